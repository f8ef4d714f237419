#include "afeis/common/journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace afeis {

Result<LineJournal> LineJournal::open(const std::string& path) {
  std::error_code ec;
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec) return Error{path + ": cannot create the directory " + parent.string() + ": " + ec.message()};
  LineJournal j;
  j.path_ = path;
  std::string text;
  {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  std::size_t start = 0, complete = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\n') continue;
    j.lines_.push_back(text.substr(start, i - start));
    start = i + 1;
    complete = start;
  }
  j.fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (j.fd_ < 0) return Error{path + ": cannot open the journal: " + std::strerror(errno)};
  // Drop a cut-off last line.
  if (complete != text.size() && ::ftruncate(j.fd_, static_cast<off_t>(complete)) != 0) {
    return Error{path + ": cannot drop the cut-off last line: " + std::strerror(errno)};
  }
  ::lseek(j.fd_, 0, SEEK_END);
  return j;
}

LineJournal::LineJournal(LineJournal&& o) noexcept : path_(std::move(o.path_)), fd_(o.fd_), lines_(std::move(o.lines_)) {
  o.fd_ = -1;
}

LineJournal& LineJournal::operator=(LineJournal&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(o.path_);
    fd_ = o.fd_;
    lines_ = std::move(o.lines_);
    o.fd_ = -1;
  }
  return *this;
}

LineJournal::~LineJournal() {
  if (fd_ >= 0) ::close(fd_);
}

Status LineJournal::append(const std::string& line) {
  const std::string data = line + "\n";
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd_, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Error{path_ + ": cannot write the journal: " + std::strerror(errno)};
    done += static_cast<std::size_t>(n);
  }
  if (::fdatasync(fd_) != 0) return Error{path_ + ": cannot sync the journal: " + std::strerror(errno)};
  return Status::Ok();
}

std::string default_state_dir() {
  if (const char* s = std::getenv("AFEIS_STATE_DIR"); s != nullptr && *s != '\0') return s;
  if (const char* s = std::getenv("XDG_STATE_HOME"); s != nullptr && *s != '\0') return std::string(s) + "/afeis";
  if (const char* s = std::getenv("HOME"); s != nullptr && *s != '\0') return std::string(s) + "/.local/state/afeis";
  return "afeis-state";
}

}  // namespace afeis
