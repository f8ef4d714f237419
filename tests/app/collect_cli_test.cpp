// afeis collect run as a user runs it, on the synthetic diver's camera: the
// folder it writes (read back by afeis eval with the shipped model), resume,
// a different segmentation refused, the skip/redo/quit keys from standard
// input, and the window under Xvfb with a snapshot of it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "run_afeis.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using afeis::testing::Outcome;
using afeis::testing::run_afeis;
using afeis::testing::run_shell;
using afeis::testing::TempDir;

constexpr int kPerGesture = 5;
constexpr double kCountdownS = 1.0;
constexpr double kFps = 30.0;

// The synthetic diver's orange glove: the segmentation defaults.
const char* kSegmentation = "color: {h_low: 4, h_high: 30, s_low: 100, s_high: 255, v_low: 51, v_high: 255}\n";

// A script in step with collect at --countdown 1 --per-gesture 5 on an
// unpaced 30 fps camera: each gesture takes collect 30 countdown frames and
// 5 recorded ones (35 frames, P = 1.167 s). The diver holds gesture k from
// k P + 0.9 s to (k + 1) P + 0.2 s, moving (0.7 s, a hidden moment no longer)
// during the countdown; the recording, k P + 1.0 to k P + 1.167 s, is inside
// the hold, with 3 frames to spare before and 6 after. The last is held long.
std::string script_for(const std::vector<std::string>& gestures) {
  const double period = (std::ceil(kCountdownS * kFps) + kPerGesture) / kFps;
  const double transition = 0.7;
  std::ostringstream s;
  s << "transition " << transition << "\n";
  for (std::size_t i = 0; i < gestures.size(); ++i) {
    const double hold = i + 1 == gestures.size() ? 6.0 : i == 0 ? period + 0.2 : period - transition;
    s << gestures[i] << " " << hold << "\n";
  }
  return s.str();
}

std::string collect_args(const TempDir& dir, const std::string& script, const std::string& gestures,
                         const std::string& segmentation = "seg.yaml") {
  return "collect --camera synthetic:" + dir.file(script) + " --segmentation " + dir.file(segmentation) +
         " --out " + dir.file("out") + " --gestures " + gestures + " --per-gesture " +
         std::to_string(kPerGesture) + " --countdown 1 --unpaced";
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

int files_in(const std::string& dir, const std::string& ext) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ext ? 1 : 0;
  return n;
}

// labels.csv's rows for `gesture`.
int rows_for(const std::string& out, const std::string& gesture) {
  int n = 0;
  for (const std::string& line : lines_of(out + "/labels.csv")) n += line.rfind(gesture + "/", 0) == 0 ? 1 : 0;
  return n;
}

std::string lines(int n) { return std::string(static_cast<std::size_t>(n), '\n'); }

