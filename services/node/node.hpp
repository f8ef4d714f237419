// The DDS side every service shares: one participant per process built from
// the QoS profile file, typed writers and readers opened from a topic
// descriptor (topics.hpp) whose QoS is the profile named after the topic, and
// a wake-up that any reader event triggers so a service's loop sleeps until
// there is work. Fast DDS return codes are translated here, once.
//
// Only service shells include this (and Fast DDS); libraries and service
// cores never do.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/core/status/DeadlineMissedStatus.hpp>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "afeis/common/result.hpp"
#include "log.hpp"
#include "options.hpp"
#include "topics.hpp"
#include "trace.hpp"

namespace afeis::services {

class Node;

// What a reader heard besides data: a writer lost or regained liveliness, or
// an instance missed its deadline. `publication` / `instance` identify it;
// readers map them to keys through the samples they took (ReaderBase::key_of).
struct ReaderEvent {
  enum class Kind {
    kLivelinessLost,    // an alive writer stopped asserting its liveliness (or left while alive)
    kLivelinessGained,  // a writer is alive: it wrote (or asserted) again
    kWriterRemoved,     // a writer that was not alive is gone for good (its participant left
                        // or its lease ran out): it does not come back; a new one is announced anew
    kDeadlineMissed,
  };
  Kind kind = Kind::kLivelinessLost;
  eprosima::fastdds::dds::InstanceHandle_t publication;  // liveliness
  eprosima::fastdds::dds::InstanceHandle_t instance;     // deadline
};

// The untyped part of a reader: its listener and events.
class ReaderBase : public eprosima::fastdds::dds::DataReaderListener {
 public:
  explicit ReaderBase(Node* node) : node_(node) {}
  // Events since the last call.
  std::vector<ReaderEvent> events();

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader* reader,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& status) override;
  void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader* reader,
                                    const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& status) override;

 protected:
  // "reading TOPIC: WHY" for a failed take.
  Error take_error(const eprosima::fastrtps::types::ReturnCode_t& rc) const;

  Node* node_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::vector<ReaderEvent> events_;
  friend class Node;
};

// A typed reader; T is the IDL type (afeis::msg::Program, ...).
template <typename T>
class Reader : public ReaderBase {
 public:
  using ReaderBase::ReaderBase;
  // Takes every available sample; calls f(sample, info) for each valid one.
  // Returns how many it passed on: 0 is "no data", not an error. An error is
  // a failure of the reader itself (named with the topic); the samples
  // passed on before it stay passed on.
  template <typename F>
  [[nodiscard]] Result<int> take(F&& f) {
    int n = 0;
    T sample;
    eprosima::fastdds::dds::SampleInfo info;
    for (;;) {
      const auto rc = reader_->take_next_sample(&sample, &info);
      if (rc == eprosima::fastrtps::types::ReturnCode_t::RETCODE_NO_DATA) return n;
      if (rc != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return take_error(rc);
      if (!info.valid_data) continue;
      f(static_cast<const T&>(sample), static_cast<const eprosima::fastdds::dds::SampleInfo&>(info));
      ++n;
    }
  }
  eprosima::fastdds::dds::DataReader* raw() const { return reader_; }
};

// Fast DDS's return code as words ("timeout", "out of resources", ...).
std::string return_code_text(const eprosima::fastrtps::types::ReturnCode_t& rc);

// A typed writer.
template <typename T>
class Writer {
 public:
  explicit Writer(eprosima::fastdds::dds::DataWriter* w) : writer_(w) {}
  // Publishes `sample`. Fails (naming the topic and Fast DDS's reason) when
  // the writer refuses it: a reliable writer whose history is full of
  // unacknowledged samples past its max_blocking_time, a sample too large, a
  // participant being deleted.
  [[nodiscard]] Status write(const T& sample) {
    // Fast DDS takes a void* but does not modify the sample. (The overload
    // with a handle is the one that returns a reason; write(void*) returns a bool.)
    const auto rc = writer_->write(const_cast<T*>(&sample), eprosima::fastdds::dds::HANDLE_NIL);
    if (rc == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return Status::Ok();
    return Error{"writing " + writer_->get_topic()->get_name() + ": " + return_code_text(rc)};
  }
  // Readers currently matched.
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }
  eprosima::fastdds::dds::DataWriter* raw() const { return writer_; }

