#include "web_state.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "afeis/interpreter/interpreter.hpp"
#include "convert.hpp"

namespace afeis::services {

namespace {

using interpreter::json_number;
using interpreter::json_string;

// A JSON object or array written field by field: commas are its business.
class Json {
 public:
  Json& open(char c) {
    comma();
    s_ += c;
    first_ = true;
    return *this;
  }
  Json& close(char c) {
    s_ += c;
    first_ = false;
    return *this;
  }
  // The key of the next value, inside an object.
  Json& key(const char* k) {
    comma();
    s_ += json_string(k);
    s_ += ':';
    first_ = true;
    return *this;
  }
  Json& str(const std::string& v) { return raw(json_string(v)); }
  // Rounded to `digits` decimals, so a snapshot is not mostly float noise.
  Json& num(double v, int digits = 3) {
    if (!std::isfinite(v)) return raw("null");
    const double scale = std::pow(10.0, digits);
    return raw(json_number(std::round(v * scale) / scale));
  }
  Json& integer(std::int64_t v) { return raw(std::to_string(v)); }
  Json& boolean(bool v) { return raw(v ? "true" : "false"); }
  Json& raw(const std::string& v) {
    comma();
    s_ += v;
    return *this;
  }
  Json& field(const char* k, const std::string& v) { return key(k).str(v); }
  Json& field(const char* k, const char* v) { return key(k).str(v); }
  Json& field_int(const char* k, std::int64_t v) { return key(k).integer(v); }
  Json& field_num(const char* k, double v, int digits = 3) { return key(k).num(v, digits); }
  Json& field_bool(const char* k, bool v) { return key(k).boolean(v); }
  std::string take() { return std::move(s_); }

