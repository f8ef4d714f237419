// A recursive-descent parser for one AFEIS statement, one function per BNF
// non-terminal (docs/grammar.md). Lexing is contextual: each position asks
// whether the next gesture can be read as the kind it needs, in the keymap
// active at that point.
#include "afeis/interpreter/parser.hpp"

#include <cstdint>
#include <cstdlib>
#include <limits>
#include <optional>
#include <set>
#include <string>

namespace afeis::interpreter {
namespace {

constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();

std::int64_t sat_add(std::int64_t a, std::int64_t b) { return a > kMax - b ? kMax : a + b; }
std::int64_t sat_mul(std::int64_t a, std::int64_t b) {
  if (a == 0 || b == 0) return 0;
  return a > kMax / b ? kMax : a * b;
}

// Thrown inside the parser only: the signals ran out where one was needed.
struct OutOfSignals {};
// Thrown inside the parser only: a rule was broken.
struct Broken {
  SignalError error;
};

const GestureMeaning& no_meaning() {
  static const GestureMeaning kNone;
  return kNone;
}

std::string join_kinds(const std::set<SymbolKind>& kinds) {
  std::string out;
  std::size_t i = 0;
  for (SymbolKind k : kinds) {
    if (i > 0) out += (i + 1 == kinds.size()) ? " or " : ", ";
    out += to_string(k);
    ++i;
  }
  return out;
}

// Sizes of functions, each computed once per call of expanded_size.
class SizeCounter {
 public:
  explicit SizeCounter(const FunctionTable& functions) : functions_(functions) {}

  Size of_body(const std::vector<Cmd>& body) {
    Size total;
    for (const Cmd& c : body) {
      Size s = of_cmd(c);
      total.commands = sat_add(total.commands, s.commands);
      total.steps = sat_add(total.steps, s.steps);
    }
    return total;
  }

  Size of_function(int slot) {
    auto memo = memo_.find(slot);
    if (memo != memo_.end()) return memo->second;
    auto f = functions_.find(slot);
    Size s = f == functions_.end() ? Size{} : of_body(f->second.body);
    memo_[slot] = s;
    return s;
  }

 private:
  Size of_cmd(const Cmd& c) {
    switch (c.kind) {
      case Cmd::Kind::kFunction: return {1, 1};
      case Cmd::Kind::kCallFn: return of_function(c.slot);
      case Cmd::Kind::kLoadKeymap:  // a no-op when run, but a step all the same
      case Cmd::Kind::kSetVar:
      case Cmd::Kind::kMath: return {0, 1};
      case Cmd::Kind::kLoop: {
        Size body = of_body(c.body);
        return {sat_mul(body.commands, c.count), sat_mul(body.steps, c.count)};
      }
    }
    return {};
  }

  const FunctionTable& functions_;
  std::map<int, Size> memo_;
};

// Whether function `from` calls `target`, directly or through others.
bool reaches(const FunctionTable& functions, int from, int target, std::set<int>* seen) {
  if (from == target) return true;
  if (!seen->insert(from).second) return false;
  auto f = functions.find(from);
  if (f == functions.end()) return false;
  bool found = false;
  auto visit = [&](const std::vector<Cmd>& body, auto&& self) -> void {
    for (const Cmd& c : body) {
      if (found) return;
      if (c.kind == Cmd::Kind::kCallFn && reaches(functions, c.slot, target, seen)) found = true;
      if (c.kind == Cmd::Kind::kLoop) self(c.body, self);
    }
  };
  visit(f->second.body, visit);
  return found;
}

class Parser {
 public:
  Parser(const std::vector<Signal>& signals, int keymap, const ParseContext& context)
      : signals_(signals), context_(context), keymap_(keymap) {}

  ParseOutcome run() {
    try {
      Statement s = explist();
      if (!at_end()) {
        // Cannot happen: the interpreter parses after every signal.
        throw Broken{error_at(signals_[pos_], "explist", "signal after a complete statement")};
      }
      return Complete{std::move(s), keymap_};
    } catch (const OutOfSignals&) {
      return NeedMore{available(tried_), keymap_};
    } catch (const Broken& b) {
      return b.error;
    }
  }

 private:
  // ---- the cursor: advance / check / match / consume -------------------

