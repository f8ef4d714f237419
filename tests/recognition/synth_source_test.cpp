// The synthetic camera: opened from a spec like any camera, paced in real
// time or as fast as possible, ending when the script ends.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "afeis/synth/source.hpp"

namespace afeis::synth {
namespace {

using std::chrono::milliseconds;

std::string write_script(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / (name + std::to_string(::getpid()) + ".script");
  std::ofstream(path) << text;
  return path.string();
}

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
  EXPECT_EQ(missing.error().message, "/nonexistent.script: cannot read the script");
  const std::string bad = write_script("afeis_bad", "A\nnot_a_gesture\n");
  auto parsed = open_source("synthetic:" + bad, small(false, 30));
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.error().message, bad + ":2: unknown gesture 'not_a_gesture'");
  std::filesystem::remove(bad);
  auto fps = open_source("synthetic:x", small(false, 0.0));
  ASSERT_FALSE(fps.ok());
  EXPECT_NE(fps.error().message.find("frame rate"), std::string::npos);
}

TEST(SourceTest, AsFastAsPossibleGivesEveryFrameThenEnds) {
  const std::string path = write_script("afeis_fast", "A 0.5 0.2\nB 0.5\n");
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
  std::filesystem::remove(path);
}

TEST(SourceTest, RealTimePacesFramesAndDropsWhatIsNotRead) {
  // 10 fps (100 ms apart) so that a loaded machine descheduling this thread
  // for a few tens of milliseconds does not change what is due.
  const std::string path = write_script("afeis_paced", "A 0.6 0\nB 0.6\n");
  auto source = open_source("synthetic:" + path, small(true, 10));
  ASSERT_TRUE(source.ok()) << source.error().message;
  FrameSource& s = **source;
  cv::Mat3b frame;
  std::int64_t t = -1;
  const auto start = std::chrono::steady_clock::now();
  // Right after a frame the next one is not due yet.
  auto first = s.read(&frame, &t, milliseconds(300));
  ASSERT_TRUE(first.ok());
  ASSERT_EQ(*first, ReadStatus::kFrame);
  auto soon = s.read(&frame, &t);
  ASSERT_TRUE(soon.ok());
  EXPECT_EQ(*soon, ReadStatus::kNotYet);
  // Waiting gets the next frame; its time stamp is the schedule's.
  std::int64_t previous = t;
  auto next = s.read(&frame, &t, milliseconds(300));
  ASSERT_TRUE(next.ok());
  ASSERT_EQ(*next, ReadStatus::kFrame);
  EXPECT_EQ(t - previous, 100);
  // A reader that falls behind gets the latest frame, not a backlog.
  std::this_thread::sleep_for(milliseconds(450));
  previous = t;
  auto late = s.read(&frame, &t, milliseconds(300));
  ASSERT_TRUE(late.ok());
  ASSERT_EQ(*late, ReadStatus::kFrame);
  EXPECT_GE(t - previous, 400);
  int frames = 3;
  for (;;) {
    auto r = s.read(&frame, &t, milliseconds(300));
    ASSERT_TRUE(r.ok());
    if (*r == ReadStatus::kEnd) break;
    frames += *r == ReadStatus::kFrame;
  }
  const auto elapsed = std::chrono::steady_clock::now() - start;
  // 1.2 s of script: the end comes no earlier than its last frame (1.1 s).
  EXPECT_GE(elapsed, milliseconds(1050));
  EXPECT_LT(elapsed, milliseconds(5000));
  EXPECT_LT(frames, 12);  // some were dropped while we slept
  EXPECT_GT(frames, 5);
  std::filesystem::remove(path);
}

TEST(SourceTest, LoopingStartsTheScriptOver) {
  const std::string path = write_script("afeis_loop", "A 0.2\n");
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
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace afeis::synth
