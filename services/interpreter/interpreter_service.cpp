// afeis interpreter: gesture/frames → confirmation filter → AFEIS →
// vehicle/programs, with afeis/signals and afeis/state (docs/dds.md).
#include <cmath>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "afeis/common/flags.hpp"
#include "afeis/common/journal.hpp"
#include "afeis/interpreter/confirmation.hpp"
#include "afeis/interpreter/interpreter.hpp"
#include "afeis/interpreter/lexer.hpp"
#include "afeis/msg/afeisPubSubTypes.h"
#include "afeis/common/config.hpp"
#include "convert.hpp"
#include "node.hpp"
#include "services.hpp"
#include "afeis/vehicle/adapter.hpp"

namespace afeis::services {
namespace {

namespace ip = afeis::interpreter;

struct Settings {
  std::string id = "interpreter";
  std::string keymaps;
  std::string vocabulary;
  std::string state_dir;
  bool fresh = false;
  ip::ConfirmationConfig confirmation;
  ip::InterpreterOptions options;
  std::set<std::string> sources;   // recognizers listened to; empty: all
  int target_variable = -1;        // variable slot that selects the vehicle; -1: none
  std::vector<std::string> vehicles;  // value n (1-based) → vehicles[n-1]
  std::int64_t merge_ms = 500;     // same gesture from another camera within this: one signal
};

Result<Settings> read_settings(const Flags& flags) {
  auto loaded = Config::load(flags.get("config").value_or(""));
  if (!loaded.ok()) return loaded.error();
  const Config& c = *loaded;
  if (auto st = c.only({"id", "keymaps", "vocabulary", "state_dir", "confirmation", "timeout_s", "limits", "sources",
                        "targets", "merge_ms"});
      !st.ok()) {
    return Error{st.message()};
  }
  Settings s;
  AFEIS_TRY(id, c.text("id", "interpreter"));
  AFEIS_TRY(keymaps, c.text("keymaps", ""));
  AFEIS_TRY(vocabulary, c.text("vocabulary", ""));
  AFEIS_TRY(state_dir, c.text("state_dir", default_state_dir()));
  AFEIS_TRY(timeout, c.number("timeout_s", 0, 3600, 30));
  AFEIS_TRY(merge, c.integer("merge_ms", 0, 10000, 500));
  AFEIS_TRY(sources, c.texts("sources"));
  s.id = flags.get("id").value_or(*id);
  s.keymaps = flags.get("keymaps").value_or(*keymaps);
  s.vocabulary = flags.get("vocabulary").value_or(*vocabulary);
  s.state_dir = flags.get("state-dir").value_or(*state_dir);
  s.fresh = flags.has("fresh");
  s.options.timeout_ms = static_cast<std::int64_t>(*timeout * 1000.0);
  s.merge_ms = *merge;
  s.sources.insert(sources->begin(), sources->end());
  if (s.keymaps.empty()) return Error{"no keymaps: give --keymaps DIR or 'keymaps:' in the configuration"};

  AFEIS_TRY(limits, c.section("limits"));
  if (auto st = limits->only({"max_commands", "max_steps", "max_signals"}); !st.ok()) return Error{st.message()};
  AFEIS_TRY(max_commands, limits->integer("max_commands", 1, 10000, 10000));
  AFEIS_TRY(max_steps, limits->integer("max_steps", 1, 100000000, 1000000));
  AFEIS_TRY(max_signals, limits->integer("max_signals", 1, 100000, 1000));
  s.options.limits.max_commands = *max_commands;
  s.options.limits.max_steps = *max_steps;
  s.options.limits.max_statement_signals = *max_signals;

  AFEIS_TRY(conf, c.section("confirmation"));
  if (auto st = conf->only({"mode", "min_confidence", "window_ms", "threshold", "edge_window_ms", "accept_support",
                            "release_support", "min_frames", "weighted"});
      !st.ok()) {
    return Error{st.message()};
  }
  ip::ConfirmationConfig& cc = s.confirmation;
  AFEIS_TRY(mode, conf->text("mode", "edge"));
  auto m = ip::confirmation_mode_from_string(*mode);
  if (!m) return Error{conf->where("mode") + ": '" + *mode + "' is not edge or window"};
  cc.mode = *m;
  AFEIS_TRY(min_conf, conf->number("min_confidence", 0, 1, cc.min_confidence));
  AFEIS_TRY(window, conf->integer("window_ms", 1, 60000, cc.window_ms));
  AFEIS_TRY(threshold, conf->number("threshold", 0, 1, cc.threshold));
  AFEIS_TRY(edge_window, conf->integer("edge_window_ms", 1, 60000, cc.edge_window_ms));
  AFEIS_TRY(accept, conf->number("accept_support", 0, 1, cc.accept_support));
  AFEIS_TRY(release, conf->number("release_support", 0, 1, cc.release_support));
  AFEIS_TRY(min_frames, conf->integer("min_frames", 1, 1000, cc.min_frames));
  AFEIS_TRY(weighted, conf->flag("weighted", cc.weight_by_confidence));
  cc.min_confidence = *min_conf;
  cc.window_ms = *window;
  cc.threshold = *threshold;
  cc.edge_window_ms = *edge_window;
  cc.accept_support = *accept;
  cc.release_support = *release;
  cc.min_frames = static_cast<int>(*min_frames);
  cc.weight_by_confidence = *weighted;
  if (auto st = ip::validate(cc); !st.ok()) return Error{c.file() + ": confirmation: " + st.message()};

  AFEIS_TRY(targets, c.section("targets"));
  if (auto st = targets->only({"variable", "vehicles"}); !st.ok()) return Error{st.message()};
  AFEIS_TRY(variable, targets->integer("variable", -1, 1000000, -1));
  AFEIS_TRY(vehicles, targets->texts("vehicles"));
  s.target_variable = static_cast<int>(*variable);
  s.vehicles = *vehicles;
  if (s.target_variable >= 0 && s.vehicles.empty()) {
    return Error{targets->where("vehicles") + ": a target variable needs the list of vehicles it numbers"};
  }
  return s;
}

std::int64_t now_ms() { return now_ns() / 1000000; }

msg::Disposition disposition_msg(ip::Disposition d) {
  switch (d) {
    case ip::Disposition::kAccepted: return msg::DISPOSITION_ACCEPTED;
    case ip::Disposition::kIgnored: return msg::DISPOSITION_IGNORED;
    case ip::Disposition::kUndone: return msg::DISPOSITION_UNDONE;
    case ip::Disposition::kAborted: return msg::DISPOSITION_ABORTED;
    case ip::Disposition::kRejected: return msg::DISPOSITION_REJECTED;
  }
  return msg::DISPOSITION_IGNORED;
}

// What the interpreter knows of one vehicle.
struct VehicleInfo {
  std::optional<vehicle::Capabilities> capabilities;
  bool alive = false;
  bool status_seen = false;
};

class InterpreterService {
 public:
  InterpreterService(Settings settings, ip::KeymapSet keymaps, std::unique_ptr<Node> node, LineJournal journal)
      : s_(std::move(settings)),
        interp_(std::move(keymaps), s_.options),
        node_(std::move(node)),
        journal_(std::move(journal)) {}

