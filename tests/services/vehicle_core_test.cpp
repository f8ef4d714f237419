// The vehicle service's core without DDS: programs in, acks and status out,
// on the test's own clock (tick(dt)).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <memory>

#include "afeis/vehicle/journal.hpp"
#include "afeis/vehicle/sim.hpp"
#include "convert.hpp"
#include "ids.hpp"
#include "temp_dir.hpp"
#include "vehicle_core.hpp"
#include "vehicle_settings.hpp"

namespace afeis::services {
namespace {

using testing::TempDir;

constexpr std::int64_t kNow = 1'000'000'000'000;  // [ns]

Result<VehicleSettings> settings(const std::vector<std::string>& args) {
  Flags flags = vehicle_flags();
  EXPECT_EQ(flags.parse(args), Flags::Outcome::kRun);
  return read_vehicle_settings(flags);
}

interpreter::Program program(const std::string& name, double arg) {
  interpreter::Command c;
  c.name = name;
  interpreter::Value v;
  v.is_number = true;
  v.number = arg;
  c.args.push_back(v);
  return {c};
}

class VehicleCoreTest : public ::testing::Test {
 protected:
  // Fast simulated time by default, so a 1 m dive takes a few ticks.
  std::unique_ptr<VehicleCore> make(std::vector<std::string> more = {"--time-scale", "100"}) {
    std::vector<std::string> args = {"--id", "sim-1", "--state-dir", dir_.path()};
    args.insert(args.end(), more.begin(), more.end());
    auto s = settings(args);
    EXPECT_TRUE(s.ok()) << s.error().message;
    auto adapter = make_adapter(*s);
    EXPECT_TRUE(adapter.ok());
    auto journal = vehicle::ProgramJournal::open(s->journal_path());
    EXPECT_TRUE(journal.ok());
    auto core = std::make_unique<VehicleCore>(std::move(*s), std::move(*adapter), std::move(*journal));
    core->start(kNow);
    return core;
  }
  // Ticks until the core says nothing more (at most `ticks` of 0.1 s).
  std::vector<AckOutput> run(VehicleCore& core, int ticks = 200) {
    std::vector<AckOutput> out;
    for (int i = 0; i < ticks && core.status().mode == VehicleMode::kExecuting; ++i) {
      core.tick(0.1);
      for (auto& a : core.take_acks()) out.push_back(std::move(a));
    }
    return out;
  }
  TempDir dir_{"vehicle_core"};
};

TEST_F(VehicleCoreTest, AProgramForUsIsAcceptedRunAndCompleted) {
  auto core = make();
  core->on_program({"sim-1", "i/1", false, kNow, program("DOWN", 1)}, kNow);
  auto acks = core->take_acks();
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].kind, AckKind::kAccepted);
  EXPECT_EQ(acks[0].program_id, "i/1");
  EXPECT_EQ(core->status().mode, VehicleMode::kExecuting);
  acks = run(*core);
  ASSERT_FALSE(acks.empty());
  EXPECT_EQ(acks.back().kind, AckKind::kCompleted);
  EXPECT_EQ(core->status().mode, VehicleMode::kIdle);
  EXPECT_NEAR(core->status().state.depth, 1.0, 0.05);
}

TEST_F(VehicleCoreTest, AnotherVehiclesProgramIsIgnoredAndOneForAllIsRun) {
  auto core = make();
  core->on_program({"sim-2", "i/1", false, kNow, program("DOWN", 1)}, kNow);
  EXPECT_TRUE(core->take_acks().empty());
  core->on_program({kAllVehicles, "i/2", false, kNow, program("DOWN", 1)}, kNow);
  auto acks = core->take_acks();
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].program_id, "i/2");
}

TEST_F(VehicleCoreTest, AStaleProgramIsRejectedAndNeverLookedAtAgain) {
  auto core = make();
  const std::int64_t sent = kNow - 31'000'000'000;  // 31 s ago, past max_program_age_s 30
  core->on_program({"sim-1", "i/1", false, sent, program("DOWN", 1)}, kNow);
  auto acks = core->take_acks();
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].kind, AckKind::kRejected);
  EXPECT_EQ(acks[0].reason, "stale: sent 31 s ago (max_program_age_s 30)");
  core->on_program({"sim-1", "i/1", false, sent, program("DOWN", 1)}, kNow);
  EXPECT_TRUE(core->take_acks().empty());
}

