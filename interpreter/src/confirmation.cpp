// The confirmation filter: the paper's fixed-interval vote (kWindow) and our
// sliding-window vote with accept/release hysteresis (kEdge).
#include "afeis/interpreter/confirmation.hpp"

#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <sstream>
#include <utility>

namespace afeis::interpreter {
namespace {

using Mode = ConfirmationConfig::Mode;

// Gesture id for "no hand, or not confident enough to say which".
constexpr int kNone = -1;

// Edge-mode weights are fixed-point (1e-6 units) so that the running sums,
// added to on push and subtracted from on expiry, never drift the way
// doubles would over a long session.
constexpr std::int64_t kWeightScale = 1'000'000;

// `to - from` for from <= to, exact even when the int64 difference would
// overflow (times are the caller's and may be anything).
std::uint64_t elapsed(std::int64_t from, std::int64_t to) {
  return static_cast<std::uint64_t>(to) - static_cast<std::uint64_t>(from);
}

// `t + d` saturated at the largest time, for interval ends.
std::int64_t add_saturated(std::int64_t t, std::int64_t d) {
  return t > std::numeric_limits<std::int64_t>::max() - d
             ? std::numeric_limits<std::int64_t>::max()
             : t + d;
}

std::string format_number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

Error range_error(const std::string& field, const std::string& range, const std::string& got) {
  return Error{"confirmation: " + field + " must be " + range + ", got " + got};
}

// Maps gesture names to small dense ids, so per-frame bookkeeping is an
// index into a vector rather than a map lookup or a string copy. The set of
// gestures a classifier can emit is small (tens), so a linear scan is fine.
class GestureTable {
 public:
  // The id of `name`, adding it on first sight.
  int intern(const std::string& name) {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == name) return static_cast<int>(i);
    }
    names_.push_back(name);
    return static_cast<int>(names_.size() - 1);
  }
  const std::string& name(int id) const { return names_[static_cast<std::size_t>(id)]; }
  std::size_t size() const { return names_.size(); }

 private:
  std::vector<std::string> names_;
};

// The time base shared by both modes. Frames are expected in non-decreasing
// time; one that arrives earlier than the latest time seen (by a frame or a
// flush) is taken as at that time, so a jittery clock can neither reorder
// evidence nor add a frame to an interval that is already closed.
class Clock {
 public:
  std::int64_t observe(std::int64_t t_ms) {
    if (!started_ || t_ms > now_) now_ = t_ms;
    started_ = true;
    return now_;
  }
  void reset() { started_ = false; }

 private:
  bool started_ = false;
  std::int64_t now_ = 0;
};

// The gesture a frame votes for, or kNone. Below-threshold frames are "no
// hand": a guess the classifier itself doubts is not evidence of a gesture.
// NaN confidence fails the comparison and so also counts as none.
int vote_of(const Recognition& frame, double min_confidence, GestureTable& table) {
  if (!frame.gesture || !(frame.confidence >= min_confidence)) return kNone;
  return table.intern(*frame.gesture);
}

// The paper's model: consecutive intervals of window_ms anchored at the first
// frame; at the end of each, the most frequent gesture is accepted if its
// count exceeds threshold × |G|.
class WindowFilter final : public ConfirmationFilter {
 public:
  explicit WindowFilter(const ConfirmationConfig& config) : config_(config) {}

  std::vector<ConfirmedSignal> push(const Recognition& frame) override {
    const std::int64_t t = clock_.observe(frame.t_ms);
    std::vector<ConfirmedSignal> out;
    if (!anchored_) {
      anchored_ = true;
      start_ = t;
    } else {
      close_through(t, out);
    }
    ++frames_;
    const int id = vote_of(frame, config_.min_confidence, gestures_);
    if (id != kNone) {
      if (counts_.size() < gestures_.size()) counts_.resize(gestures_.size(), 0);
      ++counts_[static_cast<std::size_t>(id)];
    }
    return out;
  }

  std::vector<ConfirmedSignal> flush(std::int64_t now_ms) override {
    const std::int64_t now = clock_.observe(now_ms);
    std::vector<ConfirmedSignal> out;
    if (anchored_) close_through(now, out);
    return out;
  }

  void reset() override {
    clock_.reset();
    anchored_ = false;
    start_ = 0;
    clear_interval();
  }

 private:
  // If `t` is at or beyond the open interval's end, evaluates that interval
  // and moves to the interval containing `t`. The intervals in between had
  // no frames (a dropout) and accept nothing, so they are skipped in one
  // step rather than walked.
  void close_through(std::int64_t t, std::vector<ConfirmedSignal>& out) {
    const auto width = static_cast<std::uint64_t>(config_.window_ms);
    const std::uint64_t since_start = elapsed(start_, t);
    if (since_start < width) return;
    evaluate(out);
    clear_interval();
    // Stays on the grid anchored at the first frame; the sum is <= t.
    start_ = static_cast<std::int64_t>(static_cast<std::uint64_t>(start_) +
                                       since_start / width * width);
  }

