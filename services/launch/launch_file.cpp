// Launch files: YAML in, a checked LaunchFile out, every error naming the
// file, the line and the field. yaml-cpp's exceptions stop here.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "launch.hpp"
#include "launch_internal.hpp"

namespace afeis::services {

namespace {

constexpr int kMaxDomain = 232;  // the largest id the RTPS port mapping allows
const char* const kTopKeys = "domain, profiles, log_level, env, services";
const char* const kServiceKeys = "name, run, exec, after, restart, env";

// "FILE:LINE: " for a node; "FILE:1: " when yaml-cpp has no position.
std::string at(const std::string& path, const YAML::Mark& mark) {
  return path + ":" + std::to_string(mark.line >= 0 ? mark.line + 1 : 1) + ": ";
}

bool is_string(const YAML::Node& n) { return n.IsScalar(); }

// Raised inside this file only, turned into an Error by load_launch_file.
struct FileError {
  std::string message;
};

std::vector<std::string> string_list(const YAML::Node& n, const std::string& where,
                                     const std::string& field, const std::string& example) {
  const std::string bad = where + "'" + field + "' must be a list of strings, like " + example;
  if (!n.IsSequence()) throw FileError{bad};
  std::vector<std::string> out;
  for (const YAML::Node& e : n) {
    if (!is_string(e)) throw FileError{bad};
    out.push_back(e.Scalar());
  }
  if (out.empty()) throw FileError{where + "'" + field + "' is empty"};
  return out;
}

// `env: {NAME: value, ...}`; `label` ("service 'x': ") goes into messages.
std::vector<std::pair<std::string, std::string>> parse_env(const YAML::Node& n, const std::string& path,
                                                           const std::string& label) {
  const std::string bad = at(path, n.Mark()) + label + "'env' must be a map of NAME: value";
  if (!n.IsMap()) throw FileError{bad};
  std::vector<std::pair<std::string, std::string>> env;
  for (auto it = n.begin(); it != n.end(); ++it) {
    if (!it->first.IsScalar() || !is_string(it->second)) throw FileError{bad};
    const std::string& name = it->first.Scalar();
    if (name.empty() || name.find('=') != std::string::npos) {
      throw FileError{at(path, it->first.Mark()) + label + "'env' name '" + name +
                      "' must be non-empty and without '='"};
    }
    const bool taken = std::any_of(env.begin(), env.end(), [&](const auto& kv) { return kv.first == name; });
    if (taken) throw FileError{at(path, it->first.Mark()) + label + "'env' names '" + name + "' twice"};
    env.emplace_back(name, it->second.Scalar());
  }
  return env;
}

struct Positions {
  int node = 1;                        // the service's own line
  std::map<std::string, int> fields;  // key → line, "after#N" for each entry
};

ServiceSpec parse_service(const YAML::Node& node, std::size_t index, const std::string& path,
                          Positions& pos) {
  pos.node = node.Mark().line + 1;
  if (!node.IsMap()) {
    throw FileError{at(path, node.Mark()) + "service #" + std::to_string(index + 1) +
                    " must be a map (name: ..., run: [...])"};
  }
  ServiceSpec spec;
  // The name first, so that every other message can use it.
  std::string label = "service #" + std::to_string(index + 1);
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == "name") {
      if (!is_string(it->second) || it->second.Scalar().empty()) {
        throw FileError{at(path, it->second.Mark()) + label + ": 'name' must be a string"};
      }
      spec.name = it->second.Scalar();
      label = "service '" + spec.name + "'";
      break;
    }
  }
  std::map<std::string, YAML::Node> fields;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : "?";
    const std::string where = at(path, it->first.Mark()) + label + ": ";
    static const std::set<std::string> kKnown = {"name", "run", "exec", "after", "restart", "env"};
    if (kKnown.count(key) == 0) {
      throw FileError{where + "unknown key '" + key + "' (expected " + kServiceKeys + ")"};
    }
    if (fields.count(key) != 0) throw FileError{where + "duplicate key '" + key + "'"};
    fields[key] = it->second;
    pos.fields[key] = it->first.Mark().line + 1;
  }
  auto where = [&](const YAML::Node& n) { return at(path, n.Mark()) + label + ": "; };
  if (auto f = fields.find("run"); f != fields.end()) {
    spec.run = string_list(f->second, where(f->second), "run", "[vehicle, --id, sim-1]");
  }
  if (auto f = fields.find("exec"); f != fields.end()) {
    spec.exec = string_list(f->second, where(f->second), "exec", "[/usr/bin/program, --flag]");
  }
  if (auto f = fields.find("after"); f != fields.end()) {
    const YAML::Node& n = f->second;
    const std::string bad = where(n) + "'after' must be a service name or a list of them";
    if (is_string(n)) {
      spec.after.push_back(n.Scalar());
      pos.fields["after#0"] = n.Mark().line + 1;
    } else if (n.IsSequence()) {
      for (const YAML::Node& e : n) {
        if (!is_string(e)) throw FileError{bad};
        pos.fields["after#" + std::to_string(spec.after.size())] = e.Mark().line + 1;
        spec.after.push_back(e.Scalar());
      }
    } else {
      throw FileError{bad};
    }
  }
  if (auto f = fields.find("restart"); f != fields.end()) {
    const std::string text = is_string(f->second) ? f->second.Scalar() : "";
    std::optional<RestartPolicy> policy = parse_restart_policy(text);
    if (!policy) {
      throw FileError{where(f->second) + "'restart' must be never, on-failure or always, got '" + text +
                      "'"};
    }
    spec.restart = *policy;
  }
  if (auto f = fields.find("env"); f != fields.end()) spec.env = parse_env(f->second, path, label + ": ");
  return spec;
}

