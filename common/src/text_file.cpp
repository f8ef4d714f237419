// The one reader of text inputs (stat, refuse what is not a regular file,
// open without blocking, read, each failure the OS's reason), standard input
// read alike, and the quoting of input bytes in messages.
#include "afeis/common/text_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

namespace afeis {

namespace {

Error os_error(int err) { return Error{std::strerror(err)}; }

// True for a regular file; otherwise why a file of this type is not read.
Result<bool> refuse(const struct stat& st) {
  if (S_ISREG(st.st_mode)) return true;
  if (S_ISDIR(st.st_mode)) return os_error(EISDIR);
  const char* kind = S_ISFIFO(st.st_mode)  ? "a FIFO"
                     : S_ISSOCK(st.st_mode) ? "a socket"
                     : S_ISCHR(st.st_mode)  ? "a character device"
                     : S_ISBLK(st.st_mode)  ? "a block device"
                                            : "of an unknown type";
  return Error{std::string("not a regular file (") + kind + ")"};
}

Error too_large(std::size_t max_bytes) {
  return Error{"larger than " + std::to_string(max_bytes >> 20) + " MiB, the most " +
               (max_bytes == kMaxTextFileBytes ? std::string("a text input") : std::string("such a file")) +
               " may be"};
}

// `input` escaped, at most `max_chars` characters of it (an escape is never
// cut in half); `*whole` false when some of `input` was left out.
std::string escape_prefix(std::string_view input, std::size_t max_chars, bool* whole) {
  static const char kHex[] = "0123456789abcdef";
  std::string out;
  std::size_t i = 0;
  for (; i < input.size(); ++i) {
    const auto c = static_cast<unsigned char>(input[i]);
    char piece[4];
    std::size_t len = 0;
    if (c == '\\') {
      piece[len++] = '\\';
      piece[len++] = '\\';
    } else if (c >= 0x20 && c < 0x7f) {
      piece[len++] = static_cast<char>(c);
    } else {
      piece[len++] = '\\';
      piece[len++] = 'x';
      piece[len++] = kHex[c >> 4];
      piece[len++] = kHex[c & 0xf];
    }
    if (out.size() + len > max_chars) break;
    out.append(piece, len);
  }
  *whole = i == input.size();
  return out;
}

// Reads `fd` to its end; the error the OS's reason.
Result<std::string> read_all(int fd, std::size_t max_bytes = kMaxTextFileBytes) {
  std::string bytes;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return os_error(errno);
    if (n == 0) return bytes;
    bytes.append(buf, static_cast<std::size_t>(n));
    if (bytes.size() > max_bytes) return too_large(max_bytes);
  }
}

}  // namespace

Result<std::string> read_regular_file(const std::string& path, std::size_t max_bytes) {
  // Asked before the open, so that a FIFO or a device is never opened for
  // reading (a FIFO's open blocks until a writer comes; a device's may act).
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return os_error(errno);
  if (auto r = refuse(st); !r.ok()) return r.error();
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes) return too_large(max_bytes);

  // O_NONBLOCK: were the path replaced by a FIFO since the stat, the open
  // still returns at once; the fstat below then refuses it.
  int fd;
  do {
    fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) return os_error(errno);
  auto fail = [fd](Error e) {
    ::close(fd);
    return e;
  };
  if (::fstat(fd, &st) != 0) return fail(os_error(errno));
  if (auto r = refuse(st); !r.ok()) return fail(r.error());

  auto bytes = read_all(fd, max_bytes);  // too large: the file grew since the stat
  ::close(fd);                           // read-only: nothing a failed close could lose
  return bytes;
}

Result<std::string> read_text_file_or_reason(const std::string& path) {
  AFEIS_TRY(bytes, read_regular_file(path, kMaxTextFileBytes));
  return normalize_text(std::move(bytes.value()));
}

Result<std::string> read_text_input(int fd, std::string_view name, std::string_view what) {
  auto bytes = read_all(fd);
  if (!bytes.ok()) {
    return Error{std::string(name) + ": cannot read the " + std::string(what) + ": " +
                 bytes.error().message};
  }
  return normalize_text(std::move(bytes.value()));
}

Result<std::string> read_text_file(const std::string& path, std::string_view what) {
  auto text = read_text_file_or_reason(path);
  if (!text.ok()) {
    return Error{path + ": cannot read the " + std::string(what) + ": " + text.error().message};
  }
  return text;
}

std::string normalize_text(std::string bytes) {
  std::size_t from = 0;
  if (bytes.compare(0, 3, "\xEF\xBB\xBF") == 0) from = 3;
  std::size_t to = 0;
  for (std::size_t i = from; i < bytes.size(); ++i) {
    if (bytes[i] == '\r' && i + 1 < bytes.size() && bytes[i + 1] == '\n') continue;
    bytes[to++] = bytes[i];
  }
  bytes.resize(to);
  return bytes;
}

std::string escape_input(std::string_view input, std::size_t max_chars) {
  bool whole = true;
  std::string out = escape_prefix(input, max_chars, &whole);
  if (!whole) out += "...";
  return out;
}

std::string quote_input(std::string_view input, std::size_t max_chars) {
  bool whole = true;
  std::string out = "'" + escape_prefix(input, max_chars, &whole) + "'";
  if (!whole) out += "... (" + std::to_string(input.size()) + " bytes)";
  return out;
}

}  // namespace afeis
