// A recursive-descent parser for one AFEIS statement, one function per BNF
// non-terminal (docs/grammar.md). Lexing is contextual: each position asks
// whether the next gesture can be read as the kind it needs, in the keymap
// active at that point.
//
// The descent is resumable: signals arrive one at a time, so each grammar
// function is a small state machine over its own Frame, and the frames form
// a stack that lives on the heap, shared between the states after each
// signal. A grammar function runs until it has advanced past the newest
// signal and would look at the next one: there it waits (its `label` says
// where it resumes). What may come next is found by running a copy of the
// waiting state as if the signals had ended there. The stack on the heap
// means no input nests the C++ stack; Limits::max_depth bounds the nesting
// for the evaluator and the function table, which do recurse.
//
// Inside a grammar function: `case N:` is where it resumes; after advance()
// the next look at a signal must be preceded by `if (consumed_) return
// wait(f, N);`; a call of another grammar function is `return call(f, N,
// child)` and its result is read at `case N:` from got_int_ / got_num_;
// `return fail(...)` either breaks the rule (throws Broken) or, without a
// signal, ends the run: the statement goes on.
#include "afeis/interpreter/parser.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>

namespace afeis::interpreter {
namespace {

constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();

std::int64_t sat_add(std::int64_t a, std::int64_t b) { return a > kMax - b ? kMax : a + b; }
std::int64_t sat_mul(std::int64_t a, std::int64_t b) {
  if (a == 0 || b == 0) return 0;
  return a > kMax / b ? kMax : a * b;
}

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

// A set of SymbolKinds as bits: iterating it in bit order is the order of
// std::set<SymbolKind>.
using KindBits = std::uint16_t;
constexpr int kKindCount = static_cast<int>(SymbolKind::kFn) + 1;
KindBits bit(SymbolKind k) { return static_cast<KindBits>(1u << static_cast<int>(k)); }
std::set<SymbolKind> kinds_of(KindBits bits) {
  std::set<SymbolKind> out;
  for (int k = 0; k < kKindCount; ++k) {
    if (bits & (1u << k)) out.insert(static_cast<SymbolKind>(k));
  }
  return out;
}

// The kinds that some gesture of `keymap` can be read as.
KindBits kinds_in(const Keymap& keymap) {
  KindBits bits = 0;
  for (int k = 0; k < kKindCount; ++k) {
    for (const auto& [gesture, m] : keymap.gestures) {
      if (matches(m, static_cast<SymbolKind>(k))) {
        bits |= static_cast<KindBits>(1u << k);
        break;
      }
    }
  }
  return bits;
}

// Sizes of functions, each computed once while `memo` lives.
class SizeCounter {
 public:
  SizeCounter(const FunctionTable& functions, std::map<int, Size>* memo)
      : functions_(functions), memo_(*memo) {}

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
  std::map<int, Size>& memo_;
};

}  // namespace

// ---- facts about the function table ---------------------------------------

Size FunctionFacts::size(int slot, const FunctionTable& functions) {
  return SizeCounter(functions, &sizes_).of_function(slot);
}

std::int64_t FunctionFacts::depth_of_body(const std::vector<Cmd>& body,
                                          const FunctionTable& functions) {
  std::int64_t deepest = 0;  // levels below the body's own
  for (const Cmd& c : body) {
    if (c.kind == Cmd::Kind::kLoop) deepest = std::max(deepest, 1 + depth_of_body(c.body, functions));
    if (c.kind == Cmd::Kind::kCallFn) deepest = std::max(deepest, depth(c.slot, functions));
  }
  return deepest;
}

std::int64_t FunctionFacts::depth(int slot, const FunctionTable& functions) {
  auto memo = depths_.find(slot);
  if (memo != depths_.end()) return memo->second;
  auto f = functions.find(slot);
  const std::int64_t d = f == functions.end() ? 0 : 1 + depth_of_body(f->second.body, functions);
  depths_[slot] = d;
  return d;
}

bool FunctionFacts::reaches(int from, int target, const FunctionTable& functions) {
  if (from == target) return true;
  if (target != reach_target_) {
    reaches_.clear();
    reach_target_ = target;
  }
  auto memo = reaches_.find(from);
  if (memo != reaches_.end()) return memo->second;
  reaches_[from] = false;  // the table is acyclic; this only guards it
  auto f = functions.find(from);
  if (f == functions.end()) return false;
  bool found = false;
  auto visit = [&](const std::vector<Cmd>& body, auto&& self) -> void {
    for (const Cmd& c : body) {
      if (found) return;
      if (c.kind == Cmd::Kind::kCallFn && reaches(c.slot, target, functions)) found = true;
      if (c.kind == Cmd::Kind::kLoop) self(c.body, self);
    }
  };
  visit(f->second.body, visit);
  reaches_[from] = found;
  return found;
}

void FunctionFacts::clear() {
  sizes_.clear();
  depths_.clear();
  reaches_.clear();
}

// ---- the parser's state ----------------------------------------------------

namespace {

enum class Rule : std::uint8_t {
  kExplist, kLoop, kCmdset, kCmd, kFunction, kArg, kCallFn, kMathFn, kInteger, kNum,
};

// One grammar function in progress: where it resumes and its locals. Small
// and without heap memory, since every signal copies the top one.
struct Frame {
  Rule rule = Rule::kExplist;
  std::uint8_t label = 0;   // where it resumes
  bool flag[3] = {};        // explist: can BEGIN, DEF, SET; cmd: can BEGIN
  char op = '+';            // math-fn
  std::int8_t digits = 0;   // integer, num: digits read
  std::uint8_t text_len = 0;
  char text[19] = {};       // num: the number as text
  std::int32_t head = 0;    // the position of the signal that starts it
  std::int32_t slot = 0;    // call-fn, math-fn, cmd
  std::int64_t n = 0;       // integer: the value so far; loop: the count; explist, cmd: the integer
  std::int64_t outer = 0;   // loop: the product of the enclosing counts
  double number = 0.0;      // math-fn: the operand
  const char* rule_name = "";  // cmdset, cmd, integer, num: the rule to blame
  const char* what = "";       // integer: what the integer is

