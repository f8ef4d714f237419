// Camera sources: folders, files, GStreamer, and reconnection after faults.
#include "afeis/camera/camera.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "bluerov_sender.hpp"
#include "eventually.hpp"
#include "temp_dir.hpp"

namespace afeis::camera {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using afeis::testing::BlueRovSender;
using afeis::testing::eventually;
using afeis::testing::free_udp_port;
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

TEST(CameraTest, FolderSkipsAnUndecodableImageWithAWarningAndGoesOn) {
  const TempDir dir("camera_badimage");
  const fs::path d = dir.path();
  std::ofstream(d / "a.png") << "garbage";
  cv::imwrite((d / "b.png").string(), numbered(3));
  std::ofstream(d / "c.png") << "more garbage";
  std::ofstream(d / "d.jpg") << "and more";
  cv::imwrite((d / "e.png").string(), numbered(4));
  SourceOptions options = as_fast_as_possible();
  std::vector<std::string> warnings;
  options.on_warning = [&warnings](const std::string& m) { warnings.push_back(m); };
  auto src = open_camera("folder:" + d.string(), options);
  ASSERT_TRUE(src.ok());
  cv::Mat3b f;
  std::int64_t t;
  auto first = (*src)->read(&f, &t);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_EQ(*first, ReadStatus::kFrame);
  EXPECT_EQ(f(0, 0)[0], 60) << "b.png, the image after the bad one";
  EXPECT_EQ(t, 0);
  auto second = (*src)->read(&f, &t);
  ASSERT_TRUE(second.ok()) << second.error().message;
  EXPECT_EQ(f(0, 0)[0], 80) << "e.png, after two more bad ones";
  EXPECT_EQ(*(*src)->read(&f, &t), ReadStatus::kEnd);
  // One warning a second: the first names a.png, the two after it are held back.
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "folder:" + d.string() + ": skipped a.png: cannot decode the image");
}

TEST(CameraTest, AFolderOfOnlyUndecodableImagesThatLoopsIsAnError) {
  const TempDir dir("camera_allbad");
  std::ofstream(fs::path(dir.path()) / "a.png") << "garbage";
  SourceOptions options = as_fast_as_possible();
  options.loop = true;
  auto src = open_camera("folder:" + dir.path(), options);
  ASSERT_TRUE(src.ok());
  cv::Mat3b f;
  std::int64_t t;
  auto r = (*src)->read(&f, &t);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "folder:" + dir.path() + ": no image decodes");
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
  const auto until = std::chrono::steady_clock::now() + 30s;
  while ((r = (*src)->read(&f, &t, 100ms)).ok() && *r != ReadStatus::kEnd &&
         std::chrono::steady_clock::now() < until) {
    if (*r == ReadStatus::kNotYet) continue;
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
  EXPECT_EQ(v4l2.error().message, "v4l2:/dev/video99: no such device");
  auto regular = open_camera("v4l2:" + std::string(AFEIS_SOURCE_DIR) + "/CMakeLists.txt", SourceOptions{});
  ASSERT_FALSE(regular.ok());
  EXPECT_NE(regular.error().message.find("CMakeLists.txt: not a video device"), std::string::npos)
      << regular.error().message;
  auto unknown = open_camera("telepathy:diver", SourceOptions{});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("unknown kind"), std::string::npos);
  auto port = open_camera("bluerov:http", SourceOptions{});
  ASSERT_FALSE(port.ok());
  EXPECT_NE(port.error().message.find("bluerov:PORT"), std::string::npos);
  EXPECT_FALSE(open_camera("folder:/no/such/dir", SourceOptions{}).ok());
  EXPECT_NE(bluerov_pipeline(5600).find("udpsrc port=5600"), std::string::npos);
}

TEST(CameraTest, AResilientFolderSkipsACorruptImageAndReachesItsEnd) {
  const TempDir dir("camera_corrupt");
  const fs::path d = dir.path();
  cv::imwrite((d / "a.png").string(), numbered(1));
  std::ofstream(d / "b.png") << "garbage";
  cv::imwrite((d / "c.png").string(), numbered(3));
  const std::string spec = "folder:" + d.string();
  std::vector<std::string> faults;
  ResilientSource src(
      spec, [spec] { return open_camera(spec, as_fast_as_possible()); }, Backoff{1ms, 1ms},
      [&faults](const std::string& m) { faults.push_back(m); });
  cv::Mat3b f;
  std::int64_t t;
  int frames = 0;
  Result<ReadStatus> r = ReadStatus::kNotYet;
  const auto until = std::chrono::steady_clock::now() + 2s;
  while (std::chrono::steady_clock::now() < until && (r = src.read(&f, &t, 5ms)).ok() && *r != ReadStatus::kEnd) {
    if (*r == ReadStatus::kFrame) ++frames;
  }
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, ReadStatus::kEnd) << "the folder started over at every corrupt image";
  EXPECT_EQ(frames, 2);
  EXPECT_EQ(src.reopen_count(), 0) << "one bad image is not a camera that is gone";
}