TEST_F(VehicleCoreTest, ARestartedCoreNeverRunsAProgramAgain) {
  {
    auto core = make();
    core->on_program({"sim-1", "i/1", false, kNow, program("DOWN", 1)}, kNow);
    run(*core);
  }
  auto core = make();  // the same journal
  core->on_program({"sim-1", "i/1", false, kNow, program("DOWN", 1)}, kNow);
  EXPECT_TRUE(core->take_acks().empty());
  EXPECT_EQ(core->status().mode, VehicleMode::kIdle);
}

TEST_F(VehicleCoreTest, AfterACorruptJournalLineAProgramSentBeforeTheStartIsRefused) {
  // Line 2 was "accepted i/2" before it was damaged: i/2 ran. The journal
  // cannot say so, so nothing sent before this start runs; later ones do.
  std::ofstream(dir_.file("sim-1.programs")) << "accepted i/1\ndone i/1\nacc\x01pted i/2\n";
  ::testing::internal::CaptureStderr();
  auto core = make();
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find(dir_.file("sim-1.programs") + ":3: corrupt line 'acc\\x01pted i/2', expected 'accepted ID' or "
                                                   "'done ID'; skipped, the other lines are kept"),
            std::string::npos)
      << log;
  core->on_program({"sim-1", "i/2", false, kNow - 1'000'000'000, program("DOWN", 1)}, kNow);
  auto acks = core->take_acks();
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].kind, AckKind::kRejected);
  EXPECT_NE(acks[0].reason.find("sent before the vehicle service started, and its program journal had unreadable "
                                "lines"),
            std::string::npos)
      << acks[0].reason;
  EXPECT_EQ(core->status().mode, VehicleMode::kIdle);
  core->on_program({"sim-1", "i/3", false, kNow + 1'000'000'000, program("DOWN", 1)}, kNow + 1'000'000'000);
  acks = core->take_acks();
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].kind, AckKind::kAccepted);
}

TEST_F(VehicleCoreTest, AProgramInterruptedByARestartIsAckedAbortedAtStart) {
  {
    auto core = make();
    core->on_program({"sim-1", "i/1", false, kNow, program("DOWN", 5)}, kNow);
    core->tick(0.1);  // running when the service is killed: no stop(), no done
  }
  auto core = make();
  const auto acks = core->take_acks();
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].program_id, "i/1");
  EXPECT_EQ(acks[0].kind, AckKind::kAborted);
  EXPECT_EQ(acks[0].reason, "interrupted by a restart of the vehicle service");
}

TEST_F(VehicleCoreTest, AbortStopsTheRunningProgramAndHolds) {
  auto core = make();
  core->on_program({"sim-1", "i/1", false, kNow, program("DOWN", 5)}, kNow);
  core->tick(0.1);
  core->tick(0.1);
  (void)core->take_acks();
  core->on_program({kAllVehicles, "i/2", true, kNow, {}}, kNow);
  const auto acks = core->take_acks();
  ASSERT_EQ(acks.size(), 2u);
  EXPECT_EQ(acks[0].program_id, "i/1");
  EXPECT_EQ(acks[0].kind, AckKind::kAborted);
  EXPECT_EQ(acks[0].command_index, 0);
  EXPECT_EQ(acks[1].program_id, "i/2");
  EXPECT_EQ(acks[1].kind, AckKind::kCompleted);
  EXPECT_EQ(acks[1].reason, "stopped and holding");
  EXPECT_EQ(core->status().mode, VehicleMode::kHolding);
}

TEST_F(VehicleCoreTest, AProgramBeyondTheVehiclesRangesIsRejectedWithTheReason) {
  auto core = make();
  core->on_program({"sim-1", "i/1", false, kNow, program("DOWN", 100000)}, kNow);
  const auto acks = core->take_acks();
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].kind, AckKind::kRejected);
  EXPECT_NE(acks[0].reason.find("DOWN"), std::string::npos) << acks[0].reason;
}

