#include "interpreter_core.hpp"

#include <algorithm>
#include <cmath>

#include "convert.hpp"
#include "ids.hpp"
#include "log.hpp"
#include "signal_journal.hpp"

namespace afeis::services {

namespace ip = afeis::interpreter;

const char* disposition_text(ip::Disposition d) {
  switch (d) {
    case ip::Disposition::kAccepted: return "accepted";
    case ip::Disposition::kIgnored: return "ignored (no meaning in this keymap, or skipped after a rejected statement)";
    case ip::Disposition::kUndone: return "undo";
    case ip::Disposition::kAborted: return "ABORT";
    case ip::Disposition::kRejected: return "rejected";
  }
  return "?";
}

namespace {

// The IDL's bounds of KeymapSet (idl/afeis.idl).
constexpr std::size_t kMaxKeymapTables = 32, kMaxKeymapEntries = 256;
constexpr std::size_t kMaxKeymapName = 128, kMaxGesture = 64, kMaxMeaning = 160;

// `text` cut to at most `max` bytes, not inside a UTF-8 character; `what`
// names it in the warning when it is cut.
std::string fit(const std::string& text, std::size_t max, const std::string& what) {
  if (text.size() <= max) return text;
  std::size_t n = max;
  while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0) == 0x80) --n;  // a continuation byte
  log_warn(what + " is " + std::to_string(text.size()) + " bytes long; afeis/keymaps shows its first " +
           std::to_string(n));
  return text.substr(0, n);
}

}  // namespace

std::vector<KeymapTableOutput> keymap_tables(const ip::KeymapSet& set) {
  std::vector<KeymapTableOutput> out;
  for (const auto& [slot, km] : set.slots) {
    if (out.size() == kMaxKeymapTables) {
      log_warn("the keymap set has " + std::to_string(set.slots.size()) + " files; afeis/keymaps shows the first " +
               std::to_string(kMaxKeymapTables) + " slots, up to slot " + std::to_string(out.back().slot));
      break;
    }
    KeymapTableOutput t;
    t.slot = slot;
    const std::string file = km.path.substr(km.path.find_last_of('/') + 1);  // npos + 1: the whole path
    t.name = fit(file, kMaxKeymapName, "keymap file name " + file);
    for (const auto& [gesture, meaning] : km.gestures) {
      if (t.entries.size() == kMaxKeymapEntries) {
        log_warn(km.path + ": " + std::to_string(km.gestures.size()) + " gestures; afeis/keymaps shows the first " +
                 std::to_string(kMaxKeymapEntries) + " by name, up to " + t.entries.back().first);
        break;
      }
      t.entries.emplace_back(fit(gesture, kMaxGesture, km.path + ": gesture " + gesture),
                             fit(ip::describe(meaning), kMaxMeaning, km.path + ": the meaning of " + gesture));
    }
    out.push_back(std::move(t));
  }
  return out;
}

InterpreterCore::InterpreterCore(InterpreterSettings settings, LineJournal journal)
    : s_(std::move(settings)), interp_(s_.keymaps, s_.options), journal_(std::move(journal)) {}

