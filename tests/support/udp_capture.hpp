// The wire under a DDS test: every IPv4 UDP datagram that crosses the
// loopback interface, captured with an AF_PACKET socket (root: CAP_NET_RAW,
// as CI runs), and sent again byte for byte. Participants on one host that
// do not share memory talk UDP over `lo`, also to the host's own addresses.
// And the UDP ports a process has bound (/proc), to tell whose datagrams are whose.
#pragma once

#include <arpa/inet.h>
#include <dirent.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace afeis::testing {

// Fast DDS's UDP ports on domain `d` (the RTPS 2.x formula with its default
// parameters PB 7400, DG 250, PG 2, d0 0, d1 10, d2 1, d3 11), for a
// participant of id `i`: multicast discovery PB + DG*d (+ d0), multicast user
// data + d2; unicast discovery PB + DG*d + d1 + PG*i, unicast user data
// + d3 + PG*i. Ids count per process and a port in use moves on by PG, so a
// participant's actual ports are read from the system (udp_ports_of).
inline int rtps_port_base(int domain) { return 7400 + 250 * domain; }
// A participant's own port on `domain` (not one of the two multicast ports).
inline bool rtps_unicast(int port, int domain) {
  const int offset = port - rtps_port_base(domain);
  return offset >= 10 && offset < 250;
}
// A participant's user-data port on `domain` (not its discovery port).
inline bool rtps_user_unicast(int port, int domain) {
  return rtps_unicast(port, domain) && (port - rtps_port_base(domain)) % 2 == 1;
}

// One datagram as it went: its destination and its UDP payload.
struct Datagram {
  in_addr address{};  // destination
  std::uint16_t port = 0;
  std::string payload;
};

// Captures, on its own thread from construction to stop(), the datagrams to
// ports [first_port, last_port] seen on `lo` (each once: the loopback's
// outgoing copy is skipped). error() is empty, or says why nothing is captured.
class UdpCapture {
 public:
  UdpCapture(int first_port, int last_port) : first_(first_port), last_(last_port) {
    fd_ = ::socket(AF_PACKET, SOCK_DGRAM, htons(ETH_P_IP));
    if (fd_ < 0) {
      error_ = std::string("socket(AF_PACKET): ") + std::strerror(errno) + " (capturing needs root, as CI runs)";
      return;
    }
    // Large enough that a burst (a secure handshake, certificates and all) waits for the thread.
    const int buffer = 8 << 20;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &buffer, sizeof buffer);
    sockaddr_ll where{};
    where.sll_family = AF_PACKET;
    where.sll_protocol = htons(ETH_P_IP);
    where.sll_ifindex = static_cast<int>(::if_nametoindex("lo"));
    if (where.sll_ifindex == 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&where), sizeof where) != 0) {
      error_ = std::string("binding the capture to lo: ") + std::strerror(errno);
      return;
    }
    thread_ = std::thread([this] { run(); });
  }
  ~UdpCapture() { stop(); }
  UdpCapture(const UdpCapture&) = delete;
  UdpCapture& operator=(const UdpCapture&) = delete;

  const std::string& error() const { return error_; }

  // Stops capturing; what was captured, in order. Later calls return the same.
  const std::vector<Datagram>& stop() {
    if (thread_.joinable()) {
      stopping_ = true;
      thread_.join();
      tpacket_stats stats{};
      socklen_t n = sizeof stats;
      if (::getsockopt(fd_, SOL_PACKET, PACKET_STATISTICS, &stats, &n) == 0) dropped_ = stats.tp_drops;
    }
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    return captured_;
  }
  // Packets the kernel dropped because the capture fell behind (after stop()).
  unsigned dropped() const { return dropped_; }
  // IP fragments seen (not reassembled; none are expected on lo, whose MTU is 64 KiB).
  int fragments() const { return fragments_; }

 private:
  void run() {
    std::vector<unsigned char> buf(70000);
    while (!stopping_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      sockaddr_ll from{};
      socklen_t len = sizeof from;
      const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (n <= 0 || from.sll_pkttype == PACKET_OUTGOING) continue;
      take(buf.data(), static_cast<std::size_t>(n));
    }
  }
  void take(const unsigned char* p, std::size_t n) {
    if (n < sizeof(iphdr)) return;
    iphdr ip;
    std::memcpy(&ip, p, sizeof ip);
    const std::size_t ihl = ip.ihl * 4u;
    if (ip.version != 4 || ip.protocol != IPPROTO_UDP || n < ihl + sizeof(udphdr)) return;
    if ((ntohs(ip.frag_off) & 0x3fff) != 0) {  // MF set or an offset: a fragment
      ++fragments_;
      return;
    }
    udphdr udp;
    std::memcpy(&udp, p + ihl, sizeof udp);
    const int port = ntohs(udp.dest);
    const std::size_t size = ntohs(udp.len);
    if (port < first_ || port > last_ || size < sizeof udp || ihl + size > n) return;
    Datagram d;
    d.address.s_addr = ip.daddr;
    d.port = static_cast<std::uint16_t>(port);
    d.payload.assign(reinterpret_cast<const char*>(p + ihl + sizeof udp), size - sizeof udp);
    captured_.push_back(std::move(d));
  }

  int first_, last_;
  int fd_ = -1;
  std::string error_;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  std::vector<Datagram> captured_;  // the thread's until stop()
  unsigned dropped_ = 0;
  int fragments_ = 0;
};