TEST_F(VehicleCoreTest, AcceptedAndRejectedSignalsAreSignedBack) {
  auto core = make();
  core->on_signal(interpreter::Disposition::kAccepted, 3, "A");
  core->on_signal(interpreter::Disposition::kIgnored, 4, "fist");
  core->on_signal(interpreter::Disposition::kRejected, 5, "B");
  const auto acks = core->take_acks();
  ASSERT_EQ(acks.size(), 2u);
  EXPECT_EQ(acks[0].kind, AckKind::kFeedback);
  EXPECT_EQ(acks[0].reason, "signal 3 A accepted");
  EXPECT_EQ(acks[1].reason, "signal 5 B rejected");
}

TEST_F(VehicleCoreTest, AProgramWithABadIdIsRejectedOnceAndNotJournalled) {
  auto core = make();
  for (int i = 0; i < 2; ++i) core->on_program({"sim-1", "../x/1", false, kNow, program("DOWN", 1)}, kNow);
  const auto acks = core->take_acks();
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].kind, AckKind::kRejected);
  EXPECT_NE(acks[0].reason.find("program id (its interpreter id): '../x'"), std::string::npos) << acks[0].reason;
  EXPECT_EQ(core->status().mode, VehicleMode::kIdle);
}

// An adapter whose capabilities and photo count the test sets while the core
// runs, as a real vehicle's change (GOTO only with a position estimate, a
// camera's own counter). Behind the Adapter interface; its commands end at once.
class ChangingAdapter : public vehicle::Adapter {
 public:
  struct Knobs {
    vehicle::Capabilities capabilities = vehicle::make_sim()->capabilities();
    int snapshots = 0;
    // Takes `name` out of the capabilities.
    void drop(const std::string& name) {
      auto& c = capabilities.commands;
      c.erase(std::remove_if(c.begin(), c.end(), [&](const vehicle::CommandSpec& x) { return x.name == name; }),
              c.end());
    }
  };
  explicit ChangingAdapter(std::shared_ptr<Knobs> knobs) : knobs_(std::move(knobs)) {}
  vehicle::Capabilities capabilities() const override { return knobs_->capabilities; }
  Status start(const interpreter::Command&) override { return Status::Ok(); }
  vehicle::Progress step(double) override { return vehicle::Progress{vehicle::Progress::Kind::kDone, {}, false}; }
  void stop() override {}
  void feedback(vehicle::Feedback) override {}
  vehicle::VehicleState state() const override {
    vehicle::VehicleState s;
    s.snapshots = knobs_->snapshots;
    return s;
  }

 private:
  std::shared_ptr<Knobs> knobs_;
};

class VehicleCoreChangingTest : public VehicleCoreTest {
 protected:
  std::unique_ptr<VehicleCore> make_changing() {
    auto s = settings({"--id", "sim-1", "--state-dir", dir_.path()});
    EXPECT_TRUE(s.ok()) << s.error().message;
    auto journal = vehicle::ProgramJournal::open(s->journal_path());
    EXPECT_TRUE(journal.ok());
    auto core = std::make_unique<VehicleCore>(std::move(*s), std::make_unique<ChangingAdapter>(knobs_),
                                              std::move(*journal));
    core->start(kNow);
    return core;
  }
  static std::vector<std::string> names(const vehicle::Capabilities& c) {
    std::vector<std::string> out;
    for (const auto& spec : c.commands) out.push_back(spec.name);
    return out;
  }
  std::shared_ptr<ChangingAdapter::Knobs> knobs_ = std::make_shared<ChangingAdapter::Knobs>();
};

TEST_F(VehicleCoreChangingTest, CapabilitiesArePublishedAtFirstAndAgainOnlyWhenTheyChange) {
  auto core = make_changing();
  auto first = core->take_capabilities();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(*first, knobs_->capabilities);
  EXPECT_FALSE(core->take_capabilities().has_value()) << "unchanged: nothing to publish";
  core->tick(0.1);
  EXPECT_FALSE(core->take_capabilities().has_value());

  knobs_->drop("GOTO");  // the position estimate is lost
  auto second = core->take_capabilities();
  ASSERT_TRUE(second.has_value());
  const auto without = names(*second);
  EXPECT_EQ(std::count(without.begin(), without.end(), "GOTO"), 0);
  EXPECT_EQ(without.size(), names(*first).size() - 1);
  EXPECT_FALSE(core->take_capabilities().has_value());

  knobs_->capabilities.commands[0].args[0].max = 30.0;  // a range changes: that is a change too
  EXPECT_TRUE(core->take_capabilities().has_value());
  knobs_->capabilities = *first;  // and back
  auto third = core->take_capabilities();
  ASSERT_TRUE(third.has_value());
  EXPECT_EQ(*third, *first);
}

