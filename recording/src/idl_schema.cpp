// idl_schema: a scan of the IDL's definitions (module, struct, enum) with
// their text, then the wanted struct's dependencies in definition order.
#include "afeis/recording/idl_schema.hpp"

#include <cctype>
#include <map>
#include <set>
#include <vector>

namespace afeis::recording {
namespace {

struct Definition {
  std::string module;  // "afeis::msg"
  std::string name;    // "GestureFrame"
  std::string text;    // from its leading comment to its ';'
  std::set<std::string> words;  // every identifier of its body
};

std::string scoped(const std::string& module, const std::string& name) {
  return module.empty() ? name : module + "::" + name;
}

// "afeis::msg" → {"afeis", "msg"}; "" → {}.
std::vector<std::string> split(const std::string& module) {
  std::vector<std::string> out;
  for (std::size_t from = 0; from < module.size();) {
    const std::size_t p = module.find("::", from);
    out.push_back(module.substr(from, p == std::string::npos ? std::string::npos : p - from));
    from = p == std::string::npos ? module.size() : p + 2;
  }
  return out;
}

bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

class Scanner {
 public:
  explicit Scanner(std::string_view s) : s_(s) {}

  Result<std::vector<Definition>> run() {
    std::vector<std::string> modules;
    std::vector<Definition> defs;
    while (skip_space_and_comments(), pos_ < s_.size()) {
      const std::size_t start = pos_;
      if (s_[pos_] == '}') {  // a module ends
        if (modules.empty()) return Error{"idl:" + std::to_string(line(pos_)) + ": '}' closes nothing"};
        modules.pop_back();
        ++pos_;
        skip_space_and_comments();
        if (pos_ < s_.size() && s_[pos_] == ';') ++pos_;
        continue;
      }
      const std::string word = ident();
      if (word.empty()) {
        ++pos_;
        continue;
      }
      skip_space_and_comments();
      const std::string name = ident();
      if (word == "module") {
        skip_space_and_comments();
        if (pos_ >= s_.size() || s_[pos_] != '{') return Error{"idl:" + std::to_string(line(start)) + ": module without '{'"};
        ++pos_;
        modules.push_back(name);
        continue;
      }
      if (word != "struct" && word != "enum") continue;
      skip_space_and_comments();
      if (pos_ >= s_.size() || s_[pos_] != '{') continue;  // a forward declaration
      const std::size_t open = pos_;
      int depth = 0;
      for (; pos_ < s_.size(); ++pos_) {
        skip_comment();
        if (pos_ >= s_.size()) break;
        if (s_[pos_] == '{') ++depth;
        if (s_[pos_] == '}' && --depth == 0) break;
      }
      if (depth != 0) return Error{"idl:" + std::to_string(line(open)) + ": '{' of " + name + " is never closed"};
      ++pos_;
      skip_space_and_comments();
      if (pos_ < s_.size() && s_[pos_] == ';') ++pos_;
      Definition d;
      for (std::size_t i = 0; i < modules.size(); ++i) d.module += (i ? "::" : "") + modules[i];
      d.name = name;
      d.text = std::string(s_.substr(leading_comment(start), pos_ - leading_comment(start)));
      d.words = words(s_.substr(open, pos_ - open));
      defs.push_back(std::move(d));
    }
    if (!modules.empty()) return Error{"idl: module " + modules.back() + " is never closed"};
    return defs;
  }

 private:
  void skip_comment() {
    if (s_.compare(pos_, 2, "//") == 0) {
      while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
    } else if (s_.compare(pos_, 2, "/*") == 0) {
      const std::size_t end = s_.find("*/", pos_ + 2);
      pos_ = end == std::string_view::npos ? s_.size() : end + 2;
    }
  }
  void skip_space_and_comments() {
    for (;;) {
      while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
      const std::size_t before = pos_;
      if (pos_ < s_.size()) skip_comment();
      if (pos_ == before) return;
    }
  }
  std::string ident() {
    const std::size_t start = pos_;
    while (pos_ < s_.size() && ident_char(s_[pos_])) ++pos_;
    return std::string(s_.substr(start, pos_ - start));
  }
  // Where the `//` lines right above `at`'s line begin (or that line).
  std::size_t leading_comment(std::size_t at) const {
    std::size_t begin = at;
    while (begin > 0 && s_[begin - 1] != '\n') --begin;
    while (begin > 0) {
      std::size_t prev = begin - 1;  // the '\n' ending the line above
      while (prev > 0 && s_[prev - 1] != '\n') --prev;
      std::string_view l = s_.substr(prev, begin - 1 - prev);
      while (!l.empty() && std::isspace(static_cast<unsigned char>(l.front()))) l.remove_prefix(1);
      if (l.substr(0, 2) != "//") break;
      begin = prev;
    }
    return begin;
  }
  static std::set<std::string> words(std::string_view body) {
    std::set<std::string> out;
    for (std::size_t i = 0; i < body.size();) {
      if (body.compare(i, 2, "//") == 0) {
        while (i < body.size() && body[i] != '\n') ++i;
        continue;
      }
      if (!ident_char(body[i])) {
        ++i;
        continue;
      }
      const std::size_t start = i;
      while (i < body.size() && ident_char(body[i])) ++i;
      out.insert(std::string(body.substr(start, i - start)));
    }
    return out;
  }
  std::size_t line(std::size_t at) const {
    std::size_t n = 1;
    for (std::size_t i = 0; i < at && i < s_.size(); ++i) n += s_[i] == '\n';
    return n;
  }

  std::string_view s_;
  std::size_t pos_ = 0;
};

}  // namespace

Result<std::string> idl_schema(std::string_view idl, const std::string& type) {
  auto defs = Scanner(idl).run();
  if (!defs.ok()) return defs.error();
  std::map<std::string, std::size_t> by_name;  // scoped name → index
  for (std::size_t i = 0; i < defs->size(); ++i) by_name[scoped((*defs)[i].module, (*defs)[i].name)] = i;
  const auto root = by_name.find(type);
  if (root == by_name.end()) return Error{"idl: no struct " + type};
  // Dependencies: every definition of the same module that the body names,
  // and theirs (a type used before it is defined is an IDL error anyway).
  std::set<std::size_t> wanted;
  std::vector<std::size_t> todo{root->second};
  while (!todo.empty()) {
    const std::size_t i = todo.back();
    todo.pop_back();
    if (!wanted.insert(i).second) continue;
    for (const std::string& w : (*defs)[i].words) {
      const auto d = by_name.find(scoped((*defs)[i].module, w));
      if (d != by_name.end() && d->second != i) todo.push_back(d->second);
    }
  }
  // In file order, which puts each dependency before its user; one module
  // block per run of definitions in the same module.
  std::string out;
  const std::string* open_module = nullptr;
  auto close = [&]() {
    if (open_module) for (std::size_t k = 0; k < split(*open_module).size(); ++k) out += "};\n";
  };
  for (std::size_t i : wanted) {
    const Definition& d = (*defs)[i];
    if (!open_module || d.module != *open_module) {
      close();
      open_module = &d.module;
      for (const std::string& m : split(d.module)) out += "module " + m + " {\n";
    }
    out += "\n" + d.text + "\n";
  }
  close();
  return out;
}

}  // namespace afeis::recording
