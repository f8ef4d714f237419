// The program journal: an append-only text file of the programs a vehicle
// service accepted and finished, so that a service killed and restarted does
// not run a program again when DDS redelivers it (vehicle/programs is
// transient local: a restarted reader gets the last program again).
//
// Format, one event per line, each ended by '\n':
//   accepted <program_id>
//   done <program_id>
// A program id is 1 to 96 bytes without spaces or control characters (the
// IDL's string<96>: no longer id comes over DDS).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "afeis/common/file_system.hpp"
#include "afeis/common/journal.hpp"
#include "afeis/common/result.hpp"

namespace afeis::vehicle {

class ProgramJournal {
 public:
  // Opens the journal at `path`, creating it (and its parent directories)
  // when missing, and reads what it holds; changes nothing in the file.
  // Errors: the file cannot be created or read. A line it cannot use is
  // skipped and reported (skipped()), the others are kept: a corrupt line,
  // "PATH:LINE: corrupt line 'LINE': WHAT" (unknown word, missing or bad id,
  // more after the id), or one out of order, "PATH:LINE: WHAT" (an id
  // accepted twice, done twice; "done" before "accepted" is reported too,
  // and the program counts as accepted and done). A last line without '\n'
  // is what a kill during a write leaves behind: it counts as not written, is
  // reported (torn_line()), and is cut off by the next record, so that the
  // record starts on a line of its own. The file is read and written through
  // `fs`, which must outlive the journal.
  static Result<ProgramJournal> open(const std::string& path, FileSystem& fs = FileSystem::posix());

  ProgramJournal(ProgramJournal&&) noexcept = default;
  ProgramJournal& operator=(ProgramJournal&&) noexcept = default;

  // The program was accepted (whether or not it has finished).
  bool seen(const std::string& program_id) const;
  // The program was accepted and finished (completed, failed or aborted).
  bool done(const std::string& program_id) const;
  // Programs accepted but not finished, in the order accepted: those a
  // killed service was running or had queued; the service acks them as
  // aborted after a restart and records them done.
  std::vector<std::string> unfinished() const;

  // Appends "accepted ID", flushed and fsync'd before returning. Errors: a bad
  // id, an id already seen, a failed write or fsync (then the journal is
  // unchanged in memory, and a partial line on disk is cut off before the
  // next record or at the next open).
  Status record_accepted(const std::string& program_id);
  // Appends "done ID", the same way. Errors: a bad id, an id never accepted
  // or already done, a failed write or fsync.
  Status record_done(const std::string& program_id);

  const std::string& path() const { return lines_.path(); }
  // The unfinished last line open() ignored, for the service to log; nullopt
  // when there was none.
  const std::optional<LineJournal::TornLine>& torn_line() const { return lines_.torn_line(); }
  // The complete lines open() skipped, each "PATH:LINE: what is wrong", in
  // file order, for the service to log. A skipped line may have been an
  // "accepted ID": seen() cannot vouch for that id.
  const std::vector<std::string>& skipped() const { return skipped_; }

 private:
  explicit ProgramJournal(LineJournal lines) : lines_(std::move(lines)) {}
  Status apply(const std::string& word, const std::string& id);  // in memory only

  LineJournal lines_;                           // the file: one fsync'd line per record
  std::unordered_map<std::string, bool> done_;  // id -> finished
  std::vector<std::string> accepted_;           // ids in the order accepted
  std::vector<std::string> skipped_;            // lines open() could not use
};

}  // namespace afeis::vehicle