TEST_F(VehicleCoreChangingTest, AProgramIsCheckedAgainstTheCapabilitiesOfTheMomentItArrives) {
  auto core = make_changing();
  knobs_->drop("DOWN");
  core->on_program({"sim-1", "i/1", false, kNow, program("DOWN", 1)}, kNow);
  auto acks = core->take_acks();
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].kind, AckKind::kRejected);
  EXPECT_EQ(acks[0].reason, "command 1 (DOWN 1): the vehicle has no command DOWN");
  knobs_->capabilities = vehicle::make_sim()->capabilities();
  core->on_program({"sim-1", "i/2", false, kNow, program("DOWN", 1)}, kNow);
  acks = core->take_acks();
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].kind, AckKind::kAccepted);
}

TEST_F(VehicleCoreTest, EachPhotoTheVehicleTakesBecomesOneSnapshotRequest) {
  auto core = make();
  interpreter::Program p = program("DOWN", 1);
  p.insert(p.begin(), interpreter::Command{"SNAPSHOT", {}});
  p.push_back(interpreter::Command{"SNAPSHOT", {}});  // SNAPSHOT; DOWN 1; SNAPSHOT
  core->on_program({"sim-1", "i/1", false, kNow, p}, kNow);
  EXPECT_TRUE(core->take_snapshot_requests().empty());
  const auto acks = run(*core);
  ASSERT_FALSE(acks.empty());
  EXPECT_EQ(acks.back().kind, AckKind::kCompleted);
  const auto requests = core->take_snapshot_requests();
  ASSERT_EQ(requests.size(), 2u);
  EXPECT_EQ(requests[0].number, 1);
  EXPECT_EQ(requests[0].program_id, "i/1");
  EXPECT_EQ(requests[0].command_index, 0);
  EXPECT_EQ(requests[1].number, 2);
  EXPECT_EQ(requests[1].program_id, "i/1");
  EXPECT_EQ(requests[1].command_index, 2) << "the last command, though its program completed in that tick";
  EXPECT_EQ(core->status().state.snapshots, 2);
  EXPECT_TRUE(core->take_snapshot_requests().empty());
}

TEST_F(VehicleCoreChangingTest, PhotosCountFromTheAdaptersCountAtStartAndAJumpAsksForTheNewestOnly) {
  knobs_->snapshots = 41;  // a camera that counted before this service started
  auto core = make_changing();
  core->tick(0.1);
  EXPECT_TRUE(core->take_snapshot_requests().empty());
  knobs_->snapshots = 43;  // two photos while idle
  core->tick(0.1);
  auto requests = core->take_snapshot_requests();
  ASSERT_EQ(requests.size(), 2u);
  EXPECT_EQ(requests[0].number, 42);
  EXPECT_EQ(requests[1].number, 43);
  EXPECT_EQ(requests[1].program_id, "");
  EXPECT_EQ(requests[1].command_index, -1);
  knobs_->snapshots = 1000;
  core->tick(0.1);
  requests = core->take_snapshot_requests();
  ASSERT_EQ(requests.size(), static_cast<std::size_t>(VehicleCore::kMaxSnapshotBurst));
  EXPECT_EQ(requests.front().number, 1000 - VehicleCore::kMaxSnapshotBurst + 1);
  EXPECT_EQ(requests.back().number, 1000);
}

TEST(VehicleSettingsTest, BadAdapterIdAndTimeScaleAreNamed) {
  auto a = settings({"--adapter", "warp"});
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("unknown adapter 'warp'"), std::string::npos);
  auto b = settings({"--id", "*"});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("--id: '*' addresses every vehicle"), std::string::npos) << b.error().message;
  auto c = settings({"--time-scale", "fast"});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("--time-scale"), std::string::npos) << c.error().message;
  TempDir dir("vehicle_settings");
  const std::string config = dir.write("v.yaml", "sim:\n  speed: 99\n");
  auto d = settings({"--config", config});
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("v.yaml:2: sim.speed: 99 is outside"), std::string::npos) << d.error().message;
}

