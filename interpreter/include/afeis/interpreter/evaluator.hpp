// The evaluator: runs a complete top-level <exp> into a flat Program. Loops
// are expanded, calls inlined (a function is looked up when it is called),
// variables read when the command that uses them is reached, set-var and
// math-fn applied in order.
#pragma once

#include <map>
#include <variant>

#include "afeis/interpreter/parser.hpp"
#include "afeis/interpreter/program.hpp"
#include "afeis/interpreter/signal_error.hpp"

namespace afeis::interpreter {

using Variables = std::map<int, double>;

// Expands `loop` (a kLoop Cmd). On success returns the program and leaves the
// final variable values in `variables`. On a run-time fault (an unset
// variable, a division by zero, a limit) returns a SignalError at the signal
// of the statement where it arose (for a fault inside a called function: the
// CALL of that function) and leaves `variables` unchanged.
std::variant<Program, SignalError> evaluate(const Cmd& loop, const FunctionTable& functions,
                                            Variables* variables, const Limits& limits);

}  // namespace afeis::interpreter
