// The parser: one top-level statement of the AFEIS grammar (docs/grammar.md)
// from the signals signed so far. Signals arrive one at a time, so a parse
// ends in one of three ways: the statement is complete, it needs more
// signals (and says which kinds may come next), or it broke a rule at a
// signal. Parsing is cheap, so the interpreter re-parses the statement in
// progress after each signal; that makes UNDO and keymap changes inside a
// statement exact.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "afeis/interpreter/keymap.hpp"
#include "afeis/interpreter/lexer.hpp"
#include "afeis/interpreter/signal_error.hpp"

namespace afeis::interpreter {

// One accepted signal: the gesture and its index in the whole input stream.
struct Signal {
  std::string gesture;
  std::int64_t index = 0;
};

// <arg> ::= <num> | <load-var> | PARAM
struct Arg {
  enum class Kind { kNumber, kVariable, kParam };
  Kind kind = Kind::kNumber;
  double number = 0.0;  // kNumber
  int variable = 0;     // kVariable: the slot of CALL <integer>
  std::string param;    // kParam
  std::int64_t index = 0;  // the signal that starts it (CALL for kVariable)
  std::string gesture;
};

// A <cmd>. `index` and `gesture` are those of the signal that starts it.
struct Cmd {
  enum class Kind {
    kFunction,    // FN <arg-list>: a vehicle command
    kCallFn,      // CALL <integer>
    kLoadKeymap,  // <set> <integer>: a reading directive, no run-time effect
    kSetVar,      // <set> <integer> PARAM_SEP <num>
    kMath,        // <math-op> <load-var> PARAM_SEP (<load-var> | <num>)
    kLoop,        // BEGIN <integer> <do> <cmdset> [CMD_SEP] END
  };
  Kind kind = Kind::kFunction;
  std::int64_t index = 0;
  std::string gesture;

  std::string name;        // kFunction: the command
  std::vector<Arg> args;   // kFunction
  int slot = 0;            // kCallFn, kLoadKeymap, kSetVar, kMath: the slot
  double value = 0.0;      // kSetVar
  char op = '+';           // kMath: + - * /
  Arg operand;             // kMath
  std::int64_t count = 0;  // kLoop: iterations (>= 0)
  std::vector<Cmd> body;   // kLoop
};

// A defined function: its body and how it was signed (for persistence).
struct Function {
  std::vector<Cmd> body;
  std::vector<std::string> source;  // the def-fn statement's gestures
  int source_keymap = 0;            // the keymap slot its first signal was read in
};

using FunctionTable = std::map<int, Function>;

// A complete top-level statement (<explist>).
struct Statement {
  enum class Kind { kProgram, kDefine, kSetVar, kChangeKeymap };
  Kind kind = Kind::kProgram;
  Cmd loop;           // kProgram: the top-level <exp>
  int slot = 0;       // kDefine: function slot; kSetVar: variable; kChangeKeymap: keymap
  std::vector<Cmd> body;  // kDefine
  double value = 0.0;     // kSetVar
};

// Limits that keep a diver's program bounded.
struct Limits {
  std::int64_t max_commands = 10000;    // commands in one expanded program
  std::int64_t max_steps = 1000000;     // commands + variable and math operations run
  std::int64_t max_statement_signals = 1000;  // signals in one statement
};

// What the parser may look up: the keymaps, the functions defined so far,
// and the limits. Not owned.
struct ParseContext {
  const KeymapSet* keymaps = nullptr;
  const FunctionTable* functions = nullptr;
  Limits limits;
};

// The statement needs more signals.
struct NeedMore {
  std::set<SymbolKind> expected;  // kinds the next signal may be read as
  int keymap = 0;                 // the slot the next signal will be read in
};

struct Complete {
  Statement statement;
  int keymap = 0;  // the slot active after the statement
};

// A SignalError is a broken rule: the signal that broke it and the BNF
// non-terminal it broke.
using ParseOutcome = std::variant<Complete, NeedMore, SignalError>;

// Parses `signals` (one statement in progress) starting in keymap slot
// `keymap`. Checks, as early as the signals allow: the grammar, undefined
// keymap slots and functions, recursion, literal division by zero, malformed
// numbers, and the expanded size against the limits.
ParseOutcome parse_statement(const std::vector<Signal>& signals, int keymap,
                             const ParseContext& context);

// The number of commands and steps `body` expands to, saturating at
// INT64_MAX; functions are looked up in `functions` (which must be acyclic).
struct Size {
  std::int64_t commands = 0;
  std::int64_t steps = 0;
};
Size expanded_size(const std::vector<Cmd>& body, const FunctionTable& functions);

}  // namespace afeis::interpreter
