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

// read_text_file for a caller that names the file itself (a keymap set's
// list of `file: message`): the error is REASON alone.
Result<std::string> read_text_file_or_reason(const std::string& path);

// The text of a file's bytes as every reader sees it: one UTF-8 byte-order
// mark at the start is skipped and each CRLF line end becomes LF. Other bytes
// are left as they are (a reader reports the ones it does not accept).
std::string normalize_text(std::string bytes);

// `input`, a piece of a text input, made safe for a message: printable ASCII
// stays, a backslash becomes `\\`, any other byte (control, DEL, non-ASCII)
// becomes `\xNN`; at most `max_bytes` bytes of `input` are shown, followed by
// `...` when there were more. Plain ASCII whatever the input.
std::string escape_input(std::string_view input, std::size_t max_bytes = 40);

// escape_input(input) in single quotes, the ellipsis outside them when cut:
// `'Q7'`, `'\xff\xfe'`, `'AAAA...AAAA'... (1000 bytes)`.
std::string quote_input(std::string_view input, std::size_t max_bytes = 40);

}  // namespace afeis
