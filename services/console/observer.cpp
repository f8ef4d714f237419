#include "observer.hpp"

namespace afeis::services {

Result<std::unique_ptr<Observer>> Observer::create(Node& node, bool previews) {
  std::unique_ptr<Observer> o(new Observer());
  AFEIS_CHECK(node.open(topic::kFrames, &o->frames_in_));
  AFEIS_CHECK(node.open(topic::kVocabulary, &o->vocabulary_in_));
  AFEIS_CHECK(node.open(topic::kSignals, &o->signals_in_));
  AFEIS_CHECK(node.open(topic::kState, &o->state_in_));
  AFEIS_CHECK(node.open(topic::kPrograms, &o->programs_in_));
  AFEIS_CHECK(node.open(topic::kAbort, &o->abort_in_));
  AFEIS_CHECK(node.open(topic::kCapabilities, &o->capabilities_in_));
  AFEIS_CHECK(node.open(topic::kStatus, &o->status_in_));
  AFEIS_CHECK(node.open(topic::kAcks, &o->acks_in_));
  AFEIS_CHECK(node.open(topic::kKeymaps, &o->keymaps_in_));
  if (previews) AFEIS_CHECK(node.open(topic::kPreview, &o->preview_in_));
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
  take_into(keymaps_in_, [&](const auto& k, const auto&) { return on_keymaps(k); }, &out);
  if (preview_in_) take_into(preview_in_, [&](const auto& p, const auto&) { return on_preview(p); }, &out);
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
  take_into(abort_in_, [&](const auto& p, const auto&) { return on_program(p); }, &out);
  take_into(acks_in_, [&](const auto& a, const auto&) { return on_ack(a); }, &out);
  return out;
}

}  // namespace afeis::services
