// Text inputs, read one way: every text file a person hands to afeis (keymaps,
// vocabularies, frame files, gesture scripts, programs) goes through
// read_text_file, and every message that quotes what such a file holds goes
// through quote_input(), so that no input can block a reader, hide a fault or put
// raw bytes on a terminal.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "afeis/common/result.hpp"

namespace afeis {

// The largest text file read [B]: an hour of frames at 30 frames/s is ~3 MB.
inline constexpr std::size_t kMaxTextFileBytes = 64u << 20;

// Reads the whole of `path`, a text input that the message calls `what`
// ("keymap file", "frame file"), as normalize_text() returns it.
// Only a regular file (or a symbolic link to one) is read: anything else is
// refused before it is opened for reading, so that a FIFO, a socket or a
// device never blocks. Never throws. Error: `PATH: cannot read the WHAT: REASON`,
// REASON the operating system's (strerror: "No such file or directory",
// "Is a directory", "Permission denied", "Too many levels of symbolic
// links", ...), or "not a regular file (a FIFO)" and the like, or the file
// is larger than kMaxTextFileBytes.
Result<std::string> read_text_file(const std::string& path, std::string_view what);

// The bytes of `path`, as they are, at most `max_bytes` of them: the one
// reader under read_text_file and read_file (afeis/common/files.hpp). Only a
// regular file (or a link to one) is opened; anything else is refused before
// it is opened. Error: REASON alone (strerror, "not a regular file (a FIFO)",
// "larger than N MiB ...").
Result<std::string> read_regular_file(const std::string& path, std::size_t max_bytes);

// read_text_file for a caller that names the file itself (a keymap set's
// list of `file: message`): the error is REASON alone.
Result<std::string> read_text_file_or_reason(const std::string& path);

// Reads descriptor `fd` (standard input: 0) to its end, of any type (a pipe,
// a terminal), as normalize_text() returns it; `name` and `what` are for the
// message. Blocks as the descriptor does. Error: `NAME: cannot read the
// WHAT: REASON` ("Is a directory" for `< DIR`), or more than
// kMaxTextFileBytes came; what was read is dropped.
Result<std::string> read_text_input(int fd, std::string_view name, std::string_view what);

// The text of a file's bytes as every reader sees it: one UTF-8 byte-order
// mark at the start is skipped and each CRLF line end becomes LF. Other bytes
// are left as they are (a reader reports the ones it does not accept).
std::string normalize_text(std::string bytes);

// `input`, a piece of a text input, made safe for a message: printable ASCII
// stays, a backslash becomes `\\`, any other byte (control, DEL, non-ASCII)
// becomes `\xNN`; cut to at most `max_chars` characters (never inside an
// escape), followed by `...` when some of `input` was left out. Plain ASCII
// whatever the input.
std::string escape_input(std::string_view input, std::size_t max_chars = 40);

// escape_input(input) in single quotes; when cut, the ellipsis and the size
// of the whole outside them: `'Q7'`, `'\xff\xfe'`, `'AAAA...AAAA'... (1000 bytes)`.
std::string quote_input(std::string_view input, std::size_t max_chars = 40);

}  // namespace afeis