 private:
  void comma() {
    if (!first_) s_ += ',';
    first_ = false;
  }
  std::string s_;
  bool first_ = true;
};

std::int64_t ms(std::int64_t ns) { return ns / 1'000'000; }

const char* disposition_name(msg::Disposition d) {
  switch (d) {
    case msg::DISPOSITION_ACCEPTED: return "ACCEPTED";
    case msg::DISPOSITION_IGNORED: return "IGNORED";
    case msg::DISPOSITION_UNDONE: return "UNDONE";
    case msg::DISPOSITION_ABORTED: return "ABORTED";
    case msg::DISPOSITION_REJECTED: return "REJECTED";
  }
  return "?";
}

// The active keymap of an interpreter: gesture → meaning.
struct ActiveKeymap {
  const msg::KeymapTable* table = nullptr;
  std::map<std::string, std::string> meaning;
  std::string of(const std::string& gesture) const {
    auto it = meaning.find(gesture);
    return it == meaning.end() ? std::string() : it->second;
  }
};

ActiveKeymap active_keymap(const ConsoleCore& core, const msg::InterpreterState& s) {
  ActiveKeymap k;
  auto set = core.keymaps().find(s.interpreter_id().to_string());
  if (set == core.keymaps().end()) return k;
  for (const auto& t : set->second.keymaps()) {
    if (t.slot() != s.active_keymap()) continue;
    k.table = &t;
    for (const auto& e : t.entries()) k.meaning[e.gesture().to_string()] = e.meaning().to_string();
  }
  return k;
}

void gestures(Json& j, const char* key, const std::vector<std::string>& names, const ActiveKeymap& k) {
  j.key(key).open('[');
  for (const auto& g : names) j.open('{').field("gesture", g).field("meaning", k.of(g)).close('}');
  j.close(']');
}

void cameras(Json& j, const ConsoleCore& core) {
  j.key("cameras").open('[');
  for (const auto& [id, c] : core.cameras()) {
    j.open('{').field("id", id).field("model", c.model).field_int("frames", static_cast<std::int64_t>(c.frames));
    const auto names = core.vocabularies().find(id);
    auto name_of = [&](int index) -> std::string {
      if (index < 0) return "";
      if (names != core.vocabularies().end() && static_cast<std::size_t>(index) < names->second.size()) {
        return names->second[static_cast<std::size_t>(index)];
      }
      return "#" + std::to_string(index);
    };
    if (c.frame) {
      const msg::GestureFrame& f = *c.frame;
      j.field_int("seq", static_cast<std::int64_t>(f.seq()))
          .field_int("width", f.width())
          .field_int("height", f.height())
          .field("gesture", name_of(f.class_index()))
          .field_num("confidence", f.class_index() >= 0 ? f.confidence() : 0.0);
      j.key("top").open('[');
      for (std::size_t i = 0; i < f.top().size() && i < 3; ++i) {
        j.open('{').field("gesture", name_of(f.top()[i].class_index())).field_num("p", f.top()[i].probability()).close('}');
      }
      j.close(']');
      j.key("hand")
          .open('{')
          .field_int("x", f.hand().x())
          .field_int("y", f.hand().y())
          .field_int("width", f.hand().width())
          .field_int("height", f.hand().height())
          .close('}');
      j.field_num("ms", f.segment_ms() + f.classify_ms(), 2);
    }
    j.field_int("previews", static_cast<std::int64_t>(c.previews));
    j.close('}');
  }
  j.close(']');
}

void interpreters(Json& j, const ConsoleCore& core) {
  j.key("interpreters").open('[');
  for (const auto& [id, s] : core.interpreters()) {
    const ActiveKeymap k = active_keymap(core, s);
    j.open('{').field("id", id);
    gestures(j, "pending", to_strings(s.pending()), k);
    j.key("expected_kinds").open('[');
    for (const auto& e : s.expected_kinds()) j.str(e.to_string());
    j.close(']');
    gestures(j, "expected", to_strings(s.expected_gestures()), k);
    j.field_int("active_keymap", s.active_keymap()).field("target", s.target().to_string());
    j.key("keymap");
    if (k.table) {
      j.open('{').field_int("slot", k.table->slot()).field("name", k.table->name().to_string());
      std::vector<std::string> names;
      for (const auto& e : k.table->entries()) names.push_back(e.gesture().to_string());
      gestures(j, "entries", names, k);
      j.close('}');
    } else {
      j.raw("null");
    }
    j.key("functions").open('[');
    for (const auto& f : s.functions()) {
      j.open('{').field_int("slot", f.slot()).field_int("commands", f.commands());
      j.key("source").open('[');
      for (const auto& g : f.source()) j.str(g.to_string());
      j.close(']').close('}');
    }
    j.close(']');
    j.key("variables").open('[');
    for (const auto& v : s.variables()) j.open('{').field_int("slot", v.slot()).field_num("value", v.value(), 6).close('}');
    j.close(']');
    j.field("last_error", s.last_error().to_string())
        .field_int("last_error_index", s.last_error_index())
        .field_int("programs_sent", static_cast<std::int64_t>(s.programs_sent()));
    j.close('}');
  }
  j.close(']');
}

void signals(Json& j, const ConsoleCore& core) {
  constexpr std::size_t kMax = 60;
  const auto& all = core.signals();
  j.key("signals").open('[');
  for (std::size_t i = all.size() > kMax ? all.size() - kMax : 0; i < all.size(); ++i) {
    const msg::Signal& s = all[i];
    j.open('{')
        .field("interpreter", s.interpreter_id().to_string())
        .field_int("index", s.index())
        .field("gesture", s.gesture().to_string())
        .field("disposition", disposition_name(s.disposition()))
        .field("source", s.source_id().to_string())
        .field_int("t_ms", ms(s.stamp_ns()))
        .close('}');
  }
  j.close(']');
}

void vehicles(Json& j, const ConsoleCore& core, const WebStateInfo& info) {
  j.key("vehicles").open('[');
  for (const auto& [id, v] : core.vehicles()) {
    j.open('{').field("id", id).field("kind", v.kind).field_bool("alive", v.alive).field_int("lost_ms", ms(v.lost_ns));
    if (v.status) {
      const msg::VehicleStatus& s = *v.status;
      j.field("mode", mode_name(s.mode()))
          .field_num("depth", s.depth())
          .field_num("heading", s.heading(), 1)
          .field_num("x", s.x())
          .field_num("y", s.y())
          .field_num("battery", s.battery())
          .field("program_id", s.program_id().to_string())
          .field_int("command_index", s.command_index())
          .field("command_name", s.command_name().to_string())
          .field_int("snapshots", s.snapshots());
      j.key("faults").open('[');
      for (const auto& f : s.faults()) j.str(f.to_string());
      j.close(']');
    } else {
      j.field("mode", "").key("faults").open('[').close(']');
    }
    j.key("history").open('[');
    for (const auto& p : v.track) {
      j.open('[').num(static_cast<double>(p.stamp_ns - info.start_ns) / 1e9, 1).num(p.depth).num(p.x).num(p.y).close(']');
    }
    j.close(']');
    j.close('}');
  }
  j.close(']');
}

void programs(Json& j, const ConsoleCore& core) {
  constexpr std::size_t kMax = 40;
  const auto& order = core.program_order();
  j.key("programs").open('[');
  for (std::size_t n = 0; n < order.size() && n < kMax; ++n) {
    const std::string& id = order[order.size() - 1 - n];
    const ProgramView& pv = core.programs().at(id);
    const msg::Program& p = pv.program;
    j.open('{')
        .field("id", id)
        .field("interpreter", p.interpreter_id().to_string())
        .field("target", p.vehicle_id().to_string())
        .field("kind", p.kind() == msg::PROGRAM_ABORT ? "ABORT" : "EXECUTE")
        .field_int("t_ms", ms(p.stamp_ns()));
    j.key("commands").open('[');
    for (const auto& c : from_msg(p.commands())) j.str(describe(c));
    j.close(']');
    j.key("acks").open('[');
    for (const auto& a : pv.ack_log) {
      j.open('{')
          .field("vehicle", a.vehicle_id().to_string())
          .field("kind", ack_name(a.kind()))
          .field_int("command_index", a.command_index())
          .field("reason", a.reason().to_string())
          .close('}');
    }
    j.close(']');
    j.key("outcome").open('{');
    for (const auto& [vehicle, kinds] : pv.acks) {
      if (!kinds.empty()) j.field(vehicle.c_str(), ack_name(kinds.back()));
    }
    j.close('}');
    j.close('}');
  }
  j.close(']');
}

void alerts(Json& j, const ConsoleCore& core) {
  j.key("alerts").open('[');
  const auto& all = core.alerts();
  for (auto it = all.rbegin(); it != all.rend(); ++it) {
    j.open('{').field_int("t_ms", ms(it->stamp_ns)).field("level", it->alarm ? "alarm" : "warn").field("text", it->text);
    j.close('}');
  }
  j.close(']');
}

}  // namespace

std::string web_state_json(const ConsoleCore& core, const WebStateInfo& info) {
  Json j;
  j.open('{').field_int("version", static_cast<std::int64_t>(info.version)).field_int("now_ms", ms(info.now_ns));
  j.key("console")
      .open('{')
      .field("id", info.console_id)
      .field_int("domain", info.domain)
      .field_bool("allow_abort", info.allow_abort)
      .field_bool("token_required", info.token_required)
      .close('}');
  cameras(j, core);
  interpreters(j, core);
  signals(j, core);
  vehicles(j, core, info);
  programs(j, core);
  alerts(j, core);
  j.close('}');
  return j.take();
}

std::string web_preview_json(const std::string& camera, const CameraView& view) {
  if (!view.preview) return "";
  const msg::CameraPreview& p = *view.preview;
  Json j;
  j.open('{')
      .field("camera", camera)
      .field_int("seq", static_cast<std::int64_t>(p.seq()))
      .field_int("width", p.width())
      .field_int("height", p.height())
      .field("jpeg", base64(p.jpeg().data(), p.jpeg().size()))
      .close('}');
  return j.take();
}

std::string base64(const std::uint8_t* bytes, std::size_t n) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const std::uint32_t b0 = bytes[i];
    const std::uint32_t b1 = i + 1 < n ? bytes[i + 1] : 0;
    const std::uint32_t b2 = i + 2 < n ? bytes[i + 2] : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += i + 1 < n ? abc[(v >> 6) & 63] : '=';
    out += i + 2 < n ? abc[v & 63] : '=';
  }
  return out;
}

}  // namespace afeis::services
