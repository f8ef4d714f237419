// The synthetic camera: opened from a spec like any camera, paced in real
// time or as fast as possible, ending when the script ends. Pacing is
// checked on a clock the test moves, and once on the steady clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "afeis/synth/source.hpp"
#include "temp_dir.hpp"

namespace afeis::synth {
namespace {

using std::chrono::milliseconds;
using afeis::testing::TempDir;

// Time that moves only when the source waits for it or the test steps it.
class ManualClock : public PacingClock {
 public:
  time_point now() const override { return now_; }
  void sleep_until(time_point t) override { now_ = std::max(now_, t); }
  void step(milliseconds d) { now_ += d; }
  // Since the clock was made.
  milliseconds elapsed() const { return std::chrono::duration_cast<milliseconds>(now_ - time_point{}); }

 private:
  time_point now_{};
};

SourceOptions small(bool realtime, double fps) {
  SourceOptions o;
  o.width = 96;
  o.height = 72;
  o.fps = fps;
  o.realtime = realtime;
  return o;
}

TEST(SourceTest, UnknownSpecsAndBadScriptsAreNamed) {
  auto unknown = open_source("v4l3:/dev/video0", small(false, 30));
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().message, "unknown camera source 'v4l3:/dev/video0' (known: synthetic:SCRIPT)");
  auto missing = open_source("synthetic:/nonexistent.script", small(false, 30));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "/nonexistent.script: cannot open: No such file or directory");
  const TempDir dir("synth_source");
  const std::string bad = dir.write("bad.script", "A\nnot_a_gesture\n");
  auto parsed = open_source("synthetic:" + bad, small(false, 30));
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.error().message, bad + ":2: unknown gesture 'not_a_gesture'");
  auto fps = open_source("synthetic:x", small(false, 0.0));
  ASSERT_FALSE(fps.ok());
  EXPECT_NE(fps.error().message.find("frame rate"), std::string::npos);
}

TEST(SourceTest, AsFastAsPossibleGivesEveryFrameThenEnds) {
  const TempDir dir("synth_source");
  const std::string path = dir.write("fast.script", "A 0.5 0.2\nB 0.5\n");
  auto source = open_source("synthetic:" + path, small(false, 20));
  ASSERT_TRUE(source.ok()) << source.error().message;
  FrameSource& s = **source;
  EXPECT_EQ(s.size(), cv::Size(96, 72));
  EXPECT_DOUBLE_EQ(s.fps(), 20.0);
  EXPECT_NE(s.describe().find("as fast as possible"), std::string::npos) << s.describe();
  auto* synthetic = dynamic_cast<SyntheticSource*>(&s);
  ASSERT_NE(synthetic, nullptr);
  cv::Mat3b frame;
  std::int64_t t = -1;
  std::vector<std::int64_t> times;
  std::vector<std::string> labels;
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    auto r = s.read(&frame, &t);
    ASSERT_TRUE(r.ok());
    if (*r == ReadStatus::kEnd) break;
    ASSERT_EQ(*r, ReadStatus::kFrame);  // never "not yet" when not paced
    EXPECT_EQ(frame.size(), cv::Size(96, 72));
    times.push_back(t);
    labels.push_back(synthetic->last_truth().label());
  }
  // 1.2 s at 20 fps: 24 frames, 50 ms apart, far faster than real time.
  ASSERT_EQ(times.size(), 24u);
  for (std::size_t i = 0; i < times.size(); ++i) EXPECT_EQ(times[i], static_cast<std::int64_t>(50 * i));
  EXPECT_LT(std::chrono::steady_clock::now() - start, milliseconds(1000));
  EXPECT_EQ(labels.front(), "A");
  EXPECT_EQ(labels[12], "transition");
  EXPECT_EQ(labels.back(), "B");
  auto after = s.read(&frame, &t);  // the end stays the end
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(*after, ReadStatus::kEnd);
}