  static Frame of(Rule r, const char* rule_name = "", const char* what = "") {
    Frame f;
    f.rule = r;
    f.rule_name = rule_name;
    f.what = what;
    return f;
  }
};

struct FrameNode {
  Frame frame;
  std::shared_ptr<const FrameNode> below;
};

}  // namespace

// The whole state between two signals: the grammar frames (the top one here,
// the others shared), the cursor's state, and what may come next.
struct ParserState {
  Frame top = Frame::of(Rule::kExplist);
  std::shared_ptr<const FrameNode> below;
  int keymap = 0;
  std::optional<int> pending_keymap;
  KindBits tried = 0;  // kinds tried at the current position
  bool defining = false;
  int def_slot = 0;
  std::int64_t mult = 1;      // product of the counts of the open loops
  std::int64_t commands = 0;  // commands the statement expands to, so far
  std::int64_t steps = 0;
  std::int64_t depth = 0;     // the level of the commands being read
  // What may come next (found as if the signals ended here).
  KindBits expected = 0;
  int expected_keymap = 0;
};

namespace {

// Builds the Statement while the signals of a complete one are read again.
class Builder {
 public:
  Statement statement;

  void open_loop(const Signal& head, std::int64_t count) {
    Cmd c;
    c.kind = Cmd::Kind::kLoop;
    c.index = head.index;
    c.gesture = head.gesture;
    c.count = count;
    open_.push_back(std::move(c));
  }
  void close_loop() {
    Cmd c = std::move(open_.back());
    open_.pop_back();
    if (open_.empty()) {
      statement.loop = std::move(c);
    } else {
      open_.back().body.push_back(std::move(c));
    }
  }
  // A def-fn's body: read into a loop that is never closed.
  void open_body() { open_.emplace_back(); }
  std::vector<Cmd> take_body() { return std::move(open_.back().body); }
  void add(Cmd c) { open_.back().body.push_back(std::move(c)); }
  void add_arg(Arg a) { open_.back().body.back().args.push_back(std::move(a)); }

 private:
  std::vector<Cmd> open_;  // the loops open now, outermost first
};

// One run of the grammar functions from a waiting state: on the next signal,
// or (`signal` null) as if the signals ended, which is how the parser knows
// what may come next.
class Machine {
 public:
  Machine(const std::vector<Signal>& signals, const Signal* signal, const ParseContext& context,
          FunctionFacts* facts, std::map<int, KindBits>* kinds, ParserState* state, Builder* builder)
      : signals_(signals), signal_(signal), context_(context), facts_(*facts), kinds_(*kinds),
        s_(*state), builder_(builder) {}

  enum class End { kWaiting, kComplete, kOutOfSignals };
  // Runs until the grammar waits for a signal after this one, the statement
  // is complete, or (without a signal) it needs one. Throws Broken.
  End run() {
    for (;;) {
      Step step = dispatch(s_.top);
      switch (step.kind) {
        case Step::kWait: return End::kWaiting;
        case Step::kOut: return End::kOutOfSignals;
        case Step::kCall:
          s_.below = std::make_shared<const FrameNode>(FrameNode{s_.top, std::move(s_.below)});
          s_.top = step.child;
          break;
        case Step::kReturn:
          if (!s_.below) return End::kComplete;  // <explist> is complete
          s_.top = s_.below->frame;
          s_.below = s_.below->below;
          break;
      }
    }
  }

 private:
  struct Step {
    enum Kind { kWait, kCall, kReturn, kOut } kind;
    Frame child;
  };
  // The signals ran out where one was needed: the statement goes on.
  static Step out_of_signals() { return {Step::kOut, {}}; }