  Status open() {
#define AFEIS_OPEN(var, expr)                    \
  {                                              \
    auto r = (expr);                             \
    if (!r.ok()) return Error{r.error().message}; \
    var = *r;                                    \
  }
    AFEIS_OPEN(frames_, node_->reader<msg::GestureFramePubSubType>(topic::kFrames));
    AFEIS_OPEN(vocabulary_, node_->reader<msg::GestureVocabularyPubSubType>(topic::kVocabulary));
    AFEIS_OPEN(capabilities_, node_->reader<msg::VehicleCapabilitiesPubSubType>(topic::kCapabilities));
    AFEIS_OPEN(status_, node_->reader<msg::VehicleStatusPubSubType>(topic::kStatus));
    AFEIS_OPEN(acks_, node_->reader<msg::ProgramAckPubSubType>(topic::kAcks));
    AFEIS_OPEN(signals_out_, node_->writer<msg::SignalPubSubType>(topic::kSignals));
    AFEIS_OPEN(state_out_, node_->writer<msg::InterpreterStatePubSubType>(topic::kState));
    AFEIS_OPEN(programs_out_, node_->writer<msg::ProgramPubSubType>(topic::kPrograms));
#undef AFEIS_OPEN
    return Status::Ok();
  }

  // Replays the journal: restores what the diver defined, sends nothing.
  Status replay() {
    std::int64_t n = 0;
    for (std::size_t i = 0; i < journal_.lines().size(); ++i) {
      const std::string& line = journal_.lines()[i];
      std::istringstream in(line);
      std::string what;
      in >> what;
      if (what == "signal") {
        std::int64_t t = 0;
        std::string gesture;
        if (!(in >> t >> gesture)) return Error{journal_.path() + ":" + std::to_string(i + 1) + ": bad line '" + line + "'"};
        interp_.tick(t);
        interp_.feed(gesture, t);
        ++signal_index_;
        ++n;
      } else if (what == "program") {
        unsigned long long seq = 0;
        if (!(in >> seq)) return Error{journal_.path() + ":" + std::to_string(i + 1) + ": bad line '" + line + "'"};
        seq_ = std::max<std::uint64_t>(seq_, seq);
      } else {
        return Error{journal_.path() + ":" + std::to_string(i + 1) + ": unknown entry '" + what + "'"};
      }
    }
    if (n > 0) {
      log_info("restored " + std::to_string(n) + " signals from " + journal_.path() + ": " +
               std::to_string(interp_.functions().size()) + " functions, " +
               std::to_string(interp_.variables().size()) + " variables, keymap " +
               std::to_string(interp_.active_keymap()) + ", " + std::to_string(seq_) + " programs sent");
    }
    return Status::Ok();
  }

