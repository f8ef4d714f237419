#include "ids.hpp"

#include <cstdio>

namespace afeis::services {

namespace {

bool id_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
         c == '-';
}
bool alnum(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'); }

// The id as a message shows it: quoted, other bytes as \xNN, cut at 80.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (std::size_t i = 0; i < s.size() && i < 80; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f && c != '\'' && c != '\\') {
      out += static_cast<char>(c);
    } else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      out += b;
    }
  }
  if (s.size() > 80) out += "...";
  return out + "'";
}

}  // namespace

Status check_id(const std::string& id, const std::string& what) {
  const std::string head = what + ": " + quoted(id) + ": ";
  if (id.empty()) return Error{what + ": an id may not be empty"};
  if (id.size() > kMaxIdLength) {
    return Error{head + "longer than " + std::to_string(kMaxIdLength) + " characters"};
  }
  if (!alnum(id[0])) return Error{head + "must start with a letter or a digit"};
  for (char c : id) {
    if (!id_char(c)) return Error{head + "may hold only letters, digits and . _ - (an id is a name, not a path)"};
  }
  return Status::Ok();
}

Status check_program_id(const std::string& id, const std::string& what) {
  const std::size_t slash = id.rfind('/');
  if (slash == std::string::npos) return Error{what + ": " + quoted(id) + ": not <interpreter id>/<number>"};
  AFEIS_CHECK(check_id(id.substr(0, slash), what + " (its interpreter id)"));
  const std::string n = id.substr(slash + 1);
  bool digits = !n.empty() && n.size() <= 19 && n[0] != '0';
  for (char c : n) digits = digits && c >= '0' && c <= '9';
  if (!digits) return Error{what + ": " + quoted(id) + ": the part after '/' is not a number from 1"};
  return Status::Ok();
}

}  // namespace afeis::services