  Step dispatch(Frame& f) {
    switch (f.rule) {
      case Rule::kExplist: return explist(f);
      case Rule::kLoop: return loop(f);
      case Rule::kCmdset: return cmdset(f);
      case Rule::kCmd: return cmd(f);
      case Rule::kFunction: return function(f);
      case Rule::kArg: return arg(f);
      case Rule::kCallFn: return call_fn(f);
      case Rule::kMathFn: return math_fn(f);
      case Rule::kInteger: return integer(f);
      case Rule::kNum: return num(f);
    }
    return done();
  }

  static Step wait(Frame& f, int label) {
    f.label = static_cast<std::uint8_t>(label);
    return {Step::kWait, {}};
  }
  static Step call(Frame& f, int label, Frame child) {
    f.label = static_cast<std::uint8_t>(label);
    return {Step::kCall, child};
  }
  Step done() { return {Step::kReturn, {}}; }
  Step done_int(std::int64_t v) {
    got_int_ = v;
    return done();
  }
  Step done_num(double v) {
    got_num_ = v;
    return done();
  }

  // ---- the cursor: advance / check / match / consume -------------------

  bool at_end() const { return signal_ == nullptr; }
  const Signal& at(std::int32_t position) const { return signals_[static_cast<std::size_t>(position)]; }
  std::int32_t position() const { return static_cast<std::int32_t>(signals_.size()) - 1; }

  // What the newest signal means in the active keymap (looked up once: the
  // keymap only changes when a signal is consumed).
  const GestureMeaning& meaning() {
    if (at_end()) return no_meaning();
    if (meaning_ == nullptr) {
      const Keymap* km = context_.keymaps->slot(s_.keymap);
      const GestureMeaning* m = km == nullptr ? nullptr : km->find(signal_->gesture);
      meaning_ = m == nullptr ? &no_meaning() : m;
    }
    return *meaning_;
  }

  // Whether the next signal can be read as `k`; `k` joins the kinds tried
  // here (what may come next, or what was expected when it does not fit).
  bool check(SymbolKind k) {
    s_.tried |= bit(k);
    return !at_end() && matches(meaning(), k);
  }
  // Like check, for kinds that are never valid here (for a sharper message).
  bool next_is(SymbolKind k) { return !at_end() && matches(meaning(), k); }

  // Consumes the signal; the grammar then waits before it looks at another.
  const Signal& advance() {
    consumed_ = true;
    meaning_ = nullptr;
    s_.tried = 0;
    if (s_.pending_keymap) {  // a <load-keymap> takes effect after its terminator
      s_.keymap = *s_.pending_keymap;
      s_.pending_keymap.reset();
    }
    return *signal_;
  }

  bool match(SymbolKind k) {
    if (!check(k)) return false;
    advance();
    return true;
  }

  // clox's consume(kind, "Expect X.") is written out here as
  // `if (!check(k)) return fail(rule, "expected X"); advance();`, since fail
  // returns (the statement goes on) when there is no signal.

  static SignalError error_at(const Signal& s, const std::string& rule, const std::string& message) {
    return SignalError{s.index, s.gesture, rule, message};
  }

  // The next signal does not fit: at the end of the signals that only means
  // the statement goes on; otherwise it breaks `rule`.
  Step fail(const std::string& rule, const std::string& what) {
    if (at_end()) return out_of_signals();
    const Keymap* km = context_.keymaps->slot(s_.keymap);
    throw Broken{error_at(*signal_, rule, what + ", got " + describe(*km, signal_->gesture))};
  }
  Step fail_expected(const std::string& rule) {
    if (at_end()) return out_of_signals();  // (the message is not needed)
    return fail(rule, "expected " + join_kinds(available(s_.tried)));
  }
  [[noreturn]] void fail_at(const Signal& s, const std::string& rule, const std::string& msg) {
    throw Broken{error_at(s, rule, msg)};
  }

 public:
  // The kinds that some gesture of the active keymap can be read as: a
  // keymap without DOT never expects one.
  std::set<SymbolKind> available(KindBits bits) const { return kinds_of(available_bits(bits)); }
  KindBits available_bits(KindBits bits) const {
    auto known = kinds_.find(s_.keymap);
    if (known == kinds_.end()) {
      const Keymap* km = context_.keymaps->slot(s_.keymap);
      known = kinds_.emplace(s_.keymap, km == nullptr ? 0 : kinds_in(*km)).first;
    }
    return bits & known->second;
  }

 private:
  // ---- size and depth accounting ---------------------------------------

  // `n` more commands and `steps` more steps inside the loops open now.
  void account(std::int64_t n, std::int64_t steps, const Signal& at) {
    s_.commands = sat_add(s_.commands, sat_mul(s_.mult, n));
    s_.steps = sat_add(s_.steps, sat_mul(s_.mult, steps));
    const Limits& lim = context_.limits;
    const char* rule = s_.defining ? "def-fn" : "exp";
    if (s_.commands > lim.max_commands) {
      fail_at(at, rule,
              std::string(s_.defining ? "the function" : "the program") +
                  " would expand to more than " + std::to_string(lim.max_commands) +
                  " commands (the limit)");
    }
    if (s_.steps > lim.max_steps) {
      fail_at(at, rule,
              std::string(s_.defining ? "the function" : "the program") + " would run more than " +
                  std::to_string(lim.max_steps) + " steps (the limit)");
    }
  }