  bool at_end() const { return pos_ >= signals_.size(); }

  const GestureMeaning& meaning() const {
    if (at_end()) return no_meaning();
    const Keymap* km = context_.keymaps->slot(keymap_);
    const GestureMeaning* m = km == nullptr ? nullptr : km->find(signals_[pos_].gesture);
    return m == nullptr ? no_meaning() : *m;
  }

  // Whether the next signal can be read as `k`; `k` joins the kinds tried
  // here (what may come next, or what was expected when it does not fit).
  bool check(SymbolKind k) {
    tried_.insert(k);
    return !at_end() && matches(meaning(), k);
  }
  // Like check, for kinds that are never valid here (for a sharper message).
  bool next_is(SymbolKind k) const { return !at_end() && matches(meaning(), k); }

  const Signal& advance() {
    const Signal& s = signals_[pos_++];
    tried_.clear();
    if (pending_keymap_) {  // a <load-keymap> takes effect after its terminator
      keymap_ = *pending_keymap_;
      pending_keymap_.reset();
    }
    return s;
  }

  bool match(SymbolKind k) {
    if (!check(k)) return false;
    advance();
    return true;
  }

  const Signal& consume(SymbolKind k, const char* rule, const std::string& what) {
    if (!check(k)) fail(rule, what);
    return advance();
  }

  SignalError error_at(const Signal& s, const std::string& rule, const std::string& message) const {
    return SignalError{s.index, s.gesture, rule, message};
  }

  // The next signal does not fit: at the end of the signals that only means
  // the statement goes on; otherwise it breaks `rule`.
  [[noreturn]] void fail(const std::string& rule, const std::string& what) {
    if (at_end()) throw OutOfSignals{};
    const Keymap* km = context_.keymaps->slot(keymap_);
    throw Broken{error_at(signals_[pos_], rule,
                          what + ", got " + describe(*km, signals_[pos_].gesture))};
  }
  [[noreturn]] void fail_expected(const std::string& rule) {
    fail(rule, "expected " + join_kinds(available(tried_)));
  }

  // The kinds that some gesture of the active keymap can be read as: a
  // keymap without DOT never expects one.
  std::set<SymbolKind> available(const std::set<SymbolKind>& kinds) const {
    const Keymap* km = context_.keymaps->slot(keymap_);
    std::set<SymbolKind> out;
    for (SymbolKind k : kinds) {
      if (km == nullptr) break;
      for (const auto& [gesture, m] : km->gestures) {
        if (matches(m, k)) {
          out.insert(k);
          break;
        }
      }
    }
    return out;
  }
  [[noreturn]] void fail_at(const Signal& s, const std::string& rule, const std::string& msg) {
    throw Broken{error_at(s, rule, msg)};
  }

  // ---- size accounting -------------------------------------------------

  // `n` more commands and `steps` more steps inside the loops open now.
  void account(std::int64_t n, std::int64_t steps, const Signal& at) {
    commands_ = sat_add(commands_, sat_mul(mult_, n));
    steps_ = sat_add(steps_, sat_mul(mult_, steps));
    const Limits& lim = context_.limits;
    const char* rule = defining_ ? "def-fn" : "exp";
    if (commands_ > lim.max_commands) {
      fail_at(at, rule,
              std::string(defining_ ? "the function" : "the program") +
                  " would expand to more than " + std::to_string(lim.max_commands) +
                  " commands (the limit)");
    }
    if (steps_ > lim.max_steps) {
      fail_at(at, rule,
              std::string(defining_ ? "the function" : "the program") + " would run more than " +
                  std::to_string(lim.max_steps) + " steps (the limit)");
    }
  }

  // ---- the grammar -----------------------------------------------------

