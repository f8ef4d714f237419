#include "participant_ids.hpp"

#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <optional>
#include <tuple>

namespace afeis::services {

ParticipantIds::~ParticipantIds() {
  for (const auto& [slot, fd] : held_) ::close(fd);
}

std::string ParticipantIds::slot(int domain, int id) const {
  return dir_ + "/afeis_participant_d" + std::to_string(domain) + "_" + std::to_string(id);
}

Result<int> ParticipantIds::claim(int domain, int preferred, const std::set<int>& in_use_here,
                                  const std::function<bool(int)>& usable) {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto it = held_.begin(); it != held_.end();) {
    if (it->first.first == domain && in_use_here.count(it->first.second) == 0) {
      ::close(it->second);
      it = held_.erase(it);
    } else {
      ++it;
    }
  }
  // One process of the machine picks at a time: between its look at a slot
  // and its claim nobody else takes that slot.
  const std::string guard_path = dir_ + "/afeis_participant_d" + std::to_string(domain) + ".lock";
  const int guard = ::open(guard_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (guard < 0) return Error{guard_path + ": cannot open to claim a participant id: " + std::strerror(errno)};
  ::fchmod(guard, 0666);  // the services may run as several users; may fail when another owns it
  if (::flock(guard, LOCK_EX) != 0) {
    const int err = errno;
    ::close(guard);
    return Error{guard_path + ": cannot lock to claim a participant id: " + std::strerror(err)};
  }

  // The best so far: (never claimed, the oldest claim, nearest after `preferred`).
  std::optional<std::tuple<bool, timespec, int>> best;
  const auto better = [](const std::tuple<bool, timespec, int>& a, const std::tuple<bool, timespec, int>& b) {
    const auto& [a_never, a_at, a_k] = a;
    const auto& [b_never, b_at, b_k] = b;
    if (a_never != b_never) return a_never;
    if (!a_never && (a_at.tv_sec != b_at.tv_sec || a_at.tv_nsec != b_at.tv_nsec)) {
      return a_at.tv_sec != b_at.tv_sec ? a_at.tv_sec < b_at.tv_sec : a_at.tv_nsec < b_at.tv_nsec;
    }
    return a_k < b_k;
  };
  for (int k = 0; k < count_; ++k) {
    const int id = ((preferred + k) % count_ + count_) % count_;
    if (held_.count({domain, id}) != 0) continue;
    // Opened without O_CREAT: a look must not make a slot look claimed now.
    const int fd = ::open(slot(domain, id).c_str(), O_RDONLY | O_CLOEXEC);
    std::tuple<bool, timespec, int> candidate{true, timespec{}, k};
    if (fd >= 0) {
      struct stat st {};
      const bool live = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
      const bool stated = ::fstat(fd, &st) == 0;
      ::close(fd);  // drops the lock taken to look
      if (live || !stated) continue;
      candidate = {false, st.st_mtim, k};
    } else if (errno != ENOENT) {
      continue;
    }
    if (!usable(id)) continue;
    if (!best || better(candidate, *best)) best = candidate;
  }

  Result<int> out = Error{dir_ + ": every one of the " + std::to_string(count_) + " participant ids of domain " +
                          std::to_string(domain) + " is held by a live participant or its ports are taken"};
  if (best) {
    const int id = ((preferred + std::get<2>(*best)) % count_ + count_) % count_;
    const std::string path = slot(domain, id);
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) {
      out = Error{path + ": cannot open to claim participant id " + std::to_string(id) + ": " + std::strerror(errno)};
    } else if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      out = Error{path + ": cannot lock to claim participant id " + std::to_string(id) + ": " + std::strerror(errno)};
      ::close(fd);
    } else {
      ::fchmod(fd, 0666);
      ::futimens(fd, nullptr);  // the moment of the claim
      held_[{domain, id}] = fd;
      out = id;
    }
  }
  ::close(guard);
  return out;
}

bool udp_port_free(int port) {
  if (port <= 0 || port > 65535) return false;
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return true;  // no look possible: Fast DDS moves the participant on if it is taken
  sockaddr_in at{};
  at.sin_family = AF_INET;
  at.sin_addr.s_addr = htonl(INADDR_ANY);
  at.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool free = ::bind(fd, reinterpret_cast<const sockaddr*>(&at), sizeof at) == 0;
  ::close(fd);
  return free;
}

}  // namespace afeis::services
