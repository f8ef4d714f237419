// What the interpreter hands a vehicle: a flat list of commands, loops
// expanded and calls inlined. Plain C++ types; services translate to IDL.
#pragma once

#include <string>
#include <vector>

namespace afeis::interpreter {

// One command argument: a number or a named value (the grammar's PARAM).
struct Value {
  bool is_number = true;
  double number = 0.0;  // when is_number
  std::string name;     // when !is_number, e.g. "LOC1"

  static Value of(double n) { return Value{true, n, {}}; }
  static Value of(std::string s) { return Value{false, 0.0, std::move(s)}; }
  bool operator==(const Value& o) const {
    return is_number == o.is_number && (is_number ? number == o.number : name == o.name);
  }
};

// One command for the vehicle, e.g. {"DOWN", [1]}; units are the command's
// (keymaps/README.md).
struct Command {
  std::string name;
  std::vector<Value> args;
  bool operator==(const Command& o) const { return name == o.name && args == o.args; }
};

using Program = std::vector<Command>;

}  // namespace afeis::interpreter
