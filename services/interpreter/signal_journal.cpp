// The signal journal's lines: written by the two functions at the end, read
// back by the parser, which refuses whatever they would not have written.
#include "signal_journal.hpp"

#include <charconv>
#include <optional>
#include <string_view>
#include <system_error>

#include "afeis/common/journal.hpp"

namespace afeis::services {
namespace {

// Takes " FIELD" off the front of `rest`, leaving what follows it (which
// starts with the next space, if any). Nothing when `rest` is empty or the
// field is (two spaces in a row).
std::optional<std::string_view> take_field(std::string_view& rest) {
  if (rest.empty() || rest.front() != ' ') return std::nullopt;
  rest.remove_prefix(1);
  const std::size_t end = rest.find(' ');
  const std::string_view field = rest.substr(0, end);
  rest = end == std::string_view::npos ? std::string_view() : rest.substr(end);
  if (field.empty()) return std::nullopt;
  return field;
}

// A decimal integer, all of `text`, in [lo, hi]; nothing otherwise (a sign
// where none may be, other characters, too many digits).
template <typename T>
std::optional<T> whole_number(std::string_view text, T lo, T hi) {
  T v{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi) return std::nullopt;
  return v;
}

bool valid_gesture(std::string_view g) {
  if (g.size() > kMaxGestureLength) return false;
  for (const char ch : g) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < ' ' || c == 0x7f) return false;  // a space cannot be in a field
  }
  return true;
}

std::string quoted(std::string_view s) { return "'" + shown_bytes(s) + "'"; }

}  // namespace

Result<SignalJournalEntry> parse_signal_journal_line(const std::string& line) {
  const std::string bad = "bad line " + quoted(line) + ": ";
  const std::size_t space = line.find(' ');
  const std::string_view word = std::string_view(line).substr(0, space);
  std::string_view rest = std::string_view(line).substr(word.size());
  // " SEQ" after 'program', to the end of the line.
  auto program_seq = [&]() -> Result<std::uint64_t> {
    const auto seq_text = take_field(rest);
    if (!seq_text) return Error{bad + "no program sequence number after 'program'"};
    const auto seq = whole_number<std::uint64_t>(*seq_text, 1, kMaxProgramSeq);
    if (!seq) {
      return Error{bad + "the program sequence number " + quoted(*seq_text) + " is not a whole number from 1 to " +
                   std::to_string(kMaxProgramSeq)};
    }
    if (!rest.empty()) return Error{bad + "trailing " + quoted(rest) + " after the program sequence number"};
    return *seq;
  };
  if (word == "program") {
    AFEIS_TRY(seq, program_seq());
    return SignalJournalEntry{ProgramEntry{*seq}};
  }
  if (word == "signal") {
    const auto t_text = take_field(rest);
    if (!t_text) return Error{bad + "no signal time after 'signal'"};
    const auto t = whole_number<std::int64_t>(*t_text, 0, kMaxSignalTimeMs);
    if (!t) {
      return Error{bad + "the signal time " + quoted(*t_text) + " is not a whole number of ms from 0 to " +
                   std::to_string(kMaxSignalTimeMs) + " (since the Unix epoch, up to the year 9999)"};
    }
    const auto gesture = take_field(rest);
    if (!gesture) return Error{bad + "no gesture after the signal time"};
    if (!valid_gesture(*gesture)) {
      return Error{bad + "the gesture " + quoted(*gesture) + " is not 1 to " + std::to_string(kMaxGestureLength) +
                   " printable characters"};
    }
    SignalEntry entry{*t, std::string(*gesture), 0};
    if (!rest.empty()) {
      std::string_view after = rest;
      if (take_field(after) != std::string_view("program")) {
        return Error{bad + "trailing " + quoted(rest) + " after the gesture"};
      }
      rest = after;
      AFEIS_TRY(seq, program_seq());
      entry.program_seq = *seq;
    }
    return SignalJournalEntry{std::move(entry)};
  }
  return Error{bad + "unknown entry " + quoted(word) + ", expected 'signal TIME GESTURE' or 'program SEQ'"};
}

std::string signal_line(std::int64_t t_ms, const std::string& gesture, std::uint64_t program_seq) {
  std::string line = "signal " + std::to_string(t_ms) + " " + gesture;
  if (program_seq > 0) line += " program " + std::to_string(program_seq);
  return line;
}

std::string program_line(std::uint64_t seq) { return "program " + std::to_string(seq); }

}  // namespace afeis::services
