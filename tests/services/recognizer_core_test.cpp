// The recognizer service's core without DDS: a synthetic camera through the
// segmentation and the shipped model, report by report.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include <opencv2/imgcodecs.hpp>

#include "recognizer_core.hpp"
#include "recognizer_settings.hpp"
#include "temp_dir.hpp"

namespace afeis::services {
namespace {

using testing::TempDir;

Result<RecognizerSettings> settings(const std::vector<std::string>& args) {
  Flags flags = recognizer_flags();
  EXPECT_EQ(flags.parse(args), Flags::Outcome::kRun);
  return read_recognizer_settings(flags);
}

TEST(RecognizerCoreTest, ASyntheticDiversGesturesComeOutAsReportsUntilTheEnd) {
  TempDir dir("recognizer_core");
  const std::string script = dir.write("s.script", "A 1.0\n- 0.4\nB 1.0\n");
  const std::string config = dir.write("r.yaml", "realtime: false\nfps: 15\n");
  auto s = settings({"--config", config, "--camera", "synthetic:" + script, "--id", "cam-7"});
  ASSERT_TRUE(s.ok()) << s.error().message;
  RecognizerCore core(std::move(*s));
  EXPECT_EQ(core.class_names().size(), 50u);
  EXPECT_EQ(core.model_label().rfind("gestures.afm (", 0), 0u) << core.model_label();

  std::set<std::string> seen;
  std::uint64_t last_seq = 0;
  for (int i = 0; i < 1000 && !core.ended(); ++i) {
    auto r = core.next(std::chrono::milliseconds(100));
    ASSERT_TRUE(r.ok()) << r.error().message;
    if (!*r) continue;
    const FrameReport& f = **r;
    EXPECT_EQ(f.seq, last_seq + 1);
    last_seq = f.seq;
    EXPECT_EQ(f.width, 640);
    EXPECT_EQ(f.height, 480);
    if (f.class_index >= 0) {
      seen.insert(core.class_names()[static_cast<std::size_t>(f.class_index)]);
      EXPECT_GT(f.confidence, 0.0f);
      EXPECT_GT(f.box.area(), 0);
    } else {
      EXPECT_EQ(f.confidence, 0.0f);
    }
  }
  EXPECT_TRUE(core.ended());
  EXPECT_EQ(core.frames(), last_seq);
  EXPECT_GE(last_seq, 30u);  // 2.4 s at 15 fps
  EXPECT_TRUE(seen.count("A")) << "the diver's A was never recognised";
  EXPECT_TRUE(seen.count("B")) << "the diver's B was never recognised";
}

TEST(RecognizerCoreTest, AFolderCameraSkipsACorruptImageAndReachesItsEnd) {
  TempDir dir("recognizer_core_folder");
  const std::string good = dir.write("a.png", "");
  const std::filesystem::path d = std::filesystem::path(good).parent_path();
  ASSERT_TRUE(cv::imwrite((d / "a.png").string(), cv::Mat3b(120, 160, cv::Vec3b(40, 90, 160))));
  dir.write("b.png", "not an image");
  ASSERT_TRUE(cv::imwrite((d / "c.png").string(), cv::Mat3b(120, 160, cv::Vec3b(40, 90, 160))));
  const std::string config = dir.write("r.yaml", "realtime: false\n");
  auto s = settings({"--config", config, "--camera", "folder:" + d.string()});
  ASSERT_TRUE(s.ok()) << s.error().message;
  RecognizerCore core(std::move(*s));
  for (int i = 0; i < 1000 && !core.ended(); ++i) {
    auto r = core.next(std::chrono::milliseconds(10));
    ASSERT_TRUE(r.ok()) << r.error().message;
  }
  EXPECT_TRUE(core.ended()) << "the folder started over at its corrupt image";
  EXPECT_EQ(core.frames(), 2u);
}

TEST(RecognizerSettingsTest, ABadCameraOrModelIsAUsageErrorNamingIt) {
  auto a = settings({"--camera", "warp:9"});
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("warp:9"), std::string::npos) << a.error().message;
  auto b = settings({});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("no camera"), std::string::npos);
  TempDir dir("recognizer_settings");
  const std::string model = dir.write("bad.afm", "not a model");
  auto c = settings({"--camera", "synthetic:recognition/synth/scripts/task1_down_photo.script", "--model", model});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("bad.afm"), std::string::npos) << c.error().message;
}

}  // namespace
}  // namespace afeis::services
