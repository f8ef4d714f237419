// The diver in time: a gesture script (what the diver signs and for how
// long) and its timeline at a frame rate, with the transient hands between
// gestures, body sway and the occasional moment the hand cannot be seen.
//
// Script format (UTF-8 text, one item per line):
//
//   # a comment; '#' also starts a comment after an item
//   hold 0.8          default hold time of the gesture lines below [s]
//   transition 0.3    default time to move to the next gesture [s]
//   A                 gesture A, held for the default hold
//   1 1.5             gesture 1, held 1.5 s
//   D 1.0 0.6         gesture D, held 1.0 s, then 0.6 s to move on
//   - 1.0             no hand: the diver lowers it out of view for 1.0 s
//                     (leaving and coming back included)
//
// Between two gestures the hand moves through blended joint angles for the
// transition time (the paper's transient frames); between two equal ones
// it loosens and re-forms, so that a repeated sign is seen twice.
//
// Gesture names are those of gesture_table() (keymaps/vocabulary.txt),
// case-sensitive. Times: hold in (0, 60], transition in [0, 10].
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "afeis/common/result.hpp"
#include "afeis/synth/scene.hpp"

namespace afeis::synth {

inline constexpr double kDefaultHoldSeconds = 0.8;
inline constexpr double kDefaultTransitionSeconds = 0.3;

// One line of a script.
struct ScriptStep {
  std::string gesture;      // a gesture name, or "-" for no hand
  int gesture_index = -1;   // into gesture_table(); -1 for "-"
  double hold_s = kDefaultHoldSeconds;              // [s]
  double transition_s = kDefaultTransitionSeconds;  // to the next step [s]
  int line = 0;             // in the script file, for messages
};

struct Script {
  std::string name;  // the file it came from (or a name given), for messages
  std::vector<ScriptStep> steps;

  // The gesture names in order, "-" left out: what the interpreter receives.
  std::vector<std::string> signals() const;
  // Sum of holds and transitions (the last transition not counted) [s].
  double duration_s() const;
};

// Parses script text; `name` prefixes messages. Fails on the first problem
// with `name:line: message` (an unknown gesture, a bad or out-of-range
// number, an extra word) or `name: no gestures` for an empty script.
Result<Script> parse_script(std::string_view text, const std::string& name);
// Reads and parses a script file; fails naming the file if it cannot be read.
Result<Script> read_script(const std::string& path);

// How a script is played.
struct ScriptOptions {
  double fps = 30.0;            // frames per second
  std::uint64_t seed = 1;       // the scene, sway, hidden moments and noise
  // Chance that the move between two gestures happens out of sight: the hand
  // leaves the frame, or a bubble curtain passes in front of it.
  double hidden_probability = 0.1;
  Range hidden_s{0.3, 0.7};     // how long such a moment lasts [s]
  // Body sway: slow drift of the hand in position [units of
  // SynthConfig::position: 1 is the room left free by the hand], in-plane
  // rotation [deg] and distance [share of the distance], each a sine with a
  // period drawn from sway_period_s.
  double sway_position = 0.12;
  double sway_rotation_deg = 4.0;
  double sway_distance = 0.05;
  Range sway_period_s{2.5, 6.0};
};

// The ground truth of one frame.
struct FrameTruth {
  enum class Kind { kGesture, kTransition, kHidden };
  Kind kind = Kind::kGesture;
  int step = 0;            // the script step held, or the step being left
  int gesture_index = -1;  // kGesture: the gesture held; else -1
  double t_s = 0.0;        // frame time from the start [s]
  // "A", "thumb_up", ... for kGesture; "transition"; "hidden".
  std::string label() const;
};

// A script laid out in time. Cheap to copy; deterministic from (script,
// options, config); any frame can be asked for in any order.
class ScriptTimeline {
 public:
  ScriptTimeline(Script script, ScriptOptions options, const SynthConfig& config);

  int frame_count() const { return frame_count_; }
  double fps() const { return options_.fps; }
  const Script& script() const { return script_; }
  // Truth of frame i in [0, frame_count()).
  FrameTruth truth(int i) const;
  // Everything the scene needs to render frame i: the scene drawn once for
  // the whole video (from options.seed), the hand where the script has it.
  FrameParams frame(int i) const;

 private:
  struct Segment {
    enum class Kind { kHold, kMove, kReform, kHidden } kind = Kind::kHold;
    double t0 = 0.0, t1 = 0.0;  // [s]
    int from = 0, to = 0;       // steps
    bool curtain = false;       // kHidden: bubble curtain (else out of frame)
  };
  const Segment& segment_at(double t, double* local) const;
  Script script_;
  ScriptOptions options_;
  FrameParams base_;  // the scene of the whole video
  std::vector<Segment> segments_;
  int frame_count_ = 0;
  double sway_phase_[4]{}, sway_period_[4]{};
  double frame_height_ = 480.0;  // [px]
};

}  // namespace afeis::synth
