// The BlueROV2 camera for tests: gst-launch-1.0 sending H.264 over RTP on UDP
// to a loopback port, as the vehicle does on 5600 (deploy/install-deps.sh
// installs gst-launch-1.0 and x264enc). Loopback only, and it stops by itself.
#pragma once

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>

namespace afeis::testing {

// A UDP port on 127.0.0.1 that was free a moment ago (bound, read, released).
inline int free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  int port = -1;
  if (fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0) {
    port = ntohs(a.sin_port);
  }
  if (fd >= 0) ::close(fd);
  return port;
}

// 320x240 at 15 fps to 127.0.0.1:`port` for at most `seconds`, with a key
// frame and the parameter sets every second so that a receiver that starts
// late still decodes. Stopped (SIGKILL, reaped) by stop() or the destructor.
class BlueRovSender {
 public:
  BlueRovSender(int port, int seconds) {
    const std::string buffers = "num-buffers=" + std::to_string(15 * seconds);
    const std::string dest = "port=" + std::to_string(port);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::execlp("gst-launch-1.0", "gst-launch-1.0", "-q", "videotestsrc", "is-live=true", buffers.c_str(), "!",
               "video/x-raw,width=320,height=240,framerate=15/1", "!", "x264enc", "tune=zerolatency",
               "key-int-max=15", "!", "rtph264pay", "config-interval=1", "!", "udpsink", "host=127.0.0.1",
               dest.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~BlueRovSender() { stop(); }
  BlueRovSender(const BlueRovSender&) = delete;
  BlueRovSender& operator=(const BlueRovSender&) = delete;

  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

}  // namespace afeis::testing