TEST(CameraTest, AMissingVideoFileSaysNoSuchFileAndOpenCVStaysQuiet) {
  const TempDir dir("camera_missing");
  const fs::path d = dir.path();
  std::ofstream(d / "junk.avi") << "not a video at all";
  fs::create_directory(d / "folder.mp4");
  ::testing::internal::CaptureStderr();
  auto missing = open_camera("file:" + (d / "nope.avi").string(), SourceOptions{});
  auto bare = open_camera((d / "nope.mp4").string(), SourceOptions{});
  auto folder = open_camera((d / "folder.mp4").string(), SourceOptions{});
  auto junk = open_camera("file:" + (d / "junk.avi").string(), SourceOptions{});
  const std::string noise = ::testing::internal::GetCapturedStderr();
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "file:" + (d / "nope.avi").string() + ": no such file");
  ASSERT_FALSE(bare.ok());
  EXPECT_EQ(bare.error().message, (d / "nope.mp4").string() + ": no such file");
  ASSERT_FALSE(folder.ok());
  EXPECT_EQ(folder.error().message, (d / "folder.mp4").string() + ": not a regular file");
  ASSERT_FALSE(junk.ok());
  EXPECT_NE(junk.error().message.find("junk.avi: cannot open"), std::string::npos) << junk.error().message;
  EXPECT_EQ(noise, "") << "OpenCV's own messages before ours";
}

TEST(CameraTest, ABlueROVStreamWithNoSenderAnswersNotYetWithinTheWait) {
  const int port = free_udp_port();
  // Opened and read on a thread: a read that blocks must fail the test, not hang it.
  auto done = std::make_shared<std::atomic<bool>>(false);
  auto status = std::make_shared<Result<ReadStatus>>(ReadStatus::kEnd);
  std::thread([port, done, status] {
    auto src = open_camera("bluerov:" + std::to_string(port), SourceOptions{});
    if (!src.ok()) {
      *status = src.error();
    } else {
      cv::Mat3b f;
      std::int64_t t;
      *status = (*src)->read(&f, &t, 100ms);
    }
    *done = true;
  }).detach();
  ASSERT_TRUE(eventually([&] { return done->load(); }, 2s)) << "open or read blocked on a stream with no data";
  ASSERT_TRUE(status->ok()) << status->error().message;
  EXPECT_EQ(**status, ReadStatus::kNotYet);
}

TEST(CameraTest, ABlueROVStreamThatStopsIsReportedOncePerQuietPeriodAndReadsStayBounded) {
  const int port = free_udp_port();
  BlueRovSender sender(port, 60);
  std::vector<std::string> faults;
  const std::string spec = "bluerov:" + std::to_string(port);
  ResilientSource src(
      spec, [spec] { return open_camera(spec, SourceOptions{}); }, Backoff{},
      [&faults](const std::string& m) { faults.push_back(m); }, 500ms);
  cv::Mat3b f;
  std::int64_t t;
  auto read_is_bounded = [&](ReadStatus* got) {
    const auto before = std::chrono::steady_clock::now();
    auto r = src.read(&f, &t, 50ms);
    EXPECT_LT(std::chrono::steady_clock::now() - before, 1s) << "a read waited past its wait";
    EXPECT_TRUE(r.ok());
    *got = r.ok() ? *r : ReadStatus::kEnd;
  };
  int frames = 0;
  ASSERT_TRUE(eventually([&] {
    ReadStatus r;
    read_is_bounded(&r);
    frames += r == ReadStatus::kFrame;
    return frames >= 5;
  }, 30s, 0ms)) << "no frames from the sender";
  EXPECT_EQ(f.size(), cv::Size(320, 240));
  sender.stop();
  faults.clear();
  const auto stopped = std::chrono::steady_clock::now();
  ASSERT_TRUE(eventually([&] {
    ReadStatus r;
    read_is_bounded(&r);
    return faults.size() >= 2;
  }, 10s, 0ms)) << "the stall was never reported";
  const auto elapsed = std::chrono::steady_clock::now() - stopped;
  EXPECT_EQ(faults[0], spec + ": no frames for 0.5 s; waiting");
  EXPECT_EQ(faults[1], spec + ": no frames for 1 s; waiting");
  EXPECT_GE(elapsed, 900ms) << "reported per read, not once per quiet period";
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

TEST(CameraTest, ASlowFolderIsNotReportedAsQuietBetweenItsFrames) {
  const TempDir dir("camera_slow");
  cv::imwrite(dir.file("a.png"), numbered(1));
  cv::imwrite(dir.file("b.png"), numbered(2));
  SourceOptions slow;
  slow.fps = 10;  // a frame every 100 ms, against a quiet period of 50 ms
  const std::string spec = "folder:" + dir.path();
  std::vector<std::string> faults;
  ResilientSource src(
      spec, [spec, slow] { return open_camera(spec, slow); }, Backoff{},
      [&faults](const std::string& m) { faults.push_back(m); }, 50ms);
  cv::Mat3b f;
  std::int64_t t;
  int frames = 0;
  ASSERT_TRUE(eventually([&] {
    auto r = src.read(&f, &t, 5ms);
    frames += r.ok() && *r == ReadStatus::kFrame;
    return r.ok() && *r == ReadStatus::kEnd;
  }, 5s, 0ms));
  EXPECT_EQ(frames, 2);
  EXPECT_TRUE(faults.empty()) << faults[0];
}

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
