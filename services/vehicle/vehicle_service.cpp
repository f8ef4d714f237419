// afeis vehicle: hosts one adapter for one vehicle; publishes its
// capabilities and status, runs the programs addressed to it, acknowledges
// each (docs/dds.md).
#include <chrono>
#include <set>
#include <thread>

#include "afeis/common/flags.hpp"
#include "afeis/common/journal.hpp"
#include "afeis/msg/afeisPubSubTypes.h"
#include "afeis/common/config.hpp"
#include "convert.hpp"
#include "node.hpp"
#include "services.hpp"
#include "afeis/vehicle/executor.hpp"
#include "afeis/vehicle/journal.hpp"
#include "afeis/vehicle/sim.hpp"

namespace afeis::services {
namespace {

struct Settings {
  std::string id = "sim-1";
  std::string adapter = "sim";
  std::string state_dir;
  bool fresh = false;
  double status_period_s = 0.2;
  double max_program_age_s = 30.0;
  vehicle::SimConfig sim;
};

Result<Settings> read_settings(const Flags& flags) {
  auto loaded = Config::load(flags.get("config").value_or(""));
  if (!loaded.ok()) return loaded.error();
  const Config& c = *loaded;
  if (auto st = c.only({"id", "adapter", "state_dir", "status_period_s", "max_program_age_s", "sim"}); !st.ok()) {
    return Error{st.message()};
  }
  AFEIS_TRY(id, c.text("id", "sim-1"));
  AFEIS_TRY(adapter, c.text("adapter", "sim"));
  AFEIS_TRY(state_dir, c.text("state_dir", default_state_dir()));
  AFEIS_TRY(period, c.number("status_period_s", 0.01, 0.9, 0.2));
  AFEIS_TRY(age, c.number("max_program_age_s", 0.1, 86400, 30));
  AFEIS_TRY(sim, c.section("sim"));
  if (auto st = sim->only({"speed", "vertical_speed", "yaw_rate", "max_depth", "max_distance", "time_scale"}); !st.ok()) {
    return Error{st.message()};
  }
  Settings s;
  AFEIS_TRY(speed, sim->number("speed", 0.01, 20, s.sim.speed));
  AFEIS_TRY(vertical, sim->number("vertical_speed", 0.01, 20, s.sim.vertical_speed));
  AFEIS_TRY(yaw, sim->number("yaw_rate", 0.1, 720, s.sim.yaw_rate));
  AFEIS_TRY(depth, sim->number("max_depth", 0.1, 11000, s.sim.max_depth));
  AFEIS_TRY(distance, sim->number("max_distance", 0.1, 100000, s.sim.max_distance));
  AFEIS_TRY(scale, sim->number("time_scale", 0.01, 1000, s.sim.time_scale));
  s.id = flags.get("id").value_or(*id);
  s.adapter = flags.get("adapter").value_or(*adapter);
  s.state_dir = flags.get("state-dir").value_or(*state_dir);
  s.fresh = flags.has("fresh");
  s.status_period_s = *period;
  s.max_program_age_s = *age;
  s.sim.speed = *speed;
  s.sim.vertical_speed = *vertical;
  s.sim.yaw_rate = *yaw;
  s.sim.max_depth = *depth;
  s.sim.max_distance = *distance;
  s.sim.time_scale = flags.has("time-scale") ? std::stod(*flags.get("time-scale")) : *scale;
  if (s.id.empty() || s.id == kAllVehicles) return Error{"vehicle id '" + s.id + "' is reserved or empty"};
  return s;
}

// The adapters this build hosts.
Result<std::unique_ptr<vehicle::Adapter>> make_adapter(const Settings& s) {
  if (s.adapter == "sim") {
    if (auto st = vehicle::check_sim_config(s.sim); !st.ok()) return Error{st.message()};
    return vehicle::make_sim(s.sim);
  }
  return Error{"unknown adapter '" + s.adapter + "' (this build has: sim; a robot in another language speaks the "
               "IDL topics itself, see README)"};
}

msg::AckKind ack_of(vehicle::ExecEvent::Kind k) {
  switch (k) {
    case vehicle::ExecEvent::Kind::kAccepted: return msg::ACK_ACCEPTED;
    case vehicle::ExecEvent::Kind::kRejected: return msg::ACK_REJECTED;
    case vehicle::ExecEvent::Kind::kCompleted: return msg::ACK_COMPLETED;
    case vehicle::ExecEvent::Kind::kAborted:
    case vehicle::ExecEvent::Kind::kFailed: return msg::ACK_ABORTED;
    case vehicle::ExecEvent::Kind::kCommandStarted: break;
  }
  return msg::ACK_FEEDBACK;
}

class VehicleService {
 public:
  VehicleService(Settings s, std::unique_ptr<vehicle::Adapter> adapter, vehicle::ProgramJournal journal,
                 std::unique_ptr<Node> node)
      : s_(std::move(s)),
        adapter_(std::move(adapter)),
        executor_(*adapter_),
        journal_(std::move(journal)),
        node_(std::move(node)) {}

