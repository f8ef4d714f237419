// The interpreter: accepted signals in, statements out. It keeps what the
// diver has defined (functions, variables, the active keymap) across
// statements; a statement that breaks a rule is dropped whole and the
// interpreter waits for a new one, keeping everything defined before: it
// skips the signals that cannot start one (one kSkip event says so) until
// one can.
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "afeis/interpreter/evaluator.hpp"
#include "afeis/interpreter/keymap.hpp"
#include "afeis/interpreter/parser.hpp"
#include "afeis/interpreter/program.hpp"
#include "afeis/interpreter/signal_error.hpp"

namespace afeis::interpreter {

// Something a statement (or a safety signal) produced.
struct Event {
  enum class Kind {
    kProgram,  // a top-level <exp> completed: `program` is ready to send
    kDefine,   // function `slot` defined
    kSet,      // variable `slot` set to `value`
    kKeymap,   // keymap `slot` loaded by a top-level <change-keymap>
    kAbort,    // ABORT: the statement was dropped; stop the vehicle
    kError,    // a rule was broken or time ran out; the statement was dropped
    kSkip,     // after a kError: this signal and the next ones that cannot
               // start a statement are ignored, silently, until one can
  };
  Kind kind = Kind::kProgram;
  Program program;     // kProgram
  int slot = 0;        // kDefine, kSet, kKeymap
  double value = 0.0;  // kSet
  SignalError error;   // kError: where and why; kSkip: the first signal skipped
};

// What became of one signal.
enum class Disposition {
  kAccepted,  // part of the statement in progress (it may have completed it)
  kIgnored,   // no meaning in the active keymap (the paper's empty definition),
              // or skipped after a rejected statement (see Event::kSkip)
  kUndone,    // UNDO: the last accepted signal was removed
  kAborted,   // ABORT
  kRejected,  // broke a rule: an kError event says why
};

struct FeedResult {
  Disposition disposition = Disposition::kAccepted;
  std::vector<Event> events;
};

struct InterpreterOptions {
  Limits limits;
  // A half-finished statement is dropped after this long without a signal;
  // 0 disables. [ms]
  std::int64_t timeout_ms = 30000;
  // Read-back (docs/confirmation.md): a completed statement does not take
  // effect at once but waits, shown in pending(), for the keymap's CONFIRM
  // gesture; UNDO takes its last signal back (the statement goes on), ABORT
  // drops it, every other signal is ignored, and the timeout drops it too.
  // Without a CONFIRM gesture in the keymap nothing ever takes effect.
  // The diver sees the statement, so a signal that breaks a rule is refused
  // alone (a kError event, kRejected) and the statement stays as it was.
  bool read_back = false;
};

class Interpreter {
 public:
  // `keymaps` must hold slot 0.
  explicit Interpreter(KeymapSet keymaps, InterpreterOptions options = {});

  // Feeds the next accepted signal, seen at `t_ms` [ms] (used for the
  // timeout only; pass 0 when time does not matter). A gesture that the
  // keymap set does not know is an error.
  FeedResult feed(const std::string& gesture, std::int64_t t_ms = 0);

  // Time has moved on to `t_ms` without a signal: drops a statement older
  // than the timeout (an kError event), else returns nothing.
  std::vector<Event> tick(std::int64_t t_ms);

  // What the diver has entered so far in the statement in progress.
  const std::vector<Signal>& pending() const { return parser_.signals(); }
  bool in_statement() const { return !parser_.signals().empty(); }
  // Read-back: pending() is a complete statement waiting for CONFIRM.
  bool awaiting_confirmation() const { return held_.has_value(); }
  // Kinds the next signal may be read as (ABORT and UNDO, where the keymap
  // has them, may always come and are not listed).
  const std::set<SymbolKind>& expected() const { return expected_; }
  // The gestures of the active keymap that may come next, sorted; while a
  // statement waits for CONFIRM (read-back), CONFIRM's gesture.
  std::vector<std::string> expected_gestures() const;
  // The slot the next signal will be read in.
  int active_keymap() const { return keymap_; }
  const FunctionTable& functions() const { return functions_; }
  const Variables& variables() const { return variables_; }
  const KeymapSet& keymaps() const { return keymaps_; }
  // The last error, if any statement failed since start.
  const std::optional<Event>& last_error() const { return last_error_; }
  // Whether signals that cannot start a statement are being skipped (after
  // a rejected statement, until one can start).
  bool skipping() const { return recovering_; }

 private:
  ParseContext context();
  FeedResult reject(Event error);
  // Drops the statement in progress and starts a new one in statement_keymap_.
  void drop_statement();
  // Takes what may come next from the parser.
  void update_expected();
  std::vector<Event> complete(Complete done);
  // Read-back: UNDO of the statement's last signal; the statement goes on.
  void reopen();
  // A signal skipped after a rejected statement: reported once.
  FeedResult skip(std::int64_t index, const std::string& gesture);
  // A definition that makes a function that calls it nest deeper than the
  // limit, as an error at `at`; nullopt when it fits.
  std::optional<SignalError> check_redefinition(int slot, std::int64_t old_depth, const Signal& at);

  KeymapSet keymaps_;
  InterpreterOptions options_;
  FunctionTable functions_;
  FunctionFacts facts_;  // about functions_, cleared when it changes
  Variables variables_;
  StatementParser parser_;    // the statement in progress
  std::optional<Complete> held_;  // read-back: parser_'s statement, complete, awaiting CONFIRM
  int statement_keymap_ = 0;  // slot active when the statement began
  int keymap_ = 0;            // slot the next signal is read in
  std::set<SymbolKind> expected_;
  std::optional<Event> last_error_;
  bool recovering_ = false;      // skipping to the next statement start
  bool skip_reported_ = false;   // the kSkip event of this recovery is out
  std::int64_t next_index_ = 0;
  std::int64_t last_signal_ms_ = 0;
};

// Gesture names from a program text: whitespace-separated; `#` or `//`
// starts a comment to the end of the line, so a program can be written as
// the paper's figure writes it (`A 1 D  // DEF 1`).
std::vector<std::string> split_signals(const std::string& text);

// One event as a JSON object on one line, as `afeis dryrun` prints it:
// {"kind":"program","commands":[{"name":"DOWN","args":[1]}]} ...
std::string to_json(const Event& event);
// A number as JSON prints it: shortest form that reads back the same.
std::string json_number(double v);
// A string as a JSON string literal, quotes and escapes included.
std::string json_string(const std::string& s);

}  // namespace afeis::interpreter
