#include "observer.hpp"

#include <cstdio>

#include "afeis/interpreter/interpreter.hpp"
#include "afeis/msg/afeisPubSubTypes.h"
#include "convert.hpp"

namespace afeis::services {

namespace {

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

template <typename Seq>
std::vector<std::string> strings(const Seq& seq) {
  std::vector<std::string> out;
  for (const auto& x : seq) out.push_back(x.to_string());
  return out;
}

std::string fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

}  // namespace

const char* mode_name(msg::VehicleMode mode) {
  switch (mode) {
    case msg::MODE_IDLE: return "IDLE";
    case msg::MODE_EXECUTING: return "EXECUTING";
    case msg::MODE_HOLDING: return "HOLDING";
    case msg::MODE_FAULT: return "FAULT";
  }
  return "?";
}

const char* ack_name(msg::AckKind kind) {
  switch (kind) {
    case msg::ACK_ACCEPTED: return "ACCEPTED";
    case msg::ACK_REJECTED: return "REJECTED";
    case msg::ACK_COMPLETED: return "COMPLETED";
    case msg::ACK_ABORTED: return "ABORTED";
    case msg::ACK_FEEDBACK: return "FEEDBACK";
  }
  return "?";
}

Result<std::unique_ptr<Observer>> Observer::create(Node& node) {
  std::unique_ptr<Observer> o(new Observer(node));
#define AFEIS_OPEN(var, P, name)                 \
  {                                              \
    auto r = node.reader<P>(name);               \
    if (!r.ok()) return r.error();               \
    o->var = *r;                                 \
  }
  AFEIS_OPEN(frames_in_, msg::GestureFramePubSubType, topic::kFrames);
  AFEIS_OPEN(vocabulary_in_, msg::GestureVocabularyPubSubType, topic::kVocabulary);
  AFEIS_OPEN(signals_in_, msg::SignalPubSubType, topic::kSignals);
  AFEIS_OPEN(state_in_, msg::InterpreterStatePubSubType, topic::kState);
  AFEIS_OPEN(programs_in_, msg::ProgramPubSubType, topic::kPrograms);
  AFEIS_OPEN(capabilities_in_, msg::VehicleCapabilitiesPubSubType, topic::kCapabilities);
  AFEIS_OPEN(status_in_, msg::VehicleStatusPubSubType, topic::kStatus);
  AFEIS_OPEN(acks_in_, msg::ProgramAckPubSubType, topic::kAcks);
#undef AFEIS_OPEN
  return o;
}

std::string Observer::describe_state(const msg::InterpreterState& s) const {
  std::string line = "interpreter " + s.interpreter_id().to_string() + ": keymap " + std::to_string(s.active_keymap());
  line += ", entered [" + join(strings(s.pending()), " ") + "]";
  std::vector<std::string> kinds;
  for (const auto& k : s.expected_kinds()) kinds.push_back(k.to_string());
  line += ", next: " + (kinds.empty() ? std::string("-") : join(kinds, "|"));
  if (!s.expected_gestures().empty()) {
    std::vector<std::string> g = strings(s.expected_gestures());
    if (g.size() > 12) {
      g.resize(12);
      g.push_back("...");
    }
    line += " (" + join(g, " ") + ")";
  }
  std::vector<std::string> fns, vars;
  for (const auto& f : s.functions()) fns.push_back(std::to_string(f.slot()) + ": " + join(strings(f.source()), " "));
  for (const auto& v : s.variables()) vars.push_back(std::to_string(v.slot()) + "=" + interpreter::json_number(v.value()));
  line += ", functions {" + join(fns, "; ") + "}";
  line += ", variables {" + join(vars, ", ") + "}";
  line += ", target " + (s.target().size() ? s.target().to_string() : std::string("all"));
  line += ", programs sent " + std::to_string(s.programs_sent());
  if (s.last_error().size()) line += ", last error: " + s.last_error().to_string();
  return line;
}

std::string Observer::describe_status(const msg::VehicleStatus& s) const {
  std::string line = "vehicle " + s.vehicle_id().to_string() + ": " + mode_name(s.mode());
  if (s.program_id().size()) line += " " + s.program_id().to_string();
  if (s.command_index() >= 0) line += " command " + std::to_string(s.command_index() + 1) + " " + s.command_name().to_string();
  line += ", depth " + fixed(s.depth(), 2) + " m, x " + fixed(s.x(), 2) + " y " + fixed(s.y(), 2) + " m, heading " +
          fixed(s.heading(), 0) + " deg, battery " + fixed(100.0 * s.battery(), 0) + "%, photos " +
          std::to_string(s.snapshots());
  for (const auto& f : s.faults()) line += ", fault: " + f.to_string();
  return line;
}

std::vector<std::string> Observer::poll() {
  std::vector<std::string> out;
  vocabulary_in_->take([&](const msg::GestureVocabulary& v, const auto&) {
    vocabularies_[v.source_id().to_string()] = strings(v.classes());
    out.push_back("camera " + v.source_id().to_string() + ": model " + v.model().to_string() + ", " +
                  std::to_string(v.classes().size()) + " gestures");
  });
  frames_in_->take([&](const msg::GestureFrame& f, const auto&) {
    ++frames_;
    const std::string source = f.source_id().to_string();
    std::string seen = "-";
    auto names = vocabularies_.find(source);
    if (f.class_index() >= 0) {
      seen = names != vocabularies_.end() && static_cast<std::size_t>(f.class_index()) < names->second.size()
                 ? names->second[static_cast<std::size_t>(f.class_index())]
                 : "#" + std::to_string(f.class_index());
    } else if (f.hand().width() > 0) {
      seen = "?";
    }
    auto& last = last_seen_[source];
    if (seen != last) {
      last = seen;
      out.push_back("camera " + source + ": " +
                    (seen == "-" ? std::string("no hand")
                     : seen == "?" ? std::string("a hand, no gesture it knows")
                                   : seen + " (" + fixed(f.confidence(), 2) + ")") +
                    ", " + fixed(f.segment_ms() + f.classify_ms(), 2) + " ms");
    }
  });
  signals_in_->take([&](const msg::Signal& s, const auto&) {
    static const char* names[] = {"accepted", "ignored", "undone", "ABORT", "rejected"};
    out.push_back("signal " + std::to_string(s.index()) + " of " + s.interpreter_id().to_string() + ": " +
                  s.gesture().to_string() + " " + names[static_cast<int>(s.disposition())] + " (camera " +
                  s.source_id().to_string() + ")");
    signals_.push_back(s);
  });
  state_in_->take([&](const msg::InterpreterState& s, const auto&) {
    states_[s.interpreter_id().to_string()] = s;
    std::string line = describe_state(s);
    std::string& last = last_state_line_[s.interpreter_id().to_string()];
    if (line != last) out.push_back(line);
    last = std::move(line);
  });
  capabilities_in_->take([&](const msg::VehicleCapabilities& c, const auto&) {
    VehicleView& v = vehicles_[c.vehicle_id().to_string()];
    v.id = c.vehicle_id().to_string();
    v.capabilities = from_msg(c);
    std::vector<std::string> names;
    for (const auto& cmd : c.commands()) names.push_back(cmd.name().to_string());
    out.push_back("vehicle " + v.id + " (" + c.kind().to_string() + ") accepts " + join(names, " "));
  });
  status_in_->take([&](const msg::VehicleStatus& s, const eprosima::fastdds::dds::SampleInfo& info) {
    VehicleView& v = vehicles_[s.vehicle_id().to_string()];
    v.id = s.vehicle_id().to_string();
    publication_vehicle_[info.publication_handle] = v.id;
    const bool was_alive = v.alive;
    v.alive = true;
    v.status = s;
    const std::string key = std::string(mode_name(s.mode())) + "|" + s.program_id().to_string() + "|" +
                            std::to_string(s.command_index()) + "|" + std::to_string(s.snapshots());
    if (!was_alive || last_status_line_[v.id] != key) {
      last_status_line_[v.id] = key;
      out.push_back(describe_status(s));
    }
  });
  for (const auto& e : status_in_->events()) {
    if (e.kind == ReaderEvent::Kind::kDeadlineMissed) continue;
    auto it = publication_vehicle_.find(e.publication);
    if (it == publication_vehicle_.end()) continue;
    VehicleView& v = vehicles_[it->second];
    const bool alive = e.kind == ReaderEvent::Kind::kLivelinessGained;
    if (v.alive != alive) out.push_back("vehicle " + v.id + (alive ? ": back" : ": LOST (liveliness lost)"));
    v.alive = alive;
  }
  programs_in_->take([&](const msg::Program& p, const auto&) {
    const std::string id = p.program_id().to_string();
    ProgramView& pv = programs_[id];
    if (pv.program.program_id().size() != 0) return;  // seen before (durability)
    pv.program = p;
    const std::string to = p.vehicle_id().to_string() == kAllVehicles ? "all vehicles" : p.vehicle_id().to_string();
    out.push_back(p.kind() == msg::PROGRAM_ABORT ? "ABORT " + id + " → " + to
                                                 : "program " + id + " → " + to + ": " + describe(from_msg(p.commands())));
  });
  acks_in_->take([&](const msg::ProgramAck& a, const auto&) {
    const std::string vid = a.vehicle_id().to_string(), pid = a.program_id().to_string();
    VehicleView& v = vehicles_[vid];
    v.id = vid;
    if (a.kind() == msg::ACK_FEEDBACK) {
      ++v.feedback;
      return;
    }
    ProgramView& pv = programs_[pid];
    pv.acks[vid].push_back(a.kind());
    if (a.kind() == msg::ACK_COMPLETED) {
      v.completed.push_back(pid);
    } else if (a.kind() == msg::ACK_ABORTED) {
      v.aborted.push_back(pid);
    } else if (a.kind() == msg::ACK_REJECTED) {
      v.rejected.push_back(pid);
    }
    out.push_back("ack " + vid + " " + pid + ": " + ack_name(a.kind()) +
                  (a.reason().size() ? " (" + a.reason().to_string() + ")" : ""));
  });
  return out;
}

interpreter::Program Observer::executed(const std::string& vehicle_id) const {
  interpreter::Program out;
  auto v = vehicles_.find(vehicle_id);
  if (v == vehicles_.end()) return out;
  for (const auto& pid : v->second.completed) {
    auto p = programs_.find(pid);
    if (p == programs_.end()) continue;
    for (auto& c : from_msg(p->second.program.commands())) out.push_back(std::move(c));
  }
  return out;
}

std::vector<std::string> Observer::summary() const {
  std::vector<std::string> out;
  for (const auto& [id, s] : states_) out.push_back(describe_state(s));
  for (const auto& [id, v] : vehicles_) {
    std::string line = v.status ? describe_status(*v.status) : "vehicle " + id + ": no status yet";
    if (!v.alive) line += " [LOST]";
    line += "; completed " + std::to_string(v.completed.size()) + " programs (" + describe(executed(id)) + ")";
    out.push_back(line);
  }
  return out;
}

}  // namespace afeis::services