  int run() {
    publish_state();
    while (!stop_requested()) {
      node_->wait(std::chrono::milliseconds(50));
      bool changed = false;
      read_vocabulary();
      changed |= read_vehicles();
      changed |= read_acks();
      changed |= read_frames();
      const std::int64_t now = now_ms();
      for (auto& [source, filter] : filters_) {
        for (const auto& sig : filter->flush(source_now(source, now))) changed |= accept(sig.gesture, source, now);
      }
      for (const auto& e : interp_.tick(now)) {
        handle(e);
        changed = true;
      }
      if (changed) publish_state();
    }
    log_info("stopped");
    return kExitOk;
  }

 private:
  void read_vocabulary() {
    vocabulary_->take([&](const msg::GestureVocabulary& v, const auto&) {
      std::vector<std::string> names;
      for (const auto& c : v.classes()) names.push_back(c.to_string());
      const std::string source = v.source_id().to_string();
      std::string unknown;
      for (const auto& n : names) {
        if (!interp_.keymaps().knows(n)) unknown += (unknown.empty() ? "" : ", ") + n;
      }
      if (!unknown.empty()) {
        log_warn("recognizer " + source + " knows gestures no keymap names (they are ignored): " + unknown);
      }
      log_info("recognizer " + source + ": " + std::to_string(names.size()) + " gestures (" + v.model().to_string() + ")");
      class_names_[source] = std::move(names);
    });
  }