  // <explist> ::= <exp> | <set-var> | <def-fn> | <change-keymap>
  Statement explist() {
    if (!(check(SymbolKind::kBegin) || check(SymbolKind::kDef) || check(SymbolKind::kSet))) {
      fail("explist", "a statement starts with BEGIN, DEF or SET");
    }
    const GestureMeaning m = meaning();
    const Signal head = advance();
    const bool can_begin = matches(m, SymbolKind::kBegin);
    const bool can_def = matches(m, SymbolKind::kDef);
    const bool can_set = matches(m, SymbolKind::kSet);
    const char* rule = can_begin ? "explist" : can_def ? "def-fn" : "set-var";
    const std::int64_t n = integer(rule, "a slot number or loop count");

    Statement st;
    if (can_begin && check(SymbolKind::kDo)) {  // <exp>
      advance();
      st.kind = Statement::Kind::kProgram;
      st.loop = loop(head, n);
      return st;
    }
    if (can_def && check(SymbolKind::kCmdSep)) {  // <def-fn>
      advance();
      st.kind = Statement::Kind::kDefine;
      st.slot = slot_of(head, n);
      defining_ = true;
      def_slot_ = st.slot;
      st.body = cmdset("def-fn");
      if (!check(SymbolKind::kEnd)) fail_expected("def-fn");
      advance();
      return st;
    }
    if (can_set && check(SymbolKind::kParamSep)) {  // <set-var>
      advance();
      st.kind = Statement::Kind::kSetVar;
      st.slot = slot_of(head, n);
      st.value = num("set-var");
      consume(SymbolKind::kEnd, "set-var", "expected END after the value");
      return st;
    }
    if (can_set && check(SymbolKind::kEnd)) {  // <change-keymap>
      st.kind = Statement::Kind::kChangeKeymap;
      st.slot = keymap_slot(head, n, "change-keymap");
      advance();
      keymap_ = st.slot;
      return st;
    }
    fail_expected(rule);
  }

  // The rest of <exp> after BEGIN <integer> <do>: <cmdset> [CMD_SEP] END.
  Cmd loop(const Signal& head, std::int64_t count) {
    Cmd c;
    c.kind = Cmd::Kind::kLoop;
    c.index = head.index;
    c.gesture = head.gesture;
    c.count = count;
    const std::int64_t outer = mult_;
    mult_ = sat_mul(mult_, count);
    c.body = cmdset("exp");
    if (!check(SymbolKind::kEnd)) fail_expected("exp");
    advance();
    mult_ = outer;
    return c;
  }

  // <cmdset> ::= <cmd> [CMD_SEP <cmdset>]; a CMD_SEP right before the END
  // that closes it is allowed (as <exp> allows).
  std::vector<Cmd> cmdset(const char* rule) {
    std::vector<Cmd> cmds;
    for (;;) {
      cmds.push_back(cmd(rule));
      if (!match(SymbolKind::kCmdSep)) break;
      if (check(SymbolKind::kEnd)) break;
    }
    return cmds;
  }

  // <cmd> ::= <function> | <call-fn> | <load-keymap> | <set-var> | <math-fn> | <exp>
  Cmd cmd(const char* rule) {
    if (check(SymbolKind::kFn)) return function();
    if (check(SymbolKind::kCall)) return call_fn();
    if (check(SymbolKind::kMathOp)) return math_fn();
    if (check(SymbolKind::kBegin) || check(SymbolKind::kSet)) {
      const GestureMeaning m = meaning();
      const Signal head = advance();
      const std::int64_t n = integer("cmd", "a slot number or loop count");
      if (matches(m, SymbolKind::kBegin) && check(SymbolKind::kDo)) {  // a nested <exp>
        advance();
        return loop(head, n);
      }
      Cmd c;
      c.index = head.index;
      c.gesture = head.gesture;
      if (check(SymbolKind::kParamSep)) {  // <set-var> without END
        advance();
        c.kind = Cmd::Kind::kSetVar;
        c.slot = slot_of(head, n);
        account(0, 1, head);
        c.value = num("set-var");
        return c;
      }
      // <load-keymap>: complete once the signal after the integer shows it
      // is neither a digit, DO nor PARAM_SEP; that signal is read in the
      // old keymap, the ones after it in the new.
      if (at_end()) {
        tried_.insert(SymbolKind::kCmdSep);
        tried_.insert(SymbolKind::kEnd);
        throw OutOfSignals{};
      }
      c.kind = Cmd::Kind::kLoadKeymap;
      c.slot = keymap_slot(head, n, "load-keymap");
      pending_keymap_ = c.slot;
      account(0, 1, head);
      return c;
    }
    if (next_is(SymbolKind::kDef)) {
      fail("cmd", "a function is defined only at the top level, not inside a command set");
    }
    fail("cmd", std::string("expected a command in ") + rule + " (" + join_kinds(available(tried_)) +
                    ")");
  }

