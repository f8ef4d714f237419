// Checks programs against a vehicle's capabilities, with messages that name
// the command, its position and the broken rule.
#include <charconv>
#include <cmath>
#include <string>

#include "afeis/vehicle/adapter.hpp"

namespace afeis::vehicle {
namespace {

// Shortest text that reads back as `v`: 120, 0.5, 1e+20, inf.
std::string format_number(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec != std::errc()) return "?";
  return std::string(buf, end);
}

std::string with_unit(double v, const std::string& unit) {
  return unit.empty() ? format_number(v) : format_number(v) + " " + unit;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

std::string plural(int n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

// "takes no arguments", "takes 1 argument", "takes 0 or 1 arguments", ...
std::string arity(const CommandSpec& spec) {
  if (spec.max_args <= 0) return "takes no arguments";
  if (spec.min_args == spec.max_args) return "takes " + plural(spec.max_args, "argument");
  const char* sep = spec.max_args == spec.min_args + 1 ? " or " : " to ";
  return "takes " + std::to_string(spec.min_args) + sep + std::to_string(spec.max_args) + " arguments";
}

const CommandSpec* find_spec(const Capabilities& caps, const std::string& name) {
  for (const CommandSpec& spec : caps.commands) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

Status check_argument(const ArgumentSpec& spec, const interpreter::Value& v, int position) {
  const std::string arg = "argument " + std::to_string(position);
  if (spec.names.empty()) {
    if (!v.is_number) return Error{arg + " is " + v.name + ", expected a number" +
                                   (spec.unit.empty() ? "" : " in " + spec.unit)};
    if (!std::isfinite(v.number)) return Error{arg + " is " + format_number(v.number) + ", not a finite number"};
    if (v.number < spec.min) {
      return Error{arg + " is " + with_unit(v.number, spec.unit) + ", below the minimum " +
                   with_unit(spec.min, spec.unit)};
    }
    if (v.number > spec.max) {
      return Error{arg + " is " + with_unit(v.number, spec.unit) + ", above the maximum " +
                   with_unit(spec.max, spec.unit)};
    }
    return Status::Ok();
  }
  if (v.is_number) return Error{arg + " is " + format_number(v.number) + ", expected one of " + join(spec.names)};
  for (const std::string& name : spec.names) {
    if (name == v.name) return Status::Ok();
  }
  return Error{arg + " is " + v.name + ", not one of " + join(spec.names)};
}

}  // namespace

std::string command_text(const interpreter::Command& command) {
  std::string out = command.name;
  for (const interpreter::Value& v : command.args) out += " " + (v.is_number ? format_number(v.number) : v.name);
  return out;
}

Status check_command(const Capabilities& capabilities, const interpreter::Command& command) {
  const CommandSpec* spec = find_spec(capabilities, command.name);
  if (spec == nullptr) return Error{"the vehicle has no command " + command.name};
  const auto n = static_cast<int>(command.args.size());
  if (n < spec->min_args || n > spec->max_args) return Error{arity(*spec) + ", got " + std::to_string(n)};
  for (int i = 0; i < n; ++i) {
    const auto at = static_cast<std::size_t>(i);
    // A capabilities table with fewer argument rules than max_args is the
    // adapter's bug; refuse rather than let an unchecked value through.
    if (at >= spec->args.size()) {
      return Error{"argument " + std::to_string(i + 1) + " has no rule in the vehicle's capabilities"};
    }
    Status s = check_argument(spec->args[at], command.args[at], i + 1);
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

Status check_program(const Capabilities& capabilities, const interpreter::Program& program) {
  for (std::size_t i = 0; i < program.size(); ++i) {
    Status s = check_command(capabilities, program[i]);
    if (!s.ok()) {
      return Error{"command " + std::to_string(i + 1) + " (" + command_text(program[i]) + "): " + s.message()};
    }
  }
  return Status::Ok();
}

}  // namespace afeis::vehicle
