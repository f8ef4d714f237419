// The evaluator: runs a complete top-level <exp> into a flat Program. Loops
// are expanded, calls inlined (a function is looked up when it is called),
// variables read when the command that uses them is reached, set-var and
// math-fn applied in order.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <variant>

#include "afeis/interpreter/parser.hpp"
#include "afeis/interpreter/program.hpp"

namespace afeis::interpreter {

using Variables = std::map<int, double>;

// A run-time fault: an unset variable, a division by zero, a limit. `index`
// and `gesture` name the signal of the statement where it arose (for a fault
// inside a called function: the CALL of that function).
struct EvalError {
  std::int64_t index = 0;
  std::string gesture;
  std::string rule;
  std::string message;
};

// Expands `loop` (a kLoop Cmd). On success returns the program and leaves the
// final variable values in `variables`; on failure `variables` is unchanged.
std::variant<Program, EvalError> evaluate(const Cmd& loop, const FunctionTable& functions,
                                          Variables* variables, const Limits& limits);

}  // namespace afeis::interpreter