  // The commands at `level` would be nested deeper than the limit.
  void check_depth(std::int64_t level, const Signal& at, const char* rule, const std::string& how) {
    if (level <= context_.limits.max_depth) return;
    fail_at(at, rule,
            "nested too deeply at signal " + std::to_string(at.index) + ": " + how + "more than " +
                std::to_string(context_.limits.max_depth) +
                " loops and function calls inside each other (the limit)");
  }

  // ---- the grammar -----------------------------------------------------

  // <explist> ::= <exp> | <set-var> | <def-fn> | <change-keymap>
  Step explist(Frame& f) {
    switch (f.label) {
      case 0: {
        if (!(check(SymbolKind::kBegin) || check(SymbolKind::kDef) || check(SymbolKind::kSet))) {
          return fail("explist", "a statement starts with BEGIN, DEF or SET");
        }
        const GestureMeaning& m = meaning();
        f.flag[0] = matches(m, SymbolKind::kBegin);
        f.flag[1] = matches(m, SymbolKind::kDef);
        f.flag[2] = matches(m, SymbolKind::kSet);
        f.head = position();
        advance();
        const char* rule = f.flag[0] ? "explist" : f.flag[1] ? "def-fn" : "set-var";
        f.rule_name = rule;
        return call(f, 1, Frame::of(Rule::kInteger, rule, "a slot number or loop count"));
      }
      case 1: {
        f.n = got_int_;
        const Signal& head = at(f.head);
        const bool can_begin = f.flag[0], can_def = f.flag[1], can_set = f.flag[2];
        if (can_begin && check(SymbolKind::kDo)) {  // <exp>
          advance();
          Frame c = Frame::of(Rule::kLoop);
          c.head = f.head;
          c.n = f.n;
          return call(f, 2, c);
        }
        if (can_def && check(SymbolKind::kCmdSep)) {  // <def-fn>
          advance();
          const int slot = slot_of(head, f.n);
          if (builder_) {
            builder_->statement.kind = Statement::Kind::kDefine;
            builder_->statement.slot = slot;
            builder_->open_body();
          }
          s_.defining = true;
          s_.def_slot = slot;
          s_.depth = 1;  // the body is a level below the CALLs that will run it
          return call(f, 3, Frame::of(Rule::kCmdset, "def-fn"));
        }
        if (can_set && check(SymbolKind::kParamSep)) {  // <set-var>
          advance();
          if (builder_) {
            builder_->statement.kind = Statement::Kind::kSetVar;
            builder_->statement.slot = slot_of(head, f.n);
          }
          return call(f, 4, Frame::of(Rule::kNum, "set-var"));
        }
        if (can_set && check(SymbolKind::kEnd)) {  // <change-keymap>
          const int slot = keymap_slot(head, f.n, "change-keymap");
          if (builder_) {
            builder_->statement.kind = Statement::Kind::kChangeKeymap;
            builder_->statement.slot = slot;
          }
          advance();
          s_.keymap = slot;
          return done();
        }
        return fail_expected(f.rule_name);
      }
      case 2:  // the <exp> is read
        if (builder_) builder_->statement.kind = Statement::Kind::kProgram;
        return done();
      case 3:  // the body of the <def-fn> is read
        if (consumed_) return wait(f, 3);
        if (!check(SymbolKind::kEnd)) return fail_expected("def-fn");
        advance();
        if (builder_) builder_->statement.body = builder_->take_body();
        return done();
      case 4:  // the value of the <set-var> is read
        if (builder_) builder_->statement.value = got_num_;
        if (consumed_) return wait(f, 5);
        [[fallthrough]];
      case 5:
        if (consumed_) return wait(f, 5);
        if (!check(SymbolKind::kEnd)) return fail("set-var", "expected END after the value");
        advance();
        return done();
    }
    return done();
  }

  // The rest of <exp> after BEGIN <integer> <do>: <cmdset> [CMD_SEP] END.
  Step loop(Frame& f) {
    switch (f.label) {
      case 0: {
        const Signal& head = at(f.head);
        check_depth(s_.depth + 1, head, "exp", "");
        ++s_.depth;
        if (builder_) builder_->open_loop(head, f.n);
        f.outer = s_.mult;
        s_.mult = sat_mul(s_.mult, f.n);
        return call(f, 1, Frame::of(Rule::kCmdset, "exp"));
      }
      case 1:
        if (consumed_) return wait(f, 1);
        if (!check(SymbolKind::kEnd)) return fail_expected("exp");
        advance();
        s_.mult = f.outer;
        --s_.depth;
        if (builder_) builder_->close_loop();
        return done();
    }
    return done();
  }

