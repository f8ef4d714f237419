#include "afeis/common/config.hpp"

#include "afeis/common/files.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace afeis {

namespace {

std::string line_of(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? std::to_string(m.line + 1) : "?";
}

// "file:line: " ("file: " when the line is unknown).
std::string head(const std::string& file, const std::string& line) {
  return line == "?" ? file + ": " : file + ":" + line + ": ";
}

// A mapping's keys are plain values, each given once. yaml-cpp keeps both
// entries of `a: 1` / `a: 2` and operator[] would quietly take the first.
// `prefix` is the mapping's own ("", "confirmation.", "services[1].").
Status check_keys(const YAML::Node& map, const std::string& file, const std::string& prefix) {
  if (!map.IsMap()) return Status::Ok();
  std::map<std::string, std::string> seen;  // key -> its line
  for (const auto& kv : map) {
    const std::string line = line_of(kv.first);
    if (!kv.first.IsScalar()) {
      const std::string name = prefix.empty() ? "" : prefix.substr(0, prefix.size() - 1) + ": ";
      return Error{head(file, line) + name + "a key must be a value, not a list or mapping"};
    }
    const auto [first, fresh] = seen.emplace(kv.first.Scalar(), line);
    if (!fresh) {
      return Error{head(file, line) + prefix + kv.first.Scalar() + ": given twice (first at line " +
                   first->second + ")"};
    }
  }
  return Status::Ok();
}

}  // namespace

Result<Config> Config::parse(const std::string& text, const std::string& name) {
  Config c;
  c.file_ = name;
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsNull() && !root.IsMap()) {
      return Error{name + ":" + line_of(root) + ": expected a mapping of keys to values"};
    }
    c.node_ = std::make_shared<YAML::Node>(root);
  } catch (const YAML::Exception& e) {
    return Error{name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg};
  }
  c.line_ = 1;  // an empty document still starts somewhere
  AFEIS_CHECK(check_keys(*c.node_, name, ""));
  return c;
}

Result<Config> Config::load(const std::string& path) {
  if (path.empty()) {
    auto none = parse("", "(no configuration)");
    if (none.ok()) none->line_ = 0;  // no file, no line
    return none;
  }
  // read_file: an ifstream's read error would pass for the end of the file.
  AFEIS_TRY(text, read_file(path));
  return parse(*text, path);
}

std::string Config::line() const {
  std::string line = node_ ? line_of(*node_) : "?";
  if (line == "?" && line_ > 0) line = std::to_string(line_);
  return line;
}

std::string Config::where(const std::string& key) const {
  std::string line = "?";
  if (node_ && node_->IsMap()) {
    for (const auto& kv : *node_) {
      if (kv.first.Scalar() == key) {
        line = line_of(kv.first);  // the key's: a null value's mark is the next token's
        break;
      }
    }
  }
  if (line == "?") line = this->line();
  return head(file_, line) + prefix_ + key;
}

std::string Config::where(const std::string& key, std::size_t index) const {
  if (has(key)) {
    const YAML::Node& map = *node_;
    const YAML::Node list = map[key];
    if (list.IsSequence() && index < list.size()) {
      return head(file_, line_of(list[index])) + prefix_ + key + "[" + std::to_string(index) + "]";
    }
  }
  return where(key);
}

std::string Config::where() const {
  const std::string at = line() == "?" ? file_ : file_ + ":" + line();
  return prefix_.empty() ? at : at + ": " + prefix_.substr(0, prefix_.size() - 1);
}

bool Config::has(const std::string& key) const {
  return node_ && node_->IsMap() && (*node_)[key] && !(*node_)[key].IsNull();
}

Result<std::string> Config::text(const std::string& key, const std::string& fallback) const {
  if (!has(key)) return fallback;
  const YAML::Node n = (*node_)[key];
  if (!n.IsScalar()) return Error{where(key) + ": expected a value, not a list or mapping"};
  return n.as<std::string>();
}