LaunchFile parse_file(const YAML::Node& root, const std::string& path,
                      std::vector<Positions>& positions) {
  LaunchFile file;
  file.path = path;
  if (root.IsNull()) throw FileError{path + ":1: no 'services' list"};
  if (!root.IsMap()) throw FileError{at(path, root.Mark()) + "the file must be a map with a 'services' list"};
  std::map<std::string, YAML::Node> fields;
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : "?";
    static const std::set<std::string> kKnown = {"domain", "profiles", "log_level", "env", "services"};
    if (kKnown.count(key) == 0) {
      throw FileError{at(path, it->first.Mark()) + "unknown key '" + key + "' (expected " + kTopKeys + ")"};
    }
    if (fields.count(key) != 0) throw FileError{at(path, it->first.Mark()) + "duplicate key '" + key + "'"};
    fields[key] = it->second;
  }
  if (auto f = fields.find("domain"); f != fields.end()) {
    const std::string text = is_string(f->second) ? f->second.Scalar() : "";
    errno = 0;
    char* end = nullptr;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno == ERANGE || v < 0 || v > kMaxDomain) {
      throw FileError{at(path, f->second.Mark()) + "'domain' must be a whole number from 0 to " +
                      std::to_string(kMaxDomain) + ", got '" + text + "'"};
    }
    file.domain = static_cast<int>(v);
  }
  for (const char* key : {"profiles", "log_level"}) {
    auto f = fields.find(key);
    if (f == fields.end()) continue;
    if (!is_string(f->second) || f->second.Scalar().empty()) {
      throw FileError{at(path, f->second.Mark()) + "'" + key + "' must be a string"};
    }
    (std::string(key) == "profiles" ? file.profiles : file.log_level) = f->second.Scalar();
  }
  if (auto f = fields.find("env"); f != fields.end()) file.env = parse_env(f->second, path, "");
  auto s = fields.find("services");
  if (s == fields.end()) throw FileError{at(path, root.Mark()) + "no 'services' list"};
  if (!s->second.IsSequence() || s->second.size() == 0) {
    throw FileError{at(path, s->second.Mark()) + "'services' must be a list of one or more services"};
  }
  std::size_t index = 0;
  for (const YAML::Node& n : s->second) {
    positions.emplace_back();
    file.services.push_back(parse_service(n, index++, path, positions.back()));
  }
  return file;
}

}  // namespace

std::optional<RestartPolicy> parse_restart_policy(const std::string& text) {
  if (text == "never") return RestartPolicy::kNever;
  if (text == "on-failure") return RestartPolicy::kOnFailure;
  if (text == "always") return RestartPolicy::kAlways;
  return std::nullopt;
}

