// Expands a complete <exp> into a flat program.
#include "afeis/interpreter/evaluator.hpp"

#include <cmath>
#include <string>
#include <utility>

namespace afeis::interpreter {
namespace {

struct Fault {
  SignalError error;
};

// The signal a fault is reported at.
struct Where {
  std::int64_t index;
  const std::string* gesture;
  Where(const Cmd& c) : index(c.index), gesture(&c.gesture) {}  // NOLINT: implicit
  Where(const Arg& a) : index(a.index), gesture(&a.gesture) {}  // NOLINT: implicit
};

class Evaluator {
 public:
  Evaluator(const FunctionTable& functions, Variables variables, const Limits& limits)
      : functions_(functions), variables_(std::move(variables)), limits_(limits) {}

  Program run(const Cmd& loop) {
    exec(loop, nullptr);
    return std::move(program_);
  }
  Variables& variables() { return variables_; }

 private:
  // Runs `c`. `site` is the command of the top-level statement that led
  // here (null while running the statement's own commands); faults are
  // reported there, since a function's own signals belong to another
  // statement.
  void exec(const Cmd& c, const Cmd* site) {
    const Cmd& at = site != nullptr ? *site : c;
    // Steps count as the parser counts them: loops and calls are free.
    const bool is_step = c.kind != Cmd::Kind::kLoop && c.kind != Cmd::Kind::kCallFn;
    if (is_step && ++steps_ > limits_.max_steps) {
      fault(at, "exp", "the program runs more than " + std::to_string(limits_.max_steps) +
                           " steps (the limit)");
    }
    switch (c.kind) {
      case Cmd::Kind::kFunction: {
        if (static_cast<std::int64_t>(program_.size()) >= limits_.max_commands) {
          fault(at, "exp", "the program expands to more than " +
                               std::to_string(limits_.max_commands) + " commands (the limit)");
        }
        Command out;
        out.name = c.name;
        for (const Arg& a : c.args) out.args.push_back(value_of(a, site));
        program_.push_back(std::move(out));
        return;
      }
      case Cmd::Kind::kCallFn: {
        auto f = functions_.find(c.slot);
        if (f == functions_.end()) {
          fault(at, "call-fn", "function " + std::to_string(c.slot) + " is not defined");
        }
        enter(at, "call-fn");
        const int outer = function_;
        function_ = c.slot;
        for (const Cmd& b : f->second.body) exec(b, &at);
        function_ = outer;
        --depth_;
        return;
      }
      case Cmd::Kind::kLoadKeymap:
        return;  // read while signing; nothing to run
      case Cmd::Kind::kSetVar:
        variables_[c.slot] = c.value;
        return;
      case Cmd::Kind::kMath: {
        const double lhs = variable(c.slot, at);
        const double rhs = c.operand.kind == Arg::Kind::kVariable
                               ? variable(c.operand.variable, site ? Where{*site} : Where{c.operand})
                               : c.operand.number;
        double r = 0.0;
        switch (c.op) {
          case '+': r = lhs + rhs; break;
          case '-': r = lhs - rhs; break;
          case '*': r = lhs * rhs; break;
          default:
            if (rhs == 0.0) fault(at, "math-fn", "division by zero");
            r = lhs / rhs;
        }
        if (!std::isfinite(r)) fault(at, "math-fn", "the result is too large");
        variables_[c.slot] = r;
        return;
      }
      case Cmd::Kind::kLoop:
        enter(at, "exp");
        for (std::int64_t i = 0; i < c.count; ++i) {
          for (const Cmd& b : c.body) exec(b, site);
        }
        --depth_;
        return;
    }
  }

  // One level deeper: a loop's body or a called function's. The parser keeps
  // programs within the limit; this guards the C++ stack all the same.
  void enter(Where at, const char* rule) {
    if (++depth_ > limits_.max_depth) {
      fault(at, rule, "nested too deeply at signal " + std::to_string(at.index) + ": more than " +
                          std::to_string(limits_.max_depth) +
                          " loops and function calls inside each other (the limit)");
    }
  }

  Value value_of(const Arg& a, const Cmd* site) {
    switch (a.kind) {
      case Arg::Kind::kNumber: return Value::of(a.number);
      case Arg::Kind::kVariable:
        // At its own CALL in the statement, or at the statement's CALL of
        // the function it is in.
        return Value::of(variable(a.variable, site ? Where{*site} : Where{a}));
      case Arg::Kind::kParam: return Value::of(a.param);
    }
    return Value::of(0.0);
  }

  double variable(int slot, Where at) {
    auto v = variables_.find(slot);
    if (v == variables_.end()) fault(at, "load-var", "variable " + std::to_string(slot) + " is not set");
    return v->second;
  }

  [[noreturn]] void fault(Where at, const std::string& rule, const std::string& message) {
    std::string in = function_ >= 0 ? "in function " + std::to_string(function_) + ": " : "";
    throw Fault{SignalError{at.index, *at.gesture, rule, in + message}};
  }

  const FunctionTable& functions_;
  Variables variables_;
  const Limits& limits_;
  Program program_;
  std::int64_t steps_ = 0;
  std::int64_t depth_ = 0;  // loops and calls open now
  int function_ = -1;  // the function running now, -1 for the statement itself
};

}  // namespace

std::variant<Program, SignalError> evaluate(const Cmd& loop, const FunctionTable& functions,
                                            Variables* variables, const Limits& limits) {
  Evaluator e(functions, *variables, limits);
  try {
    Program p = e.run(loop);
    *variables = std::move(e.variables());
    return p;
  } catch (const Fault& f) {
    return f.error;
  }
}

}  // namespace afeis::interpreter