  bool read_vehicles() {
    bool changed = false;
    capabilities_->take([&](const msg::VehicleCapabilities& c, const auto&) {
      const std::string id = c.vehicle_id().to_string();
      vehicles_[id].capabilities = from_msg(c);
      log_info("vehicle " + id + " (" + c.kind().to_string() + "): " + std::to_string(c.commands().size()) + " commands");
      changed = true;
    });
    status_->take([&](const msg::VehicleStatus& st, const eprosima::fastdds::dds::SampleInfo& info) {
      const std::string id = st.vehicle_id().to_string();
      publication_vehicle_[info.publication_handle] = id;
      VehicleInfo& v = vehicles_[id];
      if (!v.alive) {
        log_info("vehicle " + id + " is alive");
        changed = true;
      }
      v.alive = v.status_seen = true;
    });
    for (const auto& e : status_->events()) {
      if (e.kind != ReaderEvent::Kind::kLivelinessLost) continue;
      auto it = publication_vehicle_.find(e.publication);
      if (it == publication_vehicle_.end()) continue;
      VehicleInfo& v = vehicles_[it->second];
      if (v.alive) log_warn("vehicle " + it->second + " is gone (liveliness lost)");
      v.alive = false;
      changed = true;
    }
    return changed;
  }

  bool read_acks() {
    bool changed = false;
    acks_->take([&](const msg::ProgramAck& a, const auto&) {
      const std::string vid = a.vehicle_id().to_string(), pid = a.program_id().to_string();
      if (pid.rfind(s_.id + "/", 0) != 0) return;  // another interpreter's
      switch (a.kind()) {
        case msg::ACK_ACCEPTED: log_info(vid + " accepted " + pid); break;
        case msg::ACK_COMPLETED: log_info(vid + " completed " + pid); break;
        case msg::ACK_ABORTED: log_info(vid + " aborted " + pid + (a.reason().size() ? ": " + a.reason().to_string() : "")); break;
        case msg::ACK_REJECTED:
          last_error_ = vid + " rejected program " + pid + ": " + a.reason().to_string();
          last_error_index_ = -1;
          log_warn(last_error_);
          changed = true;
          break;
        case msg::ACK_FEEDBACK: break;
      }
    });
    return changed;
  }

  // The source's clock now, estimated from its last frame.
  std::int64_t source_now(const std::string& source, std::int64_t now) const {
    auto it = last_frame_.find(source);
    if (it == last_frame_.end()) return now;
    return it->second.first + (now - it->second.second);
  }

  bool read_frames() {
    bool changed = false;
    const std::int64_t now = now_ms();
    frames_->take([&](const msg::GestureFrame& f, const auto&) {
      const std::string source = f.source_id().to_string();
      if (!s_.sources.empty() && s_.sources.count(source) == 0) return;
      auto names = class_names_.find(source);
      if (names == class_names_.end()) {
        if (warned_vocabulary_.insert(source).second) {
          log_warn("frames from " + source + " but no gesture/vocabulary yet; waiting for it");
        }
        return;
      }
      ip::Recognition r;
      r.t_ms = f.stamp_ns() / 1000000;
      auto& last = last_frame_[source];
      if (r.t_ms < last.first) r.t_ms = last.first;  // the filter needs time that does not go back
      last = {r.t_ms, now};
      if (f.class_index() >= 0 && static_cast<std::size_t>(f.class_index()) < names->second.size()) {
        r.gesture = names->second[static_cast<std::size_t>(f.class_index())];
        r.confidence = f.confidence();
      }
      auto& filter = filters_[source];
      if (!filter) filter = ip::make_confirmation_filter(s_.confirmation).value();
      for (const auto& sig : filter->push(r)) changed |= accept(sig.gesture, source, now);
    });
    return changed;
  }