  // <function> ::= FN [<arg-list>]; the paper's example gives SNAPSHOT no
  // argument, so the list may be empty.
  Cmd function() {
    Cmd c;
    c.kind = Cmd::Kind::kFunction;
    c.name = *meaning().fn;
    const Signal& head = advance();
    c.index = head.index;
    c.gesture = head.gesture;
    account(1, 1, head);
    if (check(SymbolKind::kCall) || check(SymbolKind::kNeg) || check(SymbolKind::kDigit) ||
        check(SymbolKind::kParam) || next_is(SymbolKind::kDot)) {
      c.args.push_back(arg());
      while (match(SymbolKind::kParamSep)) c.args.push_back(arg());
    }
    return c;
  }

  // <arg> ::= <num> | <load-var> | PARAM
  Arg arg() {
    Arg a;
    if (!at_end()) {
      a.index = signals_[pos_].index;
      a.gesture = signals_[pos_].gesture;
    }
    if (check(SymbolKind::kCall)) {  // <load-var> ::= CALL <integer>
      const Signal head = advance();
      a.kind = Arg::Kind::kVariable;
      a.variable = slot_of(head, integer("load-var", "a variable slot"));
      return a;
    }
    if (check(SymbolKind::kNeg) || check(SymbolKind::kDigit) || next_is(SymbolKind::kDot)) {
      a.kind = Arg::Kind::kNumber;
      a.number = num("arg");
      return a;
    }
    if (check(SymbolKind::kParam)) {
      a.kind = Arg::Kind::kParam;
      a.param = meaning().param->name;
      advance();
      return a;
    }
    fail("arg", "expected an argument: a number, CALL <variable> or a PARAM");
  }

  // <call-fn> ::= CALL <integer>
  Cmd call_fn() {
    const Signal head = advance();
    Cmd c;
    c.kind = Cmd::Kind::kCallFn;
    c.index = head.index;
    c.gesture = head.gesture;
    c.slot = slot_of(head, integer("call-fn", "a function slot"));
    if (at_end()) return c;  // more digits may follow: check once the slot is whole
    const FunctionTable& fns = *context_.functions;
    if (fns.count(c.slot) == 0) {
      fail_at(head, "call-fn", "function " + std::to_string(c.slot) + " is not defined");
    }
    if (defining_) {
      std::set<int> seen;
      if (c.slot == def_slot_) {
        fail_at(head, "call-fn",
                "recursion: function " + std::to_string(def_slot_) + " calls itself");
      }
      if (reaches(fns, c.slot, def_slot_, &seen)) {
        fail_at(head, "call-fn",
                "recursion: function " + std::to_string(c.slot) + " calls function " +
                    std::to_string(def_slot_) + ", which is being defined");
      }
    }
    Size s = SizeCounter(fns).of_function(c.slot);
    account(s.commands, s.steps, head);
    return c;
  }

  // <math-fn> ::= <math-op> <load-var> PARAM_SEP <math-arg-list>
  Cmd math_fn() {
    const GestureMeaning m = meaning();
    const Signal head = advance();
    Cmd c;
    c.kind = Cmd::Kind::kMath;
    c.index = head.index;
    c.gesture = head.gesture;
    c.op = m.has(SystemSymbol::kAdd)   ? '+'
           : m.has(SystemSymbol::kSub) ? '-'
           : m.has(SystemSymbol::kMul) ? '*'
                                       : '/';
    const Signal call = consume(SymbolKind::kCall, "math-fn",
                                "expected CALL <variable> after the math operator");
    c.slot = slot_of(call, integer("load-var", "a variable slot"));
    consume(SymbolKind::kParamSep, "math-fn", "expected PARAM_SEP after the variable");
    // <math-arg-list> ::= <load-var> | <num>
    if (check(SymbolKind::kCall)) {
      const Signal var = advance();
      c.operand.kind = Arg::Kind::kVariable;
      c.operand.index = var.index;
      c.operand.gesture = var.gesture;
      c.operand.variable = slot_of(var, integer("load-var", "a variable slot"));
    } else if (check(SymbolKind::kNeg) || check(SymbolKind::kDigit) || next_is(SymbolKind::kDot)) {
      c.operand.kind = Arg::Kind::kNumber;
      c.operand.number = num("math-arg-list");
      // A literal zero divisor is certain once the number is whole.
      if (c.op == '/' && c.operand.number == 0.0 && !at_end()) {
        fail_at(head, "math-fn", "division by zero");
      }
    } else {
      fail("math-arg-list", "expected CALL <variable> or a number");
    }
    account(0, 1, head);
    return c;
  }