  // <cmdset> ::= <cmd> [CMD_SEP <cmdset>]; a CMD_SEP right before the END
  // that closes it is allowed (as <exp> allows).
  Step cmdset(Frame& f) {
    switch (f.label) {
      case 0: return call(f, 1, Frame::of(Rule::kCmd, f.rule_name));
      case 1:  // a <cmd> is read
        if (consumed_) return wait(f, 1);
        if (!match(SymbolKind::kCmdSep)) return done();
        return wait(f, 2);
      case 2:
        if (consumed_) return wait(f, 2);
        if (check(SymbolKind::kEnd)) return done();
        return call(f, 1, Frame::of(Rule::kCmd, f.rule_name));
    }
    return done();
  }

  // <cmd> ::= <function> | <call-fn> | <load-keymap> | <set-var> | <math-fn> | <exp>
  Step cmd(Frame& f) {
    switch (f.label) {
      case 0: {
        if (consumed_) return wait(f, 0);
        if (check(SymbolKind::kFn)) return call(f, 9, Frame::of(Rule::kFunction));
        if (check(SymbolKind::kCall)) return call(f, 9, Frame::of(Rule::kCallFn));
        if (check(SymbolKind::kMathOp)) return call(f, 9, Frame::of(Rule::kMathFn));
        if (check(SymbolKind::kBegin) || check(SymbolKind::kSet)) {
          f.flag[0] = matches(meaning(), SymbolKind::kBegin);
          f.head = position();
          advance();
          return call(f, 1, Frame::of(Rule::kInteger, "cmd", "a slot number or loop count"));
        }
        if (next_is(SymbolKind::kDef)) {
          return fail("cmd", "a function is defined only at the top level, not inside a command set");
        }
        if (at_end()) return out_of_signals();
        return fail("cmd", std::string("expected a command in ") + f.rule_name + " (" +
                        join_kinds(available(s_.tried)) + ")");
      }
      case 1: {  // BEGIN or SET, and the integer
        f.n = got_int_;
        if (consumed_) return wait(f, 2);
        [[fallthrough]];
      }
      case 2: {
        if (consumed_) return wait(f, 2);
        const Signal& head = at(f.head);
        if (f.flag[0] && check(SymbolKind::kDo)) {  // a nested <exp>
          advance();
          Frame c = Frame::of(Rule::kLoop);
          c.head = f.head;
          c.n = f.n;
          return call(f, 9, c);
        }
        if (check(SymbolKind::kParamSep)) {  // <set-var> without END
          advance();
          f.slot = slot_of(head, f.n);
          account(0, 1, head);
          return call(f, 3, Frame::of(Rule::kNum, "set-var"));
        }
        // <load-keymap>: complete once the signal after the integer shows it
        // is neither a digit, DO nor PARAM_SEP; that signal is read in the
        // old keymap, the ones after it in the new.
        if (at_end()) {
          s_.tried |= bit(SymbolKind::kCmdSep);
          s_.tried |= bit(SymbolKind::kEnd);
          return out_of_signals();
        }
        const int slot = keymap_slot(head, f.n, "load-keymap");
        s_.pending_keymap = slot;
        account(0, 1, head);
        if (builder_) {
          Cmd c;
          c.kind = Cmd::Kind::kLoadKeymap;
          c.index = head.index;
          c.gesture = head.gesture;
          c.slot = slot;
          builder_->add(std::move(c));
        }
        return done();
      }
      case 3:  // the value of a <set-var>
        if (builder_) {
          const Signal& head = at(f.head);
          Cmd c;
          c.kind = Cmd::Kind::kSetVar;
          c.index = head.index;
          c.gesture = head.gesture;
          c.slot = f.slot;
          c.value = got_num_;
          builder_->add(std::move(c));
        }
        return done();
      case 9: return done();  // the command it was is read
    }
    return done();
  }

  // <function> ::= FN [<arg-list>]; the paper's example gives SNAPSHOT no
  // argument, so the list may be empty.
  Step function(Frame& f) {
    switch (f.label) {
      case 0: {
        const std::string name = *meaning().fn;
        f.head = position();
        const Signal& head = advance();
        account(1, 1, head);
        if (builder_) {
          Cmd c;
          c.kind = Cmd::Kind::kFunction;
          c.name = name;
          c.index = head.index;
          c.gesture = head.gesture;
          builder_->add(std::move(c));
        }
        return wait(f, 1);
      }
      case 1:
        if (consumed_) return wait(f, 1);
        if (check(SymbolKind::kCall) || check(SymbolKind::kNeg) || check(SymbolKind::kDigit) ||
            check(SymbolKind::kParam) || next_is(SymbolKind::kDot)) {
          return call(f, 2, Frame::of(Rule::kArg));
        }
        return done();
      case 2:  // an <arg> is read
        if (consumed_) return wait(f, 2);
        if (match(SymbolKind::kParamSep)) return call(f, 2, Frame::of(Rule::kArg));
        return done();
    }
    return done();
  }

