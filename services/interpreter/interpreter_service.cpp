// afeis interpreter: gesture/frames → confirmation filter → AFEIS →
// vehicle/programs, with afeis/signals and afeis/state, and its keymap set
// once at start on afeis/keymaps (docs/dds.md). The shell: samples in and
// out; the decisions are the core's.
#include "afeis/common/journal.hpp"
#include "convert.hpp"
#include "interpreter_core.hpp"
#include "interpreter_settings.hpp"
#include "service.hpp"
#include "services.hpp"

namespace afeis::services {
namespace {

std::int64_t now_ms() { return now_ns() / 1000000; }

class InterpreterService : public Service {
 public:
  explicit InterpreterService(InterpreterCore core) : core_(std::move(core)) {}

  Status open(Node& node) override {
    AFEIS_CHECK(node.open(topic::kFrames, &frames_));
    AFEIS_CHECK(node.open(topic::kVocabulary, &vocabulary_));
    AFEIS_CHECK(node.open(topic::kCapabilities, &capabilities_));
    AFEIS_CHECK(node.open(topic::kStatus, &status_));
    AFEIS_CHECK(node.open(topic::kAcks, &acks_));
    AFEIS_CHECK(node.open(topic::kSignals, &signals_out_));
    AFEIS_CHECK(node.open(topic::kState, &state_out_));
    AFEIS_CHECK(node.open(topic::kPrograms, &programs_out_));
    AFEIS_TRY(keymaps, node.open_writer(topic::kKeymaps));  // written once, here
    publish_keymaps(**keymaps);
    return Status::Ok();
  }

  std::chrono::milliseconds period() const override { return std::chrono::milliseconds(50); }

  Result<bool> turn() override {
    AFEIS_CHECK(read());
    core_.tick(now_ms());
    write_outputs();
    return true;
  }

 private:
  Status read() {
    AFEIS_TRY(v, vocabulary_->take([&](const msg::GestureVocabulary& m, const auto&) {
      std::vector<std::string> names;
      for (const auto& c : m.classes()) names.push_back(c.to_string());
      core_.on_vocabulary(m.source_id().to_string(), std::move(names), m.model().to_string());
    }));
    AFEIS_TRY(c, capabilities_->take([&](const msg::VehicleCapabilities& m, const auto&) {
      core_.on_capabilities(m.vehicle_id().to_string(), from_msg(m), m.kind().to_string());
    }));
    AFEIS_TRY(s, status_->take([&](const msg::VehicleStatus& m, const eprosima::fastdds::dds::SampleInfo& info) {
      publication_vehicle_[info.publication_handle] = m.vehicle_id().to_string();
      core_.on_status(m.vehicle_id().to_string());
    }));
    for (const auto& e : status_->events()) {
      // A vehicle is alive again only when it writes a status (on_status), never on an event.
      if (e.kind != ReaderEvent::Kind::kLivelinessLost && e.kind != ReaderEvent::Kind::kWriterRemoved) continue;
      auto it = publication_vehicle_.find(e.publication);
      if (it == publication_vehicle_.end()) continue;
      core_.on_vehicle_lost(it->second);
      if (e.kind == ReaderEvent::Kind::kWriterRemoved) publication_vehicle_.erase(it);
    }
    AFEIS_TRY(a, acks_->take([&](const msg::ProgramAck& m, const auto&) {
      core_.on_ack({m.vehicle_id().to_string(), m.program_id().to_string(), from_msg(m.kind()), m.reason().to_string()});
    }));
    const std::int64_t now = now_ms();
    AFEIS_TRY(f, frames_->take([&](const msg::GestureFrame& m, const auto&) {
      core_.on_frame({m.source_id().to_string(), m.stamp_ns() / 1000000, m.class_index(), m.confidence()}, now);
    }));
    return Status::Ok();
  }

  void write_outputs() {
    for (const auto& s : core_.take_signals()) {
      msg::Signal m;
      m.interpreter_id(core_.settings().id);
      m.seq(++signal_seq_);
      m.stamp_ns(now_ns());
      m.index(s.index);
      m.gesture(s.gesture);
      m.disposition(to_msg(s.disposition));
      m.source_id(s.source);
      if (auto st = signals_out_->write(m); !st.ok()) {
        log_error(st.message() + " (signal " + std::to_string(s.index) + " " + s.gesture + ")");
      }
    }
    for (const auto& p : core_.take_programs()) {
      msg::Program m;
      m.vehicle_id(p.vehicle_id);
      m.program_id(p.program_id);
      m.interpreter_id(core_.settings().id);
      m.seq(p.seq);
      m.stamp_ns(p.stamp_ms * 1000000);  // when it was signed: a program sent again after a restart ages
      m.kind(p.abort ? msg::PROGRAM_ABORT : msg::PROGRAM_EXECUTE);
      to_msg(p.program, &m.commands());
      if (auto st = programs_out_->write(m); !st.ok()) {
        core_.on_send_failed((p.abort ? "ABORT " : "program ") + p.program_id + " not sent: " + st.message());
      }
    }
    if (core_.take_state_changed()) publish_state();
  }