  Status open() {
    auto programs = node_->reader<msg::ProgramPubSubType>(topic::kPrograms);
    auto signals = node_->reader<msg::SignalPubSubType>(topic::kSignals);
    auto caps = node_->writer<msg::VehicleCapabilitiesPubSubType>(topic::kCapabilities);
    auto status = node_->writer<msg::VehicleStatusPubSubType>(topic::kStatus);
    auto acks = node_->writer<msg::ProgramAckPubSubType>(topic::kAcks);
    for (const Error* e : {programs.ok() ? nullptr : &programs.error(), signals.ok() ? nullptr : &signals.error(),
                           caps.ok() ? nullptr : &caps.error(), status.ok() ? nullptr : &status.error(),
                           acks.ok() ? nullptr : &acks.error()}) {
      if (e != nullptr) return *e;
    }
    programs_in_ = *programs;
    signals_in_ = *signals;
    status_out_ = *status;
    acks_out_ = *acks;
    msg::VehicleCapabilities c;
    c.vehicle_id(s_.id);
    c.stamp_ns(now_ns());
    to_msg(adapter_->capabilities(), &c);
    c.kind(s_.adapter);
    (*caps)->write(c);
    return Status::Ok();
  }

  int run() {
    // A program accepted but not finished before a restart is not run again.
    for (const auto& id : journal_.unfinished()) {
      log_warn("program " + id + " was interrupted by a restart of this service; it is not run again");
      ack(id, msg::ACK_ABORTED, -1, "interrupted by a restart of the vehicle service");
      if (auto st = journal_.record_done(id); !st.ok()) log_error(st.message());
    }
    using clock = std::chrono::steady_clock;
    auto last = clock::now();
    auto next_status = last;
    while (!stop_requested()) {
      node_->wait(std::chrono::milliseconds(20));
      read_programs();
      read_signals();
      const auto now = clock::now();
      const double dt = std::chrono::duration<double>(now - last).count();
      if (dt >= 0.02) {
        last = now;
        for (const auto& e : executor_.tick(dt)) report(e);
      }
      if (now >= next_status) {
        publish_status();
        next_status = now + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(s_.status_period_s));
      }
    }
    for (const auto& e : executor_.abort("the vehicle service stopped")) report(e);
    publish_status();
    log_info("stopped");
    return kExitOk;
  }

 private:
  void read_programs() {
    programs_in_->take([&](const msg::Program& p, const auto&) {
      const std::string to = p.vehicle_id().to_string(), id = p.program_id().to_string();
      if (to != s_.id && to != kAllVehicles) return;
      if (journal_.seen(id)) {
        if (reported_seen_.insert(id).second) log_info("program " + id + " has been run already; not again");
        return;
      }
      const double age_s = static_cast<double>(now_ns() - p.stamp_ns()) / 1e9;
      if (age_s > s_.max_program_age_s) {
        log_warn("program " + id + " was sent " + std::to_string(static_cast<int>(age_s)) + " s ago; refused as stale");
        if (auto st = journal_.record_accepted(id); st.ok()) (void)journal_.record_done(id);
        ack(id, msg::ACK_REJECTED, -1,
            "stale: sent " + std::to_string(static_cast<int>(age_s)) + " s ago (max_program_age_s " +
                std::to_string(static_cast<int>(s_.max_program_age_s)) + ")");
        return;
      }
      if (auto st = journal_.record_accepted(id); !st.ok()) {
        log_error(st.message());
        ack(id, msg::ACK_REJECTED, -1, "cannot journal the program: " + st.message());
        return;
      }
      if (p.kind() == msg::PROGRAM_ABORT) {
        log_warn("ABORT " + id);
        for (const auto& e : executor_.abort("ABORT " + id)) report(e);
        held_ = true;
        (void)journal_.record_done(id);
        ack(id, msg::ACK_COMPLETED, -1, "stopped and holding");
        return;
      }
      const interpreter::Program program = from_msg(p.commands());
      log_info("program " + id + ": " + describe(program));
      const vehicle::ExecEvent e = executor_.submit(id, program);
      if (e.kind == vehicle::ExecEvent::Kind::kAccepted) held_ = false;
      report(e);
    });
  }

  void read_signals() {
    signals_in_->take([&](const msg::Signal& s, const auto&) {
      if (s.disposition() == msg::DISPOSITION_ACCEPTED) {
        adapter_->feedback(vehicle::Feedback::kSignalAccepted);
        ack("", msg::ACK_FEEDBACK, -1, "signal " + std::to_string(s.index()) + " " + s.gesture().to_string() + " accepted");
      } else if (s.disposition() == msg::DISPOSITION_REJECTED) {
        adapter_->feedback(vehicle::Feedback::kSignalRejected);
        ack("", msg::ACK_FEEDBACK, -1, "signal " + std::to_string(s.index()) + " " + s.gesture().to_string() + " rejected");
      }
    });
  }