 private:
  eprosima::fastdds::dds::DataWriter* writer_;
};

// The DDS Security properties of identity `files` (PKI-DH, Access-Permissions,
// AES-GCM-GMAC), added to `qos`.
void add_security(const SecurityFiles& files, eprosima::fastdds::dds::DomainParticipantQos* qos);

// One participant. Writers and readers live as long as the node.
class Node {
 public:
  // Loads the profile file (once per process) and creates the participant
  // from profile "afeis.participant", named `name`; a secure one with
  // options.security. Fails naming the profile file, or the identity when
  // Fast DDS refuses it (its reason is on stderr).
  static Result<std::unique_ptr<Node>> create(const CommonOptions& options, const std::string& name);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // A writer or reader on `t`, with the QoS profile named after the topic.
  // The node owns what it returns: valid as long as the node. Fails naming
  // the topic when the type, the topic or the entity cannot be created (a
  // profile missing from the file, most often).
  template <typename P>
  Result<Writer<typename P::type>*> open_writer(const Topic<P>& t) {
    AFEIS_TRY(topic, make_topic<P>(t.name));
    AFEIS_TRY(w, make_writer(*topic, t.name));
    auto owned = std::make_shared<Writer<typename P::type>>(*w);
    owned_.push_back(owned);
    return owned.get();
  }
  template <typename P>
  Result<Reader<typename P::type>*> open_reader(const Topic<P>& t) {
    AFEIS_TRY(topic, make_topic<P>(t.name));
    auto r = std::make_shared<Reader<typename P::type>>(this);
    AFEIS_CHECK(attach_reader(*topic, t.name, r.get()));
    owned_.push_back(r);
    return r.get();
  }

  // The same, into a member: `AFEIS_CHECK(node.open(topic::kAcks, &acks_))`.
  template <typename P>
  Status open(const Topic<P>& t, Reader<typename P::type>** out) {
    AFEIS_TRY(r, open_reader(t));
    *out = *r;
    return Status::Ok();
  }
  template <typename P>
  Status open(const Topic<P>& t, Writer<typename P::type>** out) {
    AFEIS_TRY(w, open_writer(t));
    *out = *w;
    return Status::Ok();
  }

  // Sleeps until a reader has news, wake() is called, or `timeout` passes.
  void wait(std::chrono::milliseconds timeout);
  void wake();

  const std::string& name() const { return name_; }

  // The names of the participants ("afeis interpreter interp-1") with a
  // reader matched to `w`, one per reader; "" for a participant not yet
  // discovered by name.
  std::vector<std::string> matched_reader_names(const eprosima::fastdds::dds::DataWriter* w) const;

 private:
  Node() = default;
  template <typename P>
  Result<eprosima::fastdds::dds::Topic*> make_topic(const std::string& topic_name) {
    AFEIS_TRY(type, register_type(new P()));
    return make_topic(topic_name, *type);
  }
  Result<std::string> register_type(eprosima::fastdds::dds::TopicDataType* type);
  Result<eprosima::fastdds::dds::Topic*> make_topic(const std::string& topic_name, const std::string& type);
  Result<eprosima::fastdds::dds::DataWriter*> make_writer(eprosima::fastdds::dds::Topic* t,
                                                          const std::string& profile);
  Status attach_reader(eprosima::fastdds::dds::Topic* t, const std::string& profile, ReaderBase* r);

  std::string name_;
  std::unique_ptr<ParticipantListener> listener_;  // matches, and AFEIS_DDS_TRACE (trace.hpp)
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::TypeSupport> types_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::vector<eprosima::fastdds::dds::DataWriter*> writers_;
  std::vector<eprosima::fastdds::dds::DataReader*> readers_;
  std::vector<std::shared_ptr<void>> owned_;  // the Reader<T> and Writer<T> objects
  std::mutex wake_mutex_;
  std::condition_variable wake_cv_;
  bool woken_ = false;
};

}  // namespace afeis::services
