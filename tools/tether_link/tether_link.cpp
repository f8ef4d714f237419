// The userspace tether: TUN devices made inside two namespaces, one thread
// forwarding between them (docs/tether.md).
#include "tether_link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <linux/if.h>
#include <linux/if_tun.h>
#include <poll.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <random>
#include <sstream>
#include <vector>

namespace afeis::tether {

namespace {

using Clock = std::chrono::steady_clock;

std::string sys_error(const std::string& what) { return what + ": " + std::strerror(errno); }

bool set_address(int sock, unsigned long request, const char* device, const std::string& dotted) {
  ifreq r{};
  std::strncpy(r.ifr_name, device, IFNAMSIZ - 1);
  sockaddr_in in{};
  in.sin_family = AF_INET;
  if (::inet_pton(AF_INET, dotted.c_str(), &in.sin_addr) != 1) {
    errno = EINVAL;
    return false;
  }
  std::memcpy(&r.ifr_addr, &in, sizeof in);
  return ::ioctl(sock, request, &r) == 0;
}

// On a thread of its own (setns changes the calling thread only): enters
// the namespace, makes the TUN device and sets it up. Returns its fd.
Result<int> make_device_in(const LinkEnd& end) {
  const std::string where = "tether link end in namespace '" + end.netns + "'";
  if (end.device.empty() || end.device.size() >= IFNAMSIZ) {
    return Error{where + ": device name '" + end.device + "' must have 1 to 15 characters"};
  }
  for (const std::string* a : {&end.address, &end.peer}) {
    in_addr probe{};
    if (::inet_pton(AF_INET, a->c_str(), &probe) != 1) return Error{where + ": '" + *a + "' is not an IPv4 address"};
  }
  const std::string ns_path = "/run/netns/" + end.netns;
  const int ns = ::open(ns_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (ns < 0) return Error{sys_error(where + ": cannot open " + ns_path)};
  const bool entered = ::setns(ns, CLONE_NEWNET) == 0;
  const int setns_errno = errno;
  ::close(ns);
  if (!entered) {
    errno = setns_errno;
    return Error{sys_error(where + ": cannot enter it (setns)")};
  }
  const int fd = ::open("/dev/net/tun", O_RDWR | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return Error{sys_error(where + ": cannot open /dev/net/tun")};
  ifreq r{};
  r.ifr_flags = IFF_TUN | IFF_NO_PI;
  std::strncpy(r.ifr_name, end.device.c_str(), IFNAMSIZ - 1);
  std::string failed;
  if (::ioctl(fd, TUNSETIFF, &r) != 0) failed = sys_error("cannot make TUN device '" + end.device + "'");
  const int sock = failed.empty() ? ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0) : -1;
  if (failed.empty() && sock < 0) failed = sys_error("socket");
  if (failed.empty() && !set_address(sock, SIOCSIFADDR, end.device.c_str(), end.address)) {
    failed = sys_error("cannot give " + end.device + " the address " + end.address);
  }
  if (failed.empty() && !set_address(sock, SIOCSIFDSTADDR, end.device.c_str(), end.peer)) {
    failed = sys_error("cannot give " + end.device + " the peer " + end.peer);
  }
  if (failed.empty()) {
    ifreq f{};
    std::strncpy(f.ifr_name, end.device.c_str(), IFNAMSIZ - 1);
    if (::ioctl(sock, SIOCGIFFLAGS, &f) != 0) {
      failed = sys_error("cannot read the flags of " + end.device);
    } else {
      f.ifr_flags = static_cast<short>(f.ifr_flags | IFF_UP | IFF_RUNNING);
      if (::ioctl(sock, SIOCSIFFLAGS, &f) != 0) failed = sys_error("cannot bring " + end.device + " up");
    }
  }
  if (sock >= 0) ::close(sock);
  if (!failed.empty()) {
    ::close(fd);
    return Error{where + ": " + failed};
  }
  return fd;
}

Result<int> make_device(const LinkEnd& end) {
  Result<int> out = Error{"not run"};
  std::thread t([&] { out = make_device_in(end); });
  t.join();
  return out;
}

// One direction of the wire: packets in order, each with the time it arrives.
struct Wire {
  struct Packet {
    Clock::time_point due;
    std::vector<char> bytes;
  };
  std::deque<Packet> in_flight;
  Clock::time_point free_at{};  // when the last queued packet has left the sender (with a rate)
};

}  // namespace

std::string describe(const LinkStats& s) {
  std::ostringstream out;
  auto one = [&](const char* name, const DirectionStats& d) {
    out << name << " " << d.packets << " packets, " << d.delivered << " delivered (" << d.bytes << " bytes), "
        << d.lost << " lost, " << d.overflow << " overflow, " << d.cut << " cut";
  };
  one("a->b", s.a_to_b);
  out << "; ";
  one("b->a", s.b_to_a);
  return out.str();
}

Status check(const Impairment& i) {
  if (!(i.loss >= 0 && i.loss <= 1)) return Error{"loss: " + std::to_string(i.loss) + " is outside [0, 1]"};
  if (i.delay.count() < 0 || i.delay > std::chrono::seconds(60)) {
    return Error{"delay: " + std::to_string(i.delay.count()) + " us is outside [0, 60 s]"};
  }
  if (i.queue_bytes < 1500) return Error{"queue: " + std::to_string(i.queue_bytes) + " bytes is less than 1500"};
  return Status::Ok();
}

Result<std::unique_ptr<TetherLink>> TetherLink::open(const LinkEnd& a, const LinkEnd& b, const Impairment& impairment,
                                                     std::uint64_t seed) {
  AFEIS_CHECK(check(impairment));
  std::unique_ptr<TetherLink> link(new TetherLink());
  link->impairment_ = impairment;
  link->seed_ = seed;
  AFEIS_TRY(fa, make_device(a));
  link->fd_a_ = *fa;
  AFEIS_TRY(fb, make_device(b));  // on failure the destructor closes a's device
  link->fd_b_ = *fb;
  link->wake_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (link->wake_ < 0) return Error{sys_error("tether link: eventfd")};
  TetherLink* raw = link.get();
  link->thread_ = std::thread([raw] { raw->run(); });
  return link;
}

TetherLink::~TetherLink() {
  stop_ = true;
  if (wake_ >= 0) {
    const std::uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = ::write(wake_, &one, sizeof one);
  }
  if (thread_.joinable()) thread_.join();
  for (int fd : {fd_a_, fd_b_, wake_}) {
    if (fd >= 0) ::close(fd);
  }
}

Status TetherLink::set(const Impairment& impairment) {
  AFEIS_CHECK(check(impairment));
  {
    std::lock_guard<std::mutex> lock(mu_);
    impairment_ = impairment;
  }
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_, &one, sizeof one);
  return Status::Ok();
}

Impairment TetherLink::impairment() const {
  std::lock_guard<std::mutex> lock(mu_);
  return impairment_;
}

void TetherLink::cut() {
  Impairment i = impairment();
  i.cut = true;
  (void)set(i);  // only `cut` changed: check() passed before
}

void TetherLink::restore() {
  Impairment i = impairment();
  i.cut = false;
  (void)set(i);
}

LinkStats TetherLink::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

void TetherLink::run() {
  std::mt19937_64 random(seed_);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Wire wires[2];  // 0: a -> b, 1: b -> a
  const int from[2] = {fd_a_, fd_b_};
  const int to[2] = {fd_b_, fd_a_};
  std::vector<char> buffer(65536);
  while (!stop_) {
    const Clock::time_point now = Clock::now();
    std::unique_lock<std::mutex> lock(mu_);
    const Impairment im = impairment_;
    DirectionStats* stats[2] = {&stats_.a_to_b, &stats_.b_to_a};
    // Deliver what is due; a cut loses what is in flight.
    int timeout_ms = -1;
    for (int d = 0; d < 2; ++d) {
      Wire& w = wires[d];
      if (im.cut) {
        stats[d]->cut += w.in_flight.size();
        w.in_flight.clear();
        w.free_at = now;
      }
      while (!w.in_flight.empty() && w.in_flight.front().due <= now) {
        const auto& p = w.in_flight.front().bytes;
        if (::write(to[d], p.data(), p.size()) == static_cast<ssize_t>(p.size())) {
          ++stats[d]->delivered;
          stats[d]->bytes += p.size();
        }
        w.in_flight.pop_front();
      }
      if (!w.in_flight.empty()) {
        const auto wait = std::chrono::ceil<std::chrono::milliseconds>(w.in_flight.front().due - now).count();
        const int ms = static_cast<int>(std::max<long long>(0, wait));
        timeout_ms = timeout_ms < 0 ? ms : std::min(timeout_ms, ms);
      }
    }
    lock.unlock();

    pollfd fds[3] = {{fd_a_, POLLIN, 0}, {fd_b_, POLLIN, 0}, {wake_, POLLIN, 0}};
    if (::poll(fds, 3, timeout_ms) < 0 && errno != EINTR) break;
    if (fds[2].revents & POLLIN) {
      std::uint64_t v = 0;
      [[maybe_unused]] const ssize_t n = ::read(wake_, &v, sizeof v);
    }
    lock.lock();
    const Impairment cur = impairment_;
    for (int d = 0; d < 2; ++d) {
      if (!(fds[d].revents & POLLIN)) continue;
      for (;;) {
        const ssize_t n = ::read(from[d], buffer.data(), buffer.size());
        if (n <= 0) break;  // EAGAIN: all read
        const Clock::time_point at = Clock::now();
        ++stats[d]->packets;
        if (cur.cut) {
          ++stats[d]->cut;
          continue;
        }
        if (cur.loss > 0 && uniform(random) < cur.loss) {
          ++stats[d]->lost;
          continue;
        }
        Wire& w = wires[d];
        Clock::time_point sent = at;  // when its last bit has left
        if (cur.rate_bps > 0) {
          const Clock::time_point start = std::max(at, w.free_at);
          const double waiting_bytes =
              std::chrono::duration<double>(start - at).count() * static_cast<double>(cur.rate_bps) / 8.0;
          if (waiting_bytes + static_cast<double>(n) > static_cast<double>(cur.queue_bytes)) {
            ++stats[d]->overflow;
            continue;
          }
          sent = start + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(static_cast<double>(n) * 8.0 /
                                                           static_cast<double>(cur.rate_bps)));
          w.free_at = sent;
        }
        w.in_flight.push_back({sent + cur.delay, std::vector<char>(buffer.begin(), buffer.begin() + n)});
      }
    }
  }
}

}  // namespace afeis::tether
