// Camera sources: folders, files, GStreamer, and reconnection after faults.
#include "afeis/camera/camera.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "temp_dir.hpp"

namespace afeis::camera {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using afeis::testing::TempDir;

cv::Mat3b numbered(int i, cv::Size size = {160, 120}) {
  cv::Mat3b m(size, cv::Vec3b(static_cast<std::uint8_t>(20 * i), 100, 200));
  return m;
}

SourceOptions as_fast_as_possible() {
  SourceOptions o;
  o.realtime = false;
  return o;
}

TEST(CameraTest, FolderGivesItsImagesInNameOrderThenEnds) {
  const TempDir dir("camera_folder");
  const fs::path d = dir.path();
  for (int i : {2, 0, 1}) cv::imwrite((d / ("f" + std::to_string(i) + ".png")).string(), numbered(i));
  std::ofstream(d / "notes.txt") << "not an image";
  auto src = open_camera("folder:" + d.string(), as_fast_as_possible());
  ASSERT_TRUE(src.ok()) << src.error().message;
  cv::Mat3b f;
  std::int64_t t = -1;
  for (int i = 0; i < 3; ++i) {
    auto r = (*src)->read(&f, &t);
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(*r, ReadStatus::kFrame);
    EXPECT_EQ(f(0, 0)[0], 20 * i) << "frame " << i;
    EXPECT_EQ(t, static_cast<std::int64_t>(std::lround(1000.0 * i / 30.0)));
  }
  EXPECT_EQ(*(*src)->read(&f, &t), ReadStatus::kEnd);
  EXPECT_EQ(*(*src)->read(&f, &t), ReadStatus::kEnd);
}

TEST(CameraTest, FolderNamesAnUnreadableImageAndGoesOn) {
  const TempDir dir("camera_badimage");
  const fs::path d = dir.path();
  std::ofstream(d / "a.png") << "garbage";
  cv::imwrite((d / "b.png").string(), numbered(3));
  auto src = open_camera("folder:" + d.string(), as_fast_as_possible());
  ASSERT_TRUE(src.ok());
  cv::Mat3b f;
  std::int64_t t;
  auto bad = (*src)->read(&f, &t);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("a.png: cannot read the image"), std::string::npos);
  auto good = (*src)->read(&f, &t);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, ReadStatus::kFrame);
}

TEST(CameraTest, VideoFilePlaysToItsEnd) {
  const TempDir dir("camera_video");
  const fs::path d = dir.path();
  const std::string path = (d / "clip.avi").string();
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, cv::Size(160, 120));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 10; ++i) w.write(numbered(i));
  }
  auto src = open_camera(path, as_fast_as_possible());
  ASSERT_TRUE(src.ok()) << src.error().message;
  EXPECT_EQ((*src)->size(), cv::Size(160, 120));
  EXPECT_DOUBLE_EQ((*src)->fps(), 25.0);
  cv::Mat3b f;
  std::int64_t t = 0;
  int frames = 0;
  for (;;) {
    auto r = (*src)->read(&f, &t);
    ASSERT_TRUE(r.ok()) << r.error().message;
    if (*r == ReadStatus::kEnd) break;
    EXPECT_EQ(t, frames * 40);
    ++frames;
  }
  EXPECT_EQ(frames, 10);
}

TEST(CameraTest, GStreamerPipelineDeliversFramesThenReportsTheDrop) {
  auto src = open_camera("gst:videotestsrc num-buffers=5 ! video/x-raw,width=320,height=240 ! videoconvert ! "
                         "video/x-raw,format=BGR ! appsink",
                         SourceOptions{});
  ASSERT_TRUE(src.ok()) << src.error().message;
  cv::Mat3b f;
  std::int64_t t;
  int frames = 0;
  Result<ReadStatus> r = ReadStatus::kNotYet;
  while ((r = (*src)->read(&f, &t)).ok() && *r == ReadStatus::kFrame) {
    EXPECT_EQ(f.size(), cv::Size(320, 240));
    ++frames;
  }
  EXPECT_EQ(frames, 5);
  ASSERT_FALSE(r.ok()) << "a live source that stops has dropped";
  EXPECT_NE(r.error().message.find("dropped"), std::string::npos);
}

TEST(CameraTest, BadSpecsAreClearErrors) {
  auto v4l2 = open_camera("v4l2:/dev/video99", SourceOptions{});
  ASSERT_FALSE(v4l2.ok());
  EXPECT_NE(v4l2.error().message.find("v4l2:/dev/video99: cannot open"), std::string::npos);
  auto unknown = open_camera("telepathy:diver", SourceOptions{});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("unknown kind"), std::string::npos);
  auto port = open_camera("bluerov:http", SourceOptions{});
  ASSERT_FALSE(port.ok());
  EXPECT_NE(port.error().message.find("bluerov:PORT"), std::string::npos);
  EXPECT_FALSE(open_camera("folder:/no/such/dir", SourceOptions{}).ok());
  EXPECT_NE(bluerov_pipeline(5600).find("udpsrc port=5600"), std::string::npos);
}

// A camera that gives `frames` frames, then breaks.
class FlakySource : public FrameSource {
 public:
  explicit FlakySource(int frames) : left_(frames) {}
  Result<ReadStatus> read(cv::Mat3b* frame, std::int64_t* t, std::chrono::milliseconds) override {
    if (left_-- <= 0) return Error{"flaky: cable pulled"};
    *frame = numbered(1);
    *t = 0;
    return ReadStatus::kFrame;
  }
  cv::Size size() const override { return {160, 120}; }
  double fps() const override { return 30; }
  std::string describe() const override { return "flaky"; }

 private:
  int left_;
};

TEST(CameraTest, ResilientSourceReportsAndReopensWithBackoff) {
  int attempts = 0;
  std::vector<std::string> faults;
  ResilientSource src(
      "flaky",
      [&attempts]() -> Result<std::unique_ptr<FrameSource>> {
        if (++attempts == 1) return Error{"flaky: not plugged in"};
        return std::unique_ptr<FrameSource>(std::make_unique<FlakySource>(2));
      },
      Backoff{5ms, 20ms}, [&faults](const std::string& m) { faults.push_back(m); });
  cv::Mat3b f;
  std::int64_t t;
  int frames = 0;
  const auto until = std::chrono::steady_clock::now() + 2s;
  while (frames < 6 && std::chrono::steady_clock::now() < until) {
    auto r = src.read(&f, &t, 5ms);
    ASSERT_TRUE(r.ok()) << "a resilient source never fails";
    if (*r == ReadStatus::kFrame) ++frames;
  }
  EXPECT_EQ(frames, 6);
  EXPECT_GE(src.reopen_count(), 2);
  ASSERT_GE(faults.size(), 3u);
  EXPECT_NE(faults[0].find("not plugged in; retrying"), std::string::npos);
  EXPECT_NE(faults[1].find("cable pulled; reopening flaky"), std::string::npos);
}

}  // namespace
}  // namespace afeis::camera
