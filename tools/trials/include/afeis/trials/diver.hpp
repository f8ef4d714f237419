// The diver who watches the system (docs/field-trials.md, "Feedback"): what
// the interpreter shows, and a diver who decides each next sign from it, a
// reaction time late, instead of signing a script made up front.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "afeis/interpreter/keymap.hpp"
#include "afeis/synth/random.hpp"
#include "afeis/synth/script.hpp"

namespace afeis::trials {

struct DiverModel;
struct Disturbance;
struct Task;

// What the diver sees: the statement in progress as the interpreter service
// publishes it (InterpreterState.pending; with read-back, the statement
// waiting for CONFIRM), and what became of the statements so far.
struct Display {
  std::vector<std::string> pending;
  bool awaiting = false;  // read-back: `pending` is complete and waits for CONFIRM
  int completed = 0;      // statements that took effect
  int dropped = 0;        // statements dropped: ABORT, a broken rule, the timeout
  std::vector<std::string> last_completed;  // the signals of the last one that took effect
  // Every signal the system took, in order, whatever it did with it (added,
  // UNDO, refused, ignored): the display's log of the newest signals, which
  // tells the diver which sign a change came from (TrialSettings::show_signals).
  // Not compared: a diver without the log sees only the rest.
  std::vector<std::string> taken;
  bool operator==(const Display& o) const {
    return pending == o.pending && awaiting == o.awaiting && completed == o.completed && dropped == o.dropped;
  }
  bool operator!=(const Display& o) const { return !(*this == o); }
};

// The gestures of the signals that correct: UNDO, ABORT, CONFIRM ("" unbound).
struct Roles {
  std::string undo, abort, confirm;
};
Roles roles_of(const interpreter::Keymap& keymap);

// The sign that brings `shown` closer to `meant` (one statement): UNDO while
// it holds a signal not meant (or reads back another statement), CONFIRM
// when it reads back `meant`, else the next meant signal; "" when there is
// nothing to sign (all of `meant` is in and nothing waits for CONFIRM).
std::string next_sign(const std::vector<std::string>& meant, const Display& shown, const Roles& roles);

// The gestures `g` may be mistaken for in `keymap`: those with the same kind
// of meaning (a command, a digit, a named value) and no grammar symbol.
std::vector<std::string> slip_candidates(const interpreter::Keymap& keymap, const std::string& g);

// What every diver draws first, from `r` (the interaction's stream), in
// this order, so that the open-loop and the closed-loop diver of one
// interaction share them: the usual hold and move [s], the scene's seed,
// the hidden moves and the sway.
struct DiverStart {
  double hold = 0.0, move = 0.0;
  synth::ScriptOptions options;
};
DiverStart draw_start(synth::Rng& r, const DiverModel& d, std::uint64_t seed, int task, std::uint64_t index);

// The planned slip: at (statement, position) the diver signs `wrong` instead.
struct Slip {
  std::size_t statement = 0, at = 0;
  std::string wrong;
};
// Where a slip falls from the uniform draws `where` and `which`: among the
// signs with a command or value meaning in `keymap`, one mistaken for one of
// its slip_candidates(); nullopt when there is none.
std::optional<Slip> plan_slip(const std::vector<std::vector<std::string>>& statements,
                              const interpreter::Keymap& keymap, double where, double which);

// A script step: gesture `g` ("-" for no hand), held `hold` s, then `move` s to the next.
synth::ScriptStep script_step(const std::string& g, double hold, double move);

// Appends sign `g` to `steps` as the diver makes it, drawing from `r`: when
// `after_sign` (not the first of a statement) a hesitation and a shape passed
// through on the way first; then the sign, its hold the usual `hold` × a
// jitter and its move `move` × a jitter; then an edge drift and an occlusion
// during the hold, added to `disturbances`. Returns the sign's hold [s].
double append_sign(synth::Rng& r, const DiverModel& d, double hold, double move, const std::string& g,
                   bool after_sign, std::vector<synth::ScriptStep>* steps, std::vector<Disturbance>* disturbances);

// One interaction's diver in closed loop: the script grows one decision at a
// time. The caller plays the script to end_s(), then calls act() with the
// display as it was reaction_s() before that moment, and so on until
// finished(). Deterministic from its arguments and the displays it is shown.
class ClosedLoopDiver {
 public:
  // `read_back`: statements wait for CONFIRM (the diver checks and confirms).
  // `reads_log`: the diver reads Display::taken and waits for the sign held
  // to be taken, whatever else changed (a late view of an earlier sign).
  ClosedLoopDiver(const Task& task, const interpreter::KeymapSet& keymaps, const DiverModel& diver,
                  std::uint64_t seed, std::uint64_t index, bool read_back, bool reads_log = false);

