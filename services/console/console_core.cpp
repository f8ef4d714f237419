#include "console_core.hpp"

#include <cstdio>

#include "afeis/interpreter/interpreter.hpp"
#include "convert.hpp"
#include "ids.hpp"
#include "log.hpp"

namespace afeis::services {

namespace {

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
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

std::string ConsoleCore::describe_state(const msg::InterpreterState& s) const {
  std::string line = "interpreter " + s.interpreter_id().to_string() + ": keymap " + std::to_string(s.active_keymap());
  line += ", entered [" + join(to_strings(s.pending()), " ") + "]";
  std::vector<std::string> kinds;
  for (const auto& k : s.expected_kinds()) kinds.push_back(k.to_string());
  line += ", next: " + (kinds.empty() ? std::string("-") : join(kinds, "|"));
  if (!s.expected_gestures().empty()) {
    std::vector<std::string> g = to_strings(s.expected_gestures());
    if (g.size() > 12) {
      g.resize(12);
      g.push_back("...");
    }
    line += " (" + join(g, " ") + ")";
  }
  std::vector<std::string> fns, vars;
  for (const auto& f : s.functions()) fns.push_back(std::to_string(f.slot()) + ": " + join(to_strings(f.source()), " "));
  for (const auto& v : s.variables()) vars.push_back(std::to_string(v.slot()) + "=" + interpreter::json_number(v.value()));
  line += ", functions {" + join(fns, "; ") + "}";
  line += ", variables {" + join(vars, ", ") + "}";
  line += ", target " + (s.target().size() ? s.target().to_string() : std::string("all"));
  line += ", programs sent " + std::to_string(s.programs_sent());
  if (s.last_error().size()) line += ", last error: " + s.last_error().to_string();
  return line;
}

std::string ConsoleCore::describe_status(const msg::VehicleStatus& s) const {
  std::string line = "vehicle " + s.vehicle_id().to_string() + ": " + mode_name(s.mode());
  if (s.program_id().size()) line += " " + s.program_id().to_string();
  if (s.command_index() >= 0) line += " command " + std::to_string(s.command_index() + 1) + " " + s.command_name().to_string();
  line += ", depth " + fixed(s.depth(), 2) + " m, x " + fixed(s.x(), 2) + " y " + fixed(s.y(), 2) + " m, heading " +
          fixed(s.heading(), 0) + " deg, battery " + fixed(100.0 * s.battery(), 0) + "%, photos " +
          std::to_string(s.snapshots());
  for (const auto& f : s.faults()) line += ", fault: " + f.to_string();
  return line;
}

void ConsoleCore::alert(bool alarm, std::string text) {
  alerts_.push_back(Alert{now_ns(), alarm, std::move(text)});
  while (alerts_.size() > kMaxAlerts) alerts_.pop_front();
}

bool ConsoleCore::good_id(const std::string& id, const char* what, std::vector<std::string>* lines) {
  const Status st = check_id(id, what);
  if (st.ok()) return true;
  if (bad_ids_.insert(id).second) lines->push_back("ignored: " + st.message());
  return false;
}

std::vector<std::string> ConsoleCore::on_vocabulary(const msg::GestureVocabulary& v) {
  std::vector<std::string> bad;
  if (!good_id(v.source_id().to_string(), "a gesture/vocabulary sample's source_id", &bad)) return bad;
  vocabularies_[v.source_id().to_string()] = to_strings(v.classes());
  cameras_[v.source_id().to_string()].model = v.model().to_string();
  ++version_;
  return {"camera " + v.source_id().to_string() + ": model " + v.model().to_string() + ", " +
          std::to_string(v.classes().size()) + " gestures"};
}

std::vector<std::string> ConsoleCore::on_frame(const msg::GestureFrame& f) {
  const std::string source = f.source_id().to_string();
  std::vector<std::string> bad;
  if (!good_id(source, "a gesture/frames sample's source_id", &bad)) return bad;
  ++frames_;
  ++version_;
  CameraView& camera = cameras_[source];
  ++camera.frames;
  camera.frame = f;
  std::string seen = "-";
  auto names = vocabularies_.find(source);
  if (f.class_index() >= 0) {
    seen = names != vocabularies_.end() && static_cast<std::size_t>(f.class_index()) < names->second.size()
               ? names->second[static_cast<std::size_t>(f.class_index())]
               : "#" + std::to_string(f.class_index());
  } else if (f.hand().width() > 0) {
    seen = "?";
  }
  // A recognizer with a left-hand model says which hand answered: "(left, 0.97)".
  const bool left = f.class_index() >= 0 && f.handedness().to_string() == "left";
  auto& last = last_seen_[source];
  if (seen + (left ? " left" : "") == last) return {};
  last = seen + (left ? " left" : "");
  return {"camera " + source + ": " +
          (seen == "-" ? std::string("no hand")
           : seen == "?" ? std::string("a hand, no gesture it knows")
                         : seen + " (" + (left ? "left, " : "") + fixed(f.confidence(), 2) + ")") +
          ", " + fixed(f.segment_ms() + f.classify_ms(), 2) + " ms"};
}

std::vector<std::string> ConsoleCore::on_signal(const msg::Signal& s) {
  std::vector<std::string> bad;
  if (!good_id(s.interpreter_id().to_string(), "an afeis/signals sample's interpreter_id", &bad)) return bad;
  static const char* names[] = {"accepted", "ignored", "undone", "ABORT", "rejected"};
  signals_.push_back(s);
  ++version_;
  return {"signal " + std::to_string(s.index()) + " of " + s.interpreter_id().to_string() + ": " +
          s.gesture().to_string() + " " + names[static_cast<int>(s.disposition())] + " (camera " +
          s.source_id().to_string() + ")"};
}

std::vector<std::string> ConsoleCore::on_state(const msg::InterpreterState& s) {
  std::vector<std::string> bad;
  if (!good_id(s.interpreter_id().to_string(), "an afeis/state sample's interpreter_id", &bad)) return bad;
  const std::string id = s.interpreter_id().to_string();
  auto before = states_.find(id);
  const bool new_error = s.last_error().size() && (before == states_.end() ||
                                                   before->second.last_error() != s.last_error() ||
                                                   before->second.last_error_index() != s.last_error_index());
  if (new_error) {
    alert(false, "interpreter " + id + ": " + s.last_error().to_string() +
                     (s.last_error_index() >= 0 ? " (signal " + std::to_string(s.last_error_index()) + ")" : ""));
  }
  states_[id] = s;
  ++version_;
  std::string line = describe_state(s);
  std::string& last = last_state_line_[s.interpreter_id().to_string()];
  std::vector<std::string> out;
  if (line != last) out.push_back(line);
  last = std::move(line);
  return out;
}

std::vector<std::string> ConsoleCore::on_capabilities(const msg::VehicleCapabilities& c) {
  std::vector<std::string> bad;
  if (!good_id(c.vehicle_id().to_string(), "a vehicle/capabilities sample's vehicle_id", &bad)) return bad;
  VehicleView& v = vehicles_[c.vehicle_id().to_string()];
  v.id = c.vehicle_id().to_string();
  v.kind = c.kind().to_string();
  v.capabilities = from_msg(c);
  ++version_;
  std::vector<std::string> names;
  for (const auto& cmd : c.commands()) names.push_back(cmd.name().to_string());
  return {"vehicle " + v.id + " (" + c.kind().to_string() + ") accepts " + join(names, " ")};
}

std::vector<std::string> ConsoleCore::on_status(const msg::VehicleStatus& s) {
  std::vector<std::string> bad;
  if (!good_id(s.vehicle_id().to_string(), "a vehicle/status sample's vehicle_id", &bad)) return bad;
  VehicleView& v = vehicles_[s.vehicle_id().to_string()];
  v.id = s.vehicle_id().to_string();
  const bool was_alive = v.alive;
  // A status after a loss (a cut tether mended) comes before the liveliness
  // event that would say so: say it here, once.
  const bool back = !was_alive && v.lost_ns != 0;
  if (back) alert(false, "vehicle " + v.id + " is back");
  for (const auto& f : s.faults()) {
    bool had = false;
    if (v.status) {
      for (const auto& g : v.status->faults()) had = had || g == f;
    }
    if (!had) alert(true, "vehicle " + v.id + " fault: " + f.to_string());
  }
  v.alive = true;
  v.lost_ns = 0;
  v.status = s;
  ++version_;
  if (v.track.empty() || s.stamp_ns() - v.track.back().stamp_ns >= 500'000'000) {
    if (v.track.size() >= VehicleView::kMaxTrack) {
      std::vector<TrackPoint> half;
      for (std::size_t i = 0; i < v.track.size(); i += 2) half.push_back(v.track[i]);
      v.track = std::move(half);
    }
    v.track.push_back({s.stamp_ns(), s.depth(), s.x(), s.y()});
  }
  const std::string key = std::string(mode_name(s.mode())) + "|" + s.program_id().to_string() + "|" +
                          std::to_string(s.command_index()) + "|" + std::to_string(s.snapshots());
  if (was_alive && last_status_line_[v.id] == key) return {};
  last_status_line_[v.id] = key;
  if (back) return {"vehicle " + v.id + ": back", describe_status(s)};
  return {describe_status(s)};
}

std::vector<std::string> ConsoleCore::on_liveliness(const std::string& vehicle_id, bool alive) {
  if (vehicles_.count(vehicle_id) == 0) return {};  // a vehicle never shown
  VehicleView& v = vehicles_[vehicle_id];
  v.id = vehicle_id;
  std::vector<std::string> out;
  if (v.alive != alive) {
    out.push_back("vehicle " + v.id + (alive ? ": back" : ": LOST (liveliness lost)"));
    if (alive) {
      alert(false, "vehicle " + v.id + " is back");
      v.lost_ns = 0;
    } else {
      alert(true, "vehicle " + v.id + " lost (no status for 1.5 s)");
      v.lost_ns = now_ns();
    }
    ++version_;
  }
  v.alive = alive;
  return out;
}

std::vector<std::string> ConsoleCore::on_writer_removed(const std::string& vehicle_id) {
  auto it = vehicles_.find(vehicle_id);
  if (it == vehicles_.end()) return {};
  if (it->second.alive) {
    alert(true, "vehicle " + vehicle_id + " lost (its service left)");
    it->second.lost_ns = now_ns();
  }
  it->second.alive = false;
  ++it->second.writers_removed;
  ++version_;
  return {"vehicle " + vehicle_id + ": gone (its status writer was removed)"};
}

std::vector<std::string> ConsoleCore::on_program(const msg::Program& p) {
  const std::string id = p.program_id().to_string();
  std::vector<std::string> bad;
  if (!good_id(p.interpreter_id().to_string(), "a vehicle/programs sample's interpreter_id", &bad)) return bad;
  if (p.vehicle_id().to_string() != kAllVehicles &&
      !good_id(p.vehicle_id().to_string(), "a vehicle/programs sample's vehicle_id", &bad)) {
    return bad;
  }
  ProgramView& pv = programs_[id];
  if (pv.program.program_id().size() != 0) return {};  // seen before (durability)
  pv.program = p;
  program_order_.push_back(id);
  ++version_;
  if (p.kind() == msg::PROGRAM_ABORT) alert(true, "ABORT " + id + " sent to every vehicle");
  const std::string to = p.vehicle_id().to_string() == kAllVehicles ? "all vehicles" : p.vehicle_id().to_string();
  return {p.kind() == msg::PROGRAM_ABORT ? "ABORT " + id + " → " + to
                                        : "program " + id + " → " + to + ": " + describe(from_msg(p.commands()))};
}

std::vector<std::string> ConsoleCore::on_ack(const msg::ProgramAck& a) {
  const std::string vid = a.vehicle_id().to_string(), pid = a.program_id().to_string();
  std::vector<std::string> bad;
  if (!good_id(vid, "a vehicle/acks sample's vehicle_id", &bad)) return bad;
  VehicleView& v = vehicles_[vid];
  v.id = vid;
  if (a.kind() == msg::ACK_FEEDBACK) {
    ++v.feedback;
    return {};
  }
  ProgramView& pv = programs_[pid];
  pv.acks[vid].push_back(a.kind());
  pv.ack_log.push_back(a);
  ++version_;
  if (a.kind() == msg::ACK_COMPLETED) {
    v.completed.push_back(pid);
  } else if (a.kind() == msg::ACK_ABORTED) {
    v.aborted.push_back(pid);
    alert(true, "vehicle " + vid + " aborted " + pid + (a.reason().size() ? ": " + a.reason().to_string() : ""));
  } else if (a.kind() == msg::ACK_REJECTED) {
    v.rejected.push_back(pid);
    alert(false, "vehicle " + vid + " refused " + pid + (a.reason().size() ? ": " + a.reason().to_string() : ""));
  }
  return {"ack " + vid + " " + pid + ": " + ack_name(a.kind()) +
          (a.reason().size() ? " (" + a.reason().to_string() + ")" : "")};
}

std::vector<std::string> ConsoleCore::on_preview(const msg::CameraPreview& p) {
  std::vector<std::string> bad;
  if (!good_id(p.source_id().to_string(), "a camera/preview sample's source_id", &bad)) return bad;
  CameraView& camera = cameras_[p.source_id().to_string()];
  camera.preview = p;
  ++camera.previews;
  ++version_;
  return {};
}

std::vector<std::string> ConsoleCore::on_keymaps(const msg::KeymapSet& k) {
  const std::string id = k.interpreter_id().to_string();
  std::vector<std::string> bad;
  if (!good_id(id, "an afeis/keymaps sample's interpreter_id", &bad)) return bad;
  keymaps_[id] = k;
  ++version_;
  return {};  // the text view prints the keymap slot with the state
}

interpreter::Program ConsoleCore::executed(const std::string& vehicle_id) const {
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

std::vector<std::string> ConsoleCore::summary() const {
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
