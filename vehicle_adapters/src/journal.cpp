// The program journal: read at open, one fsync'd line per record.
#include "afeis/vehicle/journal.hpp"

#include <fcntl.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace afeis::vehicle {
namespace {

constexpr std::size_t kMaxIdLength = 256;

std::string os_error(const std::string& what) { return what + ": " + std::strerror(errno); }

bool valid_id(const std::string& id) {
  if (id.empty() || id.size() > kMaxIdLength) return false;
  for (unsigned char c : id) {
    if (c <= ' ' || c == 0x7f) return false;  // no spaces, no control characters
  }
  return true;
}

// A line as it can be shown in a message: at most 60 characters, odd bytes as '?'.
std::string printable(const std::string& line) {
  std::string out;
  for (unsigned char c : line.substr(0, 60)) out += (c < ' ' || c >= 0x7f) ? '?' : static_cast<char>(c);
  return line.size() > 60 ? out + "..." : out;
}

// Closes a descriptor on every early return of open().
struct FdGuard {
  int fd;
  ~FdGuard() {
    if (fd >= 0) ::close(fd);
  }
  int release() {
    const int f = fd;
    fd = -1;
    return f;
  }
};

// Makes the file's directory entry durable, so a new journal survives a crash.
void sync_directory(const std::filesystem::path& dir) {
  const int d = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (d < 0) return;  // best effort: the file itself is fsync'd on every write
  ::fsync(d);
  ::close(d);
}

}  // namespace

Result<ProgramJournal> ProgramJournal::open(const std::string& path) {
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

  // Only lines ended by '\n' were written completely: a record is one write
  // followed by fsync, so a kill or crash mid-record leaves at most a tail
  // without '\n'. That record never returned success, so it never happened;
  // cut it off so that the next record does not run on from it.
  const std::size_t last_newline = content.rfind('\n');
  const std::size_t complete = last_newline == std::string::npos ? 0 : last_newline + 1;
  if (complete < content.size()) {
    if (::ftruncate(fd.fd, static_cast<off_t>(complete)) != 0 || ::fsync(fd.fd) != 0) {
      return Error{os_error(where + ": cannot cut off the unfinished last line")};
    }
    content.resize(complete);
  }

  ProgramJournal journal(path, -1);
  std::size_t line_no = 0;
  for (std::size_t begin = 0; begin < content.size();) {
    const std::size_t end = content.find('\n', begin);
    const std::string line = content.substr(begin, end - begin);
    begin = end + 1;
    ++line_no;
    const std::string at = path + ":" + std::to_string(line_no) + ": ";
    const std::size_t space = line.find(' ');
    const std::string word = line.substr(0, space);
    const std::string id = space == std::string::npos ? "" : line.substr(space + 1);
    if ((word != "accepted" && word != "done") || !valid_id(id)) {
      return Error{at + "corrupt line '" + printable(line) + "', expected 'accepted ID' or 'done ID'"};
    }
    Status s = journal.apply(word, id);
    if (!s.ok()) return Error{at + s.message()};
  }
  if (!existed) sync_directory(p.parent_path());

  journal.fd_ = fd.release();
  journal.size_ = content.size();
  return Result<ProgramJournal>(std::move(journal));
}

ProgramJournal::ProgramJournal(ProgramJournal&& other) noexcept
    : path_(std::move(other.path_)),
      fd_(std::exchange(other.fd_, -1)),
      size_(other.size_),
      done_(std::move(other.done_)),
      accepted_(std::move(other.accepted_)) {}

ProgramJournal& ProgramJournal::operator=(ProgramJournal&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(other.path_);
    fd_ = std::exchange(other.fd_, -1);
    size_ = other.size_;
    done_ = std::move(other.done_);
    accepted_ = std::move(other.accepted_);
  }
  return *this;
}

ProgramJournal::~ProgramJournal() {
  if (fd_ >= 0) ::close(fd_);
}

bool ProgramJournal::seen(const std::string& program_id) const { return done_.count(program_id) > 0; }

bool ProgramJournal::done(const std::string& program_id) const {
  auto it = done_.find(program_id);
  return it != done_.end() && it->second;
}

std::vector<std::string> ProgramJournal::unfinished() const {
  std::vector<std::string> out;
  for (const std::string& id : accepted_) {
    if (!done(id)) out.push_back(id);
  }
  return out;
}

Status ProgramJournal::record_accepted(const std::string& program_id) {
  if (!valid_id(program_id)) return Error{"journal " + path_ + ": bad program id '" + printable(program_id) + "'"};
  if (seen(program_id)) return Error{"journal " + path_ + ": program " + program_id + " was accepted before"};
  Status s = append("accepted " + program_id + "\n");
  if (!s.ok()) return s;
  return apply("accepted", program_id);
}

Status ProgramJournal::record_done(const std::string& program_id) {
  if (!valid_id(program_id)) return Error{"journal " + path_ + ": bad program id '" + printable(program_id) + "'"};
  if (!seen(program_id)) return Error{"journal " + path_ + ": program " + program_id + " was never accepted"};
  if (done(program_id)) return Error{"journal " + path_ + ": program " + program_id + " is already done"};
  Status s = append("done " + program_id + "\n");
  if (!s.ok()) return s;
  return apply("done", program_id);
}

Status ProgramJournal::apply(const std::string& word, const std::string& id) {
  auto it = done_.find(id);
  if (word == "accepted") {
    if (it != done_.end()) return Error{"program " + id + " accepted twice"};
    done_.emplace(id, false);
    accepted_.push_back(id);
    return Status::Ok();
  }
  if (it == done_.end()) return Error{"'done " + id + "' before 'accepted " + id + "'"};
  if (it->second) return Error{"program " + id + " done twice"};
  it->second = true;
  return Status::Ok();
}

// Cuts the file back to its last acknowledged record. Best effort: if this
// fails too, a partial line is cut off by the next open(); a whole line that
// was never acknowledged would count as recorded (it errs towards not
// running a program twice).
void ProgramJournal::take_back() {
  if (::ftruncate(fd_, static_cast<off_t>(size_)) != 0) {
    // nothing more to do here; see above
  }
}

// One line, one write, then fsync: the record exists once this returns Ok.
Status ProgramJournal::append(const std::string& line) {
  const std::string where = "journal " + path_;
  if (fd_ < 0) return Error{where + ": not open"};
  std::size_t written = 0;
  while (written < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + written, line.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = os_error(where + ": cannot write");
      // Take back a partial line so the next record starts on its own line.
      take_back();
      return Error{why};
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd_) != 0) {
    // Not durable, so not recorded: take it back, as for a failed write.
    const std::string why = os_error(where + ": cannot fsync");
    take_back();
    return Error{why};
  }
  size_ += line.size();
  return Status::Ok();
}

}  // namespace afeis::vehicle
