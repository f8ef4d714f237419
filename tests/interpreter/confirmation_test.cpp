// Unit tests for the confirmation filter, on synthetic frame streams.
#include "afeis/interpreter/confirmation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace afeis::interpreter {
namespace {

using Mode = ConfirmationConfig::Mode;

// One run of a stream: `frames` frames of `gesture` (nullopt: no hand) at
// `confidence`, or, for a gap, `frames` frame periods with no frame at all.
struct Segment {
  std::optional<std::string> gesture;
  int frames = 0;
  double confidence = 0.9;
  bool gap = false;
};

Segment hold(const std::string& gesture, int frames, double confidence = 0.9) {
  return Segment{gesture, frames, confidence, false};
}
Segment no_hand(int frames) { return Segment{std::nullopt, frames, 0.0, false}; }
Segment gap(int frame_periods) { return Segment{std::nullopt, frame_periods, 0.0, true}; }

// Frames at t = t0 + i * 1000 / fps [ms], i counting gap periods too.
std::vector<Recognition> make_stream(const std::vector<Segment>& segments, int fps = 30,
                                     std::int64_t t0 = 0) {
  std::vector<Recognition> out;
  std::int64_t i = 0;
  for (const Segment& s : segments) {
    for (int k = 0; k < s.frames; ++k, ++i) {
      if (s.gap) continue;
      out.push_back(Recognition{t0 + i * 1000 / fps, s.gesture, s.confidence});
    }
  }
  return out;
}

std::unique_ptr<ConfirmationFilter> make_filter(const ConfirmationConfig& config) {
  auto f = make_confirmation_filter(config);
  EXPECT_TRUE(f.ok()) << f.error().message;
  return std::move(f).value();
}

// Pushes every frame, then flushes at `flush_at` if given; all signals.
std::vector<ConfirmedSignal> run(ConfirmationFilter& filter,
                                 const std::vector<Recognition>& stream,
                                 std::optional<std::int64_t> flush_at = std::nullopt) {
  std::vector<ConfirmedSignal> out;
  for (const Recognition& r : stream) {
    for (auto& s : filter.push(r)) out.push_back(s);
  }
  if (flush_at) {
    for (auto& s : filter.flush(*flush_at)) out.push_back(s);
  }
  return out;
}

std::vector<std::string> names(const std::vector<ConfirmedSignal>& signals) {
  std::vector<std::string> out;
  for (const auto& s : signals) out.push_back(s.gesture);
  return out;
}

ConfirmationConfig edge_config() {
  ConfirmationConfig c;
  c.mode = Mode::kEdge;
  return c;
}

ConfirmationConfig window_config() {
  ConfirmationConfig c;
  c.mode = Mode::kWindow;
  return c;
}

using Names = std::vector<std::string>;

// ---- edge mode ----

TEST(ConfirmationEdgeTest, HeldGestureIsOneSignal) {
  auto f = make_filter(edge_config());
  const auto signals = run(*f, make_stream({hold("A", 90)}), 5000);
  ASSERT_EQ(signals.size(), 1u);
  EXPECT_EQ(signals[0].gesture, "A");
  // Accepted on the min_frames-th (3rd) frame, at its time.
  EXPECT_EQ(signals[0].t_ms, 66);
  EXPECT_DOUBLE_EQ(signals[0].support, 1.0);
}

TEST(ConfirmationEdgeTest, PalmFistTransientGivesPalmThenFistOnly) {
  auto f = make_filter(edge_config());
  const auto stream = make_stream({hold("palm", 30), hold("three", 1), hold("claw", 2),
                                   hold("two", 1), hold("fist", 30)});
  EXPECT_EQ(names(run(*f, stream)), (Names{"palm", "fist"}));
}

TEST(ConfirmationEdgeTest, IsolatedNoiseInsideHoldIsNoExtraSignal) {
  auto f = make_filter(edge_config());
  const auto stream = make_stream({hold("A", 30), hold("B", 1), hold("A", 20), hold("C", 1),
                                   no_hand(1), hold("A", 10), hold("B", 2), hold("A", 30)});
  EXPECT_EQ(names(run(*f, stream)), (Names{"A"}));
}

TEST(ConfirmationEdgeTest, DropoutDuringHoldIsNoRelease) {
  auto f = make_filter(edge_config());
  // 2 s with no frames, far longer than the 400 ms window.
  const auto stream = make_stream({hold("A", 30), gap(60), hold("A", 30)});
  EXPECT_EQ(names(run(*f, stream)), (Names{"A"}));
}

TEST(ConfirmationEdgeTest, FlushDuringDropoutIsNoRelease) {
  auto f = make_filter(edge_config());
  std::vector<ConfirmedSignal> signals = run(*f, make_stream({hold("A", 30)}));
  for (std::int64_t now = 1000; now <= 3000; now += 100) {
    EXPECT_TRUE(f->flush(now).empty());
  }
  for (auto& s : run(*f, make_stream({hold("A", 30)}, 30, 3000))) signals.push_back(s);
  EXPECT_EQ(names(signals), (Names{"A"}));
}

TEST(ConfirmationEdgeTest, NewGestureAfterDropoutIsAccepted) {
  auto f = make_filter(edge_config());
  const auto stream = make_stream({hold("A", 30), gap(60), hold("B", 30)});
  EXPECT_EQ(names(run(*f, stream)), (Names{"A", "B"}));
}

TEST(ConfirmationEdgeTest, ReleaseBetweenHoldsGivesTwoSignals) {
  auto f = make_filter(edge_config());
  const auto stream = make_stream({hold("A", 30), no_hand(30), hold("A", 30)});
  EXPECT_EQ(names(run(*f, stream)), (Names{"A", "A"}));
}

TEST(ConfirmationEdgeTest, ShortReleaseIsNotEnough) {
  auto f = make_filter(edge_config());
  // 3 no-hand frames leave A at 9/12 of the window, above release_support.
  const auto stream = make_stream({hold("A", 30), no_hand(3), hold("A", 30)});
  EXPECT_EQ(names(run(*f, stream)), (Names{"A"}));
}

TEST(ConfirmationEdgeTest, RepeatGapKeepsAHeldSignThatDriftsOutAndBackOneSignal) {
  ConfirmationConfig c = edge_config();
  c.repeat_gap_ms = 400;
  // A drift to the edge: A, then other shapes and A mixed for 300 ms (A's
  // support falls below release, but no 400 ms without an A vote), then A.
  std::vector<Segment> drift = {hold("A", 30)};
  for (int k = 0; k < 3; ++k) {
    drift.push_back(hold("fist", 2));
    drift.push_back(no_hand(1));
    drift.push_back(hold("A", 1));
  }
  drift.push_back(hold("A", 30));
  auto f = make_filter(c);
  EXPECT_EQ(names(run(*f, make_stream(drift))), (Names{"A"}));
  // Without the gap the same frames give A twice.
  auto plain = make_filter(edge_config());
  EXPECT_EQ(names(run(*plain, make_stream(drift))), (Names{"A", "A"}));
}

TEST(ConfirmationEdgeTest, RepeatGapLetsARealRepeatAndAnotherGestureThrough) {
  ConfirmationConfig c = edge_config();
  c.repeat_gap_ms = 400;
  auto f = make_filter(c);
  // The hand lowered 500 ms between two As; B straight after, no gap needed.
  const auto stream = make_stream({hold("A", 30), no_hand(15), hold("A", 30), hold("B", 30)});
  EXPECT_EQ(names(run(*f, stream)), (Names{"A", "A", "B"}));
  // 300 ms lowered is not enough for the same gesture.
  auto g = make_filter(c);
  EXPECT_EQ(names(run(*g, make_stream({hold("A", 30), no_hand(9), hold("A", 30)}))), (Names{"A"}));
}

TEST(ConfirmationEdgeTest, DirectSwitchReleasesAndAcceptsInOnePush) {
  ConfirmationConfig c = edge_config();
  c.edge_window_ms = 100;  // at 100 fps: exactly the last 10 frames
  auto f = make_filter(c);
  const auto signals = run(*f, make_stream({hold("A", 20), hold("B", 20)}, 100));
  ASSERT_EQ(names(signals), (Names{"A", "B"}));
  // B's 7th frame (t = 260) brings B to 7/10 = accept_support and A to
  // 3/10 = release_support at once; B must be accepted on that frame.
  EXPECT_EQ(signals[1].t_ms, 260);
  EXPECT_DOUBLE_EQ(signals[1].support, 0.7);
}

TEST(ConfirmationEdgeTest, LowConfidenceHoldCountsAsNoHand) {
  ConfirmationConfig c = edge_config();
  c.min_confidence = 0.5;
  auto f = make_filter(c);
  EXPECT_TRUE(run(*f, make_stream({hold("A", 60, 0.3)}), 5000).empty());
  // The same hold, confident, is accepted: the confidence made the difference.
  f->reset();
  EXPECT_EQ(names(run(*f, make_stream({hold("A", 60, 0.6)}))), (Names{"A"}));
}

// A repeating 7 A : 3 B pattern, so every full 10-frame window holds
// exactly 7 A (at `a_confidence`) and 3 B (at 1.0).
std::vector<Recognition> seven_three_pattern(double a_confidence) {
  std::vector<Segment> segments;
  for (int k = 0; k < 5; ++k) {
    segments.push_back(hold("A", 7, a_confidence));
    segments.push_back(hold("B", 3, 1.0));
  }
  return make_stream(segments, 100);
}

TEST(ConfirmationEdgeTest, WeightByConfidenceRejectsDoubtfulMajority) {
  ConfirmationConfig c = edge_config();
  c.edge_window_ms = 100;  // the last 10 frames at 100 fps
  c.min_frames = 10;
  // By count, A has 7/10 = accept_support.
  auto counted = make_filter(c);
  EXPECT_EQ(names(run(*counted, seven_three_pattern(0.55))), (Names{"A"}));
  // By weight, A has 3.85 / 6.85 = 0.56 and B 3 / 6.85 = 0.44: nothing.
  c.weight_by_confidence = true;
  auto weighted = make_filter(c);
  EXPECT_TRUE(run(*weighted, seven_three_pattern(0.55)).empty());
}

TEST(ConfirmationEdgeTest, WeightByConfidenceKeepsUniformHold) {
  ConfirmationConfig c = edge_config();
  c.weight_by_confidence = true;
  auto f = make_filter(c);
  const auto signals = run(*f, make_stream({hold("A", 30, 0.6)}));
  ASSERT_EQ(names(signals), (Names{"A"}));
  EXPECT_DOUBLE_EQ(signals[0].support, 1.0);
}

TEST(ConfirmationEdgeTest, NeedsMinFrames) {
  auto f = make_filter(edge_config());
  // Two frames, then silence: support 1.0 but below min_frames = 3.
  EXPECT_TRUE(run(*f, make_stream({hold("A", 2), gap(30), hold("A", 2)}), 5000).empty());
}

TEST(ConfirmationEdgeTest, FlushExpiresButAcceptsNothing) {
  ConfirmationConfig c = edge_config();
  c.edge_window_ms = 100;
  auto f = make_filter(c);
  // 4 no-hand then 6 A frames: A peaks at 6/10 < accept_support.
  EXPECT_TRUE(run(*f, make_stream({no_hand(4), hold("A", 6)}, 100)).empty());
  // Expiring the no-hand frames would lift A to 1.0, but a flush is no
  // evidence, so nothing is accepted by it...
  EXPECT_TRUE(f->flush(135).empty());
  // ...and the next A frame is.
  const auto signals = f->push(Recognition{140, "A", 0.9});
  ASSERT_EQ(names(signals), (Names{"A"}));
  EXPECT_EQ(signals[0].t_ms, 140);
}

// The interpreter flushes on its own clock's estimate of the camera's
// (docs/confirmation.md): when frames are late (a loaded computer, a slow
// link), that estimate runs ahead of frames still in flight. A flush must
// not move the filter's time past them, or they are all taken as at the
// flush's time: here 10 frames of no hand and the first 7 of the D would
// pile up at 400 ms and hold D under accept_support to its end.
TEST(ConfirmationEdgeTest, AFlushAheadOfFramesStillInFlightChangesNothing) {
  const auto stream = make_stream({no_hand(20), hold("D", 22), no_hand(20)}, 66);  // a frame every 15 ms
  auto plain = make_filter(edge_config());
  const Names expected = names(run(*plain, stream));
  ASSERT_EQ(expected, (Names{"D"}));
  auto f = make_filter(edge_config());
  std::vector<ConfirmedSignal> signals;
  for (std::size_t i = 0; i < stream.size(); ++i) {
    for (auto& s : f->push(stream[i])) signals.push_back(s);
    if (i == 9) {
      EXPECT_TRUE(f->flush(400).empty());  // the 10th frame is at 136 ms
    }
  }
  EXPECT_EQ(names(signals), expected);
}

TEST(ConfirmationEdgeTest, EarlierFrameIsClampedToPreviousTime) {
  auto f = make_filter(edge_config());
  EXPECT_TRUE(f->push(Recognition{1000, "A", 0.9}).empty());
  EXPECT_TRUE(f->push(Recognition{0, "A", 0.9}).empty());
  // Taken as at 1000, not expired as 1000 ms old.
  const auto signals = f->push(Recognition{5, "A", 0.9});
  ASSERT_EQ(names(signals), (Names{"A"}));
  EXPECT_EQ(signals[0].t_ms, 1000);
}

TEST(ConfirmationEdgeTest, ResetForgetsArming) {
  auto f = make_filter(edge_config());
  EXPECT_EQ(names(run(*f, make_stream({hold("A", 30)}))), (Names{"A"}));
  f->reset();
  // Without reset this continuation of the hold would be no signal.
  EXPECT_EQ(names(run(*f, make_stream({hold("A", 30)}, 30, 1000))), (Names{"A"}));
}

TEST(ConfirmationEdgeTest, ExtremeTimesDoNotOverflow) {
  auto f = make_filter(edge_config());
  constexpr auto kMin = std::numeric_limits<std::int64_t>::min();
  constexpr auto kMax = std::numeric_limits<std::int64_t>::max();
  EXPECT_TRUE(f->push(Recognition{kMin, "A", 0.9}).empty());
  EXPECT_TRUE(f->push(Recognition{kMax, "A", 0.9}).empty());  // expires the first
  EXPECT_TRUE(f->push(Recognition{kMax, "A", 0.9}).empty());
  EXPECT_EQ(names(f->push(Recognition{kMax, "A", 0.9})), (Names{"A"}));
}

// ---- window mode (the paper's model) ----

TEST(ConfirmationWindowTest, HeldGestureIsOneSignalPerInterval) {
  auto f = make_filter(window_config());
  // 3 s at 30 fps; intervals [0, 1000), [1000, 2000), [2000, 3000).
  const auto signals = run(*f, make_stream({hold("A", 90)}), 3000);
  ASSERT_EQ(names(signals), (Names{"A", "A", "A"}));
  EXPECT_EQ(signals[0].t_ms, 1000);
  EXPECT_EQ(signals[1].t_ms, 2000);
  EXPECT_EQ(signals[2].t_ms, 3000);
  EXPECT_DOUBLE_EQ(signals[2].support, 1.0);
}

TEST(ConfirmationWindowTest, CountEqualToThresholdIsNotAccepted) {
  auto f = make_filter(window_config());  // threshold 0.5
  // 10 fps: 10 frames per interval. 5/10 is not > 0.5; 6/10 is.
  const auto stream = make_stream({hold("A", 5), no_hand(5), hold("A", 6), no_hand(4)}, 10);
  const auto signals = run(*f, stream, 2000);
  ASSERT_EQ(names(signals), (Names{"A"}));
  EXPECT_EQ(signals[0].t_ms, 2000);
  EXPECT_DOUBLE_EQ(signals[0].support, 0.6);
}

TEST(ConfirmationWindowTest, FlushClosesLastInterval) {
  auto f = make_filter(window_config());
  EXPECT_TRUE(run(*f, make_stream({hold("A", 10)}, 10)).empty());
  EXPECT_TRUE(f->flush(999).empty());  // the interval [0, 1000) is still open
  const auto signals = f->flush(1000);
  ASSERT_EQ(names(signals), (Names{"A"}));
  EXPECT_EQ(signals[0].t_ms, 1000);
  EXPECT_TRUE(f->flush(5000).empty());  // closed once only
}

TEST(ConfirmationWindowTest, FrameAtIntervalEndClosesItAndStartsTheNext) {
  auto f = make_filter(window_config());
  EXPECT_TRUE(f->push(Recognition{0, "A", 0.9}).empty());
  EXPECT_TRUE(f->push(Recognition{500, "A", 0.9}).empty());
  const auto signals = f->push(Recognition{1000, "B", 0.9});
  ASSERT_EQ(names(signals), (Names{"A"}));
  EXPECT_EQ(names(f->flush(2000)), (Names{"B"}));
}

TEST(ConfirmationWindowTest, DropoutIntervalsAcceptNothingAndGridStays) {
  auto f = make_filter(window_config());
  // Frames in [0, 1000), none in [1000, 3000), frames from 3100 on.
  const auto stream = make_stream({hold("A", 10), gap(21), hold("A", 9)}, 10);
  const auto signals = run(*f, stream, 4000);
  ASSERT_EQ(names(signals), (Names{"A", "A"}));
  EXPECT_EQ(signals[0].t_ms, 1000);
  EXPECT_EQ(signals[1].t_ms, 4000);  // the grid is still anchored at 0
  EXPECT_DOUBLE_EQ(signals[1].support, 1.0);
}

TEST(ConfirmationWindowTest, TieAcceptsNothing) {
  ConfirmationConfig c = window_config();
  c.threshold = 0.3;
  auto f = make_filter(c);
  // 4 A, 4 B, 2 none: both exceed 0.3 × 10, neither wins.
  EXPECT_TRUE(run(*f, make_stream({hold("A", 4), hold("B", 4), no_hand(2)}, 10), 1000).empty());
}

TEST(ConfirmationWindowTest, LowConfidenceFramesCountInIntervalSize) {
  ConfirmationConfig c = window_config();
  c.threshold = 0.7;
  auto f = make_filter(c);
  // 8 confident of 10 is > 0.7; with 2 of those doubtful, 6 of 10 is not.
  EXPECT_EQ(names(run(*f, make_stream({hold("A", 8), no_hand(2)}, 10), 1000)), (Names{"A"}));
  f->reset();
  EXPECT_TRUE(
      run(*f, make_stream({hold("A", 6), hold("A", 2, 0.3), no_hand(2)}, 10), 1000).empty());
}

TEST(ConfirmationWindowTest, TransientSplitsIntoIntervals) {
  auto f = make_filter(window_config());
  // The paper's model: one signal per interval of the hold, none for the
  // transient frames.
  const auto stream = make_stream({hold("palm", 30), hold("claw", 3), hold("fist", 27)});
  EXPECT_EQ(names(run(*f, stream, 2000)), (Names{"palm", "fist"}));
}

TEST(ConfirmationWindowTest, EarlierFrameIsClampedIntoOpenInterval) {
  auto f = make_filter(window_config());
  EXPECT_TRUE(f->push(Recognition{1000, "A", 0.9}).empty());
  EXPECT_TRUE(f->push(Recognition{500, "A", 0.9}).empty());  // taken as at 1000
  EXPECT_TRUE(f->push(Recognition{1500, std::nullopt, 0.0}).empty());
  const auto signals = f->flush(2000);
  ASSERT_EQ(names(signals), (Names{"A"}));
  EXPECT_NEAR(signals[0].support, 2.0 / 3.0, 1e-12);
}

// ---- configuration ----

TEST(ConfirmationConfigTest, DefaultsAreValid) {
  EXPECT_TRUE(validate(ConfirmationConfig{}).ok());
  EXPECT_EQ(ConfirmationConfig{}.mode, Mode::kEdge);
}

struct BadField {
  std::string field;
  std::function<void(ConfirmationConfig&)> spoil;
  std::string message;
};

TEST(ConfirmationConfigTest, ValidateNamesEachBadField) {
  const double nan = std::nan("");
  const std::vector<BadField> cases = {
      {"window_ms", [](auto& c) { c.window_ms = 0; },
       "confirmation: window_ms must be > 0 [ms], got 0"},
      {"threshold", [](auto& c) { c.threshold = 1.5; },
       "confirmation: threshold must be in (0, 1), got 1.5"},
      {"threshold", [](auto& c) { c.threshold = 0.0; }, ""},
      {"threshold", [](auto& c) { c.threshold = 1.0; }, ""},
      {"threshold", [nan](auto& c) { c.threshold = nan; }, ""},
      {"min_confidence", [](auto& c) { c.min_confidence = -0.1; },
       "confirmation: min_confidence must be in [0, 1], got -0.1"},
      {"min_confidence", [](auto& c) { c.min_confidence = 1.01; }, ""},
      {"edge_window_ms", [](auto& c) { c.edge_window_ms = -5; },
       "confirmation: edge_window_ms must be > 0 [ms], got -5"},
      {"accept_support", [](auto& c) { c.accept_support = 0.0; },
       "confirmation: accept_support must be in (0, 1], got 0"},
      {"accept_support", [](auto& c) { c.accept_support = 1.2; }, ""},
      {"release_support", [](auto& c) { c.release_support = 0.7; },
       "confirmation: release_support must be in [0, accept_support) = [0, 0.7), got 0.7"},
      {"release_support", [](auto& c) { c.release_support = -0.1; }, ""},
      {"min_frames", [](auto& c) { c.min_frames = 0; },
       "confirmation: min_frames must be >= 1, got 0"},
      {"repeat_gap_ms", [](auto& c) { c.repeat_gap_ms = -1; },
       "confirmation: repeat_gap_ms must be >= 0 [ms], got -1"},
  };
  for (const BadField& bad : cases) {
    ConfirmationConfig c;
    bad.spoil(c);
    const Status s = validate(c);
    ASSERT_FALSE(s.ok()) << bad.field;
    EXPECT_NE(s.message().find(bad.field), std::string::npos) << s.message();
    if (!bad.message.empty()) {
      EXPECT_EQ(s.message(), bad.message);
    }
  }
}

TEST(ConfirmationConfigTest, BoundaryValuesAreValid) {
  ConfirmationConfig c;
  c.min_confidence = 0.0;
  c.accept_support = 1.0;
  c.release_support = 0.0;
  c.min_frames = 1;
  c.window_ms = 1;
  c.edge_window_ms = 1;
  EXPECT_TRUE(validate(c).ok()) << validate(c).message();
}

TEST(ConfirmationConfigTest, FactoryReturnsValidationError) {
  ConfirmationConfig c;
  c.mode = Mode::kWindow;
  c.threshold = 2.0;
  const auto f = make_confirmation_filter(c);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().message, "confirmation: threshold must be in (0, 1), got 2");
}

TEST(ConfirmationConfigTest, ModeFromString) {
  EXPECT_EQ(confirmation_mode_from_string("window"), Mode::kWindow);
  EXPECT_EQ(confirmation_mode_from_string("edge"), Mode::kEdge);
  EXPECT_EQ(confirmation_mode_from_string("Edge"), std::nullopt);
  EXPECT_EQ(confirmation_mode_from_string(""), std::nullopt);
  EXPECT_EQ(confirmation_mode_from_string("windows"), std::nullopt);
}

}  // namespace
}  // namespace afeis::interpreter
