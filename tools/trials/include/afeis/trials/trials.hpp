// The paper's field trials on the synthetic diver (docs/field-trials.md): a
// seeded diver signs a task in front of the camera; every frame goes through
// segmentation, the CNN, the confirmation filter and the interpreter, all in
// this process and in simulated time; the "vehicle" is the list of programs
// the interpreter emits. No DDS.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "afeis/cnn/model_file.hpp"
#include "afeis/common/result.hpp"
#include "afeis/interpreter/confirmation.hpp"
#include "afeis/interpreter/keymap.hpp"
#include "afeis/segment/segmentation.hpp"
#include "afeis/synth/scene.hpp"
#include "afeis/synth/script.hpp"
#include "afeis/trials/outcome.hpp"

namespace afeis::trials {

// One of the paper's tasks, from a golden file tests/interpreter/golden/taskN_*.afeis.
struct Task {
  int number = 0;
  std::string path;
  std::string keymaps;  // the file's `// keymaps:` directory, relative to the source root
  std::vector<std::vector<std::string>> statements;  // one per line of signals
  std::vector<std::string> expected_programs;        // its `// expect:` lines of kind "program"
  // Every gesture of every statement, in order.
  std::vector<std::string> signals() const;
};
// Reads a golden file; fails naming the file (no keymaps line, no signals, no program expected).
Result<Task> read_task(const std::string& path, int number);
// Task N of `dir` is its one file `taskN_*.afeis`; fails naming a missing or doubled one.
Result<Task> find_task(const std::string& dir, int number);

// A uniform range [lo, hi].
struct Between {
  double lo = 0.0, hi = 0.0;
};

// The diver, varied per interaction; every draw is uniform over its range
// (probabilities are per interaction, per gap between two signs or per
// hold, as named). docs/field-trials.md, "The diver".
struct DiverModel {
  Between hold_s{0.7, 1.4};          // this diver's usual hold [s], per interaction
  Between hold_jitter{0.75, 1.35};   // × the usual hold, per sign
  Between transition_s{0.2, 0.45};   // this diver's usual move between signs [s], per interaction
  Between transition_jitter{0.8, 1.25};  // × the usual move, per gap
  double hesitation_probability = 0.1;   // per gap: a pause before the next sign
  Between hesitation_s{0.5, 1.5};        // the pause: the hand lowered out of view, or the sign held on
  double through_probability = 0.08;     // per gap: the hand passes through another shape
  Between through_s{0.1, 0.3};           // how long that shape is held [s]
  Between hidden_probability{0.05, 0.2}; // per interaction: ScriptOptions::hidden_probability
  Between sway{0.5, 2.0};                // × ScriptOptions' sway amplitudes, per interaction
  double edge_probability = 0.05;        // per hold: the hand drifts partly out of the frame
  Between edge_s{0.2, 0.5};              // for this long [s]
  Between edge_x{1.0, 1.35};             // to this position (±; 1: touching the edge, 2: out)
  double occlusion_probability = 0.05;   // per hold: a bubble curtain partly in front of the hand
  Between occlusion_s{0.2, 0.5};
  Between occlusion{0.3, 0.8};           // curtain density
  double undo_probability = 0.15;        // per interaction: a wrong sign, taken back with UNDO
  double abort_probability = 0.1;        // per interaction: a statement dropped with ABORT, signed again
  double second_hand_probability = 0.1;  // per interaction: another diver's glove passes through
  Between second_hand_s{0.6, 1.2};       // crossing the frame in this long [s]
  Between second_hand_share{0.8, 1.2};   // its size × the diver's hand
  double lead_in_s = 0.5;                // no hand before the first sign [s]
  double between_statements_s = 1.0;     // the hand lowered between two statements [s]
  double lead_out_s = 1.0;               // no hand after the last sign [s]
  // The diver who watches the display (TrialSettings::feedback, diver.hpp).
  Between reaction_s{0.4, 0.8};          // from a change on the display to acting on it [s], per interaction
  Between reaction_jitter{0.8, 1.3};     // × that, per look
  double look_away_probability = 0.1;    // per look: not looking, going on as if the sign was taken
  Between patience_s{0.8, 1.6};          // past its hold, waiting for a sign to show before making it again [s]
  double look_every_s = 0.2;             // while waiting, looking again this often [s]
  double retry_lowered_s = 0.5;          // a sign not taken: the hand lowered this long before it again [s]
  double approach = 1.2;                 // and the diver comes this much closer (× the hand's size) ...
  double approach_share = 0.6;           // ... up to the hand filling this share of the frame height
  double give_up_s = 30.0;               // then gives up past 3 × the open-loop length + this [s]
  int restart_after = 0;                 // failed corrections (UNDO) in one statement, then ABORT and
                                         // the statement again from its start; 0: never (the default:
                                         // 2 lost more than it saved, docs/field-trials.md)
};

// Something done to the frames of one stretch of time.
struct Disturbance {
  enum class Kind {
    kEdge,        // the hand drifts to `amount` (±) in x and back
    kOcclusion,   // a bubble curtain of density `amount`
    kSecondHand,  // another glove (`gesture`) crosses from x = `amount` to −`amount`
  };
  Kind kind = Kind::kEdge;
  int step = -1;         // kEdge, kOcclusion: during the hold of this script step
  double t0_s = 0.0;     // from the start of that hold (kSecondHand: of the video) [s]
  double length_s = 0.0;
  double amount = 0.0;
  int gesture = 0;       // kSecondHand: index into gesture_table()
  double share = 1.0;    // kSecondHand: its size × the diver's hand
};

// One interaction, planned: what the diver does and what they mean.
struct Performance {
  synth::Script script;
  synth::ScriptOptions options;
  std::vector<std::string> intended;  // the signals meant, in order (a mistake, UNDO and ABORT included)
  std::vector<Disturbance> disturbances;
  bool undo = false, abort = false;
};
// Plans interaction `index` of `task` from (seed, task, index) alone, so the
// same diver signs the task in every variant and filter mode; only the
// mistaken sign depends on `keymaps` (one with the same kind of meaning as
// the one it replaces, in slot 0).
Performance plan_interaction(const Task& task, const interpreter::KeymapSet& keymaps, const DiverModel& diver,
                             std::uint64_t seed, std::uint64_t index);

// Makes a fresh confirmation filter for each interaction: where a filter
// variant plugs in.
using FilterFactory = std::function<Result<std::unique_ptr<interpreter::ConfirmationFilter>>()>;

// What the diver sees of the system: nothing (the paper's ROV: the diver
// signs the script made up front), the statement in progress on a display,
// or that and a read-back: each statement waits for CONFIRM.
enum class Feedback { kNone, kDisplay, kReadBack };
// "none", "display", "readback"; nullopt for anything else.
std::optional<Feedback> feedback_from_string(const std::string& s);
const char* feedback_name(Feedback f);

struct TrialSettings {
  int width = 320, height = 240;  // rendered frame [px]
  double fps = 15.0;              // camera rate [frames/s]
  bool rejection = true;          // false: the most probable gesture of every hand, never "unknown"
  Feedback feedback = Feedback::kReadBack;
  // With feedback, the display also lists the signals taken (Display::taken),
  // and the diver waits for the sign held to appear in it.
  bool show_signals = true;
  std::int64_t flush_ms = 1000;   // after the last frame, time is moved on this far
  std::uint64_t seed = 1;
  DiverModel diver;
  segment::SegmentConfig segmentation;
  bool trace = false;             // fill InteractionResult::trace (afeis trials --report)
};

struct InteractionResult {
  Outcome outcome = Outcome::kNoProgram;
  SignalErrors errors;
  double duration_s = 0.0;  // simulated
  int frames = 0;
  bool undo = false, abort = false, second_hand = false;
  std::vector<std::string> intended, confirmed, sent;
  // With TrialSettings::trace, in time order: each sign the diver held and
  // what the recognizer read in its frames ("4.20 s sign B 1.10 s: 4x9 Bx3 ?Bx2 -x1"),
  // and each confirmed signal with what the interpreter did and then showed.
  std::vector<std::string> trace;
};

// One cell of the table: a task and a keymap variant of it.
struct Cell {
  const Task* task = nullptr;
  std::string variant;
  const interpreter::KeymapSet* keymaps = nullptr;
};

class TrialRunner {
 public:
  TrialRunner(const cnn::Model& model, TrialSettings settings, FilterFactory filters);
  ~TrialRunner();
  // Runs interactions 0..n-1 of every cell on `threads` threads (each a
  // Recognizer of its own); results[cell][k]. The same seed gives the same
  // results whatever the thread count. `progress(done, total)` is called on
  // the caller's thread.
  Result<std::vector<std::vector<InteractionResult>>> run(
      const std::vector<Cell>& cells, int n, int threads,
      const std::function<void(std::int64_t, std::int64_t)>& progress = {}) const;
  const TrialSettings& settings() const { return settings_; }

 private:
  struct Worker;
  Result<InteractionResult> run_one(const Cell& cell, std::uint64_t index, Worker* worker) const;
  const cnn::Model& model_;
  TrialSettings settings_;
  FilterFactory filters_;
  std::unique_ptr<synth::SceneRenderer> renderer_;
};

}  // namespace afeis::trials
