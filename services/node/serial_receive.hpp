// The participant's transports with one receive lock: Fast DDS 2.9.1 runs
// each locator's receive thread (SHM unicast, UDP unicast, UDP multicast)
// into the SecurityManager at once, and the SecurityManager matches a newly
// discovered or authorized participant's builtin secure endpoints through
// one temporary proxy object per participant, unlocked
// (match_builtin_endpoints, match_builtin_key_exchange_endpoints). Two remote
// participants discovered in the same millisecond on two threads overwrite
// each other's: one of them is matched twice, the other never, and its
// handshake or key tokens are dropped for good (docs/tether.md, "Secure
// discovery: a race in Fast DDS 2.9.1"; fixed upstream in Fast DDS 2.10 by
// eProsima/Fast-DDS#3362). Wrapping every transport in a chaining transport
// whose receive() holds one mutex per participant makes those calls one at a
// time.
#pragma once

#include <memory>
#include <mutex>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace afeis::services {

// Replaces each SHM and UDPv4 descriptor of `qos`'s user transports by one
// that builds the same transport behind a receive lock shared by all of them
// (a fresh lock: one per call, so one per participant). Others stay as they are.
void serialize_receive(eprosima::fastdds::dds::DomainParticipantQos* qos);

}  // namespace afeis::services
