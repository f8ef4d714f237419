// Participant ids claimed among the machine's processes: never one a live
// process holds, and of the free ones the one claimed longest ago, so that a
// service restarted after a kill -9 does not get its predecessor's id.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "participant_ids.hpp"
#include "temp_dir.hpp"

namespace afeis::services {
namespace {

using testing::TempDir;

const auto kAny = [](int) { return true; };
constexpr int kDomain = 7;

// A child process that claims an id in `dir` (preferring `preferred`),
// writes it to the pipe, and waits for the parent to kill it.
struct Claimer {
  pid_t pid = -1;
  int id = -1;
  Claimer(const std::string& dir, int count, int preferred) {
    int fds[2];
    if (::pipe(fds) != 0) return;
    pid = ::fork();
    if (pid == 0) {
      ::close(fds[0]);
      ParticipantIds ids(dir, count);
      const auto got = ids.claim(kDomain, preferred, {}, kAny);
      const int v = got.ok() ? *got : -1;
      if (::write(fds[1], &v, sizeof v) != sizeof v) ::_exit(2);
      for (;;) ::pause();
    }
    ::close(fds[1]);
    if (::read(fds[0], &id, sizeof id) != sizeof id) id = -2;
    ::close(fds[0]);
  }
  void kill() {
    if (pid <= 0) return;
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    pid = -1;
  }
  ~Claimer() { kill(); }
};

// A slot a participant claimed an hour ago and no longer holds.
void claimed_an_hour_ago(const TempDir& dir, int id) {
  const std::string path = dir.write("afeis_participant_d" + std::to_string(kDomain) + "_" + std::to_string(id), "");
  timespec at[2];
  ::clock_gettime(CLOCK_REALTIME, &at[0]);
  at[0].tv_sec -= 3600;
  at[1] = at[0];
  ASSERT_EQ(::utimensat(AT_FDCWD, path.c_str(), at, 0), 0) << path;
}

TEST(ParticipantIdsTest, TheIdPreferredIfNeverClaimedThenTheNextNeverClaimedNotOneThisProcessHolds) {
  TempDir dir("participant_ids");
  ParticipantIds ids(dir.path(), 4);
  EXPECT_EQ(*ids.claim(kDomain, 1, {}, kAny), 1);
  EXPECT_EQ(*ids.claim(kDomain, 1, {1}, kAny), 2);
  EXPECT_EQ(*ids.claim(kDomain, 3, {1, 2}, kAny), 3);
  EXPECT_EQ(*ids.claim(kDomain, 3, {1, 2, 3}, kAny), 0);  // wraps around
  // Another domain's ports are others: its ids are claimed apart.
  EXPECT_EQ(*ids.claim(kDomain + 1, 1, {}, kAny), 1);
}

TEST(ParticipantIdsTest, AKilledProcesssIdIsTheLastAnotherGets) {
  TempDir dir("participant_ids");
  claimed_an_hour_ago(dir, 1);
  claimed_an_hour_ago(dir, 2);
  Claimer dead(dir.path(), 3, 0);
  ASSERT_EQ(dead.id, 0);
  dead.kill();  // as the tether test kills the interpreter
  // Its restart prefers the same id (its pid is the old one + 3 * k) and
  // gets the one claimed longest ago; the dead one's only when no other is free.
  ParticipantIds ids(dir.path(), 3);
  EXPECT_EQ(*ids.claim(kDomain, 0, {}, kAny), 1);
  EXPECT_EQ(*ids.claim(kDomain, 0, {1}, kAny), 2);
  EXPECT_EQ(*ids.claim(kDomain, 0, {1, 2}, kAny), 0);
  const auto none = ids.claim(kDomain, 0, {0, 1, 2}, kAny);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find(dir.path() + ": every one of the 3 participant ids of domain 7 is held"),
            std::string::npos)
      << none.error().message;
  // A participant of this process gone: its id is free again.
  EXPECT_EQ(*ids.claim(kDomain, 0, {0, 2}, kAny), 1);
}

TEST(ParticipantIdsTest, ALiveProcesssIdIsNeverClaimedUntilItDies) {
  TempDir dir("participant_ids");
  Claimer live(dir.path(), 2, 0);
  ASSERT_EQ(live.id, 0);
  ParticipantIds ids(dir.path(), 2);
  EXPECT_EQ(*ids.claim(kDomain, 0, {}, kAny), 1);
  EXPECT_FALSE(ids.claim(kDomain, 0, {1}, kAny).ok());
  live.kill();
  EXPECT_EQ(*ids.claim(kDomain, 0, {1}, kAny), 0);
}

TEST(ParticipantIdsTest, AnIdWhosePortsAreTakenIsSkipped) {
  TempDir dir("participant_ids");
  ParticipantIds ids(dir.path(), 4);
  EXPECT_EQ(*ids.claim(kDomain, 0, {}, [](int id) { return id != 0 && id != 1; }), 2);
}

TEST(ParticipantIdsTest, ADirectoryThatCannotHoldClaimsIsNamed) {
  TempDir dir("participant_ids");
  ParticipantIds ids(dir.file("missing"), 4);
  const auto id = ids.claim(kDomain, 0, {}, kAny);
  ASSERT_FALSE(id.ok());
  EXPECT_NE(id.error().message.find(dir.file("missing") + "/afeis_participant_d7.lock: cannot open"), std::string::npos)
      << id.error().message;
}

TEST(ParticipantIdsTest, AUdpPortBoundHereIsNotFree) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in at{};
  at.sin_family = AF_INET;
  at.sin_addr.s_addr = htonl(INADDR_ANY);
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&at), sizeof at), 0);
  socklen_t len = sizeof at;
  ASSERT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&at), &len), 0);
  EXPECT_FALSE(udp_port_free(ntohs(at.sin_port)));
  ::close(fd);
  EXPECT_FALSE(udp_port_free(0));
  EXPECT_FALSE(udp_port_free(70000));
}

}  // namespace
}  // namespace afeis::services
