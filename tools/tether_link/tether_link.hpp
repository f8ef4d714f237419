// A tether in userspace: two TUN devices, one in each of two network
// namespaces, and a thread that carries every IP packet from one to the
// other with loss, delay, a rate limit and cuts (docs/tether.md). The kernel
// here has no netem; this is the wire the tether tests impair.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "afeis/common/result.hpp"

namespace afeis::tether {

// One end of the link: a TUN device made in `netns` (a name under
// /run/netns, as `ip netns add` makes them) with the point-to-point address
// `address` whose peer is `peer` (dotted IPv4).
struct LinkEnd {
  std::string netns;
  std::string address;
  std::string peer;
  std::string device = "tether0";  // at most 15 characters
};

// What the link does to each packet, the same in both directions, each
// direction on its own (a full-duplex link).
struct Impairment {
  double loss = 0;                        // probability a packet is dropped, [0, 1]
  std::chrono::microseconds delay{0};     // one way, added to every packet
  std::uint64_t rate_bps = 0;             // [bit/s]; 0: no limit
  std::size_t queue_bytes = 64 * 1024;    // with a rate: a packet finding more waiting is dropped
  bool cut = false;                       // drop everything, what is in flight too
};

// Counters of one direction since the link opened.
struct DirectionStats {
  std::uint64_t packets = 0;    // read from the sending end
  std::uint64_t delivered = 0;  // written to the receiving end
  std::uint64_t lost = 0;       // dropped by `loss`
  std::uint64_t overflow = 0;   // dropped: the rate's queue was full
  std::uint64_t cut = 0;        // dropped while cut (new, or in flight at the cut)
  std::uint64_t bytes = 0;      // delivered [bytes]
};

struct LinkStats {
  DirectionStats a_to_b, b_to_a;
};

// "a→b 120 packets, 118 delivered (3.1 kB), 2 lost, 0 overflow, 0 cut; b→a ..."
std::string describe(const LinkStats& s);

// Checks an Impairment: loss within [0, 1], a delay within [0, 60 s], a
// queue of at least 1500 bytes. The error names the field.
Status check(const Impairment& i);

class TetherLink {
 public:
  // Makes both devices, brings them up with their addresses and starts
  // forwarding. `seed` drives the loss. Fails, naming the namespace and the
  // step, when a namespace does not exist, /dev/net/tun cannot be opened
  // (not root, no TUN), or a device or address cannot be set up; nothing is
  // left behind then. The calling thread's namespace is not changed.
  static Result<std::unique_ptr<TetherLink>> open(const LinkEnd& a, const LinkEnd& b, const Impairment& impairment,
                                                  std::uint64_t seed);
  // Stops forwarding and closes both devices (the kernel removes them).
  ~TetherLink();
  TetherLink(const TetherLink&) = delete;
  TetherLink& operator=(const TetherLink&) = delete;

  // Takes effect for the next packet read (and, for a cut, at once for
  // packets in flight). Fails for an impairment that check() refuses.
  Status set(const Impairment& impairment);
  Impairment impairment() const;
  // Shorthands for set() with only `cut` changed.
  void cut();
  void restore();

  LinkStats stats() const;

 private:
  TetherLink() = default;
  void run();

  int fd_a_ = -1, fd_b_ = -1, wake_ = -1;  // TUN devices; an eventfd that wakes the thread
  std::uint64_t seed_ = 0;
  mutable std::mutex mu_;
  Impairment impairment_;
  LinkStats stats_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace afeis::tether
