#include "node.hpp"
#include "log.hpp"
#include "participant_ids.hpp"
#include "serial_receive.hpp"
#include "trace.hpp"

#include <cstdio>
#include <cstdlib>
#include <set>

#include <unistd.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace afeis::services {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

std::string return_code_text(const ReturnCode_t& rc) {
  switch (rc()) {
    case ReturnCode_t::RETCODE_OK: return "ok";
    case ReturnCode_t::RETCODE_ERROR: return "error";
    case ReturnCode_t::RETCODE_UNSUPPORTED: return "unsupported";
    case ReturnCode_t::RETCODE_BAD_PARAMETER: return "bad parameter";
    case ReturnCode_t::RETCODE_PRECONDITION_NOT_MET: return "precondition not met";
    case ReturnCode_t::RETCODE_OUT_OF_RESOURCES: return "out of resources (history full)";
    case ReturnCode_t::RETCODE_NOT_ENABLED: return "not enabled";
    case ReturnCode_t::RETCODE_IMMUTABLE_POLICY: return "immutable policy";
    case ReturnCode_t::RETCODE_INCONSISTENT_POLICY: return "inconsistent policy";
    case ReturnCode_t::RETCODE_ALREADY_DELETED: return "already deleted";
    case ReturnCode_t::RETCODE_TIMEOUT: return "timeout (no room in the history within max_blocking_time)";
    case ReturnCode_t::RETCODE_NO_DATA: return "no data";
    case ReturnCode_t::RETCODE_ILLEGAL_OPERATION: return "illegal operation";
    case ReturnCode_t::RETCODE_NOT_ALLOWED_BY_SECURITY: return "not allowed by security";
  }
  return "return code " + std::to_string(rc());
}

// ---- ReaderBase -------------------------------------------------------

Error ReaderBase::take_error(const ReturnCode_t& rc) const {
  return Error{"reading " + reader_->get_topicdescription()->get_name() + ": " + return_code_text(rc)};
}

std::vector<ReaderEvent> ReaderBase::events() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<ReaderEvent> out;
  out.swap(events_);
  return out;
}

void ReaderBase::on_data_available(dds::DataReader*) { node_->wake(); }

void ReaderBase::on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& status) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ReaderEvent e;
    // Fast DDS moves a writer between two counts: alive and not alive. A
    // writer removed while not alive only leaves the not-alive count; that
    // is not a return (it used to be read as one: a dead vehicle came "back").
    if (status.alive_count_change > 0) {
      e.kind = ReaderEvent::Kind::kLivelinessGained;
    } else if (status.alive_count_change < 0) {
      e.kind = ReaderEvent::Kind::kLivelinessLost;
    } else if (status.not_alive_count_change < 0) {
      e.kind = ReaderEvent::Kind::kWriterRemoved;
    } else {
      return;  // nothing that concerns us changed
    }
    e.publication = status.last_publication_handle;
    events_.push_back(e);
  }
  node_->wake();
}

void ReaderBase::on_requested_deadline_missed(dds::DataReader*, const dds::RequestedDeadlineMissedStatus& status) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ReaderEvent e;
    e.kind = ReaderEvent::Kind::kDeadlineMissed;
    e.instance = status.last_instance_handle;
    events_.push_back(e);
  }
  node_->wake();
}

// ---- Node -------------------------------------------------------------