Status InterpreterCore::restore() {
  std::int64_t n = 0;
  std::size_t skipped = 0;
  // The last program sent to each target, to send again below. An old
  // journal's "program SEQ" line names the program of the signal before it.
  std::map<std::string, ProgramOutput> last_sent;
  std::optional<ProgramOutput> unnamed;
  const auto sent = [&](ProgramOutput p, std::uint64_t seq) {
    p.seq = seq;
    p.program_id = s_.id + "/" + std::to_string(seq);
    last_sent[p.vehicle_id] = std::move(p);
  };
  for (std::size_t i = 0; i < journal_.lines().size(); ++i) {
    const std::string at = journal_.path() + ":" + std::to_string(i + 1) + ": ";
    auto entry = parse_signal_journal_line(journal_.lines()[i]);
    if (!entry.ok()) {
      // One unreadable line costs what it held, not the rest (docs/faults.md).
      log_warn(at + entry.error().message + "; skipped, the other lines are kept");
      ++skipped;
      continue;
    }
    if (const auto* signal = std::get_if<SignalEntry>(&*entry)) {
      interp_.tick(signal->t_ms);
      const ip::FeedResult result = interp_.feed(signal->gesture, signal->t_ms);
      ++signal_index_;
      ++n;
      unnamed.reset();
      std::optional<ProgramOutput> out;
      for (const auto& e : result.events) {
        if (e.kind != ip::Event::Kind::kProgram && e.kind != ip::Event::Kind::kAbort) continue;
        const bool abort = e.kind == ip::Event::Kind::kAbort;
        auto t = abort ? Result<std::string>(std::string(kAllVehicles)) : target();
        if (t.ok()) out = ProgramOutput{*t, "", 0, abort, e.program, signal->t_ms};
      }
      if (signal->program_seq > 0 && out) sent(std::move(*out), signal->program_seq);
      else if (signal->program_seq > 0) {
        log_warn(at + "this signal sent program " + s_.id + "/" + std::to_string(signal->program_seq) +
                 ", but with these keymaps it completes none; it is not sent again");
      } else {
        unnamed = std::move(out);
      }
      seq_ = std::max(seq_, signal->program_seq);
    } else {
      // At most kMaxProgramSeq, so the ++ of the next program cannot wrap.
      const std::uint64_t seq = std::get<ProgramEntry>(*entry).seq;
      seq_ = std::max(seq_, seq);
      if (unnamed) sent(std::move(*unnamed), seq);
      unnamed.reset();
    }
  }
  if (skipped > 0) {
    // Each skipped line may have named the newest program: ids are skipped
    // past all of them, so that none a vehicle may have run is handed out
    // again (a vehicle ignores an id it has run).
    seq_ = std::min<std::uint64_t>(kMaxProgramSeq, seq_ + skipped);
    log_warn(journal_.path() + ": " + std::to_string(skipped) + " line(s) skipped; the next program id is " + s_.id +
             "/" + std::to_string(seq_ + 1) + " (past any id a skipped line may have held)");
  }
  if (n > 0) {
    log_info("restored " + std::to_string(n) + " signals from " + journal_.path() + ": " +
             std::to_string(interp_.functions().size()) + " functions, " +
             std::to_string(interp_.variables().size()) + " variables, keymap " +
             std::to_string(interp_.active_keymap()) + ", " + std::to_string(seq_) + " programs sent");
  }
  // The last program to each target is sent again, with its own id and time:
  // the one journalled just before a kill may never have left this process,
  // and a vehicle ignores an id it has run (and refuses a stale one).
  std::vector<ProgramOutput> again;
  for (auto& [to, p] : last_sent) again.push_back(std::move(p));
  std::sort(again.begin(), again.end(), [](const auto& a, const auto& b) { return a.seq < b.seq; });
  for (auto& p : again) {
    log_info("sending " + std::string(p.abort ? "ABORT " : "program ") + p.program_id +
             " again (the last one sent before the restart; a vehicle that has it ignores it)");
    programs_.push_back(std::move(p));
  }
  changed_ = true;
  return Status::Ok();
}

bool InterpreterCore::good_id(const std::string& id, const char* what) {
  const Status st = check_id(id, what);
  if (st.ok()) return true;
  if (warned_ids_.insert(id).second) log_warn(st.message() + "; its samples are ignored");
  return false;
}

void InterpreterCore::on_vocabulary(const std::string& source, std::vector<std::string> names,
                                    const std::string& model) {
  if (!good_id(source, "a gesture/vocabulary sample's source_id")) return;
  std::string unknown;
  for (const auto& n : names) {
    if (!interp_.keymaps().knows(n)) unknown += (unknown.empty() ? "" : ", ") + n;
  }
  if (!unknown.empty()) {
    log_warn("recognizer " + source + " knows gestures no keymap names (they are ignored): " + unknown);
  }
  log_info("recognizer " + source + ": " + std::to_string(names.size()) + " gestures (" + model + ")");
  class_names_[source] = std::move(names);
}

void InterpreterCore::on_capabilities(const std::string& vehicle_id, vehicle::Capabilities capabilities,
                                      const std::string& kind) {
  if (!good_id(vehicle_id, "a vehicle/capabilities sample's vehicle_id")) return;
  log_info("vehicle " + vehicle_id + " (" + kind + "): " + std::to_string(capabilities.commands.size()) +
           " commands");
  vehicles_[vehicle_id].capabilities = std::move(capabilities);
  changed_ = true;
}

void InterpreterCore::on_status(const std::string& vehicle_id) {
  if (!good_id(vehicle_id, "a vehicle/status sample's vehicle_id")) return;
  VehicleInfo& v = vehicles_[vehicle_id];
  if (!v.alive) {
    log_info("vehicle " + vehicle_id + " is alive");
    changed_ = true;
  }
  v.alive = v.status_seen = true;
}

void InterpreterCore::on_vehicle_lost(const std::string& vehicle_id) {
  if (vehicles_.count(vehicle_id) == 0) return;  // never seen: nothing to lose
  VehicleInfo& v = vehicles_[vehicle_id];
  if (v.alive) log_warn("vehicle " + vehicle_id + " is gone (liveliness lost)");
  v.alive = false;
  changed_ = true;
}

