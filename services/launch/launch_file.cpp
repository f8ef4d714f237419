// Launch files: YAML in through afeis::Config, a checked LaunchFile out,
// every error naming the file, the line and the key
// (`f.yaml:4: services[0].after[0]: unknown service 'a0'`).
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "afeis/common/config.hpp"
#include "launch.hpp"
#include "launch_internal.hpp"

namespace afeis::services {

namespace {

constexpr int kMaxDomain = 232;  // the largest id the RTPS port mapping allows

// Fails on the first key of `c` written without a value (`run:`). Config
// reads such a key as absent; in a launch file it is a mistake.
Status values_given(const Config& c) {
  for (const std::string& key : c.keys()) {
    if (!c.has(key)) return Error{c.where(key) + ": has no value"};
  }
  return Status::Ok();
}

// Fails on a value with a NUL character ("\0" in YAML): execve() would cut
// the argument or variable there without a word.
Status no_nul(const std::string& value, const std::string& where) {
  if (value.find('\0') != std::string::npos) return Error{where + ": contains a NUL character"};
  return Status::Ok();
}

// `run:` and `exec:` (given with a value): a non-empty list of strings. A
// single string is refused rather than taken as a one-word command:
// `run: vehicle --id x` would look for a program named "vehicle --id x".
Result<std::vector<std::string>> command(const Config& c, const std::string& key, const std::string& example) {
  const bool is_text = c.text(key, "").ok();  // text() succeeds on a single value only
  if (is_text) return Error{c.where(key) + ": expected a list of strings, like " + example};
  AFEIS_TRY(list, c.texts(key));
  if (list->empty()) return Error{c.where(key) + ": is empty"};
  for (std::size_t i = 0; i < list->size(); ++i) AFEIS_CHECK(no_nul((*list)[i], c.where(key, i)));
  return list;
}

// A non-empty string (`profiles:`, `log_level:`).
Result<std::string> nonempty_text(const Config& c, const std::string& key) {
  AFEIS_TRY(t, c.text(key, ""));
  if (t->empty()) return Error{c.where(key) + ": is empty"};
  return t;
}

// `env: {NAME: value, ...}`, in file order.
Result<std::vector<std::pair<std::string, std::string>>> environment(const Config& c) {
  AFEIS_TRY(env, c.section("env"));
  AFEIS_CHECK(values_given(*env));
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& name : env->keys()) {
    if (name.empty()) return Error{env->where() + ": a variable name is empty"};
    if (name.find('=') != std::string::npos) return Error{env->where(name) + ": a variable name cannot contain '='"};
    AFEIS_TRY(value, env->text(name, ""));
    AFEIS_CHECK(no_nul(name + *value, env->where(name)));
    out.emplace_back(name, *value);
  }
  return out;
}

std::chrono::milliseconds to_ms(double seconds) {
  return std::chrono::milliseconds(static_cast<std::int64_t>(std::llround(seconds * 1000)));
}

// `restart_limit: {restarts: N, within: S}`, both keys required.
Result<std::optional<RestartLimit>> restart_limit(const Config& c) {
  if (!c.has("restart_limit")) return std::optional<RestartLimit>();
  AFEIS_TRY(m, c.section("restart_limit"));
  AFEIS_CHECK(m->only({"restarts", "within"}));
  AFEIS_CHECK(values_given(*m));
  for (const char* key : {"restarts", "within"}) {
    if (!m->has(key)) return Error{m->where() + ": needs '" + key + "', like {restarts: 5, within: 60}"};
  }
  RestartLimit limit;
  AFEIS_TRY(restarts, m->integer("restarts", 1, 1000, 0));
  limit.restarts = static_cast<int>(*restarts);
  AFEIS_TRY(within, m->number("within", 0.1, 86400, 0));
  limit.within = to_ms(*within);
  limit.origin = c.where("restart_limit");
  return std::optional<RestartLimit>(limit);
}

// `restart_backoff: {first: S, max: S, reset_after: S}`, each key optional.
Result<std::optional<RestartBackoff>> restart_backoff(const Config& c) {
  if (!c.has("restart_backoff")) return std::optional<RestartBackoff>();
  AFEIS_TRY(m, c.section("restart_backoff"));
  AFEIS_CHECK(m->only({"first", "max", "reset_after"}));
  AFEIS_CHECK(values_given(*m));
  RestartBackoff b;
  AFEIS_TRY(first, m->number("first", 0.001, 3600, 0.5));
  AFEIS_TRY(max, m->number("max", 0.001, 3600, std::max(8.0, *first)));
  AFEIS_TRY(reset_after, m->number("reset_after", 0.001, 86400, 10));
  if (*max < *first) {
    return Error{m->where("max") + ": " + m->text("max", "").value() + " is less than first (" +
                 m->text("first", "0.5").value() + ")"};
  }
  b.first = to_ms(*first);
  b.max = to_ms(*max);
  b.reset_after = to_ms(*reset_after);
  return std::optional<RestartBackoff>(b);
}

// One entry of `services:`. Names, run/exec and `after` are checked across
// the services by check_services().
Result<ServiceSpec> read_service(const Config& c) {
  AFEIS_CHECK(c.only({"name", "run", "exec", "after", "restart", "restart_limit", "restart_backoff", "env"}));
  AFEIS_CHECK(values_given(c));
  ServiceSpec spec;
  AFEIS_TRY(name, c.text("name", ""));
  spec.name = *name;
  if (c.has("run")) {
    AFEIS_TRY(run, command(c, "run", "[vehicle, --id, sim-1]"));
    spec.run = std::move(*run);
  }
  if (c.has("exec")) {
    AFEIS_TRY(exec, command(c, "exec", "[/usr/bin/program, --flag]"));
    spec.exec = std::move(*exec);
  }
  AFEIS_TRY(after, c.texts("after"));  // a name or a list of names
  spec.after = std::move(*after);
  if (c.has("restart")) {
    AFEIS_TRY(text, c.text("restart", ""));
    const std::optional<RestartPolicy> policy = parse_restart_policy(*text);
    if (!policy) return Error{c.where("restart") + ": '" + *text + "' is not never, on-failure or always"};
    spec.restart = *policy;
  }
  AFEIS_TRY(limit, restart_limit(c));
  spec.restart_limit = *limit;
  AFEIS_TRY(backoff, restart_backoff(c));
  spec.restart_backoff = *backoff;
  AFEIS_TRY(env, environment(c));
  spec.env = std::move(*env);
  return spec;
}

}  // namespace