// Sends each datagram again, byte for byte, to its own address and port,
// from a new socket. Returns an empty string, or what failed.
inline std::string replay(const std::vector<Datagram>& datagrams) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return std::string("socket: ") + std::strerror(errno);
  std::string error;
  for (const Datagram& d : datagrams) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr = d.address;
    to.sin_port = htons(d.port);
    const ssize_t sent = ::sendto(fd, d.payload.data(), d.payload.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
    if (sent != static_cast<ssize_t>(d.payload.size())) {
      error = std::string("sendto ") + ::inet_ntoa(d.address) + ":" + std::to_string(d.port) + ": " + std::strerror(errno);
      break;
    }
  }
  ::close(fd);
  return error;
}

// The IPv4 UDP ports process `pid` has bound: its socket inodes
// (/proc/PID/fd) looked up in the UDP table of its network namespace.
inline std::set<int> udp_ports_of(int pid) {
  const std::string proc = "/proc/" + std::to_string(pid);
  std::set<std::string> inodes;
  if (DIR* dir = ::opendir((proc + "/fd").c_str())) {
    while (const dirent* e = ::readdir(dir)) {
      char target[64] = {};
      const ssize_t n = ::readlink((proc + "/fd/" + e->d_name).c_str(), target, sizeof target - 1);
      const std::string t(target, n > 0 ? static_cast<std::size_t>(n) : 0);
      if (t.rfind("socket:[", 0) == 0) inodes.insert(t.substr(8, t.size() - 9));
    }
    ::closedir(dir);
  }
  std::set<int> ports;
  std::ifstream table(proc + "/net/udp");
  std::string line;
  std::getline(table, line);  // the heading
  while (std::getline(table, line)) {
    // sl local_address rem_address st tx_queue:rx_queue tr:tm->when retrnsmt uid timeout inode ...
    std::istringstream fields(line);
    std::string sl, local, remote, st, queues, timer, retransmits, uid, timeout, inode;
    fields >> sl >> local >> remote >> st >> queues >> timer >> retransmits >> uid >> timeout >> inode;
    const auto colon = local.find(':');
    if (colon != std::string::npos && inodes.count(inode) > 0) ports.insert(std::stoi(local.substr(colon + 1), nullptr, 16));
  }
  return ports;
}

}  // namespace afeis::testing
