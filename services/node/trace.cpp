#include "trace.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <unistd.h>

#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDescription.hpp>

namespace afeis::services {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {
std::string guid_text(const rtps::GUID_t& g) {
  std::ostringstream s;
  s << g;
  return s.str();
}
std::string handle_text(const dds::InstanceHandle_t& h) {
  rtps::GUID_t g;
  rtps::iHandle2GUID(g, h);
  return guid_text(g);
}
}  // namespace

bool trace_enabled() {
  const char* trace = std::getenv("AFEIS_DDS_TRACE");
  if (trace == nullptr) return false;
  // AFEIS_DDS_TRACE=2: Fast DDS's warnings too (its info is compiled out of Debian's build).
  if (std::string(trace) == "2") eprosima::fastdds::dds::Log::SetVerbosity(eprosima::fastdds::dds::Log::Kind::Warning);
  return true;
}

void ParticipantListener::line(const std::string& text) {
  if (!print_) return;
  const double t = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  std::fprintf(stderr, "[dds-trace %.3f %s pid %d] %s\n", t, name_.c_str(), static_cast<int>(::getpid()), text.c_str());
}

std::vector<std::string> ParticipantListener::matched_reader_names(const rtps::GUID_t& w) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out;
  auto it = matched_.find(w);
  if (it == matched_.end()) return out;
  for (const auto& reader : it->second) {
    auto name = names_.find(reader.guidPrefix);
    out.push_back(name == names_.end() ? std::string() : name->second);
  }
  return out;
}

void ParticipantListener::on_participant_discovery(dds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) {
  using Info = rtps::ParticipantDiscoveryInfo;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (info.status == Info::DISCOVERED_PARTICIPANT || info.status == Info::CHANGED_QOS_PARTICIPANT) {
      names_[info.info.m_guid.guidPrefix] = info.info.m_participantName.to_string();
    } else {
      names_.erase(info.info.m_guid.guidPrefix);
    }
  }
  const char* what = info.status == Info::DISCOVERED_PARTICIPANT ? "discovered"
                     : info.status == Info::CHANGED_QOS_PARTICIPANT ? "changed"
                     : info.status == Info::REMOVED_PARTICIPANT     ? "removed"
                                                                    : "dropped";
  line(std::string("participant ") + what + " " + guid_text(info.info.m_guid) + " '" +
       info.info.m_participantName.to_string() + "'");
}

void ParticipantListener::onParticipantAuthentication(dds::DomainParticipant*, rtps::ParticipantAuthenticationInfo&& info) {
  line(std::string("participant ") +
       (info.status == rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT ? "authorized " : "UNAUTHORIZED ") +
       guid_text(info.guid));
}

void ParticipantListener::on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) {
  static const char* kinds[] = {"discovered", "changed", "removed"};
  line(std::string("remote reader ") + kinds[static_cast<int>(info.status) % 3] + " " + guid_text(info.info.guid()) +
       " " + info.info.topicName().to_string());
}

void ParticipantListener::on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) {
  static const char* kinds[] = {"discovered", "changed", "removed"};
  line(std::string("remote writer ") + kinds[static_cast<int>(info.status) % 3] + " " + guid_text(info.info.guid()) +
       " " + info.info.topicName().to_string());
}

void ParticipantListener::on_publication_matched(dds::DataWriter* w, const dds::PublicationMatchedStatus& s) {
  {
    rtps::GUID_t reader;
    rtps::iHandle2GUID(reader, s.last_subscription_handle);
    std::lock_guard<std::mutex> lock(mutex_);
    if (s.current_count_change > 0) {
      matched_[w->guid()].insert(reader);
    } else if (s.current_count_change < 0) {
      matched_[w->guid()].erase(reader);
    }
  }
  line("writer " + guid_text(w->guid()) + " " + w->get_topic()->get_name() + " matched " +
       std::to_string(s.current_count) + " (" + (s.current_count_change > 0 ? "+" : "-") + " " +
       handle_text(s.last_subscription_handle) + ")");
}

void ParticipantListener::on_subscription_matched(dds::DataReader* r, const dds::SubscriptionMatchedStatus& s) {
  line("reader " + guid_text(r->guid()) + " " + r->get_topicdescription()->get_name() + " matched " +
       std::to_string(s.current_count) + " (" + (s.current_count_change > 0 ? "+" : "-") + " " +
       handle_text(s.last_publication_handle) + ")");
}

}  // namespace afeis::services
