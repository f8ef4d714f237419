// afeis vehicle: hosts one adapter for one vehicle; publishes its
// capabilities (again when they change) and status, runs the programs
// addressed to it, acknowledges each, and asks the camera's recognizer for a
// photo for each one the vehicle takes (docs/dds.md, docs/vehicle-contract.md);
// FOLLOW follows the hand boxes on gesture/frames (docs/follow.md).
// The shell: samples in and out; the decisions are the core's.
#include <chrono>
#include <set>
#include <string>

#include "convert.hpp"
#include "service.hpp"
#include "services.hpp"
#include "vehicle_core.hpp"
#include "vehicle_settings.hpp"

namespace afeis::services {
namespace {

class VehicleService : public Service {
 public:
  explicit VehicleService(VehicleCore core) : core_(std::move(core)) {}

  Status open(Node& node) override {
    AFEIS_CHECK(node.open(topic::kPrograms, &programs_in_));
    AFEIS_CHECK(node.open(topic::kAbort, &abort_in_));
    AFEIS_CHECK(node.open(topic::kSignals, &signals_in_));
    AFEIS_CHECK(node.open(topic::kFrames, &frames_in_));
    AFEIS_CHECK(node.open(topic::kStatus, &status_out_));
    AFEIS_CHECK(node.open(topic::kAcks, &acks_out_));
    AFEIS_CHECK(node.open(topic::kSnapshots, &snapshots_out_));
    AFEIS_CHECK(node.open(topic::kCapabilities, &capabilities_out_));
    AFEIS_CHECK(publish_capabilities());
    core_.start(now_ns());
    last_ = next_status_ = clock::now();
    // The start's acks (programs interrupted by the restart: ABORTED) are
    // held until readers of vehicle/acks have matched (their count has not
    // changed for a second), 10 s at most, and written again to each reader
    // that matches later within those 10 s (the others see it twice): the
    // writer is volatile, and written now they would reach nobody (found by
    // tools/fault_soak).
    start_acks_ = core_.take_acks();
    start_acks_by_ = last_ + kStartAcksHold;
    return Status::Ok();
  }

  std::chrono::milliseconds period() const override { return std::chrono::milliseconds(20); }

  Result<bool> turn() override {
    AFEIS_TRY(p, programs_in_->take([&](const msg::Program& m, const auto&) { core_.on_program(input(m), now_ns()); }));
    // A console's ABORT; anything else on that topic is not a program to run.
    AFEIS_TRY(a, abort_in_->take([&](const msg::Program& m, const auto&) {
      if (m.kind() == msg::PROGRAM_ABORT) {
        core_.on_program(input(m), now_ns());
      } else if (warned_abort_topic_.insert(m.program_id().to_string()).second) {
        log_warn("vehicle/abort: " + m.program_id().to_string() + " is not an ABORT; ignored (programs come on "
                 "vehicle/programs)");
      }
    }));
    AFEIS_TRY(s, signals_in_->take([&](const msg::Signal& m, const auto&) {
      core_.on_signal(from_msg(m.disposition()), m.index(), m.gesture().to_string());
    }));
    // Every frame, with a hand or not: the core picks the followed camera's.
    AFEIS_TRY(f, frames_in_->take([&](const msg::GestureFrame& m, const auto&) {
      const msg::Box& b = m.hand();
      core_.on_frame(FrameInput{m.source_id().to_string(), m.stamp_ns(), b.x(), b.y(), b.width(), b.height(),
                                m.width(), m.height()},
                     now_ns());
    }));
    const auto now = clock::now();
    const double dt = std::chrono::duration<double>(now - last_).count();
    if (dt >= 0.02) {
      last_ = now;
      core_.tick(dt);
    }
    write_snapshot_requests();  // first: a photo's request goes out before its program's COMPLETED
    if (!start_acks_.empty()) {
      if (const int m = acks_out_->matched(); m != start_matched_) {
        start_matched_ = m;
        matched_changed_ = now;
      }
      const bool more = start_matched_ > 0 && start_matched_ > start_written_to_ &&
                        now >= matched_changed_ + kStartAcksSettle;
      if (more || (start_written_to_ < 0 && now >= start_acks_by_)) {
        write_acks(start_acks_);
        start_written_to_ = start_matched_;
      }
      if (now >= start_acks_by_) start_acks_.clear();
    }
    write_acks();
    if (now >= next_status_) {
      // Capabilities change at run time (a real vehicle's GOTO needs a position estimate).
      AFEIS_CHECK(publish_capabilities());
      publish_status();
      next_status_ = now + std::chrono::duration_cast<clock::duration>(
                               std::chrono::duration<double>(core_.settings().status_period_s));
    }
    return true;
  }

  void close() override {
    core_.stop("the vehicle service stopped");
    write_snapshot_requests();
    if (start_written_to_ < 0) write_acks(start_acks_);
    start_acks_.clear();
    write_acks();
    publish_status();
  }

 private:
  using clock = std::chrono::steady_clock;