TEST(CollectCli, HeadlessWritesTheLayoutEvalReads) {
  const TempDir dir("collect");
  dir.write("seg.yaml", kSegmentation);
  dir.write("abc.script", script_for({"A", "B", "C"}));
  const Outcome r = run_afeis(collect_args(dir, "abc.script", "A,B,C") + " --headless");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("next: A (1/3) in 1.. recording 0/5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("5/5 done"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3/3 gestures complete; 15 images"), std::string::npos) << r.out;
  const std::string out = dir.file("out");
  for (const char* g : {"A", "B", "C"}) {
    EXPECT_EQ(files_in(out + "/" + g, ".png"), kPerGesture) << g;
    EXPECT_EQ(files_in(out + "/raw/" + g, ".png"), kPerGesture) << g;
    const cv::Mat sil = cv::imread(out + "/" + g + "/0001.png", cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(sil.empty()) << g;
    EXPECT_EQ(sil.channels(), 1);  // a silhouette, the network's input
    EXPECT_EQ(sil.cols, 64);
    const cv::Mat raw = cv::imread(out + "/raw/" + g + "/0001.png", cv::IMREAD_UNCHANGED);
    EXPECT_EQ(raw.channels(), 3);  // the camera frame
    EXPECT_EQ(raw.cols, 640);
  }
  const auto labels = lines_of(out + "/labels.csv");
  ASSERT_EQ(labels.size(), 16u);
  EXPECT_EQ(labels[0], "file,gesture,raw,session,seq,t_ms,time,box_x,box_y,box_w,box_h,area");
  EXPECT_EQ(labels[1].rfind("A/0001.png,A,raw/A/0001.png,1,", 0), 0u) << labels[1];
  const auto meta = lines_of(out + "/collect.yaml");
  std::string all;
  for (const auto& l : meta) all += l + "\n";
  EXPECT_NE(all.find("segmentation_hash: fnv1a64:"), std::string::npos) << all;
  EXPECT_NE(all.find("synthetic:" + dir.file("abc.script")), std::string::npos) << all;

  // The shipped model reads the folder as it is (raw/ is not a class).
  const Outcome e = run_afeis("eval --data " + out);
  ASSERT_EQ(e.code, 0) << e.out;
  const auto at = e.out.find("\"accuracy\":");
  ASSERT_NE(at, std::string::npos) << e.out;
  EXPECT_GE(std::stod(e.out.substr(at + 11)), 0.9) << e.out;
  EXPECT_NE(e.out.find("\"samples\":15"), std::string::npos) << e.out;
}

