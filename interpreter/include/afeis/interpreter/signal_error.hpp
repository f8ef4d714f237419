// The one shape of an interpreter error: a statement broke a rule at a
// signal. The parser, the evaluator and the interpreter's events all report
// it this way.
#pragma once

#include <cstdint>
#include <string>

namespace afeis::interpreter {

// Where a statement failed and why.
struct SignalError {
  // The signal's index in the whole input stream (0 for the first signal
  // fed to the interpreter, counting ignored and rejected ones).
  std::int64_t index = 0;
  // That signal's gesture, as it was fed.
  std::string gesture;
  // The rule that was broken: a BNF non-terminal of docs/grammar.md such as
  // "num" or "call-fn", or "signal" (an unknown gesture) or "timeout".
  std::string rule;
  // What a person should know, e.g. "function 2 is not defined".
  std::string message;
};

}  // namespace afeis::interpreter
