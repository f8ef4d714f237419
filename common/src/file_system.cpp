// The POSIX FileSystem: each operation one system call (or a loop of them),
// its failure translated here, once, into the OS's reason.
#include "afeis/common/file_system.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace afeis {

namespace {

Error os_error() { return Error{std::strerror(errno)}; }

class PosixFileSystem final : public FileSystem {
 public:
  Status create_directories(const std::string& dir) override {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return Error{ec.message()};
    return Status::Ok();
  }

  Result<Opened> open_append(const std::string& path) override {
    // Asked before the open, as std::filesystem::exists would: the race with
    // another process creating it costs at most one directory sync too many
    // or too few, and a journal has one owner.
    struct stat st;
    const bool existed = ::stat(path.c_str(), &st) == 0;
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) return os_error();
    return Opened{fd, !existed};
  }

  Result<std::string> read_all(File file) override {
    std::string content;
    char buf[65536];
    for (;;) {
      const ssize_t n = ::read(file, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) return os_error();
      if (n == 0) return content;
      content.append(buf, static_cast<std::size_t>(n));
    }
  }

  Status write(File file, std::string_view data) override {
    std::size_t written = 0;
    while (written < data.size()) {
      const ssize_t n = ::write(file, data.data() + written, data.size() - written);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) return os_error();
      // write(2) on a regular file returns 0 only for 0 bytes asked; were it
      // to happen otherwise, looping would never end.
      if (n == 0) return Error{"the write wrote nothing"};
      written += static_cast<std::size_t>(n);
    }
    return Status::Ok();
  }

  Status sync_data(File file) override {
    if (::fdatasync(file) != 0) return os_error();
    return Status::Ok();
  }

  Status truncate(File file, std::uint64_t size) override {
    if (::ftruncate(file, static_cast<off_t>(size)) != 0) return os_error();
    return Status::Ok();
  }

  Status sync_directory(const std::string& dir) override {
    const int d = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (d < 0) return os_error();
    const bool synced = ::fsync(d) == 0;
    const Error why = os_error();
    ::close(d);
    if (!synced) return why;
    return Status::Ok();
  }

  Status close(File file) override {
    // Not retried on EINTR: Linux has closed the descriptor by then, and a
    // second close could close a descriptor another thread just opened.
    if (::close(file) != 0) return os_error();
    return Status::Ok();
  }
};

}  // namespace

FileSystem& FileSystem::posix() {
  static PosixFileSystem fs;
  return fs;
}

}  // namespace afeis
