#include "afeis/common/journal.hpp"

#include <fcntl.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>

namespace afeis {

namespace {

std::string os_error(const std::string& what) { return what + ": " + std::strerror(errno); }

// Closes a descriptor on every early return of open().
struct FdGuard {
  int fd;
  ~FdGuard() {
    if (fd >= 0) ::close(fd);
  }
  int release() { return std::exchange(fd, -1); }
};

// Makes the file's directory entry durable, so a new journal survives a crash.
void sync_directory(const std::filesystem::path& dir) {
  const int d = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (d < 0) return;  // best effort: the file itself is synced on every write
  ::fsync(d);
  ::close(d);
}

}  // namespace

Result<LineJournal> LineJournal::open(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string where = "journal " + path;
  std::error_code ec;
  if (p.has_parent_path()) {
    std::filesystem::create_directories(p.parent_path(), ec);
    if (ec) return Error{where + ": cannot create directory " + p.parent_path().string() + ": " + ec.message()};
  }
  const bool existed = std::filesystem::exists(p, ec);
  FdGuard fd{::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644)};
  if (fd.fd < 0) return Error{os_error(where + ": cannot open")};
  std::string content;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd.fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Error{os_error(where + ": cannot read")};
    if (n == 0) break;
    content.append(buf, static_cast<std::size_t>(n));
  }
  // Only lines ended by '\n' were written completely: a line is one write
  // followed by a sync, so a kill mid-write leaves at most a tail without
  // '\n'. That append never returned success, so it never happened; cut it
  // off so that the next line does not run on from it.
  const std::size_t last_newline = content.rfind('\n');
  const std::size_t complete = last_newline == std::string::npos ? 0 : last_newline + 1;
  if (complete < content.size()) {
    if (::ftruncate(fd.fd, static_cast<off_t>(complete)) != 0 || ::fsync(fd.fd) != 0) {
      return Error{os_error(where + ": cannot cut off the unfinished last line")};
    }
    content.resize(complete);
  }
  LineJournal j;
  j.path_ = path;
  for (std::size_t begin = 0; begin < content.size();) {
    const std::size_t end = content.find('\n', begin);
    j.lines_.push_back(content.substr(begin, end - begin));
    begin = end + 1;
  }
  if (!existed) sync_directory(p.parent_path());
  j.fd_ = fd.release();
  j.size_ = content.size();
  return j;
}

LineJournal::LineJournal(LineJournal&& o) noexcept
    : path_(std::move(o.path_)), fd_(std::exchange(o.fd_, -1)), size_(o.size_), lines_(std::move(o.lines_)) {}

LineJournal& LineJournal::operator=(LineJournal&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(o.path_);
    fd_ = std::exchange(o.fd_, -1);
    size_ = o.size_;
    lines_ = std::move(o.lines_);
  }
  return *this;
}

LineJournal::~LineJournal() {
  if (fd_ >= 0) ::close(fd_);
}

Status LineJournal::append(const std::string& line) {
  const std::string where = "journal " + path_;
  if (fd_ < 0) return Error{where + ": not open"};
  if (line.find('\n') != std::string::npos) return Error{where + ": a line may not hold a newline"};
  const std::string data = line + "\n";
  std::size_t written = 0;
  while (written < data.size()) {
    const ssize_t n = ::write(fd_, data.data() + written, data.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = os_error(where + ": cannot write");
      take_back();
      return Error{why};
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fdatasync(fd_) != 0) {
    // Not durable, so not recorded: take it back, as for a failed write.
    const std::string why = os_error(where + ": cannot sync");
    take_back();
    return Error{why};
  }
  size_ += data.size();
  return Status::Ok();
}

// Cuts the file back to its last line that was acknowledged. Best effort: if
// this fails too, a partial line is cut off by the next open().
void LineJournal::take_back() {
  if (::ftruncate(fd_, static_cast<off_t>(size_)) != 0) {
    // nothing more to do here; see above
  }
}

std::string default_state_dir() {
  if (const char* s = std::getenv("AFEIS_STATE_DIR"); s != nullptr && *s != '\0') return s;
  if (const char* s = std::getenv("XDG_STATE_HOME"); s != nullptr && *s != '\0') return std::string(s) + "/afeis";
  if (const char* s = std::getenv("HOME"); s != nullptr && *s != '\0') return std::string(s) + "/.local/state/afeis";
  return "afeis-state";
}

}  // namespace afeis
