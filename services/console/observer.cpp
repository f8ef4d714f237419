#include "observer.hpp"

namespace afeis::services {

Result<std::unique_ptr<Observer>> Observer::create(Node& node) {
  std::unique_ptr<Observer> o(new Observer());
  AFEIS_TRY(frames, node.open_reader(topic::kFrames));
  AFEIS_TRY(vocabulary, node.open_reader(topic::kVocabulary));
  AFEIS_TRY(signals, node.open_reader(topic::kSignals));
  AFEIS_TRY(state, node.open_reader(topic::kState));
  AFEIS_TRY(programs, node.open_reader(topic::kPrograms));
  AFEIS_TRY(capabilities, node.open_reader(topic::kCapabilities));
  AFEIS_TRY(status, node.open_reader(topic::kStatus));
  AFEIS_TRY(acks, node.open_reader(topic::kAcks));
  o->frames_in_ = *frames;
  o->vocabulary_in_ = *vocabulary;
  o->signals_in_ = *signals;
  o->state_in_ = *state;
  o->programs_in_ = *programs;
  o->capabilities_in_ = *capabilities;
  o->status_in_ = *status;
  o->acks_in_ = *acks;
  return o;
}

namespace {

// Takes from `reader`, passing each sample to `on` and collecting its lines.
template <typename T, typename On>
void take_into(Reader<T>* reader, On on, std::vector<std::string>* out) {
  auto n = reader->take([&](const T& sample, const eprosima::fastdds::dds::SampleInfo& info) {
    for (auto& line : on(sample, info)) out->push_back(std::move(line));
  });
  if (!n.ok()) out->push_back("error: " + n.error().message);
}

}  // namespace

std::vector<std::string> Observer::poll() {
  std::vector<std::string> out;
  take_into(vocabulary_in_, [&](const auto& v, const auto&) { return on_vocabulary(v); }, &out);
  take_into(frames_in_, [&](const auto& f, const auto&) { return on_frame(f); }, &out);
  take_into(signals_in_, [&](const auto& s, const auto&) { return on_signal(s); }, &out);
  take_into(state_in_, [&](const auto& s, const auto&) { return on_state(s); }, &out);
  take_into(capabilities_in_, [&](const auto& c, const auto&) { return on_capabilities(c); }, &out);
  take_into(status_in_, [&](const msg::VehicleStatus& s, const eprosima::fastdds::dds::SampleInfo& info) {
    publication_vehicle_[info.publication_handle] = s.vehicle_id().to_string();
    return on_status(s);
  }, &out);
  for (const auto& e : status_in_->events()) {
    if (e.kind == ReaderEvent::Kind::kDeadlineMissed) continue;
    auto it = publication_vehicle_.find(e.publication);
    if (it == publication_vehicle_.end()) continue;
    auto lines = e.kind == ReaderEvent::Kind::kWriterRemoved
                     ? on_writer_removed(it->second)
                     : on_liveliness(it->second, e.kind == ReaderEvent::Kind::kLivelinessGained);
    for (auto& line : lines) out.push_back(std::move(line));
    if (e.kind == ReaderEvent::Kind::kWriterRemoved) publication_vehicle_.erase(it);
  }
  take_into(programs_in_, [&](const auto& p, const auto&) { return on_program(p); }, &out);
  take_into(acks_in_, [&](const auto& a, const auto&) { return on_ack(a); }, &out);
  return out;
}

}  // namespace afeis::services
