// The line journal over a FileSystem: read (only) at open, then one write and
// one sync per line.
#include "afeis/common/journal.hpp"

#include <cstdlib>
#include <filesystem>
#include <utility>

namespace afeis {

namespace {

// Closes the file on every early return of open().
struct FileGuard {
  FileSystem& fs;
  FileSystem::File file;
  bool open = true;
  ~FileGuard() {
    if (open) fs.close(file);  // nothing was written: nothing to lose
  }
  FileSystem::File release() {
    open = false;
    return file;
  }
};

}  // namespace

Result<LineJournal> LineJournal::open(const std::string& path, FileSystem& fs) {
  const std::filesystem::path p(path);
  const std::string where = "journal " + path;
  if (p.has_parent_path()) {
    const Status made = fs.create_directories(p.parent_path().string());
    if (!made.ok()) {
      return Error{where + ": cannot create directory " + p.parent_path().string() + ": " + made.message()};
    }
  }
  auto opened = fs.open_append(path);
  if (!opened.ok()) return Error{where + ": cannot open: " + opened.error().message};
  FileGuard guard{fs, opened->file};
  auto read = fs.read_all(opened->file);
  if (!read.ok()) return Error{where + ": cannot read: " + read.error().message};
  const std::string& content = *read;
  // Only lines ended by '\n' were written completely: a line is one write
  // followed by a sync, so a kill mid-write leaves at most a tail without
  // '\n'. That append never returned success, so it never happened. It is
  // cut off by the first append (torn_), not here: the owner may yet refuse
  // the journal, and a refused journal must be left as it was found.
  const std::size_t last_newline = content.rfind('\n');
  const std::size_t complete = last_newline == std::string::npos ? 0 : last_newline + 1;
  LineJournal j;
  j.path_ = path;
  for (std::size_t begin = 0; begin < complete;) {
    const std::size_t end = content.find('\n', begin);
    j.lines_.push_back(content.substr(begin, end - begin));
    begin = end + 1;
  }
  if (complete < content.size()) {
    TornLine t;
    t.line = j.lines_.size() + 1;
    t.bytes = content.size() - complete;
    t.shown = shown_bytes(std::string_view(content).substr(complete));
    t.message = where + ":" + std::to_string(t.line) + ": ignoring an unfinished last line of " +
                std::to_string(t.bytes) + " bytes '" + t.shown +
                "' (a write cut off by a kill: it never happened); it is cut off before the next line is appended";
    j.torn_line_ = std::move(t);
    j.torn_ = true;
  }
  // Makes the new file's directory entry durable, so a new journal survives
  // a crash. Best effort: the file itself is synced on every append.
  if (opened->created) fs.sync_directory(p.has_parent_path() ? p.parent_path().string() : ".");
  j.fs_ = &fs;
  j.file_ = guard.release();
  j.size_ = complete;
  return j;
}

LineJournal::LineJournal(LineJournal&& o) noexcept
    : path_(std::move(o.path_)),
      fs_(std::exchange(o.fs_, nullptr)),
      file_(o.file_),
      size_(o.size_),
      torn_(o.torn_),
      lines_(std::move(o.lines_)),
      torn_line_(std::move(o.torn_line_)) {}

LineJournal& LineJournal::operator=(LineJournal&& o) noexcept {
  if (this != &o) {
    if (fs_ != nullptr) fs_->close(file_);
    path_ = std::move(o.path_);
    fs_ = std::exchange(o.fs_, nullptr);
    file_ = o.file_;
    size_ = o.size_;
    torn_ = o.torn_;
    lines_ = std::move(o.lines_);
    torn_line_ = std::move(o.torn_line_);
  }
  return *this;
}

// A failed close cannot be reported from here; every acknowledged line was
// synced already, so it costs nothing that was promised.
LineJournal::~LineJournal() {
  if (fs_ != nullptr) fs_->close(file_);
}

Status LineJournal::append(const std::string& line) {
  const std::string where = "journal " + path_;
  if (fs_ == nullptr) return Error{where + ": not open"};
  if (line.find('\n') != std::string::npos) return Error{where + ": a line may not hold a newline"};
  if (torn_) {
    // A write goes to the end of the file: the line would run on from the
    // unfinished one, and size_ would no longer be where acknowledged lines
    // end. No sync of its own: the sync of the line below makes the new size
    // durable, and until then a crash leaves the unfinished line, which the
    // next open() ignores again.
    if (const Status t = fs_->truncate(file_, size_); !t.ok()) {
      return Error{where + ": cannot cut off an unfinished line before appending: " + t.message()};
    }
    torn_ = false;
  }
  const std::string data = line + "\n";
  if (const Status w = fs_->write(file_, data); !w.ok()) {
    take_back();
    return Error{where + ": cannot write: " + w.message()};
  }
  if (const Status s = fs_->sync_data(file_); !s.ok()) {
    // Not durable, so not recorded: take it back, as for a failed write.
    take_back();
    return Error{where + ": cannot sync: " + s.message()};
  }
  size_ += data.size();
  return Status::Ok();
}

// Cuts the file back to its last line that was acknowledged. If this fails
// too, the caller reports the first failure; the partial line is cut off
// before the next append, or ignored by the next open().
void LineJournal::take_back() { torn_ = !fs_->truncate(file_, size_).ok(); }

std::string shown_bytes(std::string_view bytes, std::size_t max) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (const char ch : bytes.substr(0, max)) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\\') {
      out += "\\\\";
    } else if (c >= ' ' && c < 0x7f) {
      out += ch;
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
  }
  return bytes.size() > max ? out + "..." : out;
}

std::string default_state_dir() {
  if (const char* s = std::getenv("AFEIS_STATE_DIR"); s != nullptr && *s != '\0') return s;
  if (const char* s = std::getenv("XDG_STATE_HOME"); s != nullptr && *s != '\0') return std::string(s) + "/afeis";
  if (const char* s = std::getenv("HOME"); s != nullptr && *s != '\0') return std::string(s) + "/.local/state/afeis";
  return "afeis-state";
}

}  // namespace afeis