  // <arg> ::= <num> | <load-var> | PARAM
  Step arg(Frame& f) {
    switch (f.label) {
      case 0:
        if (consumed_) return wait(f, 0);
        f.head = at_end() ? -1 : position();
        if (check(SymbolKind::kCall)) {  // <load-var> ::= CALL <integer>
          advance();
          return call(f, 1, Frame::of(Rule::kInteger, "load-var", "a variable slot"));
        }
        if (check(SymbolKind::kNeg) || check(SymbolKind::kDigit) || next_is(SymbolKind::kDot)) {
          return call(f, 2, Frame::of(Rule::kNum, "arg"));
        }
        if (check(SymbolKind::kParam)) {
          if (builder_) {
            Arg a = arg_at(f);
            a.kind = Arg::Kind::kParam;
            a.param = meaning().param->name;
            builder_->add_arg(std::move(a));
          }
          advance();
          return done();
        }
        return fail("arg", "expected an argument: a number, CALL <variable> or a PARAM");
      case 1:  // CALL <integer>
        if (builder_) {
          Arg a = arg_at(f);
          a.kind = Arg::Kind::kVariable;
          a.variable = slot_of(at(f.head), got_int_);
          builder_->add_arg(std::move(a));
        }
        return done();
      case 2:  // <num>
        if (builder_) {
          Arg a = arg_at(f);
          a.kind = Arg::Kind::kNumber;
          a.number = got_num_;
          builder_->add_arg(std::move(a));
        }
        return done();
    }
    return done();
  }
  Arg arg_at(const Frame& f) const {
    Arg a;
    if (f.head >= 0) {
      a.index = at(f.head).index;
      a.gesture = at(f.head).gesture;
    }
    return a;
  }

  // <call-fn> ::= CALL <integer>
  Step call_fn(Frame& f) {
    switch (f.label) {
      case 0:
        f.head = position();
        advance();
        return call(f, 1, Frame::of(Rule::kInteger, "call-fn", "a function slot"));
      case 1: {
        const Signal& head = at(f.head);
        f.slot = slot_of(head, got_int_);
        if (consumed_) return wait(f, 2);
        [[fallthrough]];
      }
      case 2: {
        if (consumed_) return wait(f, 2);
        const Signal& head = at(f.head);
        const int slot = f.slot;
        if (at_end()) return done();  // more digits may follow: check once the slot is whole
        const FunctionTable& fns = *context_.functions;
        if (fns.count(slot) == 0) {
          fail_at(head, "call-fn", "function " + std::to_string(slot) + " is not defined");
        }
        if (s_.defining) {
          if (slot == s_.def_slot) {
            fail_at(head, "call-fn",
                    "recursion: function " + std::to_string(s_.def_slot) + " calls itself");
          }
          if (facts_.reaches(slot, s_.def_slot, fns)) {
            fail_at(head, "call-fn",
                    "recursion: function " + std::to_string(slot) + " calls function " +
                        std::to_string(s_.def_slot) + ", which is being defined");
          }
        }
        const std::int64_t below = facts_.depth(slot, fns);
        check_depth(s_.depth + below, head, "call-fn",
                    "function " + std::to_string(slot) + " nests " + std::to_string(below) +
                        " levels below this CALL, ");
        Size size = facts_.size(slot, fns);
        account(size.commands, size.steps, head);
        if (builder_) {
          Cmd c;
          c.kind = Cmd::Kind::kCallFn;
          c.index = head.index;
          c.gesture = head.gesture;
          c.slot = slot;
          builder_->add(std::move(c));
        }
        return done();
      }
    }
    return done();
  }

  // <math-fn> ::= <math-op> <load-var> PARAM_SEP <math-arg-list>
  Step math_fn(Frame& f) {
    switch (f.label) {
      case 0: {
        const GestureMeaning& m = meaning();
        f.op = m.has(SystemSymbol::kAdd)   ? '+'
               : m.has(SystemSymbol::kSub) ? '-'
               : m.has(SystemSymbol::kMul) ? '*'
                                           : '/';
        f.head = position();
        advance();
        return wait(f, 1);
      }
      case 1:
        if (consumed_) return wait(f, 1);
        if (!check(SymbolKind::kCall)) {
          return fail("math-fn", "expected CALL <variable> after the math operator");
        }
        advance();
        return call(f, 2, Frame::of(Rule::kInteger, "load-var", "a variable slot"));
      case 2:  // the variable
        f.slot = static_cast<std::int32_t>(got_int_);
        if (consumed_) return wait(f, 3);
        [[fallthrough]];
      case 3:
        if (consumed_) return wait(f, 3);
        if (!check(SymbolKind::kParamSep)) return fail("math-fn", "expected PARAM_SEP after the variable");
        advance();
        return wait(f, 4);
      case 4:
        if (consumed_) return wait(f, 4);
        // <math-arg-list> ::= <load-var> | <num>
        if (check(SymbolKind::kCall)) {
          f.n = position();  // the operand's CALL
          advance();
          return call(f, 5, Frame::of(Rule::kInteger, "load-var", "a variable slot"));
        }
        if (check(SymbolKind::kNeg) || check(SymbolKind::kDigit) || next_is(SymbolKind::kDot)) {
          return call(f, 6, Frame::of(Rule::kNum, "math-arg-list"));
        }
        return fail("math-arg-list", "expected CALL <variable> or a number");
      case 5: {  // CALL <integer> as the operand
        const Signal& head = at(f.head);
        account(0, 1, head);
        if (builder_) {
          Cmd c = math_cmd(f);
          const Signal& var = at(static_cast<std::int32_t>(f.n));
          c.operand.kind = Arg::Kind::kVariable;
          c.operand.index = var.index;
          c.operand.gesture = var.gesture;
          c.operand.variable = slot_of(var, got_int_);
          builder_->add(std::move(c));
        }
        return done();
      }
      case 6:  // a number as the operand
        f.number = got_num_;
        if (consumed_) return wait(f, 7);
        [[fallthrough]];
      case 7: {
        if (consumed_) return wait(f, 7);
        const Signal& head = at(f.head);
        // A literal zero divisor is certain once the number is whole.
        if (f.op == '/' && f.number == 0.0 && !at_end()) fail_at(head, "math-fn", "division by zero");
        account(0, 1, head);
        if (builder_) {
          Cmd c = math_cmd(f);
          c.operand.kind = Arg::Kind::kNumber;
          c.operand.number = f.number;
          builder_->add(std::move(c));
        }
        return done();
      }
    }
    return done();
  }
  Cmd math_cmd(const Frame& f) const {
    const Signal& head = at(f.head);
    Cmd c;
    c.kind = Cmd::Kind::kMath;
    c.index = head.index;
    c.gesture = head.gesture;
    c.op = f.op;
    c.slot = f.slot;
    return c;
  }