TEST(CollectCli, ResumesWithTheRemainingGestures) {
  const TempDir dir("collect");
  dir.write("seg.yaml", kSegmentation);
  dir.write("ab.script", script_for({"A", "B"}));
  dir.write("cd.script", script_for({"C", "D"}));
  Outcome r = run_afeis(collect_args(dir, "ab.script", "A,B") + " --headless");
  ASSERT_EQ(r.code, 0) << r.out;
  r = run_afeis(collect_args(dir, "cd.script", "A,B,C,D") + " --headless");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("A (1/4): already complete (5/5)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("B (2/4): already complete (5/5)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("next: A"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("next: C (3/4)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("4/4 gestures complete; 20 images"), std::string::npos) << r.out;
  const std::string out = dir.file("out");
  for (const char* g : {"A", "B", "C", "D"}) EXPECT_EQ(rows_for(out, g), kPerGesture) << g;
  const auto labels = lines_of(out + "/labels.csv");
  ASSERT_EQ(labels.size(), 21u);
  EXPECT_NE(labels[11].find(",raw/C/0001.png,2,"), std::string::npos) << labels[11];  // session 2
  const Outcome e = run_afeis("eval --data " + out);
  ASSERT_EQ(e.code, 0) << e.out;
  EXPECT_NE(e.out.find("\"samples\":20"), std::string::npos) << e.out;
}

TEST(CollectCli, QuitMidGestureKeepsItsImagesAndResumeCompletesIt) {
  const TempDir dir("collect");
  dir.write("seg.yaml", kSegmentation);
  dir.write("ab.script", script_for({"A", "B"}));
  dir.write("bc.script", script_for({"B", "C"}));
  // One line of standard input per camera frame: A takes frames 0-34, B's
  // recording starts at frame 65; 'q' before frame 67 leaves B with 2.
  Outcome r = run_afeis(collect_args(dir, "ab.script", "A,B,C") + " --headless", lines(67) + "q\n");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("quit ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not finished: run the same command again"), std::string::npos) << r.out;
  const std::string out = dir.file("out");
  EXPECT_EQ(rows_for(out, "A"), kPerGesture);
  const int partial = rows_for(out, "B");
  EXPECT_GE(partial, 1) << r.out;
  EXPECT_LT(partial, kPerGesture) << r.out;
  EXPECT_EQ(files_in(out + "/B", ".png"), partial);

  r = run_afeis(collect_args(dir, "bc.script", "A,B,C") + " --headless");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("next: B (2/3) [" + std::to_string(partial) + " from before]"), std::string::npos) << r.out;
  for (const char* g : {"A", "B", "C"}) {
    EXPECT_EQ(rows_for(out, g), kPerGesture) << g;
    EXPECT_EQ(files_in(out + "/" + g, ".png"), kPerGesture) << g;
  }
}

TEST(CollectCli, SkipAndRedoKeysFromStandardInput) {
  const TempDir dir("collect");
  dir.write("seg.yaml", kSegmentation);
  dir.write("bc.script", script_for({"B", "C"}));
  // 's' at the first check point skips A; B counts down over frames 0-29 and
  // records from frame 30; 'r' before frame 32 discards its 2 and starts B again.
  const Outcome r = run_afeis(collect_args(dir, "bc.script", "A,B,C") + " --headless", "s\n" + lines(32) + "r\n");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("next: A (1/3) skipped (0/5)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("redo B: 2 images discarded"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2/3 gestures complete, 1 skipped; 10 images"), std::string::npos) << r.out;
  const std::string out = dir.file("out");
  EXPECT_EQ(files_in(out + "/A", ".png"), 0);
  for (const char* g : {"B", "C"}) {
    EXPECT_EQ(rows_for(out, g), kPerGesture) << g;
    EXPECT_EQ(files_in(out + "/" + g, ".png"), kPerGesture) << g;
    EXPECT_EQ(files_in(out + "/raw/" + g, ".png"), kPerGesture) << g;
  }
  // The skipped gesture is asked for again on the next run, the others not.
  dir.write("a.script", script_for({"A"}));
  const Outcome again = run_afeis(collect_args(dir, "a.script", "A,B,C") + " --headless");
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_NE(again.out.find("next: A (1/3)"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("3/3 gestures complete; 15 images"), std::string::npos) << again.out;
}

TEST(CollectCli, RefusesAFolderOfAnotherSegmentation) {
  const TempDir dir("collect");
  dir.write("seg.yaml", kSegmentation);
  dir.write("other.yaml", "color: {h_low: 4, h_high: 28, s_low: 100, s_high: 255, v_low: 51, v_high: 255}\n");
  // The same values written otherwise (a comment, another order) are the same segmentation.
  dir.write("same.yaml", "# a copy\ncolor: {h_high: 30, h_low: 4, s_low: 100, s_high: 255, v_low: 51, v_high: 255}\n");
  dir.write("a.script", script_for({"A"}));
  ASSERT_EQ(run_afeis(collect_args(dir, "a.script", "A") + " --headless").code, 0);
  const Outcome r = run_afeis(collect_args(dir, "a.script", "A,B", "other.yaml") + " --headless");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("was collected with the segmentation file " + dir.file("seg.yaml")), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("not with --segmentation " + dir.file("other.yaml")), std::string::npos) << r.out;
  EXPECT_EQ(lines_of(dir.file("out/labels.csv")).size(), 6u);  // nothing added
  const Outcome same = run_afeis(collect_args(dir, "a.script", "A", "same.yaml") + " --headless");
  EXPECT_EQ(same.code, 0) << same.out;
  EXPECT_NE(same.out.find("already complete"), std::string::npos) << same.out;
}

TEST(CollectCli, UsageErrorsNameTheFlag) {
  const TempDir dir("collect");
  dir.write("seg.yaml", kSegmentation);
  dir.write("a.script", script_for({"A"}));
  Outcome r = run_afeis(collect_args(dir, "a.script", "A,wave") + " --headless");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--gestures: unknown gesture 'wave'"), std::string::npos) << r.out;
  r = run_afeis(collect_args(dir, "a.script", "A", "missing.yaml") + " --headless");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--segmentation " + dir.file("missing.yaml")), std::string::npos) << r.out;
  r = run_afeis("collect --camera synthetic:" + dir.file("a.script") + " --out " + dir.file("out"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("missing --segmentation"), std::string::npos) << r.out;
  r = run_afeis("collect --camera nonsense:x --segmentation " + dir.file("seg.yaml") + " --out " + dir.file("o") +
                " --headless");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--camera camera 'nonsense:x': unknown kind"), std::string::npos) << r.out;
  dir.write("full/notes.txt", "mine");
  r = run_afeis("collect --camera synthetic:" + dir.file("a.script") + " --segmentation " + dir.file("seg.yaml") +
                " --out " + dir.file("full") + " --headless");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("has no collect.yaml"), std::string::npos) << r.out;
  r = run_afeis("collect --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("p  pause / resume"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--window-snapshot"), std::string::npos) << r.out;
}

