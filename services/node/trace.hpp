// Every node's participant listener. It keeps which participants (by name)
// have a reader matched to each of the node's writers, and with
// AFEIS_DDS_TRACE=1 (docs/dds.md) it prints each discovery, authentication
// and match event of Fast DDS on stderr with the time (seconds since the
// epoch: lines of several processes merge in order) and the process, for
// diagnosing slow or stalled (secure) discovery. AFEIS_DDS_TRACE=2 also
// turns on Fast DDS's own warnings.
#pragma once

#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/common/Guid.h>

namespace afeis::services {

// Whether AFEIS_DDS_TRACE is set (and with 2, Fast DDS's warnings are on).
bool trace_enabled();

class ParticipantListener : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  // `print`: trace on stderr (trace_enabled()); the bookkeeping is always kept.
  ParticipantListener(std::string name, bool print) : name_(std::move(name)), print_(print) {}

  // The names of the participants with a reader matched to writer `w` now
  // (a participant whose name is not known yet counts as "").
  std::vector<std::string> matched_reader_names(const eprosima::fastrtps::rtps::GUID_t& w) const;

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  void on_publication_matched(eprosima::fastdds::dds::DataWriter* w,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override;
  void on_subscription_matched(eprosima::fastdds::dds::DataReader* r,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override;

 private:
  void line(const std::string& text);
  std::string name_;
  bool print_;
  mutable std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GuidPrefix_t, std::string> names_;  // discovered participants
  std::map<eprosima::fastrtps::rtps::GUID_t, std::set<eprosima::fastrtps::rtps::GUID_t>> matched_;  // writer → readers
};

}  // namespace afeis::services
