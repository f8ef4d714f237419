// An append-only journal of lines, each written and fsync'd before the
// caller acts on it, so that a process killed at any moment restarts from
// exactly what it had done. A last line without its newline was cut off by
// the kill mid-write: it is ignored, reported to the owner (torn_line()), and
// cut off by the first append, never by open(), so that a journal its owner
// refuses is left as it was.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "afeis/common/file_system.hpp"
#include "afeis/common/result.hpp"

namespace afeis {

class LineJournal {
 public:
  // Opens (creating the file and its directory) and reads every line, through
  // `fs`, which must outlive the journal (tests pass one that injects faults).
  // Changes nothing in an existing file: an unfinished last line is only
  // reported (torn_line()) and cut off by the first append(). Errors, each
  // "journal PATH: ...: REASON": the directory cannot be created, the file
  // cannot be opened or read.
  static Result<LineJournal> open(const std::string& path, FileSystem& fs = FileSystem::posix());
  LineJournal(LineJournal&& o) noexcept;
  LineJournal& operator=(LineJournal&& o) noexcept;
  LineJournal(const LineJournal&) = delete;
  LineJournal& operator=(const LineJournal&) = delete;
  ~LineJournal();

  // The complete lines read at open().
  const std::vector<std::string>& lines() const { return lines_; }

  // The bytes open() found after the last '\n': a line whose write a kill
  // cut off. That append never returned, so the line never happened: it is
  // not in lines(). The owner logs `message`.
  struct TornLine {
    std::size_t line = 0;   // its line number, from 1 (lines().size() + 1)
    std::size_t bytes = 0;  // its length [B]
    std::string shown;      // its bytes as shown_bytes() shows them
    // "journal PATH:LINE: ignoring an unfinished last line of N bytes 'SHOWN'
    // (a write cut off by a kill: it never happened); it is cut off before
    // the next line is appended"
    std::string message;
  };
  // What open() found; nullopt when the file ended with a complete line (or
  // was empty). Stays as it was after the first append cut the line off.
  const std::optional<TornLine>& torn_line() const { return torn_line_; }

  // Appends one line (no newline inside) and syncs it to disk; the line
  // exists once this returns Ok. Before it, the bytes past the last complete
  // line (an unfinished line found by open(), or the part of a failed append
  // that could not be taken back) are cut off; if they cannot be, nothing is
  // written and this fails. A failed append is taken back; if taking it back
  // fails too, the part written is cut off before the next line is written,
  // or ignored by the next open().
  // Errors, each "journal PATH: ...": cannot write or sync (REASON), cannot
  // cut off an unfinished line, a newline in `line`, not open (moved from).
  Status append(const std::string& line);
  const std::string& path() const { return path_; }

 private:
  LineJournal() = default;
  void take_back();
  std::string path_;
  FileSystem* fs_ = nullptr;  // null once moved from
  FileSystem::File file_ = -1;
  std::size_t size_ = 0;  // bytes of complete lines in the file
  bool torn_ = false;     // bytes past size_ are an unfinished line, to cut off before appending
  std::vector<std::string> lines_;
  std::optional<TornLine> torn_line_;
};

// Bytes read from a journal as a message shows them, so that a corrupt or
// torn line cannot garble a log: printable ASCII as it is, a backslash as
// "\\", any other byte as "\xNN"; past `max` bytes, cut off and followed by
// "...".
std::string shown_bytes(std::string_view bytes, std::size_t max = 60);

// The default directory for service state: $AFEIS_STATE_DIR, else
// $XDG_STATE_HOME/afeis, else $HOME/.local/state/afeis, else ./afeis-state.
std::string default_state_dir();

}  // namespace afeis