void InterpreterCore::on_ack(const AckInput& a) {
  if (a.program_id.rfind(s_.id + "/", 0) != 0) return;  // another interpreter's
  if (!good_id(a.vehicle_id, "a vehicle/acks sample's vehicle_id")) return;
  const std::string& vid = a.vehicle_id;
  const std::string& pid = a.program_id;
  switch (a.kind) {
    case AckKind::kAccepted: log_info(vid + " accepted " + pid); break;
    case AckKind::kCompleted: log_info(vid + " completed " + pid); break;
    case AckKind::kAborted: log_info(vid + " aborted " + pid + (a.reason.empty() ? "" : ": " + a.reason)); break;
    case AckKind::kRejected:
      set_error(vid + " rejected program " + pid + ": " + a.reason, -1);
      log_warn(last_error_);
      break;
    case AckKind::kFeedback: break;
  }
}

// The source's clock now, estimated from its last frame.
std::int64_t InterpreterCore::source_now(const std::string& source, std::int64_t now) const {
  auto it = last_frame_.find(source);
  if (it == last_frame_.end()) return now;
  return it->second.first + (now - it->second.second);
}

void InterpreterCore::on_frame(const FrameInput& f, std::int64_t now) {
  if (!s_.sources.empty() && s_.sources.count(f.source) == 0) return;
  // Frames of a camera whose vocabulary was refused never get past the next check.
  auto names = class_names_.find(f.source);
  if (names == class_names_.end()) {
    if (warned_vocabulary_.insert(f.source).second) {
      log_warn("frames from " + f.source + " but no gesture/vocabulary yet; waiting for it");
    }
    return;
  }
  ip::Recognition r;
  r.t_ms = f.t_ms;
  auto& last = last_frame_[f.source];
  if (r.t_ms < last.first) r.t_ms = last.first;  // the filter needs time that does not go back
  last = {r.t_ms, now};
  if (f.class_index >= 0 && static_cast<std::size_t>(f.class_index) < names->second.size()) {
    r.gesture = names->second[static_cast<std::size_t>(f.class_index)];
    r.confidence = f.confidence;
  }
  auto& filter = filters_[f.source];
  if (!filter) filter = ip::make_confirmation_filter(s_.confirmation).value();
  for (const auto& sig : filter->push(r)) accept(sig.gesture, f.source, now);
}

void InterpreterCore::tick(std::int64_t now) {
  for (auto& [source, filter] : filters_) {
    for (const auto& sig : filter->flush(source_now(source, now))) accept(sig.gesture, source, now);
  }
  for (const auto& e : interp_.tick(now)) {
    handle(e);
    changed_ = true;
  }
}

void InterpreterCore::on_send_failed(const std::string& message) {
  set_error(message, -1);
  log_error(message);
}

// One confirmed signal: feed it, journal it with the id of the program it
// completes (one line: a kill leaves both or neither), then act on it. A
// signal that cannot be journalled is taken back and refused, so that what
// the diver sees is what a restart restores.
void InterpreterCore::accept(const std::string& gesture, const std::string& source, std::int64_t now) {
  if (gesture == last_gesture_ && source != last_source_ && now - last_accept_ms_ < s_.merge_ms) {
    log_debug("signal " + gesture + " from " + source + " is the one " + last_source_ + " confirmed");
    return;
  }
  last_gesture_ = gesture;
  last_source_ = source;
  last_accept_ms_ = now;
  const std::int64_t index = signal_index_;
  ip::Interpreter before = interp_;
  ip::FeedResult result = interp_.feed(gesture, now);
  // The program or ABORT this signal completes (one at most), where it goes,
  // and whether it may be sent.
  const ip::Event* out = nullptr;
  for (const auto& e : result.events) {
    if (e.kind == ip::Event::Kind::kProgram || e.kind == ip::Event::Kind::kAbort) out = &e;
  }
  const bool abort = out != nullptr && out->kind == ip::Event::Kind::kAbort;
  std::string to = kAllVehicles;
  Status sendable = Status::Ok();
  if (out != nullptr && !abort) {
    auto t = target();
    sendable = t.ok() ? check(*t, out->program) : Status(t.error());
    if (t.ok()) to = *t;
  }
  if (out != nullptr && sendable.ok() && seq_ >= kMaxProgramSeq) {
    // restore() refuses more; never wrap onto ids vehicles have run
    sendable = Error{std::to_string(kMaxProgramSeq) + " programs sent, the most ids can count"};
  }
  const std::uint64_t seq = out != nullptr && sendable.ok() ? seq_ + 1 : 0;
  if (const Status st = journal_.append(signal_line(now, gesture, seq)); !st.ok()) {
    if (!abort) {
      interp_ = std::move(before);
      set_error("signal " + std::to_string(index) + " (" + gesture + ") refused: " + st.message() +
                    "; everything entered before it is kept",
                index);
      log_error(last_error_);
      signals_.push_back(SignalOutput{index, gesture, ip::Disposition::kRejected, source});
      return;
    }
    // Stopping matters more; this process never hands the id out again.
    log_error(st.message() + " (the ABORT is sent all the same)");
  }
  ++signal_index_;
  if (seq > 0) seq_ = seq;
  // The events first: a program that is not sent makes the signal that
  // completed it a rejected one, so the diver hears of it (the vehicle
  // signs a rejection for it).
  bool refused = false;
  for (const auto& e : result.events) {
    if (&e != out) {
      handle(e);
    } else if (seq == 0) {
      set_error("program not sent (" + describe(e.program) + "): " + sendable.message(), index);
      log_warn(last_error_);
      refused = true;
    } else {
      ProgramOutput p{to, s_.id + "/" + std::to_string(seq), seq, abort, e.program, now};
      log_info(std::string(abort ? "ABORT" : "program") + " " + p.program_id + " → " +
               (to == kAllVehicles ? "all vehicles" : to) + (abort ? "" : ": " + describe(e.program)));
      programs_.push_back(std::move(p));
    }
  }
  if (refused) result.disposition = ip::Disposition::kRejected;
  signals_.push_back(SignalOutput{index, gesture, result.disposition, source});
  log_info("signal " + std::to_string(index) + ": " + gesture + " " + disposition_text(result.disposition));
  changed_ = true;
}

