#include "vehicle_core.hpp"

#include <algorithm>

#include "afeis/vehicle/mavlink.hpp"
#include "afeis/vehicle/sim.hpp"
#include "convert.hpp"
#include "ids.hpp"
#include "log.hpp"

namespace afeis::services {

namespace {

AckKind ack_of(vehicle::ExecEvent::Kind k) {
  switch (k) {
    case vehicle::ExecEvent::Kind::kAccepted: return AckKind::kAccepted;
    case vehicle::ExecEvent::Kind::kRejected: return AckKind::kRejected;
    case vehicle::ExecEvent::Kind::kCompleted: return AckKind::kCompleted;
    case vehicle::ExecEvent::Kind::kAborted:
    case vehicle::ExecEvent::Kind::kFailed: return AckKind::kAborted;
    case vehicle::ExecEvent::Kind::kCommandStarted: break;
  }
  return AckKind::kFeedback;
}

}  // namespace

Status check_adapter(const VehicleSettings& s) {
  if (s.adapter == "sim") return vehicle::check_sim_config(s.sim);
  if (s.adapter == "mavlink") return vehicle::check_mavlink_config(s.mavlink);
  return Error{"unknown adapter '" + s.adapter + "' (this build has: sim, mavlink; a robot in another language "
               "speaks the IDL topics itself, see docs/vehicle-contract.md)"};
}

Result<std::unique_ptr<vehicle::Adapter>> make_adapter(const VehicleSettings& s) {
  AFEIS_CHECK(check_adapter(s));
  if (s.adapter == "mavlink") return vehicle::make_mavlink(s.mavlink);
  return vehicle::make_sim(s.sim);
}

VehicleCore::VehicleCore(VehicleSettings settings, std::unique_ptr<vehicle::Adapter> adapter,
                         vehicle::ProgramJournal journal)
    : s_(std::move(settings)), adapter_(std::move(adapter)), executor_(*adapter_), journal_(std::move(journal)),
      snapshots_(adapter_->state().snapshots), followed_(s_.follow_camera) {}

void VehicleCore::on_frame(const FrameInput& f, std::int64_t now_ns) {
  if (followed_.empty()) {
    followed_ = f.source_id;
    log_info("FOLLOW follows camera " + followed_ + " (the first heard; follow_camera chooses one)");
  }
  if (f.source_id != followed_) {
    if (ignored_cameras_.insert(f.source_id).second) {
      log_info("camera " + f.source_id + " is not followed (FOLLOW follows " + followed_ + ")");
    }
    return;
  }
  if (f.width <= 0 || f.height <= 0) return;  // no hand: FOLLOW times out on the silence
  // Clocks of one vehicle computer; a frame stamped ahead of ours counts as new.
  const double age_s = static_cast<double>(std::max<std::int64_t>(0, now_ns - f.stamp_ns)) / 1e9;
  adapter_->on_hand(vehicle::HandSighting{f.x, f.y, f.width, f.height, f.image_width, f.image_height, age_s});
}

void VehicleCore::start(std::int64_t now_ns) {
  for (const auto& line : journal_.skipped()) log_warn(line + "; skipped, the other lines are kept");
  if (!journal_.skipped().empty()) {
    // A skipped line may have been an "accepted ID": a program sent before
    // this start may have run already, so none of them runs now.
    distrust_before_ns_ = now_ns;
    log_warn(journal_.path() + ": " + std::to_string(journal_.skipped().size()) +
             " line(s) skipped; programs sent before this start are refused (they may have run already)");
  }
  for (const auto& id : journal_.unfinished()) {
    log_warn("program " + id + " was interrupted by a restart of this service; it is not run again");
    ack(id, AckKind::kAborted, -1, "interrupted by a restart of the vehicle service");
    record_done(id);
  }
}

void VehicleCore::on_program(const ProgramInput& p, std::int64_t now) {
  const std::string& id = p.program_id;
  if (p.vehicle_id != s_.id && p.vehicle_id != kAllVehicles) return;
  if (auto st = check_program_id(id, "program id"); !st.ok()) {
    // Not journalled: the journal holds only ids that follow the rule.
    if (reported_seen_.insert(id).second) {
      log_warn(st.message() + "; refused");
      ack(id, AckKind::kRejected, -1, st.message());
    }
    return;
  }
  if (journal_.seen(id)) {
    if (reported_seen_.insert(id).second) log_info("program " + id + " has been run already; not again");
    return;
  }
  if (p.stamp_ns < distrust_before_ns_) {
    log_warn("program " + id + " was sent before this start, and the program journal had unreadable lines; refused");
    if (auto st = journal_.record_accepted(id); st.ok()) record_done(id);
    ack(id, AckKind::kRejected, -1,
        "sent before the vehicle service started, and its program journal had unreadable lines (" + journal_.path() +
            "): it may have run already");
    return;
  }
  const double age_s = static_cast<double>(now - p.stamp_ns) / 1e9;
  if (age_s > s_.max_program_age_s) {
    const std::string age = std::to_string(static_cast<int>(age_s));
    log_warn("program " + id + " was sent " + age + " s ago; refused as stale");
    // Journalled as done, so a redelivery is not even looked at again.
    if (auto st = journal_.record_accepted(id); st.ok()) record_done(id);
    ack(id, AckKind::kRejected, -1,
        "stale: sent " + age + " s ago (max_program_age_s " + std::to_string(static_cast<int>(s_.max_program_age_s)) +
            ")");
    return;
  }
  if (auto st = journal_.record_accepted(id); !st.ok()) {
    log_error(st.message());
    ack(id, AckKind::kRejected, -1, "cannot journal the program: " + st.message());
    return;
  }
  if (p.abort) {
    log_warn("ABORT " + id);
    for (const auto& e : executor_.abort("ABORT " + id)) report(e);
    held_ = true;
    record_done(id);
    ack(id, AckKind::kCompleted, -1, "stopped and holding");
    return;
  }
  log_info("program " + id + ": " + describe(p.program));
  const vehicle::ExecEvent e = executor_.submit(id, p.program);
  if (e.kind == vehicle::ExecEvent::Kind::kAccepted) held_ = false;
  report(e);
}

void VehicleCore::on_signal(interpreter::Disposition d, std::int64_t index, const std::string& gesture) {
  const bool accepted = d == interpreter::Disposition::kAccepted;
  if (!accepted && d != interpreter::Disposition::kRejected) return;
  adapter_->feedback(accepted ? vehicle::Feedback::kSignalAccepted : vehicle::Feedback::kSignalRejected);
  ack("", AckKind::kFeedback, -1,
      "signal " + std::to_string(index) + " " + gesture + (accepted ? " accepted" : " rejected"));
}

void VehicleCore::tick(double dt_s) {
  // A photo taken during this tick's step belongs to the command that ran
  // before it: the tick may end that command, or its program, afterwards.
  const std::string program_id = executor_.running_program();
  const int command_index = executor_.running_command();
  const auto events = executor_.tick(dt_s);
  note_snapshots(program_id, command_index);
  for (const auto& e : events) report(e);
  for (const auto& line : adapter_->take_log()) {
    using L = vehicle::AdapterLog::Level;
    if (line.level == L::kError) log_error(line.text);
    else if (line.level == L::kWarning) log_warn(line.text);
    else log_info(line.text);
  }
}

void VehicleCore::note_snapshots(const std::string& program_id, int command_index) {
  const int now = adapter_->state().snapshots;
  if (now < snapshots_) {
    log_warn("the vehicle's photo count went back from " + std::to_string(snapshots_) + " to " +
             std::to_string(now) + "; counting on from there");
  }
  if (now > snapshots_) {
    int first = snapshots_ + 1;
    if (now - snapshots_ > kMaxSnapshotBurst) {
      first = now - kMaxSnapshotBurst + 1;
      log_warn("the vehicle's photo count jumped from " + std::to_string(snapshots_) + " to " + std::to_string(now) +
               "; asking for the last " + std::to_string(kMaxSnapshotBurst) + " photos only");
    }
    for (int n = first; n <= now; ++n) snapshot_requests_.push_back(SnapshotOutput{n, program_id, command_index});
  }
  snapshots_ = now;
}

std::vector<SnapshotOutput> VehicleCore::take_snapshot_requests() { return std::exchange(snapshot_requests_, {}); }

namespace {

// "added GOTO, RETURN; removed FOLLOW; changed DOWN": what a new set of
// capabilities differs in, by command name.
std::string capabilities_change(const vehicle::Capabilities& before, const vehicle::Capabilities& after) {
  auto find = [](const vehicle::Capabilities& c, const std::string& name) -> const vehicle::CommandSpec* {
    for (const auto& spec : c.commands) {
      if (spec.name == name) return &spec;
    }
    return nullptr;
  };
  std::string added, removed, changed;
  auto append = [](std::string& list, const std::string& name) { list += (list.empty() ? "" : ", ") + name; };
  for (const auto& spec : after.commands) {
    const vehicle::CommandSpec* old = find(before, spec.name);
    if (old == nullptr) append(added, spec.name);
    else if (*old != spec) append(changed, spec.name);
  }
  for (const auto& spec : before.commands) {
    if (find(after, spec.name) == nullptr) append(removed, spec.name);
  }
  std::string out;
  auto part = [&](const char* what, const std::string& list) {
    if (!list.empty()) out += (out.empty() ? "" : "; ") + std::string(what) + " " + list;
  };
  part("added", added);
  part("removed", removed);
  part("changed", changed);
  if (before.kind != after.kind) part("kind", before.kind + " -> " + after.kind);
  return out.empty() ? "the command order" : out;
}

}  // namespace

std::optional<vehicle::Capabilities> VehicleCore::take_capabilities() {
  vehicle::Capabilities now = adapter_->capabilities();
  if (published_ && *published_ == now) return std::nullopt;
  if (published_) {
    log_info("capabilities changed: " + capabilities_change(*published_, now) + " (" +
             std::to_string(now.commands.size()) + " commands); publishing them again");
  }
  published_ = now;
  return now;
}

void VehicleCore::stop(const std::string& reason) {
  for (const auto& e : executor_.abort(reason)) report(e);
}

void VehicleCore::report(const vehicle::ExecEvent& e) {
  using K = vehicle::ExecEvent::Kind;
  if (e.kind == K::kCommandStarted) {
    log_info(e.program_id + ": command " + std::to_string(e.command_index + 1) + " " +
             executor_.running_command_name());
    return;
  }
  log_info(vehicle::to_string(e));
  if (e.kind == K::kCompleted || e.kind == K::kAborted || e.kind == K::kFailed || e.kind == K::kRejected) {
    record_done(e.program_id);
  }
  ack(e.program_id, ack_of(e.kind), e.command_index, e.kind == K::kFailed ? "failed: " + e.reason : e.reason);
}

void VehicleCore::ack(const std::string& program_id, AckKind kind, int command_index, const std::string& reason) {
  acks_.push_back(AckOutput{program_id, kind, command_index, reason});
}

void VehicleCore::record_done(const std::string& program_id) {
  if (auto st = journal_.record_done(program_id); !st.ok()) log_error(st.message());
}

std::vector<AckOutput> VehicleCore::take_acks() { return std::exchange(acks_, {}); }

StatusOutput VehicleCore::status() const {
  StatusOutput s;
  s.state = adapter_->state();
  s.mode = !executor_.idle() ? VehicleMode::kExecuting : held_ ? VehicleMode::kHolding : VehicleMode::kIdle;
  if (!s.state.faults.empty()) s.mode = VehicleMode::kFault;
  s.program_id = executor_.running_program();
  s.command_index = executor_.running_command();
  s.command_name = executor_.running_command_name();
  return s;
}

}  // namespace afeis::services