Result<double> Config::number(const std::string& key, double lo, double hi, double fallback) const {
  if (!has(key)) return fallback;
  auto t = text(key, "");
  if (!t.ok()) return t.error();
  try {
    std::size_t used = 0;
    const double v = std::stod(*t, &used);
    if (used != t->size() || !std::isfinite(v)) throw std::invalid_argument(*t);
    if (v < lo || v > hi) {
      std::ostringstream m;
      m << where(key) << ": " << *t << " is outside [" << lo << ", " << hi << "]";
      return Error{m.str()};
    }
    return v;
  } catch (const std::exception&) {
    return Error{where(key) + ": '" + *t + "' is not a number"};
  }
}

Result<std::int64_t> Config::integer(const std::string& key, std::int64_t lo, std::int64_t hi,
                                     std::int64_t fallback) const {
  if (!has(key)) return fallback;
  auto t = text(key, "");
  if (!t.ok()) return t.error();
  try {
    std::size_t used = 0;
    const long long v = std::stoll(*t, &used);
    if (used != t->size()) throw std::invalid_argument(*t);
    if (v < lo || v > hi) {
      return Error{where(key) + ": " + *t + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]"};
    }
    return static_cast<std::int64_t>(v);
  } catch (const std::exception&) {
    return Error{where(key) + ": '" + *t + "' is not a whole number"};
  }
}

Result<bool> Config::flag(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  auto t = text(key, "");
  if (!t.ok()) return t.error();
  if (*t == "true" || *t == "yes" || *t == "on") return true;
  if (*t == "false" || *t == "no" || *t == "off") return false;
  return Error{where(key) + ": '" + *t + "' is not true or false"};
}

Result<std::vector<std::string>> Config::texts(const std::string& key) const {
  std::vector<std::string> out;
  if (!has(key)) return out;
  const YAML::Node n = (*node_)[key];
  if (n.IsScalar()) {
    out.push_back(n.as<std::string>());
    return out;
  }
  if (!n.IsSequence()) return Error{where(key) + ": expected a list"};
  for (const auto& item : n) {
    if (!item.IsScalar()) return Error{where(key, out.size()) + ": expected a value, not a list or mapping"};
    out.push_back(item.as<std::string>());
  }
  return out;
}

Result<Config> Config::section(const std::string& key) const {
  Config c;
  c.file_ = file_;
  c.prefix_ = prefix_ + key + ".";
  if (!has(key)) {
    c.node_ = std::make_shared<YAML::Node>();
    return c;
  }
  const YAML::Node n = (*node_)[key];
  if (!n.IsMap()) return Error{where(key) + ": expected a mapping of keys to values"};
  AFEIS_CHECK(check_keys(n, file_, c.prefix_));
  c.node_ = std::make_shared<YAML::Node>(n);
  return c;
}

Result<std::vector<Config>> Config::items(const std::string& key) const {
  std::vector<Config> out;
  if (!has(key)) return out;
  const YAML::Node n = (*node_)[key];
  if (!n.IsSequence()) return Error{where(key) + ": expected a list of mappings"};
  for (const auto& item : n) {
    const std::size_t index = out.size();
    if (!item.IsMap()) return Error{where(key, index) + ": expected a mapping of keys to values"};
    Config c;
    c.file_ = file_;
    c.prefix_ = prefix_ + key + "[" + std::to_string(index) + "].";
    AFEIS_CHECK(check_keys(item, file_, c.prefix_));
    c.node_ = std::make_shared<YAML::Node>(item);
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<std::string> Config::keys() const {
  std::vector<std::string> out;
  if (!node_ || !node_->IsMap()) return out;
  for (const auto& kv : *node_) out.push_back(kv.first.Scalar());
  return out;
}

Status Config::only(const std::set<std::string>& known) const {
  if (!node_ || !node_->IsMap()) return Status::Ok();
  for (const auto& kv : *node_) {
    const std::string k = kv.first.Scalar();
    if (known.count(k) == 0) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      return Error{file_ + ":" + line_of(kv.first) + ": unknown key '" + prefix_ + k + "' (known: " + list + ")"};
    }
  }
  return Status::Ok();
}

}  // namespace afeis