// A frame of camera `camera` captured 50 ms before kNow + t_s: a 640 x 480
// frame with a 120 px hand centred at (cx, 240), or none (cx < 0).
FrameInput frame(const std::string& camera, double t_s, int cx) {
  const std::int64_t stamp = kNow + static_cast<std::int64_t>((t_s - 0.05) * 1e9);
  if (cx < 0) return FrameInput{camera, stamp, 0, 0, 0, 0, 640, 480};
  return FrameInput{camera, stamp, cx - 40, 180, 80, 120, 640, 480};
}

TEST_F(VehicleCoreTest, FollowTurnsTowardsTheFollowedCamerasHandAndAbortStopsItAtOnce) {
  auto core = make({"--follow-camera", "cam-2"});
  core->on_program({"sim-1", "i/1", false, kNow, program("FOLLOW", 60)}, kNow);
  ASSERT_EQ(core->take_acks().at(0).kind, AckKind::kAccepted);
  double t = 0.0;
  auto tick = [&](int cx1, int cx2) {
    t += 0.05;
    const std::int64_t now = kNow + static_cast<std::int64_t>(t * 1e9);
    core->on_frame(frame("cam-1", t, cx1), now);
    core->on_frame(frame("cam-2", t, cx2), now);
    core->tick(0.05);
  };
  for (int i = 0; i < 20; ++i) tick(600, 160);  // cam-1 says right, cam-2 (followed) left
  // About 1 s at -27 deg/s (follow_test's numbers; the frames captured
  // before FOLLOW started do not count): 20 to 30 deg to the left.
  EXPECT_GT(core->status().state.heading, 330.0);
  EXPECT_LT(core->status().state.heading, 340.0);
  EXPECT_EQ(core->status().command_name, "FOLLOW");
  core->on_program({kAllVehicles, "i/2", true, kNow, {}}, kNow);
  const double heading = core->status().state.heading;
  for (int i = 0; i < 20; ++i) tick(600, 160);
  EXPECT_EQ(core->status().state.heading, heading) << "ABORT stopped FOLLOW at once";
  EXPECT_EQ(core->status().mode, VehicleMode::kHolding);
  const auto acks = core->take_acks();
  ASSERT_FALSE(acks.empty());
  EXPECT_EQ(acks.front().kind, AckKind::kAborted);
  EXPECT_EQ(acks.front().program_id, "i/1");
}

TEST_F(VehicleCoreTest, FollowFollowsTheFirstCameraHeardAndEndsWhenItsHandIsGone) {
  auto core = make({});
  core->on_program({"sim-1", "i/1", false, kNow, program("FOLLOW", 60)}, kNow);
  core->take_acks();
  double t = 0.0;
  std::vector<AckOutput> acks;
  for (int i = 0; i < 200 && acks.empty(); ++i) {
    t += 0.05;
    const std::int64_t now = kNow + static_cast<std::int64_t>(t * 1e9);
    // The first camera heard shows the hand for 1 s, then none; the second always.
    core->on_frame(frame("cam-1", t, t < 1.0 ? 480 : -1), now);
    core->on_frame(frame("cam-2", t, 160), now);
    core->tick(0.05);
    acks = core->take_acks();
  }
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].kind, AckKind::kAborted);
  EXPECT_EQ(acks[0].reason, "failed: command 1 (FOLLOW 60): lost the diver: no hand seen for 3 s");
  EXPECT_NEAR(t, 1.0 + 3.0, 0.15);
  // It turned right (cam-1) at 27 deg/s while the hand was there (about
  // 0.9 s after FOLLOW began) and for coast_s (0.5 s) after; never left (cam-2).
  EXPECT_GT(core->status().state.heading, 27.0 * 1.0);
  EXPECT_LT(core->status().state.heading, 27.0 * 1.6);
}

}  // namespace
}  // namespace afeis::services
