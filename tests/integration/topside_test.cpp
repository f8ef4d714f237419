// What the topside is shown, end to end: the real `afeis recognizer` (a
// synthetic camera) writing camera/preview beside gesture/frames, and the
// real `afeis interpreter` writing its keymap set on afeis/keymaps, read by
// this test's own participant on a private DDS domain. Every wait is bounded.
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "eventually.hpp"
#include "captured_launch.hpp"
#include "node.hpp"
#include "temp_dir.hpp"
#include "topics.hpp"

namespace afeis::services {
namespace {

using namespace std::chrono_literals;
using afeis::testing::TempDir;

// Below the other integration tests' domains (snapshot 91; system, console and
// recognizer stop 200-232; the Cyclone peers 100-199).
constexpr int kDomain = 94;  // 91 snapshot_test, 92-93 the browser test
const std::string kRoot = AFEIS_SOURCE_DIR;

struct Received {
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  int width = 0, height = 0, frame_width = 0, frame_height = 0;
  std::vector<std::uint8_t> jpeg;
  std::chrono::steady_clock::time_point at;
};

TEST(TopsideTest, TheRecognizersPreviewsAndTheInterpretersKeymapsReachALateReader) {
  const TempDir dir("topside_it");
  const std::string script = dir.write("a.script", "A 2.0\n- 1.0\n");
  const std::string config =
      dir.write("recognizer.yaml", "fps: 30\nloop: true\nwait_for_readers: 1\npreview_fps: 4\n");
  CommonOptions common;
  common.domain = kDomain;
  common.profiles = kRoot + "/deploy/afeis-profiles.xml";
  auto node = Node::create(common, "topside test");
  ASSERT_TRUE(node.ok()) << node.error().message;
  auto frames = (*node)->open_reader(topic::kFrames);
  auto previews = (*node)->open_reader(topic::kPreview);
  ASSERT_TRUE(frames.ok() && previews.ok());

  afeis::testing::CapturedLaunch launch(AFEIS_BINARY, kDomain);
  launch.add("interpreter", {"interpreter", "--keymaps", "keymaps/paper", "--state-dir", dir.path()});
  launch.add("recognizer", {"recognizer", "--config", config, "--camera", "synthetic:" + script});
  ASSERT_TRUE(launch.start().ok());

  // Three seconds of previews after the first, and every frame's stamp.
  std::map<std::uint64_t, std::int64_t> frame_stamps;
  std::vector<Received> got;
  auto take = [&] {
    (*node)->wait(50ms);
    EXPECT_TRUE((*frames)->take([&](const msg::GestureFrame& s, const auto&) {
      frame_stamps[s.seq()] = s.stamp_ns();
    }).ok());
    EXPECT_TRUE((*previews)->take([&](const msg::CameraPreview& s, const auto&) {
      EXPECT_EQ(s.source_id().to_string(), "camera");
      got.push_back({s.seq(), s.stamp_ns(), s.width(), s.height(), s.frame_width(), s.frame_height(), s.jpeg(),
                     std::chrono::steady_clock::now()});
    }).ok());
  };
  const bool first = afeis::testing::eventually([&] { take(); return !got.empty(); }, 30s, 1ms);
  ASSERT_TRUE(first) << launch.log();
  const auto start = got.front().at;
  while (std::chrono::steady_clock::now() - start < 3s) take();

  // A reader that comes after the sample was written still gets it.
  auto keymaps = (*node)->open_reader(topic::kKeymaps);
  ASSERT_TRUE(keymaps.ok());
  std::vector<msg::KeymapSet> sets;
  const bool keymaps_came = afeis::testing::eventually([&] {
    (*node)->wait(50ms);
    EXPECT_TRUE((*keymaps)->take([&](const msg::KeymapSet& s, const auto&) { sets.push_back(s); }).ok());
    return !sets.empty();
  }, 10s, 1ms);
  launch.stop();
  const std::string out = launch.log();

  // At most 4 a second (3 s after the first: 12 more), and not far fewer.
  EXPECT_LE(got.size(), 14u) << out;
  EXPECT_GE(got.size(), 8u) << out;
  int matched = 0;
  for (const Received& r : got) {
    EXPECT_EQ(r.width, 320);
    EXPECT_EQ(r.height, 240);
    EXPECT_EQ(r.frame_width, 640);
    EXPECT_EQ(r.frame_height, 480);
    EXPECT_LE(r.jpeg.size(), 24000u);
    const cv::Mat picture = cv::imdecode(r.jpeg, cv::IMREAD_COLOR);
    ASSERT_FALSE(picture.empty()) << "preview of frame " << r.seq << " does not decode";
    EXPECT_EQ(picture.cols, 320);
    EXPECT_EQ(picture.rows, 240);
    const auto it = frame_stamps.find(r.seq);
    if (it == frame_stamps.end()) continue;  // best effort: that frame was lost
    EXPECT_EQ(it->second, r.stamp_ns) << "the preview of frame " << r.seq << " has another stamp than the frame";
    ++matched;
  }
  EXPECT_GT(matched, 0) << "no preview's frame came on gesture/frames";
  EXPECT_NE(out.find("previews on camera/preview: at most 4 a second, 320 px wide, at most 24000 bytes"),
            std::string::npos)
      << out;

  ASSERT_TRUE(keymaps_came) << out;
  ASSERT_EQ(sets.size(), 1u);
  const msg::KeymapSet& k = sets.front();
  EXPECT_EQ(k.interpreter_id().to_string(), "interpreter");
  ASSERT_EQ(k.keymaps().size(), 2u);
  EXPECT_EQ(k.keymaps()[0].slot(), 0);
  EXPECT_EQ(k.keymaps()[0].name().to_string(), "0.ini");
  EXPECT_EQ(k.keymaps()[1].name().to_string(), "1.ini");
  std::map<std::string, std::string> right;
  for (const auto& e : k.keymaps()[1].entries()) right[e.gesture().to_string()] = e.meaning().to_string();
  EXPECT_EQ(right["1"], "DOWN / digit 1");
  EXPECT_EQ(right["A"], "BEGIN");
  EXPECT_EQ(right["3"], "digit 3");
}

}  // namespace
}  // namespace afeis::services