void add_security(const SecurityFiles& f, dds::DomainParticipantQos* qos) {
  auto& p = qos->properties().properties();
  auto set = [&p](const std::string& name, const std::string& value) { p.emplace_back(name, value); };
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set("dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + f.identity_ca);
  set("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + f.certificate);
  set("dds.sec.auth.builtin.PKI-DH.private_key", "file://" + f.private_key);
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set("dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + f.permissions_ca);
  set("dds.sec.access.builtin.Access-Permissions.governance", "file://" + f.governance);
  set("dds.sec.access.builtin.Access-Permissions.permissions", "file://" + f.permissions);
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

namespace {

// Participant ids (and so UDP ports and shared-memory ports): claimed among
// the host's participants (participant_ids.hpp) so that no two live ones
// ask Fast DDS for the same id and a service restarted after a kill -9 does
// not get the ports of the participant it replaces, which the others keep
// sending that participant's traffic to until its lease ends (docs/tether.md,
// "Secure discovery"). The process's n-th participant prefers (pid + n) mod
// kParticipantIds, and gets it unless claimed more recently than another
// free one. The profile's UDP transport sends to initial peers on as many
// ids (maxInitialPeersRange).
constexpr int kParticipantIds = 32;

std::int32_t next_participant_id(int domain, const dds::DomainParticipantQos& qos) {
  static std::atomic<int> created{0};
  const int preferred = (static_cast<int>(::getpid()) + created++) % kParticipantIds;
  // /dev/shm: where Fast DDS keeps its shared-memory ports, so shared by
  // every participant whose shared-memory ports could collide with ours.
  static ParticipantIds ids("/dev/shm", kParticipantIds);
  std::set<int> in_use_here;
  for (const auto* p : dds::DomainParticipantFactory::get_instance()->lookup_participants(
           static_cast<dds::DomainId_t>(domain))) {
    in_use_here.insert(p->get_qos().wire_protocol().participant_id);
  }
  const auto& port = qos.wire_protocol().port;
  const auto usable = [&](int id) {
    const int base = static_cast<int>(port.portBase + port.domainIDGain * static_cast<std::uint32_t>(domain) +
                                      port.participantIDGain * static_cast<std::uint32_t>(id));
    return udp_port_free(base + static_cast<int>(port.offsetd1)) &&
           udp_port_free(base + static_cast<int>(port.offsetd3));
  };
  const auto id = ids.claim(domain, preferred, in_use_here, usable);
  if (!id.ok()) {
    // Fast DDS moves it on if its ports are taken, as before the claims.
    log_warn(id.error().message + "; asking Fast DDS for participant id " + std::to_string(preferred));
    return preferred;
  }
  if (trace_enabled()) {
    std::fprintf(stderr, "[dds-trace pid %d] participant id %d of domain %d (preferred %d)\n",
                 static_cast<int>(::getpid()), *id, domain, preferred);
  }
  return *id;
}

}  // namespace

Result<std::unique_ptr<Node>> Node::create(const CommonOptions& options, const std::string& name) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  static std::mutex load_mutex;
  static std::set<std::string> loaded;
  {
    std::lock_guard<std::mutex> lock(load_mutex);
    if (loaded.count(options.profiles) == 0) {
      if (factory->load_XML_profiles_file(options.profiles) != ReturnCode_t::RETCODE_OK) {
        return Error{options.profiles + ": Fast DDS could not load this QoS profile file"};
      }
      loaded.insert(options.profiles);
    }
  }
  dds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("afeis.participant", qos) != ReturnCode_t::RETCODE_OK) {
    return Error{options.profiles + ": no participant profile 'afeis.participant'"};
  }
  qos.name(name);
  if (options.security) add_security(*options.security, &qos);
  // Two workarounds of Fast DDS 2.9.1 faults (docs/tether.md, "Secure
  // discovery"); the variables put the faults back, to see them again.
  if (std::getenv("AFEIS_NO_SERIAL_RECEIVE") == nullptr) serialize_receive(&qos);
  // Claimed and created under one lock: another thread's claim releases
  // this process's claims of ids no participant of it has yet.
  static std::mutex claim_mutex;
  std::unique_lock<std::mutex> claiming(claim_mutex, std::defer_lock);
  if (qos.wire_protocol().participant_id < 0 && std::getenv("AFEIS_AUTO_PARTICIPANT_ID") == nullptr) {
    claiming.lock();
    qos.wire_protocol().participant_id = next_participant_id(options.domain, qos);
  }
  std::unique_ptr<Node> node(new Node());
  node->name_ = name;
  // The writers' match statuses reach the participant's listener (no writer
  // has a listener of its own); with AFEIS_DDS_TRACE the readers' too (their
  // masks leave them out).
  const bool trace = trace_enabled();
  node->listener_ = std::make_unique<ParticipantListener>(name, trace);
  dds::StatusMask mask = dds::StatusMask::publication_matched();
  if (trace) mask << dds::StatusMask::subscription_matched();
  node->participant_ =
      factory->create_participant(static_cast<dds::DomainId_t>(options.domain), qos, node->listener_.get(), mask);
  if (node->participant_ == nullptr) {
    if (options.security) {
      // Fast DDS logs its reason (a certificate not of the Identity CA, a
      // document whose signature does not verify) on stderr just before.
      return Error{"cannot create a secure DDS participant on domain " + std::to_string(options.domain) +
                   " with identity " + options.security->certificate +
                   ": its certificate, key, permissions or the governance do not verify (Fast DDS's reason above)"};
    }
    return Error{"cannot create a DDS participant on domain " + std::to_string(options.domain) +
                 " with profile 'afeis.participant' of " + options.profiles};
  }
  node->publisher_ = node->participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  node->subscriber_ = node->participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (node->publisher_ == nullptr || node->subscriber_ == nullptr) {
    return Error{"cannot create a DDS publisher or subscriber"};
  }
  return node;
}

std::vector<std::string> Node::matched_reader_names(const dds::DataWriter* w) const {
  return listener_->matched_reader_names(w->guid());
}

Node::~Node() {
  if (participant_ == nullptr) return;
  participant_->set_listener(nullptr);
  for (auto* r : readers_) {
    r->set_listener(nullptr);
    subscriber_->delete_datareader(r);
  }
  for (auto* w : writers_) publisher_->delete_datawriter(w);
  participant_->delete_publisher(publisher_);
  participant_->delete_subscriber(subscriber_);
  for (auto& [name, t] : topics_) participant_->delete_topic(t);
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

Result<std::string> Node::register_type(dds::TopicDataType* type) {
  dds::TypeSupport support(type);
  const std::string name = support.get_type_name();
  if (types_.count(name) != 0) return name;
  // Known Fast DDS 2.9.1 issue: announcing TypeObjects breaks interop with
  // Cyclone DDS and crashes the discovery server on sequences of structs.
  // fastddsgen runs without -typeobject, so there are none to announce; this
  // keeps it so should the generator's options ever change.
  support->auto_fill_type_information(false);
  support->auto_fill_type_object(false);
  if (support.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    return Error{"cannot register DDS type " + name};
  }
  types_.emplace(name, support);
  return name;
}

Result<dds::Topic*> Node::make_topic(const std::string& topic_name, const std::string& type) {
  if (auto it = topics_.find(topic_name); it != topics_.end()) return it->second;
  dds::Topic* t = participant_->create_topic(topic_name, type, dds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) return Error{"cannot create DDS topic " + topic_name + " of type " + type};
  topics_.emplace(topic_name, t);
  return t;
}

Result<dds::DataWriter*> Node::make_writer(dds::Topic* t, const std::string& profile) {
  dds::DataWriter* w = publisher_->create_datawriter_with_profile(t, profile);
  if (w == nullptr) {
    return Error{"cannot create a DDS writer on " + t->get_name() + " with profile '" + profile +
                 "' (is it in the profile file?)"};
  }
  writers_.push_back(w);
  return w;
}

Status Node::attach_reader(dds::Topic* t, const std::string& profile, ReaderBase* r) {
  dds::DataReader* reader = subscriber_->create_datareader_with_profile(
      t, profile, r,
      dds::StatusMask::data_available() << dds::StatusMask::liveliness_changed()
                                       << dds::StatusMask::requested_deadline_missed());
  if (reader == nullptr) {
    return Error{"cannot create a DDS reader on " + t->get_name() + " with profile '" + profile +
                 "' (is it in the profile file?)"};
  }
  r->reader_ = reader;
  readers_.push_back(reader);
  return Status::Ok();
}

void Node::wait(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(wake_mutex_);
  wake_cv_.wait_for(lock, timeout, [this] { return woken_; });
  woken_ = false;
}

void Node::wake() {
  {
    std::lock_guard<std::mutex> lock(wake_mutex_);
    woken_ = true;
  }
  wake_cv_.notify_all();
}

}  // namespace afeis::services
