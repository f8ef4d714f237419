// Input and output files checked through POSIX calls, each failure
// translated here, once, into the path and the OS's reason.
#include "afeis/common/files.hpp"
#include "afeis/common/text_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace afeis {
namespace {

std::string reason(int error) { return std::strerror(error); }

// The folder a file at `path` goes in: "." for a bare name.
std::string folder_of(const std::string& path) {
  const std::string parent = std::filesystem::path(path).parent_path().string();
  return parent.empty() ? "." : parent;
}

// Creates and removes an empty file in `dir`: the one sure answer to "may
// files be created here" (access(2) says yes to root in /proc).
Status probe(const std::string& dir) {
  static std::atomic<int> counter{0};
  const std::string name = dir + "/.afeis-probe-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return Error{reason(errno)};
  ::close(fd);
  ::unlink(name.c_str());
  return Status::Ok();
}

// The nearest of `path` and its parents that exists, with its status; an
// error other than "does not exist" on the way is returned.
Result<std::pair<std::string, struct stat>> nearest_existing(const std::string& path) {
  std::filesystem::path p(path);
  for (;;) {
    const std::string s = p.empty() ? "." : p.string();
    struct stat st;
    if (::stat(s.c_str(), &st) == 0) return std::make_pair(s, st);
    if (errno != ENOENT && errno != ENOTDIR) return Error{s + ": " + reason(errno)};
    if (p.empty() || p == p.root_path()) return Error{s + ": " + reason(errno)};
    p = p.parent_path();
  }
}

}  // namespace

Status check_input_file(const std::string& path) {
  if (path.empty()) return Error{"an empty file name"};
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return Error{path + ": cannot open: " + reason(errno)};
  if (S_ISDIR(st.st_mode)) return Error{path + ": is a directory, not a file"};
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return Error{path + ": cannot open: " + reason(errno)};
  ::close(fd);
  return Status::Ok();
}

Result<std::string> read_file(const std::string& path) {
  if (path.empty()) return Error{"an empty file name"};
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return Error{path + ": is a directory, not a file"};
  // The one reader of the project (text_file.hpp): a FIFO or a device is refused, never opened.
  auto bytes = read_regular_file(path, kMaxFileBytes);
  if (!bytes.ok()) return Error{path + ": cannot open: " + bytes.error().message};
  return bytes;
}

Status check_output_file(const std::string& path, Folders folders) {
  if (path.empty()) return Error{"an empty output file name"};
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return Error{path + ": is a directory"};
    // O_NONBLOCK: a FIFO without a reader fails here instead of hanging.
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) return Error{path + ": cannot write: " + reason(errno)};
    ::close(fd);
  }
  const std::string folder = folder_of(path);
  std::string in = folder;
  if (::stat(folder.c_str(), &st) != 0) {
    if (folders == Folders::kMustExist || (errno != ENOENT && errno != ENOTDIR)) {
      return Error{path + ": the folder " + folder + " does not exist"};
    }
    auto nearest = nearest_existing(folder);
    if (!nearest.ok()) return Error{path + ": " + nearest.error().message};
    in = nearest->first;
    st = nearest->second;
  }
  if (!S_ISDIR(st.st_mode)) return Error{path + ": " + in + " is not a directory"};
  if (Status s = probe(in); !s.ok()) return Error{path + ": cannot create files in " + in + ": " + s.message()};
  return Status::Ok();
}

Status check_output_dir(const std::string& dir) {
  if (dir.empty()) return Error{"an empty output directory name"};
  auto nearest = nearest_existing(dir);
  if (!nearest.ok()) return Error{dir + ": " + nearest.error().message};
  const std::string& in = nearest->first;
  if (!S_ISDIR(nearest->second.st_mode)) {
    return Error{in == dir ? dir + ": is not a directory" : dir + ": " + in + " is not a directory"};
  }
  if (Status s = probe(in); !s.ok()) {
    return Error{in == dir ? dir + ": cannot create files in it: " + s.message()
                           : dir + ": cannot create it in " + in + ": " + s.message()};
  }
  return Status::Ok();
}

}  // namespace afeis