  // One confirmed signal: journal it, feed it, publish what became of it.
  bool accept(const std::string& gesture, const std::string& source, std::int64_t now) {
    if (gesture == last_gesture_ && source != last_source_ && now - last_accept_ms_ < s_.merge_ms) {
      log_debug("signal " + gesture + " from " + source + " is the one " + last_source_ + " confirmed");
      return false;
    }
    last_gesture_ = gesture;
    last_source_ = source;
    last_accept_ms_ = now;
    if (auto st = journal_.append("signal " + std::to_string(now) + " " + gesture); !st.ok()) {
      log_error(st.message() + " (the signal is used but would not survive a restart)");
    }
    const std::int64_t index = signal_index_++;
    ip::FeedResult result = interp_.feed(gesture, now);
    // The events first: a program that is not sent makes the signal that
    // completed it a rejected one, so the diver hears of it (the vehicle
    // signs a rejection for it).
    bool refused = false;
    for (const auto& e : result.events) refused |= !handle(e);
    if (refused) result.disposition = ip::Disposition::kRejected;
    msg::Signal sig;
    sig.interpreter_id(s_.id);
    sig.seq(++signal_seq_);
    sig.stamp_ns(now_ns());
    sig.index(index);
    sig.gesture(gesture);
    sig.disposition(disposition_msg(result.disposition));
    sig.source_id(source);
    signals_out_->write(sig);
    log_info("signal " + std::to_string(index) + ": " + gesture + " " + disposition_name(result.disposition));
    return true;
  }

  static const char* disposition_name(ip::Disposition d) {
    switch (d) {
      case ip::Disposition::kAccepted: return "accepted";
      case ip::Disposition::kIgnored: return "ignored (no meaning in this keymap)";
      case ip::Disposition::kUndone: return "undo";
      case ip::Disposition::kAborted: return "ABORT";
      case ip::Disposition::kRejected: return "rejected";
    }
    return "?";
  }

  // Acts on one event; false when a finished program could not be sent.
  bool handle(const ip::Event& e) {
    switch (e.kind) {
      case ip::Event::Kind::kProgram: return send_program(e.program);
      case ip::Event::Kind::kAbort: send_abort(); break;
      case ip::Event::Kind::kError:
        last_error_ = "signal " + std::to_string(e.error.index) + " (" + e.error.gesture + "): " + e.error.message;
        last_error_index_ = e.error.index;
        log_warn(last_error_);
        break;
      case ip::Event::Kind::kDefine: log_info("function " + std::to_string(e.slot) + " defined"); break;
      case ip::Event::Kind::kSet:
        log_info("variable " + std::to_string(e.slot) + " = " + ip::json_number(e.value) +
                 (e.slot == s_.target_variable ? " (target: " + target_text() + ")" : ""));
        break;
      case ip::Event::Kind::kKeymap: log_info("keymap " + std::to_string(e.slot)); break;
    }
    return true;
  }

  // The vehicle the next program goes to, or an error.
  Result<std::string> target() const {
    if (s_.target_variable < 0) return std::string(kAllVehicles);
    auto it = interp_.variables().find(s_.target_variable);
    if (it == interp_.variables().end()) return std::string(kAllVehicles);
    const double v = it->second;
    if (v == 0.0) return std::string(kAllVehicles);
    if (v != std::floor(v) || v < 0 || v > static_cast<double>(s_.vehicles.size())) {
      std::string list;
      for (std::size_t i = 0; i < s_.vehicles.size(); ++i) {
        list += (i ? ", " : "") + std::to_string(i + 1) + " " + s_.vehicles[i];
      }
      return Error{"target variable " + std::to_string(s_.target_variable) + " is " + ip::json_number(v) +
                   ": no such vehicle (0 all, " + list + ")"};
    }
    return s_.vehicles[static_cast<std::size_t>(v) - 1];
  }

  std::string target_text() const {
    auto t = target();
    if (!t.ok()) return "invalid";
    return *t == kAllVehicles ? "all vehicles" : *t;
  }

