// The link emulator itself (tools/tether_link): UDP datagrams from one
// namespace to the other through its TUN devices, lost, delayed, cut and
// rate-limited as told, its counters agreeing. Needs root, like the hosts.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <gtest/gtest.h>

#include <thread>

#include "two_hosts.hpp"

namespace afeis::tether_test {
namespace {

// A UDP socket made inside namespace `ns` (it stays there), bound to
// `port` when given; -1 on failure.
int udp_socket_in(const std::string& ns, int port = 0) {
  int fd = -1;
  std::thread([&] {
    if (!enter_netns(ns).ok()) return;
    fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0 || port == 0) return;
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_ANY);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd);
      fd = -1;
    }
  }).join();
  return fd;
}

class TetherLinkTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(::geteuid(), 0u) << "the tether tests need root (network namespaces, TUN devices)";
    delete_stale_namespaces();
    const std::string pid = std::to_string(::getpid());
    auto a = Netns::create("afeis-veh-" + pid);
    auto b = Netns::create("afeis-top-" + pid);
    ASSERT_TRUE(a.ok() && b.ok());
    a_ = std::move(*a);
    b_ = std::move(*b);
    tether::Impairment im;
    im.delay = 50ms;
    auto link = tether::TetherLink::open({a_->name(), kVehicleAddress, kTopsideAddress},
                                         {b_->name(), kTopsideAddress, kVehicleAddress}, im, 7);
    ASSERT_TRUE(link.ok()) << link.error().message;
    link_ = std::move(*link);
    tx_ = udp_socket_in(a_->name());
    rx_ = udp_socket_in(b_->name(), 9000);
    ASSERT_GE(tx_, 0);
    ASSERT_GE(rx_, 0);
    to_.sin_family = AF_INET;
    to_.sin_port = htons(9000);
    ::inet_pton(AF_INET, kTopsideAddress, &to_.sin_addr);
  }
  void TearDown() override {
    for (int fd : {tx_, rx_}) {
      if (fd >= 0) ::close(fd);
    }
  }
  // Sends `n` datagrams in bursts of 50, each burst once the link has read
  // the last (the TUN device's queue holds 500 packets).
  void send(int n, std::size_t bytes = 100) {
    std::vector<char> payload(bytes, 'x');
    const std::uint64_t base = link_->stats().a_to_b.packets;
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(::sendto(tx_, payload.data(), payload.size(), 0, reinterpret_cast<sockaddr*>(&to_), sizeof to_),
                static_cast<ssize_t>(payload.size()));
      if (i % 50 == 49) {
        const std::uint64_t sent = base + static_cast<std::uint64_t>(i) + 1;
        afeis::testing::eventually([&] { return link_->stats().a_to_b.packets >= sent; }, 1s, 1ms);
      }
    }
  }
  // Receives until `n` datagrams came, less those the link counts as
  // dropped since `since` (a counter of a->b), or `timeout` passed; returns
  // how many came.
  int receive(int n, std::chrono::milliseconds timeout,
              std::uint64_t tether::DirectionStats::*dropped = nullptr, std::uint64_t since = 0) {
    int got = 0;
    char buf[2048];
    afeis::testing::eventually([&] {
      while (::recv(rx_, buf, sizeof buf, 0) > 0) ++got;
      const std::uint64_t gone = dropped ? link_->stats().a_to_b.*dropped - since : 0;
      return static_cast<std::uint64_t>(got) + gone >= static_cast<std::uint64_t>(n);
    }, timeout, 1ms);
    return got;
  }

  std::unique_ptr<Netns> a_, b_;
  std::unique_ptr<tether::TetherLink> link_;
  int tx_ = -1, rx_ = -1;
  sockaddr_in to_{};
};

TEST_F(TetherLinkTest, LosesDelaysCutsAndLimitsTheRateAsTold) {
  // 50 ms: not before.
  const auto sent_at = Clock::now();
  send(1);
  ASSERT_EQ(receive(1, 5s), 1);
  EXPECT_GE(Clock::now() - sent_at, 50ms);
  // And 30 % loss: about 700 of 1000 arrive.
  tether::Impairment lossy = link_->impairment();
  lossy.loss = 0.3;
  ASSERT_TRUE(link_->set(lossy).ok());
  const tether::LinkStats before = link_->stats();
  send(1000);
  const int got = receive(1000, 3s, &tether::DirectionStats::lost, before.a_to_b.lost);
  const tether::LinkStats after = link_->stats();
  EXPECT_GT(got, 620);
  EXPECT_LT(got, 780);
  const auto lost = after.a_to_b.lost - before.a_to_b.lost;
  const auto delivered = after.a_to_b.delivered - before.a_to_b.delivered;
  EXPECT_GE(after.a_to_b.packets - before.a_to_b.packets, 1000u);
  EXPECT_GE(lost + delivered, 1000u);
  EXPECT_GE(delivered, static_cast<std::uint64_t>(got));

  // Cut: nothing crosses, everything is counted as cut; restored: it flows.
  link_->cut();
  send(20);
  EXPECT_EQ(receive(1, 300ms), 0);
  EXPECT_GE(link_->stats().a_to_b.cut, 20u);
  tether::Impairment clean;
  clean.rate_bps = 1'000'000;
  ASSERT_TRUE(link_->set(clean).ok());  // not cut, no loss, no delay, 1 Mbit/s, a 64 KiB queue
  send(1);
  EXPECT_EQ(receive(1, 2s), 1);

  // 1 Mbit/s: 50 datagrams of 1000 bytes (1028 on the wire) take 0.41 s at
  // least; 100 at once overflow the 64 KiB queue.
  const auto start = Clock::now();
  send(50, 1000);
  EXPECT_EQ(receive(50, 5s), 50);
  EXPECT_GE(Clock::now() - start, 400ms);
  const auto overflow_before = link_->stats().a_to_b.overflow;
  send(100, 1000);
  receive(100, 2s, &tether::DirectionStats::overflow, overflow_before);
  EXPECT_GT(link_->stats().a_to_b.overflow, overflow_before);

  // A bad impairment is refused, naming the field.
  tether::Impairment bad;
  bad.loss = 1.5;
  const Status st = link_->set(bad);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.message().rfind("loss: ", 0), 0u) << st.message();
}

}  // namespace
}  // namespace afeis::tether_test