// Xvfb on display :N, for the life of the object.
class Xvfb {
 public:
  explicit Xvfb(int display) : display_(display) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const std::string d = ":" + std::to_string(display);
      ::execlp("Xvfb", "Xvfb", d.c_str(), "-screen", "0", "1024x768x24", "-nolisten", "tcp",
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~Xvfb() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  // Waits (up to 10 s) for its socket.
  bool ready() const {
    const std::string socket = "/tmp/.X11-unix/X" + std::to_string(display_);
    for (int i = 0; i < 200; ++i) {
      if (fs::exists(socket)) return true;
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) return false;  // it exited
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

 private:
  int display_;
  pid_t pid_ = -1;
};

TEST(CollectCli, WindowUnderXvfbShowsTheGesturePicture) {
  const Outcome which = run_shell("command -v Xvfb");
  ASSERT_EQ(which.code, 0) << "Xvfb is not installed: run deploy/install-deps.sh (as root) to get the xvfb package";
  const int display = 100 + static_cast<int>(::getpid() % 800);
  const Xvfb x(display);
  ASSERT_TRUE(x.ready()) << "Xvfb :" << display << " did not start";
  const TempDir dir("collect");
  dir.write("seg.yaml", kSegmentation);
  dir.write("ab.script", script_for({"point_up", "B"}));
  fs::create_directories(AFEIS_TEST_OUTPUT_DIR);
  const std::string shot = std::string(AFEIS_TEST_OUTPUT_DIR) + "/collect_window.png";
  fs::remove(shot);
  // Under AddressSanitizer, strict_string_checks (.ci/run) takes libxkbcommon-x11's
  // strndup of a counted, unterminated name (Qt's X connection) for an overflow:
  // the window's run goes without that one check.
  const char* asan = std::getenv("ASAN_OPTIONS");
  const std::string asan_options = std::string("ASAN_OPTIONS='") + (asan ? asan : "") + ":strict_string_checks=0' ";
  const Outcome r = run_shell("cd '" + std::string(AFEIS_SOURCE_DIR) + "' && " + asan_options + "DISPLAY=:" +
                              std::to_string(display) + " '" + AFEIS_BINARY + "' " + collect_args(dir, "ab.script", "point_up,B") +
                              " --window-snapshot '" + shot + "' </dev/null 2>&1");
  std::cout << "window screenshot: " << shot << "\n";
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("(in the window, or a letter and Enter here)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("window snapshot: " + shot + "; window 1000x600 on DISPLAY=:" + std::to_string(display)),
            std::string::npos)
      << r.out;
  const cv::Mat3b img = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << shot;
  ASSERT_EQ(img.cols, 1000);
  // The gesture's picture (at 32,60, 256 px): not uniform, and the glove in it orange.
  const cv::Mat3b picture = img(cv::Rect(32, 60, 256, 256));
  cv::Scalar mean, stddev;
  cv::meanStdDev(picture, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 30.0) << shot;
  int orange = 0;
  for (const cv::Vec3b& p : picture) orange += (p[2] > 150 && p[1] > 50 && p[1] < 170 && p[0] < 80) ? 1 : 0;
  EXPECT_GT(orange, 256 * 256 / 50) << shot;
  // The live camera beside it, not uniform either.
  cv::meanStdDev(img(cv::Rect(336, 40, 640, 480)), mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 15.0) << shot;
  EXPECT_EQ(rows_for(dir.file("out"), "point_up"), kPerGesture);
}

}  // namespace
