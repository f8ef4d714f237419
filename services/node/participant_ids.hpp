// Participant ids (and so a participant's UDP and shared-memory ports) that
// no live participant of the machine holds and that no participant held
// recently: a service restarted after a kill -9 must not get the ports its
// dead predecessor had, which the others keep sending that one's traffic to
// for its lease (docs/tether.md, "Secure discovery"). Fast DDS 2.9.1 itself
// moves a participant whose ports are taken on to the next id's, which may be
// a dead one's; so an id is claimed here, among the machine's participants,
// before Fast DDS is asked for it.
//
// The claims are files in one directory that every participant sharing the
// machine's shared memory can reach (/dev/shm: the shared-memory ports are
// per machine, not per network namespace): <dir>/afeis_participant_d<domain>_<id>,
// flock()ed by the process whose participant has the id for as long as it
// has it (the kernel drops the lock when the process dies, however it dies),
// its modification time the moment it was last claimed.
#pragma once

#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <utility>

#include "afeis/common/result.hpp"

namespace afeis::services {

class ParticipantIds {
 public:
  // Ids 0..count-1, claimed in `dir`.
  ParticipantIds(std::string dir, int count) : dir_(std::move(dir)), count_(count) {}
  ~ParticipantIds();
  ParticipantIds(const ParticipantIds&) = delete;
  ParticipantIds& operator=(const ParticipantIds&) = delete;

  // Claims an id for a new participant of `domain`: of the ids no live
  // process holds and `usable` accepts, the one claimed longest ago (never
  // claimed first; among those, the first from `preferred` on). This
  // process's claims on `domain` for ids not in `in_use_here` (its
  // participants that still exist) are released first. Fails naming the
  // directory when it cannot claim there, or when every id is held.
  Result<int> claim(int domain, int preferred, const std::set<int>& in_use_here,
                    const std::function<bool(int)>& usable);

 private:
  std::string slot(int domain, int id) const;
  std::string dir_;
  int count_;
  std::mutex mu_;
  std::map<std::pair<int, int>, int> held_;  // (domain, id) -> the locked file
};

// Whether UDP port `port` can be bound here (in this network namespace): a
// look for the ports of participants that claim no id here (Fast DDS's own
// tools, or a service run with AFEIS_AUTO_PARTICIPANT_ID).
bool udp_port_free(int port);

}  // namespace afeis::services