  void evaluate(std::vector<ConfirmedSignal>& out) const {
    if (frames_ == 0) return;
    int best = kNone;
    std::int64_t best_count = 0;
    bool tied = false;
    for (std::size_t i = 0; i < counts_.size(); ++i) {
      if (counts_[i] > best_count) {
        best = static_cast<int>(i);
        best_count = counts_[i];
        tied = false;
      } else if (counts_[i] == best_count && best_count > 0) {
        tied = true;
      }
    }
    // A tie means the interval did not say which gesture was meant.
    if (best == kNone || tied) return;
    const auto n = static_cast<double>(frames_);
    const auto count = static_cast<double>(best_count);
    if (!(count > config_.threshold * n)) return;
    out.push_back(ConfirmedSignal{add_saturated(start_, config_.window_ms), gestures_.name(best),
                                  count / n});
  }

  // Zeroes the counts but keeps the vector, so no allocation per interval.
  void clear_interval() {
    frames_ = 0;
    for (auto& c : counts_) c = 0;
  }

  ConfirmationConfig config_;
  Clock clock_;
  GestureTable gestures_;
  bool anchored_ = false;
  std::int64_t start_ = 0;            // open interval is [start_, start_ + window_ms) [ms]
  std::int64_t frames_ = 0;           // |G| of the open interval
  std::vector<std::int64_t> counts_;  // per gesture id, confident frames only
};

// Ours: a sliding window of votes with hysteresis. A gesture is accepted when
// its support reaches accept_support, and the filter then stays disarmed
// until the accepted gesture's support falls to release_support, so a held
// gesture is one signal however long it is held.
class EdgeFilter final : public ConfirmationFilter {
 public:
  explicit EdgeFilter(const ConfirmationConfig& config) : config_(config) {}

  std::vector<ConfirmedSignal> push(const Recognition& frame) override {
    const std::int64_t t = clock_.observe(frame.t_ms);
    expire(t);
    add(t, frame);

    std::vector<ConfirmedSignal> out;
    if (votes_.size() < static_cast<std::size_t>(config_.min_frames)) return out;
    // Release before accept: on a direct switch A -> B, the frame that lifts
    // B to accept_support is usually the one that drops A to release_support,
    // and B must be accepted on that frame, not one later.
    if (!armed_ && support(accepted_) <= config_.release_support) armed_ = true;
    if (!armed_) return out;

    int best = kNone;
    std::int64_t best_weight = 0;
    bool tied = false;
    for (std::size_t i = 0; i < weights_.size(); ++i) {
      if (weights_[i] > best_weight) {
        best = static_cast<int>(i);
        best_weight = weights_[i];
        tied = false;
      } else if (weights_[i] == best_weight && best_weight > 0) {
        tied = true;
      }
    }
    // A tie can only reach accept_support when accept_support <= 0.5; then
    // the window did not say which gesture was meant.
    if (best == kNone || tied) return out;
    const double s = support(best);
    if (!(s >= config_.accept_support)) return out;
    // A held gesture that drifted out and back is not a second signal.
    if (best == accepted_ && !repeat_gap_seen_) return out;
    armed_ = false;
    accepted_ = best;
    repeat_gap_seen_ = config_.repeat_gap_ms <= 0;
    last_accepted_vote_ms_ = t;
    out.push_back(ConfirmedSignal{t, gestures_.name(best), s});
    return out;
  }

  // Nothing: with no new frame there is no new evidence, so neither an
  // accept nor a release is decided here, and the next push expires what
  // is old by its own time. Not even the clock moves: `now_ms` is the
  // caller's estimate of the camera's time, ahead of frames still in flight
  // when they are late, and a clock moved past them would take them all as
  // at `now_ms`, piled up (ConfirmationEdgeTest.AFlushAhead...).
  std::vector<ConfirmedSignal> flush(std::int64_t /*now_ms*/) override { return {}; }

  void reset() override {
    clock_.reset();
    votes_.clear();
    for (auto& w : weights_) w = 0;
    total_ = 0;
    armed_ = true;
    accepted_ = kNone;
    repeat_gap_seen_ = true;
    last_accepted_vote_ms_ = 0;
  }

 private:
  struct Vote {
    std::int64_t t_ms;
    int gesture;  // id, or kNone
    std::int64_t weight;
  };

  // Keeps the frames with t > now - edge_window_ms.
  void expire(std::int64_t now) {
    const auto width = static_cast<std::uint64_t>(config_.edge_window_ms);
    while (!votes_.empty() && elapsed(votes_.front().t_ms, now) >= width) {
      const Vote& v = votes_.front();
      if (v.gesture != kNone) weights_[static_cast<std::size_t>(v.gesture)] -= v.weight;
      total_ -= v.weight;
      votes_.pop_front();
    }
  }

