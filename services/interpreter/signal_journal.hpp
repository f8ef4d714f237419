// The interpreter's signal journal, line by line: what each line says and the
// range of every number in it. The file itself is a LineJournal.
//
//   signal <t> <gesture>   a confirmed signal, fed at t [ms since the Unix
//                          epoch, the interpreter's clock]
//   signal <t> <gesture> program <seq>
//                          the same, and the program (or ABORT) it completed
//                          was handed out as id "<interpreter id>/<seq>": the
//                          signal and its program are one line, so that a
//                          kill can never leave one without the other
//   program <seq>          (written by earlier versions, still read) program
//                          id "<interpreter id>/<seq>" was handed out for the
//                          signal before it
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>

#include "afeis/common/result.hpp"

namespace afeis::services {

// The latest signal time a journal may hold [ms]: 9999-12-31T23:59:59.999Z.
// The interpreter writes now_ns() / 10^6, so a time before 1970 or past year
// 9999 is no time it wrote; the bound also leaves int64 room for every
// window and timeout added to a time.
inline constexpr std::int64_t kMaxSignalTimeMs = 253402300799999;
// The largest program sequence number a journal may hold: 2^53 - 1. At a
// program every millisecond that is 285 000 years of programs, so a larger
// one is corruption, not history; it is far enough below 2^64 that the ++ of
// the next program can never wrap onto ids vehicles have already run; and it
// is exact as a double.
inline constexpr std::uint64_t kMaxProgramSeq = (std::uint64_t{1} << 53) - 1;
// A gesture name is at most 64 bytes (the IDL's string<64>).
inline constexpr std::size_t kMaxGestureLength = 64;

struct SignalEntry {
  std::int64_t t_ms = 0;  // [ms since the Unix epoch], 0 to kMaxSignalTimeMs
  std::string gesture;    // 1 to kMaxGestureLength bytes, no spaces or control characters
  std::uint64_t program_seq = 0;  // the program it completed was sent as this id; 0: none
};
struct ProgramEntry {
  std::uint64_t seq = 0;  // 1 to kMaxProgramSeq
};
using SignalJournalEntry = std::variant<SignalEntry, ProgramEntry>;

// Reads one line, exactly as signal_line() and program_line() write it: one
// space between fields, nothing after the last, decimal numbers in range.
// Error, without the place (the caller puts "FILE:LINE: " before it):
// "bad line 'LINE': WHAT", WHAT naming the bad field ("the program sequence
// number '-5' is not a whole number from 1 to 9007199254740991", "trailing
// ' x' after the gesture", ...). The line is shown escaped (shown_bytes).
Result<SignalJournalEntry> parse_signal_journal_line(const std::string& line);

// The line the interpreter appends for a signal; `program_seq` > 0: the
// program it completed was sent with that sequence number.
std::string signal_line(std::int64_t t_ms, const std::string& gesture, std::uint64_t program_seq = 0);
// The line earlier versions appended after the signal that completed a program.
std::string program_line(std::uint64_t seq);

}  // namespace afeis::services
