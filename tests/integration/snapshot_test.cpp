// Photos end to end: the real `afeis recognizer` (a synthetic camera, the
// synthetic diver signing a program with SNAPSHOT twice), `afeis interpreter`
// and `afeis vehicle` (sim, fast time) on a private DDS domain, started by the
// launcher. The vehicle asks for a photo on vehicle/snapshots for each
// SNAPSHOT; the recognizer saves its next camera frame as a JPEG. Every wait
// is bounded.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "captured_launch.hpp"
#include "eventually.hpp"
#include "temp_dir.hpp"

namespace afeis::services {
namespace {

using namespace std::chrono_literals;
using afeis::testing::TempDir;

// Fast DDS's port mapping stops at domain 232, and the other integration
// tests hold 200-232 (system 200-229, console 229, recognizer stop 230-232)
// and the Cyclone peers 100-199: this test's own id is below those.
constexpr int kDomain = 91;

// Under qemu (the arm64 tests: AFEIS_TEST_TIME_SCALE > 1) the recognizer
// renders and reads a frame 15-20 times slower than natively, and a camera
// in real time would skip most of them (at load, all but 2 a second: no sign
// is held long enough to be seen). There the camera gives every frame as fast
// as it can (realtime: false): the diver is seen as natively, only slower.
constexpr int kTimeScale = AFEIS_TEST_TIME_SCALE;

// BEGIN 1 DO SET 1 ; SNAPSHOT ; SNAPSHOT ; SET 0 END in the paper's keymaps
// (keymap 1: 2 is SNAPSHOT), then the hand down long enough for the camera
// to go on giving frames while the vehicle takes the photos.
constexpr const char* kScript =
    "# keymaps: keymaps/paper\n"
    "A\n1\nA\n"  // BEGIN 1 DO
    "A\n1\nD\n"  // SET 1 ;
    "2\nD\n"     // SNAPSHOT ;
    "2\nD\n"     // SNAPSHOT ;
    "A\n0\n"     // SET 0
    "B\n"        // END
    "- 40\n";

// The photos in `dir`: its *.jpg files, not the hidden temporary ones.
std::vector<std::string> photos_in(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name[0] != '.' && e.path().extension() == ".jpg") out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(SnapshotTest, TwoSnapshotsOfASignedProgramBecomeTwoPhotosOfTheRecognizersCamera) {
  const TempDir dir("snapshot_it");
  const std::string script = dir.write("two_snapshots.script", kScript);
  const std::string photos = dir.file("photos");  // made by the recognizer at start
  const std::string config =
      dir.write("recognizer.yaml", std::string("width: 640\nheight: 480\nfps: 30\nwait_for: interpreter\nlead_in_s: 1.0\n") +
                                       (kTimeScale > 1 ? "realtime: false\n" : ""));

  afeis::testing::CapturedLaunch launch(AFEIS_BINARY, kDomain);
  launch.add("vehicle", {"vehicle", "--adapter", "sim", "--id", "sim-1", "--time-scale", "10", "--state-dir", dir.path()});
  launch.add("interpreter", {"interpreter", "--keymaps", "keymaps/paper", "--state-dir", dir.path()});
  launch.add("recognizer",
             {"recognizer", "--config", config, "--camera", "synthetic:" + script, "--snapshot-dir", photos});
  ASSERT_TRUE(launch.start().ok());

  // The diver signs for about 16 s; the photos follow within a second.
  const bool two = afeis::testing::eventually([&] { return photos_in(photos).size() >= 2; }, 75s * kTimeScale, 100ms);
  // The program has completed, and the vehicle took no further photo.
  const bool completed = afeis::testing::eventually(
      [&] { return launch.log().find("completed interpreter/1") != std::string::npos; }, 10s * kTimeScale, 100ms);
  launch.stop();
  const std::string out = launch.log();
  ASSERT_TRUE(two) << "photos: " << photos_in(photos).size() << "\n" << out;
  EXPECT_TRUE(completed) << out;
  EXPECT_NE(out.find("program interpreter/1: SNAPSHOT; SNAPSHOT"), std::string::npos) << out;

  ASSERT_EQ(photos_in(photos), (std::vector<std::string>{"sim-1-0001.jpg", "sim-1-0002.jpg"})) << out;
  for (const auto& name : photos_in(photos)) {
    const cv::Mat photo = cv::imread(photos + "/" + name, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(photo.empty()) << name << " does not decode";
    EXPECT_EQ(photo.cols, 640) << name;
    EXPECT_EQ(photo.rows, 480) << name;
    EXPECT_EQ(photo.channels(), 3) << name;
  }
  EXPECT_NE(out.find("photo 1 of sim-1 (program interpreter/1, command 1): " + photos + "/sim-1-0001.jpg (640x480)"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("photo 2 of sim-1 (program interpreter/1, command 2): " + photos + "/sim-1-0002.jpg (640x480)"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("no photo taken"), std::string::npos) << out;
}

}  // namespace
}  // namespace afeis::services