  void add(std::int64_t t, const Recognition& frame) {
    const int id = vote_of(frame, config_.min_confidence, gestures_);
    // With weight_by_confidence, a gesture vote weighs its confidence, so a
    // doubtful majority can lose to a confident minority. A none vote always
    // weighs 1: "no hand" frames carry no meaningful confidence of their own,
    // and 1 - confidence would make a 0.49 frame count for less than a
    // 0.5 one. Full-weight none votes only ever make accepting harder,
    // which is the safe side for a vehicle.
    std::int64_t weight = kWeightScale;
    if (id != kNone && config_.weight_by_confidence) {
      const double c = frame.confidence > 1.0 ? 1.0 : frame.confidence;
      weight = static_cast<std::int64_t>(std::llround(c * static_cast<double>(kWeightScale)));
    }
    if (id != kNone) {
      if (weights_.size() < gestures_.size()) weights_.resize(gestures_.size(), 0);
      weights_[static_cast<std::size_t>(id)] += weight;
    }
    if (id != kNone && id == accepted_) {
      if (elapsed(last_accepted_vote_ms_, t) >= static_cast<std::uint64_t>(config_.repeat_gap_ms)) {
        repeat_gap_seen_ = true;
      }
      last_accepted_vote_ms_ = t;
    }
    total_ += weight;
    votes_.push_back(Vote{t, id, weight});
  }

  // Share of the window's weight that voted for `id`; 0 for kNone or an
  // all-zero-weight window (possible only with min_confidence 0).
  double support(int id) const {
    if (id == kNone || total_ <= 0) return 0.0;
    return static_cast<double>(weights_[static_cast<std::size_t>(id)]) /
           static_cast<double>(total_);
  }

  ConfirmationConfig config_;
  Clock clock_;
  GestureTable gestures_;
  std::deque<Vote> votes_;             // the window, oldest first
  std::vector<std::int64_t> weights_;  // per gesture id, sum over votes_
  std::int64_t total_ = 0;             // sum of all weights in votes_, none included
  bool armed_ = true;
  int accepted_ = kNone;  // the gesture accepted last
  // Since accepted_ was accepted: whether two of its votes were
  // repeat_gap_ms apart (or it has none since), and its latest vote [ms].
  bool repeat_gap_seen_ = true;
  std::int64_t last_accepted_vote_ms_ = 0;
};

}  // namespace

std::optional<ConfirmationConfig::Mode> confirmation_mode_from_string(const std::string& s) {
  if (s == "window") return Mode::kWindow;
  if (s == "edge") return Mode::kEdge;
  return std::nullopt;
}

// Written as !(in range) so that NaN is rejected too.
Status validate(const ConfirmationConfig& c) {
  if (c.mode != Mode::kWindow && c.mode != Mode::kEdge) {
    return Error{"confirmation: mode must be window or edge, got " +
                 std::to_string(static_cast<int>(c.mode))};
  }
  if (!(c.min_confidence >= 0.0 && c.min_confidence <= 1.0)) {
    return range_error("min_confidence", "in [0, 1]", format_number(c.min_confidence));
  }
  if (!(c.window_ms > 0)) {
    return range_error("window_ms", "> 0 [ms]", std::to_string(c.window_ms));
  }
  if (!(c.threshold > 0.0 && c.threshold < 1.0)) {
    return range_error("threshold", "in (0, 1)", format_number(c.threshold));
  }
  if (!(c.edge_window_ms > 0)) {
    return range_error("edge_window_ms", "> 0 [ms]", std::to_string(c.edge_window_ms));
  }
  if (!(c.accept_support > 0.0 && c.accept_support <= 1.0)) {
    return range_error("accept_support", "in (0, 1]", format_number(c.accept_support));
  }
  if (!(c.release_support >= 0.0 && c.release_support < c.accept_support)) {
    return range_error("release_support",
                       "in [0, accept_support) = [0, " + format_number(c.accept_support) + ")",
                       format_number(c.release_support));
  }
  if (!(c.min_frames >= 1)) {
    return range_error("min_frames", ">= 1", std::to_string(c.min_frames));
  }
  if (!(c.repeat_gap_ms >= 0)) {
    return range_error("repeat_gap_ms", ">= 0 [ms]", std::to_string(c.repeat_gap_ms));
  }
  return Status::Ok();
}

Result<std::unique_ptr<ConfirmationFilter>> make_confirmation_filter(
    const ConfirmationConfig& config) {
  if (Status s = validate(config); !s.ok()) return Error{s.message()};
  std::unique_ptr<ConfirmationFilter> filter;
  if (config.mode == Mode::kWindow) {
    filter = std::make_unique<WindowFilter>(config);
  } else {
    filter = std::make_unique<EdgeFilter>(config);
  }
  return Result<std::unique_ptr<ConfirmationFilter>>(std::move(filter));
}

}  // namespace afeis::interpreter