  // <integer> ::= <digit> [<integer>], as a slot number or loop count.
  std::int64_t integer(const std::string& rule, const std::string& what) {
    if (next_is(SymbolKind::kNeg)) fail(rule, what + " cannot be negative");
    if (!check(SymbolKind::kDigit)) fail(rule, "expected a digit for " + what);
    std::int64_t v = 0;
    int digits = 0;
    while (check(SymbolKind::kDigit)) {
      const int d = meaning().param->digit;
      const Signal& s = advance();
      if (++digits > 9) fail_at(s, rule, what + " has at most 9 digits");
      v = v * 10 + d;
    }
    if (next_is(SymbolKind::kDot)) fail(rule, what + " is a whole number: no decimal point");
    if (next_is(SymbolKind::kNeg)) fail(rule, "a negative sign cannot follow a digit");
    return v;
  }

  // <num> ::= [neg-sign] <integer> [<decimal-point> <integer>]
  double num(const std::string& rule) {
    std::string text;
    if (match(SymbolKind::kNeg)) text = "-";
    if (next_is(SymbolKind::kDot)) fail("num", "malformed number: a digit must come before the decimal point");
    if (next_is(SymbolKind::kNeg)) fail("num", "malformed number: two negative signs");
    if (!check(SymbolKind::kDigit)) fail(rule, "expected a digit");
    int digits = 0;
    auto read_digits = [&]() {
      while (check(SymbolKind::kDigit)) {
        text += static_cast<char>('0' + meaning().param->digit);
        const Signal& s = advance();
        if (++digits > 15) fail_at(s, "num", "malformed number: more than 15 digits");
      }
    };
    read_digits();
    if (match(SymbolKind::kDot)) {
      if (next_is(SymbolKind::kDot)) fail("num", "malformed number: a second decimal point");
      if (!check(SymbolKind::kDigit)) fail("num", "expected a digit after the decimal point");
      text += '.';
      read_digits();
      if (next_is(SymbolKind::kDot)) fail("num", "malformed number: a second decimal point");
    }
    if (next_is(SymbolKind::kNeg)) {
      fail("num", "malformed number: a negative sign only comes first");
    }
    return std::strtod(text.c_str(), nullptr);
  }

  // A slot number as an int (integer() allows at most 9 digits).
  static int slot_of(const Signal&, std::int64_t n) { return static_cast<int>(n); }

  int keymap_slot(const Signal& head, std::int64_t n, const char* rule) {
    if (context_.keymaps->slot(static_cast<int>(n)) == nullptr) {
      std::string slots;
      for (const auto& [slot, km] : context_.keymaps->slots) {
        slots += (slots.empty() ? "" : ", ") + std::to_string(slot);
      }
      fail_at(head, rule,
              "keymap slot " + std::to_string(n) + " is not defined (slots: " + slots + ")");
    }
    return static_cast<int>(n);
  }

  const std::vector<Signal>& signals_;
  const ParseContext& context_;
  std::size_t pos_ = 0;
  int keymap_;
  std::optional<int> pending_keymap_;
  std::set<SymbolKind> tried_;  // kinds tried at the current position
  bool defining_ = false;
  int def_slot_ = 0;
  std::int64_t mult_ = 1;      // product of the counts of the open loops
  std::int64_t commands_ = 0;  // commands the statement expands to, so far
  std::int64_t steps_ = 0;
};

}  // namespace

ParseOutcome parse_statement(const std::vector<Signal>& signals, int keymap,
                             const ParseContext& context) {
  return Parser(signals, keymap, context).run();
}

Size expanded_size(const std::vector<Cmd>& body, const FunctionTable& functions) {
  return SizeCounter(functions).of_body(body);
}

}  // namespace afeis::interpreter