  // Checks the program against the target's capabilities.
  Status check(const std::string& target_id, const ip::Program& program) const {
    std::vector<std::string> ids;
    if (target_id == kAllVehicles) {
      for (const auto& [id, v] : vehicles_) {
        if (v.alive && v.capabilities) ids.push_back(id);
      }
      if (ids.empty()) return Error{"no vehicle is connected (none has published capabilities and status)"};
    } else {
      auto it = vehicles_.find(target_id);
      if (it == vehicles_.end() || !it->second.capabilities) {
        return Error{"vehicle " + target_id + " is not connected (no capabilities seen)"};
      }
      if (it->second.status_seen && !it->second.alive) return Error{"vehicle " + target_id + " is gone (liveliness lost)"};
      ids.push_back(target_id);
    }
    for (const auto& id : ids) {
      if (auto st = vehicle::check_program(*vehicles_.at(id).capabilities, program); !st.ok()) {
        return Error{id + " cannot run it: " + st.message()};
      }
    }
    return Status::Ok();
  }

  bool send_program(const ip::Program& program) {
    auto t = target();
    Status ok = t.ok() ? check(*t, program) : Status(t.error());
    if (!ok.ok()) {
      last_error_ = "program not sent (" + describe(program) + "): " + ok.message();
      last_error_index_ = signal_index_ - 1;
      log_warn(last_error_);
      return false;
    }
    publish(*t, msg::PROGRAM_EXECUTE, program);
    return true;
  }

  void send_abort() { publish(kAllVehicles, msg::PROGRAM_ABORT, {}); }

  void publish(const std::string& vehicle_id, msg::ProgramKind kind, const ip::Program& program) {
    const std::uint64_t seq = ++seq_;
    if (auto st = journal_.append("program " + std::to_string(seq)); !st.ok()) log_error(st.message());
    msg::Program p;
    p.vehicle_id(vehicle_id);
    p.program_id(s_.id + "/" + std::to_string(seq));
    p.interpreter_id(s_.id);
    p.seq(seq);
    p.stamp_ns(now_ns());
    p.kind(kind);
    to_msg(program, &p.commands());
    programs_out_->write(p);
    log_info(std::string(kind == msg::PROGRAM_ABORT ? "ABORT" : "program") + " " + p.program_id().to_string() +
             " → " + (vehicle_id == kAllVehicles ? "all vehicles" : vehicle_id) +
             (kind == msg::PROGRAM_ABORT ? "" : ": " + describe(program)));
  }

  void publish_state() {
    msg::InterpreterState st;
    st.interpreter_id(s_.id);
    st.seq(++state_seq_);
    st.stamp_ns(now_ns());
    for (const auto& sig : interp_.pending()) st.pending().push_back(sig.gesture);
    for (auto k : interp_.expected()) st.expected_kinds().push_back(ip::to_string(k));
    for (const auto& g : interp_.expected_gestures()) {
      if (st.expected_gestures().size() >= 256) break;
      st.expected_gestures().push_back(g);
    }
    st.active_keymap(interp_.active_keymap());
    auto t = target();
    st.target(t.ok() && *t != kAllVehicles ? *t : "");
    for (const auto& [slot, fn] : interp_.functions()) {
      msg::FunctionInfo info;
      info.slot(slot);
      info.commands(static_cast<std::int64_t>(fn.body.size()));
      for (const auto& g : fn.source) info.source().push_back(g);
      info.source_keymap(fn.source_keymap);
      st.functions().push_back(std::move(info));
    }
    for (const auto& [slot, value] : interp_.variables()) {
      msg::VariableInfo v;
      v.slot(slot);
      v.value(value);
      st.variables().push_back(v);
    }
    st.last_error(last_error_.substr(0, 511));
    st.last_error_index(last_error_index_);
    st.programs_sent(seq_);
    state_out_->write(st);
  }

