// The DDS side every service shares: the common flags, one participant per
// process built from the QoS profile file, typed writers and readers whose
// QoS is the profile named after their topic, and a wake-up that any reader
// event triggers so a service's loop sleeps until there is work.
//
// Only services include this (and Fast DDS); the libraries never do.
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
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "afeis/common/flags.hpp"
#include "afeis/common/result.hpp"

namespace afeis::services {

// Topic names (docs/dds.md); each is also the name of its QoS profiles.
namespace topic {
inline constexpr const char* kFrames = "gesture/frames";
inline constexpr const char* kVocabulary = "gesture/vocabulary";
inline constexpr const char* kSignals = "afeis/signals";
inline constexpr const char* kState = "afeis/state";
inline constexpr const char* kPrograms = "vehicle/programs";
inline constexpr const char* kCapabilities = "vehicle/capabilities";
inline constexpr const char* kStatus = "vehicle/status";
inline constexpr const char* kAcks = "vehicle/acks";
}  // namespace topic

// The vehicle id that addresses every vehicle.
inline constexpr const char* kAllVehicles = "*";

enum class LogLevel { kError, kWarn, kInfo, kDebug };

// The flags every service takes.
struct CommonOptions {
  int domain = 0;
  std::string profiles;  // the QoS profile file
  LogLevel log_level = LogLevel::kInfo;
};

// Adds --domain, --profiles and --log-level to `flags`.
void add_common_flags(Flags& flags);
// Reads them back; the error names the flag.
Result<CommonOptions> common_options(const Flags& flags);
// Parses a service's `args`: its own flags, declared on `flags`, and the
// common ones, which this adds. Returns the exit code when the service must
// not run (--help: 0; a bad flag: 2, the message printed), else nullopt with
// `common` filled in.
std::optional<int> parse_service_flags(Flags& flags, const std::vector<std::string>& args, CommonOptions* common);
// Logs `message` as an error; returns kExitFailed, for `return failed(...)`.
int failed(const std::string& message);

// $AFEIS_PROFILES, else the source tree's deploy/afeis-profiles.xml.
std::string default_profiles_path();

// Logging to stderr: "[service] level: message", filtered by level.
void set_log(const std::string& service, LogLevel level);
void log(LogLevel level, const std::string& message);
inline void log_error(const std::string& m) { log(LogLevel::kError, m); }
inline void log_warn(const std::string& m) { log(LogLevel::kWarn, m); }
inline void log_info(const std::string& m) { log(LogLevel::kInfo, m); }
inline void log_debug(const std::string& m) { log(LogLevel::kDebug, m); }

// SIGINT and SIGTERM set a flag that service loops poll.
void install_stop_handlers();
bool stop_requested();
void request_stop();

// Nanoseconds since the Unix epoch (the IDL's stamp_ns).
std::int64_t now_ns();

class Node;

// What a reader heard besides data: a writer lost or regained liveliness, or
// an instance missed its deadline. `publication` / `instance` identify it;
// readers map them to keys through the samples they took (ReaderBase::key_of).
struct ReaderEvent {
  enum class Kind { kLivelinessLost, kLivelinessGained, kDeadlineMissed };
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
  // Returns how many it passed on.
  template <typename F>
  int take(F&& f) {
    int n = 0;
    T sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      f(static_cast<const T&>(sample), static_cast<const eprosima::fastdds::dds::SampleInfo&>(info));
      ++n;
    }
    return n;
  }
  eprosima::fastdds::dds::DataReader* raw() const { return reader_; }
};

// A typed writer.
template <typename T>
class Writer {
 public:
  explicit Writer(eprosima::fastdds::dds::DataWriter* w) : writer_(w) {}
  bool write(T& sample) { return writer_->write(&sample); }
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

// One participant. Writers and readers live as long as the node.
class Node {
 public:
  // Loads the profile file (once per process) and creates the participant
  // from profile "afeis.participant", named `name`.
  static Result<std::unique_ptr<Node>> create(const CommonOptions& options, const std::string& name);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // P is the generated PubSubType (afeis::msg::ProgramPubSubType). The
  // node owns what it returns: valid as long as the node.
  template <typename P>
  Result<Writer<typename P::type>*> writer(const std::string& topic_name) {
    auto t = topic<P>(topic_name);
    if (!t.ok()) return t.error();
    auto w = make_writer(*t, topic_name);
    if (!w.ok()) return w.error();
    auto owned = std::make_shared<Writer<typename P::type>>(*w);
    owned_.push_back(owned);
    return owned.get();
  }
  template <typename P>
  Result<Reader<typename P::type>*> reader(const std::string& topic_name) {
    auto t = topic<P>(topic_name);
    if (!t.ok()) return t.error();
    auto r = std::make_shared<Reader<typename P::type>>(this);
    auto st = attach_reader(*t, topic_name, r.get());
    if (!st.ok()) return Error{st.message()};
    owned_.push_back(r);
    return r.get();
  }

  // Sleeps until a reader has news, wake() is called, or `timeout` passes.
  void wait(std::chrono::milliseconds timeout);
  void wake();

  const std::string& name() const { return name_; }

 private:
  Node() = default;
  template <typename P>
  Result<eprosima::fastdds::dds::Topic*> topic(const std::string& topic_name) {
    auto type = register_type(new P());
    if (!type.ok()) return type.error();
    return make_topic(topic_name, *type);
  }
  Result<std::string> register_type(eprosima::fastdds::dds::TopicDataType* type);
  Result<eprosima::fastdds::dds::Topic*> make_topic(const std::string& topic_name, const std::string& type);
  Result<eprosima::fastdds::dds::DataWriter*> make_writer(eprosima::fastdds::dds::Topic* t,
                                                          const std::string& profile);
  Status attach_reader(eprosima::fastdds::dds::Topic* t, const std::string& profile, ReaderBase* r);

  std::string name_;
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
