// The real `afeis recognizer` stops within a bound of SIGTERM whatever its
// camera is doing: a BlueROV2 stream whose sender stopped, one that never
// started, a lead-in. Real processes on loopback and a private DDS domain.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bluerov_sender.hpp"
#include "eventually.hpp"
#include "temp_dir.hpp"

namespace afeis::testing {
namespace {

using namespace std::chrono_literals;

// `afeis recognizer ARGS` from the source root, stdout and stderr to a file;
// SIGKILLed and reaped if still running when destroyed.
class Recognizer {
 public:
  Recognizer(const TempDir& dir, std::vector<std::string> args) : log_(dir.file("recognizer.log")) {
    static int counter = 0;
    // 230-232: above the system tests (200-229) and the peers (100-199).
    const int domain = 230 + static_cast<int>((::getpid() + counter++) % 3);
    args.insert(args.begin(), {AFEIS_BINARY, "recognizer", "--domain", std::to_string(domain), "--log-level", "debug"});
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      if (::chdir(AFEIS_SOURCE_DIR) != 0) ::_exit(126);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  ~Recognizer() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  std::string log() const {
    std::ifstream in(log_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  bool said(const std::string& marker) const { return log().find(marker) != std::string::npos; }
  void terminate() const { ::kill(pid_, SIGTERM); }
  // True once the process has exited (reaped; its code in exit_code()).
  bool exited() {
    if (pid_ <= 0) return true;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) != pid_) return false;
    code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    pid_ = -1;
    return true;
  }
  int exit_code() const { return code_; }

 private:
  std::string log_;
  pid_t pid_ = -1;
  int code_ = -1;
};

TEST(RecognizerStopTest, AStarvedBlueROVStreamIsReportedAndSigtermStillStopsIt) {
  const TempDir dir("recognizer_stop");
  const int port = free_udp_port();
  ASSERT_GT(port, 0);
  Recognizer rec(dir, {"--camera", "bluerov:" + std::to_string(port)});
  BlueRovSender sender(port, 60);
  ASSERT_TRUE(eventually([&] { return rec.said("frame 1:"); }, 60s, 50ms)) << "no frames flowed:\n" << rec.log();
  sender.stop();
  ASSERT_TRUE(eventually([&] { return rec.said("no frames for 2 s"); }, 10s, 50ms)) << rec.log();
  rec.terminate();
  ASSERT_TRUE(eventually([&] { return rec.exited(); }, 2s)) << "still running 2 s after SIGTERM:\n" << rec.log();
  EXPECT_EQ(rec.exit_code(), 0) << rec.log();
}

TEST(RecognizerStopTest, ABlueROVStreamThatNeverStartedIsReportedAndSigtermStillStopsIt) {
  const TempDir dir("recognizer_nosender");
  const int port = free_udp_port();
  ASSERT_GT(port, 0);
  Recognizer rec(dir, {"--camera", "bluerov:" + std::to_string(port)});
  ASSERT_TRUE(eventually([&] { return rec.said("no frames for 2 s"); }, 30s, 50ms)) << rec.log();
  rec.terminate();
  ASSERT_TRUE(eventually([&] { return rec.exited(); }, 2s)) << "still running 2 s after SIGTERM:\n" << rec.log();
  EXPECT_EQ(rec.exit_code(), 0) << rec.log();
}

TEST(RecognizerStopTest, SigtermDuringTheLeadInStopsIt) {
  const TempDir dir("recognizer_leadin");
  const std::string config = dir.write("r.yaml", "lead_in_s: 60\n");
  Recognizer rec(dir, {"--config", config, "--camera", "synthetic:recognition/synth/scripts/task1_down_photo.script"});
  ASSERT_TRUE(eventually([&] { return rec.said("gestures"); }, 30s, 50ms)) << rec.log();
  rec.terminate();
  ASSERT_TRUE(eventually([&] { return rec.exited(); }, 2s)) << "still running 2 s after SIGTERM:\n" << rec.log();
  EXPECT_EQ(rec.exit_code(), 0) << rec.log();
}

}  // namespace
}  // namespace afeis::testing