  static ProgramInput input(const msg::Program& m) {
    return {m.vehicle_id().to_string(), m.program_id().to_string(), m.kind() == msg::PROGRAM_ABORT, m.stamp_ns(),
            from_msg(m.commands())};
  }

  // Writes the capabilities when they differ from those written last (at the
  // first call: always). Without them no interpreter sends this vehicle a
  // program, or it sends what the vehicle no longer accepts: a failure is fatal.
  Status publish_capabilities() {
    auto caps = core_.take_capabilities();
    if (!caps) return Status::Ok();
    msg::VehicleCapabilities c;
    c.vehicle_id(core_.settings().id);
    c.stamp_ns(now_ns());
    to_msg(*caps, &c);
    c.kind(core_.settings().adapter);
    return capabilities_out_->write(c);
  }

  void write_snapshot_requests() {
    for (const auto& r : core_.take_snapshot_requests()) {
      msg::SnapshotRequest m;
      m.vehicle_id(core_.settings().id);
      m.seq(++snapshot_seq_);
      m.stamp_ns(now_ns());
      m.program_id(r.program_id);
      m.command_index(r.command_index);
      m.number(static_cast<std::uint32_t>(r.number));
      if (auto st = snapshots_out_->write(m); !st.ok()) {
        log_error(st.message() + " (photo " + std::to_string(r.number) + ")");
      }
    }
  }

  void write_acks() {
    // After the start's: an interrupted program's ABORTED before anything newer.
    if (start_acks_.empty() || start_written_to_ >= 0) write_acks(core_.take_acks());
  }
  void write_acks(const std::vector<AckOutput>& acks) {
    for (const auto& a : acks) {
      msg::ProgramAck m;
      m.vehicle_id(core_.settings().id);
      m.program_id(a.program_id);
      m.seq(++ack_seq_);
      m.stamp_ns(now_ns());
      m.kind(to_msg(a.kind));
      m.command_index(a.command_index);
      m.reason(a.reason.substr(0, 255));
      if (auto st = acks_out_->write(m); !st.ok()) {
        log_error(st.message() + " (ack of " + (a.program_id.empty() ? "a signal" : a.program_id) + ")");
      }
    }
  }

  void publish_status() {
    const StatusOutput s = core_.status();
    msg::VehicleStatus m;
    m.vehicle_id(core_.settings().id);
    m.seq(++status_seq_);
    m.stamp_ns(now_ns());
    m.x(s.state.x);
    m.y(s.state.y);
    m.depth(s.state.depth);
    m.heading(s.state.heading);
    m.mode(to_msg(s.mode));
    m.program_id(s.program_id);
    m.command_index(s.command_index);
    m.command_name(s.command_name);
    m.battery(static_cast<float>(s.state.battery));
    m.snapshots(s.state.snapshots);
    for (const auto& f : s.state.faults) {
      if (m.faults().size() < 8) m.faults().push_back(f.substr(0, 159));
    }
    // The next period's status follows; a failed one is logged, once per failure.
    if (auto st = status_out_->write(m); !st.ok()) log_error(st.message());
  }

  VehicleCore core_;
  Reader<msg::Program>* programs_in_ = nullptr;
  Reader<msg::Program>* abort_in_ = nullptr;
  std::set<std::string> warned_abort_topic_;
  Reader<msg::Signal>* signals_in_ = nullptr;
  Reader<msg::GestureFrame>* frames_in_ = nullptr;
  Writer<msg::VehicleStatus>* status_out_ = nullptr;
  Writer<msg::ProgramAck>* acks_out_ = nullptr;
  Writer<msg::SnapshotRequest>* snapshots_out_ = nullptr;
  Writer<msg::VehicleCapabilities>* capabilities_out_ = nullptr;
  std::uint64_t ack_seq_ = 0, status_seq_ = 0, snapshot_seq_ = 0;
  clock::time_point last_, next_status_;
  static constexpr std::chrono::milliseconds kStartAcksHold{10000}, kStartAcksSettle{1000};
  std::vector<AckOutput> start_acks_;
  clock::time_point start_acks_by_, matched_changed_;
  int start_matched_ = 0;
  int start_written_to_ = -1;  // the readers matched when they were last written; -1 not yet
};

}  // namespace

int run_vehicle(const std::vector<std::string>& args) {
  ServiceDef<VehicleSettings> def{
      vehicle_flags(), read_vehicle_settings, [](const VehicleSettings& s) { return "vehicle " + s.id; },
      [](VehicleSettings&& s, const CommonOptions&) -> Result<std::unique_ptr<Service>> {
        AFEIS_TRY(adapter, make_adapter(s));
        if (s.fresh) std::remove(s.journal_path().c_str());
        AFEIS_TRY(journal, vehicle::ProgramJournal::open(s.journal_path()));
        if (journal->torn_line()) log_warn(journal->torn_line()->message);
        VehicleCore core(std::move(s), std::move(*adapter), std::move(*journal));
        return std::unique_ptr<Service>(std::make_unique<VehicleService>(std::move(core)));
      },
      [](const VehicleSettings& s) { return s.id; }};
  return run_service(std::move(def), args);
}

}  // namespace afeis::services