  // What each gesture means in each slot, for a console (transient local:
  // one that starts later gets it too). Only shown, never needed to run: a
  // failed write is logged.
  void publish_keymaps(Writer<msg::KeymapSet>& out) {
    msg::KeymapSet m;
    m.interpreter_id(core_.settings().id);
    m.stamp_ns(now_ns());
    for (const auto& t : keymap_tables(core_.settings().keymaps)) {
      msg::KeymapTable table;
      table.slot(t.slot);
      table.name(t.name);
      for (const auto& [gesture, meaning] : t.entries) {
        msg::KeymapEntry e;
        e.gesture(gesture);
        e.meaning(meaning);
        table.entries().push_back(std::move(e));
      }
      m.keymaps().push_back(std::move(table));
    }
    if (auto st = out.write(m); !st.ok()) {
      log_error(st.message() + " (the keymap set of " + core_.settings().keymaps_dir + ")");
    }
  }

  void publish_state() {
    const StateOutput s = core_.state();
    msg::InterpreterState m;
    m.interpreter_id(core_.settings().id);
    m.seq(++state_seq_);
    m.stamp_ns(now_ns());
    for (const auto& g : s.pending) m.pending().push_back(g);
    for (const auto& k : s.expected_kinds) m.expected_kinds().push_back(k);
    for (const auto& g : s.expected_gestures) m.expected_gestures().push_back(g);
    m.active_keymap(s.active_keymap);
    m.target(s.target);
    for (const auto& fn : s.functions) {
      msg::FunctionInfo info;
      info.slot(fn.slot);
      info.commands(fn.commands);
      for (const auto& g : fn.source) info.source().push_back(g);
      info.source_keymap(fn.source_keymap);
      m.functions().push_back(std::move(info));
    }
    for (const auto& [slot, value] : s.variables) {
      msg::VariableInfo v;
      v.slot(slot);
      v.value(value);
      m.variables().push_back(v);
    }
    m.last_error(s.last_error.substr(0, 511));
    m.last_error_index(s.last_error_index);
    m.programs_sent(s.programs_sent);
    // The state is durable and republished on the next change; a failed write is logged only.
    if (auto st = state_out_->write(m); !st.ok()) log_error(st.message());
  }

  InterpreterCore core_;
  Reader<msg::GestureFrame>* frames_ = nullptr;
  Reader<msg::GestureVocabulary>* vocabulary_ = nullptr;
  Reader<msg::VehicleCapabilities>* capabilities_ = nullptr;
  Reader<msg::VehicleStatus>* status_ = nullptr;
  Reader<msg::ProgramAck>* acks_ = nullptr;
  Writer<msg::Signal>* signals_out_ = nullptr;
  Writer<msg::InterpreterState>* state_out_ = nullptr;
  Writer<msg::Program>* programs_out_ = nullptr;
  std::map<eprosima::fastdds::dds::InstanceHandle_t, std::string> publication_vehicle_;
  std::uint64_t signal_seq_ = 0, state_seq_ = 0;
};

}  // namespace

int run_interpreter(const std::vector<std::string>& args) {
  ServiceDef<InterpreterSettings> def{
      interpreter_flags(), read_interpreter_settings,
      [](const InterpreterSettings& s) { return "interpreter " + s.id; },
      [](InterpreterSettings&& s, const CommonOptions&) -> Result<std::unique_ptr<Service>> {
        if (s.fresh) std::remove(s.journal_path().c_str());
        AFEIS_TRY(journal, LineJournal::open(s.journal_path()));
        if (journal->torn_line()) log_warn(journal->torn_line()->message);
        InterpreterCore core(std::move(s), std::move(*journal));
        AFEIS_CHECK(core.restore());
        return std::unique_ptr<Service>(std::make_unique<InterpreterService>(std::move(core)));
      },
      [](const InterpreterSettings& s) { return s.id; }};
  return run_service(std::move(def), args);
}

}  // namespace afeis::services