// Logs one event that sends nothing (accept() sends programs and ABORTs:
// only a signal completes one).
void InterpreterCore::handle(const ip::Event& e) {
  switch (e.kind) {
    case ip::Event::Kind::kProgram:
    case ip::Event::Kind::kAbort: break;
    case ip::Event::Kind::kError:
      set_error("signal " + std::to_string(e.error.index) + " (" + e.error.gesture + "): " + e.error.message, e.error.index);
      log_warn(last_error_);
      break;
    case ip::Event::Kind::kDefine: log_info("function " + std::to_string(e.slot) + " defined"); break;
    case ip::Event::Kind::kSet:
      log_info("variable " + std::to_string(e.slot) + " = " + ip::json_number(e.value) +
               (e.slot == s_.target_variable ? " (target: " + target_text() + ")" : ""));
      break;
    case ip::Event::Kind::kKeymap: log_info("keymap " + std::to_string(e.slot)); break;
    case ip::Event::Kind::kSkip:
      log_info("signal " + std::to_string(e.error.index) + " (" + e.error.gesture + "): " + e.error.message);
      break;
  }
}

// The vehicle the next program goes to, or an error.
Result<std::string> InterpreterCore::target() const {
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

std::string InterpreterCore::target_text() const {
  auto t = target();
  if (!t.ok()) return "invalid";
  return *t == kAllVehicles ? "all vehicles" : *t;
}

// Checks the program against the target's capabilities.
Status InterpreterCore::check(const std::string& target_id, const ip::Program& program) const {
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

void InterpreterCore::set_error(std::string message, std::int64_t index) {
  last_error_ = std::move(message);
  last_error_index_ = index;
  changed_ = true;
}

std::vector<SignalOutput> InterpreterCore::take_signals() { return std::exchange(signals_, {}); }
std::vector<ProgramOutput> InterpreterCore::take_programs() { return std::exchange(programs_, {}); }
bool InterpreterCore::take_state_changed() { return std::exchange(changed_, false); }

StateOutput InterpreterCore::state() const {
  StateOutput st;
  for (const auto& sig : interp_.pending()) st.pending.push_back(sig.gesture);
  // Read-back: the statement in pending waits for CONFIRM, and that is all
  // that may come (besides UNDO and ABORT, never listed).
  if (interp_.awaiting_confirmation()) st.expected_kinds.push_back("CONFIRM");
  for (auto k : interp_.expected()) st.expected_kinds.push_back(ip::to_string(k));
  for (const auto& g : interp_.expected_gestures()) {
    if (st.expected_gestures.size() >= 256) break;
    st.expected_gestures.push_back(g);
  }
  st.active_keymap = interp_.active_keymap();
  auto t = target();
  st.target = t.ok() && *t != kAllVehicles ? *t : "";
  for (const auto& [slot, fn] : interp_.functions()) {
    st.functions.push_back({slot, static_cast<std::int64_t>(fn.body.size()), fn.source, fn.source_keymap});
  }
  for (const auto& [slot, value] : interp_.variables()) st.variables.emplace_back(slot, value);
  st.last_error = last_error_;
  st.last_error_index = last_error_index_;
  st.programs_sent = seq_;
  return st;
}

}  // namespace afeis::services