  Settings s_;
  ip::Interpreter interp_;
  std::unique_ptr<Node> node_;
  LineJournal journal_;
  Reader<msg::GestureFrame>* frames_ = nullptr;
  Reader<msg::GestureVocabulary>* vocabulary_ = nullptr;
  Reader<msg::VehicleCapabilities>* capabilities_ = nullptr;
  Reader<msg::VehicleStatus>* status_ = nullptr;
  Reader<msg::ProgramAck>* acks_ = nullptr;
  Writer<msg::Signal>* signals_out_ = nullptr;
  Writer<msg::InterpreterState>* state_out_ = nullptr;
  Writer<msg::Program>* programs_out_ = nullptr;

  std::map<std::string, std::vector<std::string>> class_names_;  // per recognizer
  std::set<std::string> warned_vocabulary_;
  std::map<std::string, std::unique_ptr<ip::ConfirmationFilter>> filters_;
  std::map<std::string, std::pair<std::int64_t, std::int64_t>> last_frame_;  // source → (its t, our t) [ms]
  std::map<std::string, VehicleInfo> vehicles_;
  std::map<eprosima::fastdds::dds::InstanceHandle_t, std::string> publication_vehicle_;

  std::string last_gesture_, last_source_;
  std::int64_t last_accept_ms_ = 0;
  std::int64_t signal_index_ = 0;
  std::uint64_t signal_seq_ = 0, state_seq_ = 0, seq_ = 0;
  std::string last_error_;
  std::int64_t last_error_index_ = -1;
};

}  // namespace

int run_interpreter(const std::vector<std::string>& args) {
  Flags flags("afeis interpreter", "[--config FILE] [--keymaps DIR] [FLAGS]",
              "The interpreter service: confirms gesture/frames into signals, parses them with the AFEIS grammar "
              "and the keymaps, checks each finished program against the target vehicle's capabilities and "
              "publishes it on vehicle/programs; afeis/signals and afeis/state show what it heard. Every signal "
              "is journalled in the state directory first, so a restart keeps the diver's functions, variables "
              "and keymap (docs/dds.md).");
  flags.value("config", "FILE", "YAML configuration (deploy/config/interpreter.yaml documents every key)")
      .value("id", "ID", "interpreter id (default: config 'id', else 'interpreter')")
      .value("keymaps", "DIR", "keymap set (default: config 'keymaps')")
      .value("vocabulary", "FILE", "gesture names the recognizer knows, checked against the keymaps")
      .value("state-dir", "DIR", "where the journal lives (default: config 'state_dir', else " + default_state_dir() + ")")
      .toggle("fresh", "forget the journal: start with nothing defined");
  CommonOptions common;
  if (auto exit = parse_service_flags(flags, args, &common)) return *exit;
  auto settings = read_settings(flags);
  if (!settings.ok()) return flags.usage_error(settings.error().message);
  set_log("interpreter " + settings->id, common.log_level);

  std::optional<std::vector<std::string>> vocabulary;
  if (!settings->vocabulary.empty()) {
    auto v = ip::read_vocabulary(settings->vocabulary);
    if (!v.ok()) return flags.usage_error(v.error().message);
    vocabulary = *v;
  }
  auto keymaps = ip::load_keymap_set(settings->keymaps, vocabulary ? &*vocabulary : nullptr);
  if (!keymaps.ok()) return flags.usage_error(keymaps.error().message);

  const std::string journal_path = settings->state_dir + "/" + settings->id + ".signals";
  if (settings->fresh) std::remove(journal_path.c_str());
  auto journal = LineJournal::open(journal_path);
  if (!journal.ok()) return failed(journal.error().message);
  install_stop_handlers();
  auto node = Node::create(common, "afeis interpreter " + settings->id);
  if (!node.ok()) return failed(node.error().message);
  InterpreterService service(std::move(*settings), std::move(*keymaps), std::move(*node), std::move(*journal));
  if (auto st = service.open(); !st.ok()) return failed(st.message());
  if (auto st = service.replay(); !st.ok()) return failed(st.message());
  log_info("listening on domain " + std::to_string(common.domain));
  return service.run();
}

}  // namespace afeis::services
