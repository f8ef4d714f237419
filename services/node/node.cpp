#include "node.hpp"

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace afeis::services {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

std::mutex log_mutex;
std::string log_service = "afeis";
LogLevel log_level = LogLevel::kInfo;
std::atomic<bool> stop_flag{false};

const char* level_name(LogLevel l) {
  switch (l) {
    case LogLevel::kError: return "error";
    case LogLevel::kWarn: return "warn";
    case LogLevel::kInfo: return "info";
    case LogLevel::kDebug: return "debug";
  }
  return "?";
}

extern "C" void on_stop_signal(int) { stop_flag.store(true); }

}  // namespace

void add_common_flags(Flags& flags) {
  flags.value("domain", "N", "DDS domain id, 0-232", "0")
      .value("profiles", "FILE", "Fast DDS QoS profile file", default_profiles_path())
      .value("log-level", "LEVEL", "error, warn, info or debug", "info");
}

Result<CommonOptions> common_options(const Flags& flags) {
  CommonOptions o;
  auto domain = flags.get_int("domain", 0, 232);
  if (!domain.ok()) return domain.error();
  o.domain = static_cast<int>(*domain);
  o.profiles = *flags.get("profiles");
  if (!std::filesystem::is_regular_file(o.profiles)) {
    return Error{"--profiles " + o.profiles + ": no such file"};
  }
  const std::string level = *flags.get("log-level");
  if (level == "error") o.log_level = LogLevel::kError;
  else if (level == "warn") o.log_level = LogLevel::kWarn;
  else if (level == "info") o.log_level = LogLevel::kInfo;
  else if (level == "debug") o.log_level = LogLevel::kDebug;
  else return Error{"--log-level '" + level + "': expected error, warn, info or debug"};
  return o;
}

std::optional<int> parse_service_flags(Flags& flags, const std::vector<std::string>& args, CommonOptions* common) {
  add_common_flags(flags);
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  auto c = common_options(flags);
  if (!c.ok()) return flags.usage_error(c.error().message);
  *common = *c;
  return std::nullopt;
}

int failed(const std::string& message) {
  log_error(message);
  return kExitFailed;
}

std::string default_profiles_path() {
  if (const char* env = std::getenv("AFEIS_PROFILES"); env != nullptr && *env != '\0') return env;
  return std::string(AFEIS_DEPLOY_DIR) + "/afeis-profiles.xml";
}

void set_log(const std::string& service, LogLevel level) {
  std::lock_guard<std::mutex> lock(log_mutex);
  log_service = service;
  log_level = level;
}

void log(LogLevel level, const std::string& message) {
  std::lock_guard<std::mutex> lock(log_mutex);
  if (static_cast<int>(level) > static_cast<int>(log_level)) return;
  std::cerr << "[" << log_service << "] " << level_name(level) << ": " << message << std::endl;
}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return stop_flag.load(); }
void request_stop() { stop_flag.store(true); }

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// ---- ReaderBase -------------------------------------------------------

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
    e.kind = status.alive_count_change < 0 || status.not_alive_count_change > 0
                 ? ReaderEvent::Kind::kLivelinessLost
                 : ReaderEvent::Kind::kLivelinessGained;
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
  std::unique_ptr<Node> node(new Node());
  node->name_ = name;
  node->participant_ = factory->create_participant(static_cast<dds::DomainId_t>(options.domain), qos);
  if (node->participant_ == nullptr) {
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

Node::~Node() {
  if (participant_ == nullptr) return;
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
