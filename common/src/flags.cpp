// Command-line flag parsing for the afeis subcommands.
#include "afeis/common/flags.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <utility>

namespace afeis {

Flags::Flags(std::string command, std::string usage, std::string about)
    : command_(std::move(command)), usage_(std::move(usage)), about_(std::move(about)) {}

Flags& Flags::value(const std::string& name, const std::string& value_name,
                    const std::string& help, std::optional<std::string> fallback) {
  order_.push_back(name);
  specs_[name] = Spec{value_name, help, std::move(fallback)};
  return *this;
}

Flags& Flags::toggle(const std::string& name, const std::string& help) {
  order_.push_back(name);
  specs_[name] = Spec{"", help, std::nullopt};
  return *this;
}

Flags& Flags::positionals(const std::string& names, std::size_t count) {
  positional_names_ = names;
  required_positionals_ = count;
  return *this;
}

Flags::Outcome Flags::parse(const std::vector<std::string>& args) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      print_help();
      return Outcome::kHelp;
    }
    if (a.rfind("--", 0) != 0 || a == "--") {
      if (a.size() > 1 && a[0] == '-' && a != "-") {
        usage_error("unknown flag '" + a + "'");
        return Outcome::kError;
      }
      positional_.push_back(a);
      continue;
    }
    std::string name = a.substr(2);
    std::optional<std::string> inline_value;
    if (auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    auto spec = specs_.find(name);
    if (spec == specs_.end()) {
      usage_error("unknown flag '--" + name + "'");
      return Outcome::kError;
    }
    if (spec->second.value_name.empty()) {
      if (inline_value) {
        usage_error("flag '--" + name + "' takes no value");
        return Outcome::kError;
      }
      given_[name] = "";
      continue;
    }
    if (inline_value) {
      given_[name] = *inline_value;
    } else if (i + 1 < args.size() && args[i + 1].rfind("--", 0) != 0) {
      given_[name] = args[++i];
    } else {
      usage_error("flag '--" + name + "' needs a value (" + spec->second.value_name + ")");
      return Outcome::kError;
    }
  }
  if (positional_.size() < required_positionals_) {
    usage_error("missing " + positional_names_);
    return Outcome::kError;
  }
  if (positional_.size() > required_positionals_ &&
      positional_names_.find("...") == std::string::npos) {
    usage_error("unexpected argument '" + positional_[required_positionals_] + "'");
    return Outcome::kError;
  }
  return Outcome::kRun;
}

bool Flags::has(const std::string& name) const { return given_.count(name) > 0; }

std::optional<std::string> Flags::get(const std::string& name) const {
  if (auto g = given_.find(name); g != given_.end()) return g->second;
  if (auto s = specs_.find(name); s != specs_.end()) return s->second.fallback;
  return std::nullopt;
}

Result<std::int64_t> Flags::get_int(const std::string& name, std::int64_t lo,
                                    std::int64_t hi) const {
  const std::string text = get(name).value_or("");
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi) {
    return Error{"--" + name + " must be a whole number from " + std::to_string(lo) + " to " +
                 std::to_string(hi) + ", got '" + text + "'"};
  }
  return static_cast<std::int64_t>(v);
}

Result<double> Flags::get_double(const std::string& name, double lo, double hi) const {
  const std::string text = get(name).value_or("");
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
    // As a person writes them: std::to_string gives "0.000000 to 86400.000000",
    // and "0.000000" for a bound below 1e-6.
    std::ostringstream m;
    m << "--" << name << " must be a number from " << lo << " to " << hi << ", got '" << text << "'";
    return Error{m.str()};
  }
  return v;
}

int Flags::usage_error(const std::string& message) const {
  std::cerr << command_ << ": " << message << "\n"
            << "usage: " << command_ << " " << usage_ << "\n"
            << "see '" << command_ << " --help'\n";
  return kExitUsage;
}

void Flags::print_help() const {
  std::cout << "usage: " << command_ << " " << usage_ << "\n\n" << about_ << "\n";
  if (!order_.empty()) std::cout << "\nflags:\n";
  for (const std::string& name : order_) {
    const Spec& s = specs_.at(name);
    std::string left = "  --" + name + (s.value_name.empty() ? "" : " " + s.value_name);
    if (left.size() < 28) left.resize(28, ' ');
    else left += "\n" + std::string(28, ' ');
    std::cout << left << s.help;
    if (s.fallback && !s.fallback->empty()) std::cout << " (default " << *s.fallback << ")";
    std::cout << "\n";
  }
  std::cout << "  --help                    this text\n";
}

int run_tool(const std::string& command, const std::string& about, const std::vector<Tool>& tools,
             const std::vector<std::string>& args) {
  auto help = [&](std::ostream& out) {
    out << "usage: " << command << " TOOL [FLAGS]\n\n" << about << "\n\n";
    for (const Tool& t : tools) {
      std::string name = t.name;
      name.resize(9, ' ');
      out << "  " << name << t.summary << "\n";
    }
    out << "\n'" << command << " TOOL --help' tells more.\n";
  };
  if (args.empty()) {
    std::cerr << command << ": missing the tool name\n";
    help(std::cerr);
    return kExitUsage;
  }
  if (args[0] == "--help" || args[0] == "-h") {
    help(std::cout);
    return kExitOk;
  }
  for (const Tool& t : tools) {
    if (args[0] == t.name) return t.run({args.begin() + 1, args.end()});
  }
  std::cerr << command << ": unknown tool '" << args[0] << "'\n";
  help(std::cerr);
  return kExitUsage;
}

}  // namespace afeis
