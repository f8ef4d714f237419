#include "afeis/common/config.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace afeis {

namespace {

std::string line_of(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? std::to_string(m.line + 1) : "?";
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
  return c;
}

Result<Config> Config::load(const std::string& path) {
  if (path.empty()) return parse("", "(no configuration)");
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot read the configuration file"};
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

std::string Config::where(const std::string& key) const {
  std::string line = "?";
  if (node_ && node_->IsMap() && (*node_)[key]) line = line_of((*node_)[key]);
  else if (node_) line = line_of(*node_);
  if (line == "?") return file_ + ": " + prefix_ + key;
  return file_ + ":" + line + ": " + prefix_ + key;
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
    if (!item.IsScalar()) return Error{file_ + ":" + line_of(item) + ": " + prefix_ + key + ": expected a list of values"};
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
  c.node_ = std::make_shared<YAML::Node>(n);
  return c;
}

Status Config::only(const std::set<std::string>& known) const {
  if (!node_ || !node_->IsMap()) return Status::Ok();
  for (const auto& kv : *node_) {
    const std::string k = kv.first.as<std::string>();
    if (known.count(k) == 0) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      return Error{file_ + ":" + line_of(kv.first) + ": unknown key '" + prefix_ + k + "' (known: " + list + ")"};
    }
  }
  return Status::Ok();
}

}  // namespace afeis
