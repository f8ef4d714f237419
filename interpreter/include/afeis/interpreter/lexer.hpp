// The lexer: what a gesture can be read as. A gesture may mean several
// things (a command in [fn] and a digit in [param]); the parser picks the
// reading its position allows, so lexing is a question ("can this gesture be
// a DIGIT here?") rather than a pass over the input.
#pragma once

#include <string>
#include <vector>

#include "afeis/interpreter/keymap.hpp"

namespace afeis::interpreter {

// The kinds of symbol the grammar reads. DEF, SET and DO are also served by
// the BEGIN gesture (the paper's `<def> ::= DEF | BEGIN` and so on).
enum class SymbolKind {
  kBegin,
  kEnd,
  kCall,
  kCmdSep,
  kParamSep,
  kDef,
  kSet,
  kDo,
  kNeg,
  kDot,
  kMathOp,  // ADD, SUB, MUL or DIV
  kDigit,   // a [param] meaning 0-9
  kParam,   // a named [param] meaning
  kFn,      // an [fn] meaning: a command
};

// "BEGIN", "CMD_SEP", "digit", "command", ... for messages and feedback.
const char* to_string(SymbolKind k);

// Whether a gesture with meanings `m` can be read as `k`.
bool matches(const GestureMeaning& m, SymbolKind k);

// The gestures of `keymap` that can be read as `k`, sorted.
std::vector<std::string> gestures_for(const Keymap& keymap, SymbolKind k);

// What `gesture` means in `keymap`, for messages: "E (PARAM_SEP)",
// "1 (LEFT / digit 1)", "Q (no meaning)".
std::string describe(const Keymap& keymap, const std::string& gesture);

}  // namespace afeis::interpreter
