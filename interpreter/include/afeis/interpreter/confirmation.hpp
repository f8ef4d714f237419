// The confirmation filter: turns per-frame recognitions into accepted input
// signals, so that transient frames between gestures, isolated noise and
// dropouts do not become signals. Two modes, see docs/confirmation.md.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "afeis/common/result.hpp"

namespace afeis::interpreter {

// What the recognizer saw in one frame.
struct Recognition {
  std::int64_t t_ms = 0;               // frame time [ms], non-decreasing
  std::optional<std::string> gesture;  // nullopt: no hand (or unknown)
  double confidence = 0.0;             // [0, 1]
};

// One accepted signal.
struct ConfirmedSignal {
  // When it was confirmed [ms]: the confirming frame's time (edge mode) or
  // the end of the interval it was counted in (window mode).
  std::int64_t t_ms = 0;
  std::string gesture;
  double support = 0.0;   // share of the window that voted for it [0, 1]
};

struct ConfirmationConfig {
  enum class Mode { kWindow, kEdge };
  Mode mode = Mode::kEdge;
  // Frames below this confidence count as "no hand". [0, 1]
  double min_confidence = 0.5;

  // kWindow, the paper's model: time is cut into consecutive intervals of
  // `window_ms`; at the end of each, the gesture whose count exceeds
  // `threshold` × (frames in the interval) is accepted (at most one).
  std::int64_t window_ms = 1000;  // [ms]
  double threshold = 0.5;         // share of the interval's frames, (0, 1)

  // kEdge, ours: a sliding window of the last `edge_window_ms`; a gesture is
  // accepted once when its support reaches `accept_support` over at least
  // `min_frames` frames; it re-arms only when the support of the accepted
  // gesture falls to `release_support` or below (the hand changed or left),
  // so a held gesture is one signal. A dropout (no frames) is no release.
  std::int64_t edge_window_ms = 400;  // [ms]
  double accept_support = 0.7;        // (0, 1]
  double release_support = 0.4;       // [0, accept_support)
  int min_frames = 3;
  bool weight_by_confidence = false;  // votes weighted by confidence
  // The gesture accepted last is accepted again only after a gap of at
  // least this long between two frames that voted for it (the hand left or
  // changed shape that long); 0: a release is enough. Another gesture is
  // not held back. [ms]
  std::int64_t repeat_gap_ms = 0;
};

// "window" / "edge"; nullopt for anything else.
std::optional<ConfirmationConfig::Mode> confirmation_mode_from_string(const std::string& s);

// Checks a configuration; the error names the first bad field and its range.
Status validate(const ConfirmationConfig& config);

class ConfirmationFilter {
 public:
  virtual ~ConfirmationFilter() = default;
  // Feeds one frame; returns the signals it confirms (usually none).
  virtual std::vector<ConfirmedSignal> push(const Recognition& frame) = 0;
  // Time has moved to `now_ms` with no frame (end of stream, or a quiet
  // camera): returns what is confirmed by then (window mode closes the
  // intervals that ended).
  virtual std::vector<ConfirmedSignal> flush(std::int64_t now_ms) = 0;
  // Forgets all frames and arming state.
  virtual void reset() = 0;
};

// A filter for `config`, or the error from validate().
Result<std::unique_ptr<ConfirmationFilter>> make_confirmation_filter(
    const ConfirmationConfig& config);

}  // namespace afeis::interpreter
