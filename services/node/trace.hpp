// AFEIS_DDS_TRACE=1 (docs/dds.md): a participant listener that prints each
// discovery, authentication and match event of Fast DDS on stderr with the
// time (seconds since the epoch: lines of several processes merge in order)
// and the process, for diagnosing slow or stalled (secure) discovery.
// AFEIS_DDS_TRACE=2 also turns on Fast DDS's own warnings.
#pragma once

#include <string>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

namespace afeis::services {

// Whether AFEIS_DDS_TRACE is set (and with 2, Fast DDS's warnings are on).
bool trace_enabled();

class TraceListener : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit TraceListener(std::string name) : name_(std::move(name)) {}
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
};

}  // namespace afeis::services