  const synth::Script& script() const { return script_; }
  const synth::ScriptOptions& options() const { return options_; }
  const std::vector<Disturbance>& disturbances() const { return disturbances_; }
  // The signs made, as meant (corrections included), in order.
  const std::vector<std::string>& signed_signs() const { return signed_; }
  double end_s() const { return end_s_; }
  bool finished() const { return finished_; }
  // How long before end_s() the display the diver acts on was shown [s].
  double reaction_s() const { return reaction_s_; }
  // How much closer to the camera than at the start the diver is at `t_s`:
  // the hand's share of the frame × this (at most DiverModel::approach_share).
  double closer_at(double t_s) const;
  // Extends the script past end_s(), seeing `shown`.
  void act(const Display& shown);
  bool undo = false, abort = false;  // a slip taken back with UNDO, a statement abandoned with ABORT, planned
  // With `trace` set, each decision of act(): (time [s], "saw ... -> what").
  bool trace = false;
  const std::vector<std::pair<double, std::string>>& decisions() const { return decisions_; }

 private:
  void note(const Display& seen, const std::string& what);
  // Reads the log entries of `shown` not read yet against the signs made and
  // not yet seen taken; whether one was none of them (a signal not made).
  bool read_log(const Display& shown);
  // Whether the sign held now has not been seen taken (reads_log).
  bool held_not_taken() const;
  void sign(const std::string& g);
  void lower(double seconds);
  void finish();

  const DiverModel& d_;
  std::vector<std::vector<std::string>> statements_;
  Roles roles_;
  bool read_back_, reads_log_;
  synth::Rng r_;
  synth::Script script_;
  synth::ScriptOptions options_;
  std::vector<Disturbance> disturbances_;
  std::vector<std::string> signed_;
  std::vector<std::pair<double, double>> closer_{{-1e9, 1.0}};  // from (time [s]), × share
  double hold_ = 0.0, move_ = 0.0, reaction_base_ = 0.0, reaction_s_ = 0.0, patience_s_ = 0.0;
  double end_s_ = 0.0, give_up_s_ = 0.0;
  std::size_t statement_ = 0;
  bool in_statement_ = false;  // the hand is up, signing statement_
  Display before_;             // what was shown when the sign held now was begun
  double waited_s_ = 0.0;      // beyond its hold, waiting to see it
  int seen_completed_ = 0, seen_dropped_ = 0;
  // Corrections in the statement signed now: an UNDO made expecting the
  // display to show `undone_` next; the ones that did not (not taken, taken
  // twice, another signal in meanwhile) counted, up to restart_after.
  bool correcting_ = false;
  std::vector<std::string> undone_;
  int failed_corrections_ = 0;
  // The planned mistakes: a slip at (statement, position) with `slip_sign_`,
  // and ABORT after `abort_cut_` signs of a statement; -1 once made.
  int slip_statement_ = -1, slip_at_ = 0, abort_statement_ = -1, abort_cut_ = 0;
  std::string slip_sign_;
  bool finished_ = false;
  std::vector<std::pair<double, std::string>> decisions_;
  // reads_log: the signs made and not yet seen in the log (index into
  // signed_, gesture), oldest first; the log's entries read so far.
  std::vector<std::pair<std::size_t, std::string>> unseen_;
  std::size_t log_read_ = 0;
};

}  // namespace afeis::trials