TEST(SourceTest, RealTimePacesFramesAndDropsWhatIsNotRead) {
  const TempDir dir("synth_source");
  auto script = read_script(dir.write("paced.script", "A 0.6 0\nB 0.6\n"));  // 12 frames at 10 fps
  ASSERT_TRUE(script.ok()) << script.error().message;
  SynthConfig config;
  config.width = 96;
  config.height = 72;
  auto clock = std::make_shared<ManualClock>();
  SyntheticSource s(std::move(*script), small(true, 10), config, clock);
  EXPECT_NE(s.describe().find("real time"), std::string::npos) << s.describe();
  cv::Mat3b frame;
  std::int64_t t = -1;
  // The first frame is due at once.
  auto first = s.read(&frame, &t, milliseconds(300));
  ASSERT_TRUE(first.ok());
  ASSERT_EQ(*first, ReadStatus::kFrame);
  EXPECT_EQ(t, 0);
  EXPECT_EQ(clock->elapsed(), milliseconds(0));
  // Right after it the next one is not due yet, with no wait or a short one.
  auto soon = s.read(&frame, &t);
  ASSERT_TRUE(soon.ok());
  EXPECT_EQ(*soon, ReadStatus::kNotYet);
  auto short_wait = s.read(&frame, &t, milliseconds(30));
  ASSERT_TRUE(short_wait.ok());
  EXPECT_EQ(*short_wait, ReadStatus::kNotYet);
  EXPECT_EQ(clock->elapsed(), milliseconds(30));
  // Waiting long enough gets it when it is due; its time stamp is the schedule's.
  auto next = s.read(&frame, &t, milliseconds(300));
  ASSERT_TRUE(next.ok());
  ASSERT_EQ(*next, ReadStatus::kFrame);
  EXPECT_EQ(t, 100);
  EXPECT_EQ(clock->elapsed(), milliseconds(100));
  // A reader that falls behind (450 ms: to 550 ms, past frames 2 to 5) gets
  // the latest frame, not a backlog, without waiting.
  clock->step(milliseconds(450));
  auto late = s.read(&frame, &t, milliseconds(300));
  ASSERT_TRUE(late.ok());
  ASSERT_EQ(*late, ReadStatus::kFrame);
  EXPECT_EQ(t, 500);
  EXPECT_EQ(clock->elapsed(), milliseconds(550));
  // Then every frame in its turn, and the end right after the last (1.1 s).
  std::vector<std::int64_t> rest;
  for (;;) {
    auto r = s.read(&frame, &t, milliseconds(300));
    ASSERT_TRUE(r.ok());
    if (*r == ReadStatus::kEnd) break;
    ASSERT_EQ(*r, ReadStatus::kFrame);
    rest.push_back(t);
  }
  EXPECT_EQ(rest, (std::vector<std::int64_t>{600, 700, 800, 900, 1000, 1100}));
  EXPECT_EQ(clock->elapsed(), milliseconds(1100));
}

TEST(SourceTest, TheSteadyClockPacesInWallTime) {
  const TempDir dir("synth_source");
  const std::string path = dir.write("steady.script", "A 1\n");  // 20 frames at 20 fps, 50 ms apart
  const auto start = std::chrono::steady_clock::now();          // before the source's own start
  auto source = open_source("synthetic:" + path, small(true, 20));
  ASSERT_TRUE(source.ok()) << source.error().message;
  cv::Mat3b frame;
  std::vector<std::int64_t> times;
  for (int i = 0; i < 2; ++i) {
    std::int64_t t = -1;
    auto r = (*source)->read(&frame, &t, milliseconds(1000));
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(*r, ReadStatus::kFrame);
    times.push_back(t);
  }
  // No frame comes before its time (which frames, a descheduled test
  // thread decides: one that ran late skips to the latest).
  EXPECT_GT(times[1], times[0]);
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(times[1]));
}

TEST(SourceTest, LoopingStartsTheScriptOver) {
  const TempDir dir("synth_source");
  const std::string path = dir.write("loop.script", "A 0.2\n");
  SourceOptions o = small(false, 10);
  o.loop = true;
  auto source = open_source("synthetic:" + path, o);
  ASSERT_TRUE(source.ok());
  cv::Mat3b frame;
  std::int64_t t = 0;
  for (int i = 0; i < 7; ++i) {  // the script is 2 frames long
    auto r = (*source)->read(&frame, &t);
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(*r, ReadStatus::kFrame);
    EXPECT_EQ(t, 100 * i);  // time goes on across loops
  }
}

}  // namespace
}  // namespace afeis::synth
