// An append-only journal of lines, each written and fsync'd before the
// caller acts on it, so that a process killed at any moment restarts from
// exactly what it had done. A last line without its newline was cut off by
// the kill mid-write: it is ignored and cut off when the journal opens.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "afeis/common/file_system.hpp"
#include "afeis/common/result.hpp"

namespace afeis {

class LineJournal {
 public:
  // Opens (creating the file and its directory) and reads every line, through
  // `fs`, which must outlive the journal (tests pass one that injects faults).
  // Errors, each "journal PATH: ...: REASON": the directory cannot be created,
  // the file cannot be opened or read, an unfinished last line cannot be cut
  // off.
  static Result<LineJournal> open(const std::string& path, FileSystem& fs = FileSystem::posix());
  LineJournal(LineJournal&& o) noexcept;
  LineJournal& operator=(LineJournal&& o) noexcept;
  LineJournal(const LineJournal&) = delete;
  LineJournal& operator=(const LineJournal&) = delete;
  ~LineJournal();

  // The complete lines read at open().
  const std::vector<std::string>& lines() const { return lines_; }
  // Appends one line (no newline inside) and syncs it to disk; the line
  // exists once this returns Ok. A failed append is taken back; if taking it
  // back fails too, the part written is cut off before the next line is
  // written (that append fails if it still cannot be) or by the next open().
  // Errors, each "journal PATH: ...": cannot write or sync (REASON), cannot
  // cut off that partial line, a newline in `line`, not open (moved from).
  Status append(const std::string& line);
  const std::string& path() const { return path_; }

 private:
  LineJournal() = default;
  void take_back();
  std::string path_;
  FileSystem* fs_ = nullptr;  // null once moved from
  FileSystem::File file_ = -1;
  std::size_t size_ = 0;  // bytes of complete lines in the file
  bool torn_ = false;     // a take-back failed: bytes past size_ are a partial line
  std::vector<std::string> lines_;
};

// The default directory for service state: $AFEIS_STATE_DIR, else
// $XDG_STATE_HOME/afeis, else $HOME/.local/state/afeis, else ./afeis-state.
std::string default_state_dir();

}  // namespace afeis