  // <integer> ::= <digit> [<integer>], as a slot number or loop count.
  Step integer(Frame& f) {
    const char* what = f.what;
    switch (f.label) {
      case 0:
        if (consumed_) return wait(f, 0);
        if (next_is(SymbolKind::kNeg)) return fail(f.rule_name, what + std::string(" cannot be negative"));
        if (!check(SymbolKind::kDigit)) return fail(f.rule_name, std::string("expected a digit for ") + what);
        f.n = 0;
        f.digits = 0;
        [[fallthrough]];
      case 1:
        if (consumed_) return wait(f, 1);
        if (check(SymbolKind::kDigit)) {
          const int d = meaning().param->digit;
          const Signal& s = advance();
          if (++f.digits > 9) fail_at(s, f.rule_name, what + std::string(" has at most 9 digits"));
          f.n = f.n * 10 + d;
          return wait(f, 1);
        }
        if (next_is(SymbolKind::kDot)) return fail(f.rule_name, what + std::string(" is a whole number: no decimal point"));
        if (next_is(SymbolKind::kNeg)) return fail(f.rule_name, "a negative sign cannot follow a digit");
        return done_int(f.n);
    }
    return done();
  }

  // <num> ::= [neg-sign] <integer> [<decimal-point> <integer>]
  Step num(Frame& f) {
    switch (f.label) {
      case 0:
        if (consumed_) return wait(f, 0);
        f.text_len = 0;
        f.digits = 0;
        if (match(SymbolKind::kNeg)) {
          f.text[f.text_len++] = '-';
          return wait(f, 1);
        }
        [[fallthrough]];
      case 1:
        if (consumed_) return wait(f, 1);
        if (next_is(SymbolKind::kDot)) return fail("num", "malformed number: a digit must come before the decimal point");
        if (next_is(SymbolKind::kNeg)) return fail("num", "malformed number: two negative signs");
        if (!check(SymbolKind::kDigit)) return fail(f.rule_name, "expected a digit");
        [[fallthrough]];
      case 2:  // the digits before the decimal point
        if (consumed_) return wait(f, 2);
        if (read_digit(f)) return wait(f, 2);
        if (match(SymbolKind::kDot)) return wait(f, 3);
        return finish_num(f);
      case 3:
        if (consumed_) return wait(f, 3);
        if (next_is(SymbolKind::kDot)) return fail("num", "malformed number: a second decimal point");
        if (!check(SymbolKind::kDigit)) return fail("num", "expected a digit after the decimal point");
        f.text[f.text_len++] = '.';
        [[fallthrough]];
      case 4:  // the digits after it
        if (consumed_) return wait(f, 4);
        if (read_digit(f)) return wait(f, 4);
        if (next_is(SymbolKind::kDot)) return fail("num", "malformed number: a second decimal point");
        return finish_num(f);
    }
    return done();
  }
  // One more digit of a <num>, if the next signal is one.
  bool read_digit(Frame& f) {
    if (!check(SymbolKind::kDigit)) return false;
    const char digit = static_cast<char>('0' + meaning().param->digit);
    const Signal& s = advance();
    if (++f.digits > 15) fail_at(s, "num", "malformed number: more than 15 digits");
    f.text[f.text_len++] = digit;
    return true;
  }
  Step finish_num(Frame& f) {
    if (next_is(SymbolKind::kNeg)) {
      return fail("num", "malformed number: a negative sign only comes first");
    }
    f.text[f.text_len] = '\0';
    return done_num(std::strtod(f.text, nullptr));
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
  const Signal* signal_;  // the newest signal, or null: as if the signals ended
  const ParseContext& context_;
  FunctionFacts& facts_;
  std::map<int, KindBits>& kinds_;  // by keymap slot: the kinds some gesture can be read as
  ParserState& s_;
  Builder* builder_;      // only while a complete statement is read again
  bool consumed_ = false;  // the newest signal is read; the next look waits
  const GestureMeaning* meaning_ = nullptr;  // of the newest signal, once looked up
  std::int64_t got_int_ = 0;  // what the grammar function that returned last gave
  double got_num_ = 0.0;
};

// What may come next from `state`: runs a copy as if the signals ended.
// Fills state->expected; a rule broken there is returned.
std::optional<SignalError> find_expected(const std::vector<Signal>& signals, const ParseContext& context,
                                         FunctionFacts* facts, std::map<int, KindBits>* kinds,
                                         ParserState* state) {
  ParserState probe = *state;
  Machine m(signals, nullptr, context, facts, kinds, &probe, nullptr);
  try {
    if (m.run() == Machine::End::kOutOfSignals) {
      state->expected = m.available_bits(probe.tried);
      state->expected_keymap = probe.keymap;
      return std::nullopt;
    }
  } catch (const Broken& b) {
    return b.error;
  }
  // Without a signal the grammar can neither wait nor complete.
  return SignalError{signals.empty() ? 0 : signals.back().index,
                     signals.empty() ? "" : signals.back().gesture, "explist",
                     "internal error: the parser stopped without a signal"};
}

}  // namespace

StatementParser::StatementParser(int keymap, const ParseContext& context) {
  auto start = std::make_shared<ParserState>();
  start->keymap = keymap;
  FunctionFacts own;
  find_expected(signals_, context, context.facts != nullptr ? context.facts : &own, &kinds_,
                start.get());
  states_.push_back(std::move(start));
}

StatementParser::~StatementParser() = default;
StatementParser::StatementParser(StatementParser&&) noexcept = default;
StatementParser& StatementParser::operator=(StatementParser&&) noexcept = default;
// The states are immutable and shared: a copy shares them.
StatementParser::StatementParser(const StatementParser&) = default;
StatementParser& StatementParser::operator=(const StatementParser&) = default;

NeedMore StatementParser::need() const {
  const ParserState& s = *states_.back();
  return NeedMore{kinds_of(s.expected), s.expected_keymap};
}

ParseOutcome StatementParser::push(const Signal& signal, const ParseContext& context) {
  FunctionFacts own;
  FunctionFacts* facts = context.facts != nullptr ? context.facts : &own;
  auto next = std::make_shared<ParserState>(*states_.back());
  signals_.push_back(signal);
  bool complete = false;
  try {
    Machine m(signals_, &signals_.back(), context, facts, &kinds_, next.get(), nullptr);
    const Machine::End end = m.run();
    if (end == Machine::End::kOutOfSignals) {
      return SignalError{signal.index, signal.gesture, "explist",
                         "internal error: the parser ran out of signals on one"};
    }
    complete = end == Machine::End::kComplete;
  } catch (const Broken& b) {
    return b.error;
  }
  if (complete) {
    // Read the statement again, building it this time: O(signals), once.
    ParserState build;
    build.keymap = states_.front()->keymap;
    Builder builder;
    std::vector<Signal> so_far;
    so_far.reserve(signals_.size());
    for (const Signal& s : signals_) {
      so_far.push_back(s);
      Machine m(so_far, &so_far.back(), context, facts, &kinds_, &build, &builder);
      try {
        m.run();
      } catch (...) {  // it passed the first time; the same reading cannot fail
        return SignalError{s.index, s.gesture, "explist",
                           "internal error: the statement read differently the second time"};
      }
    }
    return Complete{std::move(builder.statement), build.keymap};
  }
  if (auto error = find_expected(signals_, context, facts, &kinds_, next.get())) return *error;
  states_.push_back(std::move(next));
  return NeedMore{kinds_of(states_.back()->expected), states_.back()->expected_keymap};
}

void StatementParser::pop() {
  if (signals_.empty() || states_.size() != signals_.size() + 1) return;
  signals_.pop_back();
  states_.pop_back();
}

ParseOutcome parse_statement(const std::vector<Signal>& signals, int keymap,
                             const ParseContext& context) {
  StatementParser parser(keymap, context);
  ParseOutcome outcome = parser.need();
  for (std::size_t i = 0; i < signals.size(); ++i) {
    if (!std::holds_alternative<NeedMore>(outcome)) {
      if (std::holds_alternative<SignalError>(outcome)) return outcome;
      // Cannot happen: the interpreter parses after every signal.
      return SignalError{signals[i].index, signals[i].gesture, "explist",
                         "signal after a complete statement"};
    }
    outcome = parser.push(signals[i], context);
  }
  return outcome;
}

Size expanded_size(const std::vector<Cmd>& body, const FunctionTable& functions) {
  std::map<int, Size> memo;
  return SizeCounter(functions, &memo).of_body(body);
}

}  // namespace afeis::interpreter