  void report(const vehicle::ExecEvent& e) {
    using K = vehicle::ExecEvent::Kind;
    if (e.kind == K::kCommandStarted) {
      log_info(e.program_id + ": command " + std::to_string(e.command_index + 1) + " " +
               executor_.running_command_name());
      return;
    }
    log_info(vehicle::to_string(e));
    if (e.kind == K::kCompleted || e.kind == K::kAborted || e.kind == K::kFailed || e.kind == K::kRejected) {
      if (auto st = journal_.record_done(e.program_id); !st.ok()) log_error(st.message());
    }
    const std::string reason = e.kind == K::kFailed ? "failed: " + e.reason : e.reason;
    ack(e.program_id, ack_of(e.kind), e.command_index, reason);
  }

  void ack(const std::string& program_id, msg::AckKind kind, int command_index, const std::string& reason) {
    msg::ProgramAck a;
    a.vehicle_id(s_.id);
    a.program_id(program_id);
    a.seq(++ack_seq_);
    a.stamp_ns(now_ns());
    a.kind(kind);
    a.command_index(command_index);
    a.reason(reason.substr(0, 255));
    acks_out_->write(a);
  }

  void publish_status() {
    const vehicle::VehicleState v = adapter_->state();
    msg::VehicleStatus st;
    st.vehicle_id(s_.id);
    st.seq(++status_seq_);
    st.stamp_ns(now_ns());
    st.x(v.x);
    st.y(v.y);
    st.depth(v.depth);
    st.heading(v.heading);
    st.mode(!executor_.idle() ? msg::MODE_EXECUTING : held_ ? msg::MODE_HOLDING : msg::MODE_IDLE);
    if (!v.faults.empty()) st.mode(msg::MODE_FAULT);
    st.program_id(executor_.running_program());
    st.command_index(executor_.running_command());
    st.command_name(executor_.running_command_name());
    st.battery(static_cast<float>(v.battery));
    st.snapshots(v.snapshots);
    for (const auto& f : v.faults) {
      if (st.faults().size() < 8) st.faults().push_back(f.substr(0, 159));
    }
    status_out_->write(st);
  }

  Settings s_;
  std::unique_ptr<vehicle::Adapter> adapter_;
  vehicle::Executor executor_;
  vehicle::ProgramJournal journal_;
  std::unique_ptr<Node> node_;
  Reader<msg::Program>* programs_in_ = nullptr;
  Reader<msg::Signal>* signals_in_ = nullptr;
  Writer<msg::VehicleStatus>* status_out_ = nullptr;
  Writer<msg::ProgramAck>* acks_out_ = nullptr;
  std::uint64_t ack_seq_ = 0, status_seq_ = 0;
  bool held_ = false;
  std::set<std::string> reported_seen_;
};

}  // namespace

int run_vehicle(const std::vector<std::string>& args) {
  Flags flags("afeis vehicle", "[--config FILE] [--adapter sim] [--id NAME] [FLAGS]",
              "The vehicle service: hosts one adapter for one vehicle, publishes its vehicle/capabilities and "
              "vehicle/status (every 0.2 s, with deadline and liveliness), runs the programs on vehicle/programs "
              "addressed to it (or to all: '*') one after another, and acknowledges each on vehicle/acks. ABORT "
              "stops it at once. Program ids are journalled in the state directory: a restarted service never "
              "runs a program again. Adapters: sim (the simulated vehicle).");
  flags.value("config", "FILE", "YAML configuration (deploy/config/vehicle-sim.yaml documents every key)")
      .value("id", "NAME", "the vehicle id (default: config 'id', else sim-1)")
      .value("adapter", "KIND", "the robot adapter (default: config 'adapter', else sim)")
      .value("state-dir", "DIR", "where the program journal lives (default: config 'state_dir', else " +
                                     default_state_dir() + ")")
      .value("time-scale", "X", "sim: simulated seconds per second (default: config sim.time_scale, else 1)")
      .toggle("fresh", "forget the program journal");
  CommonOptions common;
  if (auto exit = parse_service_flags(flags, args, &common)) return *exit;
  if (flags.has("time-scale")) {
    auto ts = flags.get_double("time-scale", 0.01, 1000);
    if (!ts.ok()) return flags.usage_error(ts.error().message);
  }
  auto settings = read_settings(flags);
  if (!settings.ok()) return flags.usage_error(settings.error().message);
  set_log("vehicle " + settings->id, common.log_level);
  auto adapter = make_adapter(*settings);
  if (!adapter.ok()) return flags.usage_error(adapter.error().message);
  const std::string journal_path = settings->state_dir + "/" + settings->id + ".programs";
  if (settings->fresh) std::remove(journal_path.c_str());
  auto journal = vehicle::ProgramJournal::open(journal_path);
  if (!journal.ok()) return failed(journal.error().message);
  install_stop_handlers();
  auto node = Node::create(common, "afeis vehicle " + settings->id);
  if (!node.ok()) return failed(node.error().message);
  VehicleService service(std::move(*settings), std::move(*adapter), std::move(*journal), std::move(*node));
  if (auto st = service.open(); !st.ok()) return failed(st.message());
  log_info("ready on domain " + std::to_string(common.domain));
  return service.run();
}

}  // namespace afeis::services