std::string in_code(std::size_t service, const std::string& key, std::optional<std::size_t> index) {
  std::string out = "services[" + std::to_string(service) + "]";
  if (!key.empty()) out += "." + key;
  if (index) out += "[" + std::to_string(*index) + "]";
  return out;
}

std::optional<RestartPolicy> parse_restart_policy(const std::string& text) {
  if (text == "never") return RestartPolicy::kNever;
  if (text == "on-failure") return RestartPolicy::kOnFailure;
  if (text == "always") return RestartPolicy::kAlways;
  return std::nullopt;
}

Result<std::vector<std::size_t>> check_services(const LaunchFile& file, const Locate& locate) {
  const std::vector<ServiceSpec>& services = file.services;
  auto where = [&](std::size_t i, const std::string& key = "", std::optional<std::size_t> entry = std::nullopt) {
    return locate(i, key, entry);
  };
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < services.size(); ++i) {
    const ServiceSpec& s = services[i];
    if (s.name.empty()) return Error{where(i) + ": has no 'name'"};
    const bool good_name = std::all_of(s.name.begin(), s.name.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '-' || c == '_' || c == '.';
    });
    if (!good_name) {
      return Error{where(i, "name") + ": '" + s.name + "' must be letters, digits, '-', '_' or '.'"};
    }
    if (auto first = index.find(s.name); first != index.end()) {
      return Error{where(i, "name") + ": '" + s.name + "' is already the name of " +
                   in_code(first->second, "", std::nullopt)};
    }
    index[s.name] = i;
    if (!s.run.empty() && !s.exec.empty()) {
      return Error{where(i, "exec") + ": given with 'run'; give one of them"};
    }
    if (s.run.empty() && s.exec.empty()) {
      return Error{where(i) + ": needs 'run' (an afeis subcommand) or 'exec' (a program)"};
    }
  }
  for (std::size_t i = 0; i < services.size(); ++i) {
    for (std::size_t j = 0; j < services[i].after.size(); ++j) {
      if (index.count(services[i].after[j]) == 0) {
        return Error{where(i, "after", j) + ": unknown service '" + services[i].after[j] + "'"};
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
      return Error{where(*c, "after") + ": makes a cycle: " + cycle};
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
  AFEIS_TRY(root, Config::load(path));
  AFEIS_CHECK(root->only(
      {"domain", "profiles", "log_level", "security", "env", "restart_limit", "restart_backoff", "services"}));
  AFEIS_CHECK(values_given(*root));
  LaunchFile file;
  file.path = path;
  if (root->has("domain")) {
    AFEIS_TRY(domain, root->integer("domain", 0, kMaxDomain, 0));
    file.domain = static_cast<int>(*domain);
  }
  if (root->has("profiles")) {
    AFEIS_TRY(profiles, nonempty_text(*root, "profiles"));
    file.profiles = *profiles;
  }
  if (root->has("log_level")) {
    AFEIS_TRY(level, nonempty_text(*root, "log_level"));
    file.log_level = *level;
  }
  if (root->has("security")) {
    AFEIS_TRY(security, nonempty_text(*root, "security"));
    file.security = *security;
  }
  AFEIS_TRY(env, environment(*root));
  file.env = std::move(*env);
  AFEIS_TRY(limit, restart_limit(*root));
  file.restart_limit = *limit;
  AFEIS_TRY(backoff, restart_backoff(*root));
  file.restart_backoff = *backoff;
  if (!root->has("services")) return Error{root->where("services") + ": missing; a launch file lists its services"};
  AFEIS_TRY(items, root->items("services"));
  if (items->empty()) return Error{root->where("services") + ": expected one or more services"};
  for (const Config& item : *items) {
    AFEIS_TRY(spec, read_service(item));
    file.services.push_back(std::move(*spec));
  }
  const Locate locate = [&](std::size_t service, const std::string& key, std::optional<std::size_t> index) {
    const Config& c = items->at(service);
    if (key.empty()) return c.where();
    return index ? c.where(key, *index) : c.where(key);
  };
  AFEIS_TRY(checked, check_services(file, locate));
  return file;
}

Result<std::vector<std::string>> start_order(const LaunchFile& file) {
  auto order = check_services(file);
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