Result<std::vector<std::size_t>> check_services(const LaunchFile& file, const Locate& locate) {
  const std::vector<ServiceSpec>& services = file.services;
  auto at_field = [&](std::size_t i, const std::string& field) {
    const int line = locate(i, field);
    return line > 0 ? file.path + ":" + std::to_string(line) + ": " : std::string();
  };
  auto label = [&](std::size_t i) {
    return services[i].name.empty() ? "service #" + std::to_string(i + 1)
                                    : "service '" + services[i].name + "'";
  };
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < services.size(); ++i) {
    const ServiceSpec& s = services[i];
    if (s.name.empty()) return Error{at_field(i, "") + label(i) + " has no 'name'"};
    const bool good_name = std::all_of(s.name.begin(), s.name.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '-' || c == '_' || c == '.';
    });
    if (!good_name) {
      return Error{at_field(i, "name") + "service name '" + s.name +
                   "' must be letters, digits, '-', '_' or '.'"};
    }
    if (auto first = index.find(s.name); first != index.end()) {
      const int first_line = locate(first->second, "name");
      return Error{at_field(i, "name") + label(i) + ": duplicate name" +
                   (first_line > 0 ? " (first at line " + std::to_string(first_line) + ")" : "")};
    }
    index[s.name] = i;
    if (!s.run.empty() && !s.exec.empty()) {
      return Error{at_field(i, "exec") + label(i) + ": has both 'run' and 'exec'; give one"};
    }
    if (s.run.empty() && s.exec.empty()) {
      return Error{at_field(i, "") + label(i) + ": needs 'run' (an afeis subcommand) or 'exec' (a program)"};
    }
  }
  for (std::size_t i = 0; i < services.size(); ++i) {
    for (std::size_t j = 0; j < services[i].after.size(); ++j) {
      if (index.count(services[i].after[j]) == 0) {
        return Error{at_field(i, "after#" + std::to_string(j)) + label(i) + ": 'after' names unknown service '" +
                     services[i].after[j] + "'"};
      }
    }
  }
  // Cycles: depth-first along `after`, from each service in file order.
  enum class Mark { kNew, kOnPath, kDone };
  std::vector<Mark> mark(services.size(), Mark::kNew);
  std::vector<std::size_t> path;
  std::function<std::optional<std::size_t>(std::size_t)> visit =
      [&](std::size_t i) -> std::optional<std::size_t> {
    mark[i] = Mark::kOnPath;
    path.push_back(i);
    for (const std::string& dep : services[i].after) {
      const std::size_t d = index.at(dep);
      if (mark[d] == Mark::kOnPath) return d;
      if (mark[d] == Mark::kNew) {
        if (auto c = visit(d)) return c;
      }
    }
    path.pop_back();
    mark[i] = Mark::kDone;
    return std::nullopt;
  };
  for (std::size_t i = 0; i < services.size(); ++i) {
    if (mark[i] != Mark::kNew) continue;
    if (auto c = visit(i)) {
      std::string cycle;
      auto from = std::find(path.begin(), path.end(), *c);
      for (auto p = from; p != path.end(); ++p) cycle += services[*p].name + " -> ";
      cycle += services[*c].name;
      return Error{at_field(*c, "after") + label(*c) + ": 'after' makes a cycle: " + cycle};
    }
  }
  // Start order: repeatedly the first service in file order whose `after`
  // services have all started.
  std::vector<std::size_t> order;
  std::vector<bool> started(services.size(), false);
  while (order.size() < services.size()) {
    for (std::size_t i = 0; i < services.size(); ++i) {
      if (started[i]) continue;
      const bool ready = std::all_of(services[i].after.begin(), services[i].after.end(),
                                     [&](const std::string& dep) { return started[index.at(dep)]; });
      if (ready) {
        started[i] = true;
        order.push_back(i);
        break;
      }
    }
  }
  return order;
}

Result<LaunchFile> load_launch_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Error{path + ": is a directory, not a launch file"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open: " + std::strerror(errno)};
  std::stringstream text;
  text << in.rdbuf();
  std::vector<Positions> positions;
  LaunchFile file;
  try {
    const YAML::Node root = YAML::Load(text.str());
    file = parse_file(root, path, positions);
  } catch (const FileError& e) {
    return Error{e.message};
  } catch (const YAML::Exception& e) {
    return Error{at(path, e.mark) + "YAML: " + e.msg};
  }
  const Locate locate = [&](std::size_t service, const std::string& field) {
    const Positions& p = positions.at(service);
    auto f = p.fields.find(field);
    if (f == p.fields.end() && field.rfind("after#", 0) == 0) f = p.fields.find("after");
    return f != p.fields.end() ? f->second : p.node;
  };
  auto checked = check_services(file, locate);
  if (!checked.ok()) return checked.error();
  return file;
}

Result<std::vector<std::string>> start_order(const LaunchFile& file) {
  auto order = check_services(file, [](std::size_t, const std::string&) { return 0; });
  if (!order.ok()) return order.error();
  std::vector<std::string> names;
  for (std::size_t i : order.value()) names.push_back(file.services[i].name);
  return names;
}

Result<LaunchFile> select_services(const LaunchFile& file, const std::vector<std::string>& names) {
  std::set<std::string> wanted;
  for (const std::string& name : names) {
    const bool known = std::any_of(file.services.begin(), file.services.end(),
                                   [&](const ServiceSpec& s) { return s.name == name; });
    if (!known) {
      std::string all;
      for (const ServiceSpec& s : file.services) all += (all.empty() ? "" : ", ") + s.name;
      return Error{(file.path.empty() ? std::string("the launch file") : file.path) + " has no service '" +
                   name + "' (it has " + all + ")"};
    }
    wanted.insert(name);
  }
  LaunchFile out = file;
  out.services.clear();
  for (const ServiceSpec& s : file.services) {
    if (wanted.count(s.name) == 0) continue;
    ServiceSpec kept = s;
    kept.after.clear();
    for (const std::string& dep : s.after) {
      if (wanted.count(dep) != 0) kept.after.push_back(dep);
    }
    out.services.push_back(std::move(kept));
  }
  return out;
}

}  // namespace afeis::services
