// The parser: one top-level statement of the AFEIS grammar (docs/grammar.md)
// from the signals signed so far. Signals arrive one at a time, so a parse
// ends in one of three ways: the statement is complete, it needs more
// signals (and says which kinds may come next), or it broke a rule at a
// signal. The parser is incremental: it keeps its state after each signal,
// so the next signal costs amortised O(1), and UNDO goes back to the state
// before the last signal in O(1); that keeps UNDO and keymap changes inside
// a statement exact, and a statement of any length linear.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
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
  // Loops and function calls inside each other: the commands of a program's
  // loop are at level 1, each nested loop or CALL adds a level (a function's
  // body is one level below its CALL). No diver nests 100 deep; the parser,
  // the evaluator and the function table recurse once or a few times per
  // level, so 100 levels need well under 1 MB of stack (tests check it in a
  // thread with a 1 MB stack).
  std::int64_t max_depth = 100;
};

// The number of commands and steps a body expands to (expanded_size below).
struct Size {
  std::int64_t commands = 0;
  std::int64_t steps = 0;
};

// Facts about the defined functions that each CALL needs (expanded size,
// depth, whether it calls a given function), remembered until clear(); the
// owner of the table calls clear() whenever the table changes. Recursion here
// is bounded by the depth of the functions, which the parser keeps within
// Limits::max_depth.
class FunctionFacts {
 public:
  // What function `slot` of `functions` expands to (nothing if undefined).
  Size size(int slot, const FunctionTable& functions);
  // The deepest level function `slot` reaches when its body is at level 1
  // (0 if it is not defined).
  std::int64_t depth(int slot, const FunctionTable& functions);
  // Whether function `from` calls `target`, directly or through others
  // (true when they are the same).
  bool reaches(int from, int target, const FunctionTable& functions);
  // Forgets everything: call it whenever the table changes.
  void clear();

 private:
  std::int64_t depth_of_body(const std::vector<Cmd>& body, const FunctionTable& functions);
  std::map<int, Size> sizes_;
  std::map<int, std::int64_t> depths_;
  int reach_target_ = 0;
  std::map<int, bool> reaches_;  // for reach_target_
};

// What the parser may look up: the keymaps, the functions defined so far,
// and the limits. Not owned. `facts`, when given, must describe `functions`;
// without it each parse works its facts out itself.
struct ParseContext {
  const KeymapSet* keymaps = nullptr;
  const FunctionTable* functions = nullptr;
  Limits limits;
  FunctionFacts* facts = nullptr;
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

struct ParserState;  // parser.cpp: the grammar's frames, shared between states

// One statement in progress, parsed as its signals arrive. Checks, as early
// as the signals allow: the grammar, undefined keymap slots and functions,
// recursion, literal division by zero, malformed numbers, the nesting depth
// and the expanded size against the limits.
class StatementParser {
 public:
  // A statement read from keymap slot `keymap` on.
  StatementParser(int keymap, const ParseContext& context);
  ~StatementParser();
  StatementParser(StatementParser&&) noexcept;
  StatementParser& operator=(StatementParser&&) noexcept;
  // A copy goes on from the same point on its own (the interpreter service
  // keeps one to take a signal back that it could not journal).
  StatementParser(const StatementParser&);
  StatementParser& operator=(const StatementParser&);

  // Adds the next signal; amortised O(1) time and memory, except the signal
  // that completes the statement, which builds it in O(signals). After a
  // Complete or a SignalError the statement is over: start a new parser.
  // `context` must be the one of the earlier calls (its functions unchanged).
  ParseOutcome push(const Signal& signal, const ParseContext& context);
  // UNDO: back to the state before the last signal, in O(1). Does nothing
  // when no signal has been pushed.
  void pop();

  // The signals of the statement so far.
  const std::vector<Signal>& signals() const { return signals_; }
  // What may come next (as of the last push that needed more, or the start).
  NeedMore need() const;

 private:
  std::vector<Signal> signals_;
  // The state before each signal and after the last: one more than signals_.
  std::vector<std::shared_ptr<const ParserState>> states_;
  // By keymap slot: the kinds some gesture of it can be read as.
  std::map<int, std::uint16_t> kinds_;
};

// Parses `signals` (one statement in progress) starting in keymap slot
// `keymap`, as a StatementParser fed them one by one would.
ParseOutcome parse_statement(const std::vector<Signal>& signals, int keymap,
                             const ParseContext& context);

// The number of commands and steps `body` expands to, saturating at
// INT64_MAX; functions are looked up in `functions` (which must be acyclic).
Size expanded_size(const std::vector<Cmd>& body, const FunctionTable& functions);

}  // namespace afeis::interpreter
