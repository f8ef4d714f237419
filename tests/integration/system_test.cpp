// The system over real DDS: real `afeis` service processes on a private
// domain, started by the launcher; the test process is a real DDS peer that
// plays the camera (it publishes gesture/frames as a recognizer does) and
// watches every topic through the console's Observer (system.hpp). Every
// wait is bounded.
#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include "system.hpp"

namespace afeis::services {
namespace {

// Runs `afeis console --duration 3 ARGS` on `domain` with the profile file
// `profiles` until it exits (at most 10 s); expects exit code 0 and returns
// what it printed.
std::string run_console(int domain, const std::string& profiles, std::vector<std::string> args = {}) {
  CommonFlags flags;
  flags.domain = domain;
  flags.profiles = profiles;
  // 6 s: a new participant can miss a peer's reply to its first
  // announcement and then waits up to 3 s for the next (docs/tether.md,
  // "Shared memory lost messages"); one such run of 3 s saw nothing.
  std::vector<std::string> run = {"console", "--duration", "6"};
  run.insert(run.end(), args.begin(), args.end());
  Finished r = run_until_exit(flags, System::service("console", run), 15s);
  EXPECT_EQ(r.code, 0) << r.out;
  return r.out;
}

bool has_function(const msg::InterpreterState* s, int slot) {
  if (s == nullptr) return false;
  for (const auto& f : s->functions()) {
    if (f.slot() == slot) return true;
  }
  return false;
}

// The field keymap (keymaps/field/0.ini): A BEGIN/DEF/SET, B END, C CALL,
// D CMD_SEP, E PARAM_SEP, palm ABORT, thumb_down DOWN, l_shape SNAPSHOT.

TEST(SystemTest, ASignedProgramRunsOnTheVehicleAndEveryStageShowsIt) {
  System sys;
  sys.start({System::vehicle("sim-1"), System::interpreter()});
  sys.wait_ready({"sim-1"});
  sys.sign("A 1 A thumb_down 2 D l_shape B");  // BEGIN 1 DO DOWN 2 ; SNAPSHOT END
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return executed(o, "sim-1") == "DOWN 2; SNAPSHOT"; }, 20s))
      << executed(sys.observer(), "sim-1");
  const VehicleView& v = sys.observer().vehicles().at("sim-1");
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    const auto& s = o.vehicles().at("sim-1").status;
    return s && s->snapshots() == 1 && s->mode() == msg::MODE_IDLE;
  }, 5s));
  EXPECT_NEAR(v.status->depth(), 2.0, 0.01);
  // The diver's feedback: the vehicle acknowledged each accepted signal.
  EXPECT_GE(v.feedback, 7);
  ASSERT_NE(sys.state(), nullptr);
  EXPECT_EQ(sys.state()->programs_sent(), 1u);
  EXPECT_EQ(sys.state()->last_error(), "");
  // Every program id has ACCEPTED then COMPLETED from sim-1.
  ASSERT_EQ(sys.observer().programs().size(), 1u);
  const auto& acks = sys.observer().programs().begin()->second.acks.at("sim-1");
  EXPECT_EQ(acks, (std::vector<msg::AckKind>{msg::ACK_ACCEPTED, msg::ACK_COMPLETED}));
}

TEST(SystemTest, TheDemoRunsThePapersWorkedExampleFromTheSyntheticCamera) {
  const afeis::testing::TempDir dir("demo");
  const std::string report = dir.file("report.json");
  ServiceSpec demo;
  demo.name = "demo";
  demo.exec = {AFEIS_BINARY, "demo", "--headless", "--report", report, "--timeout", "90"};
  const Finished r = run_until_exit(CommonFlags{}, demo, 100s);
  const std::string& out = r.out;
  EXPECT_EQ(r.code, 0) << out;
  std::ifstream in(report);
  std::stringstream json;
  json << in.rdbuf();
  EXPECT_EQ(json.str().rfind("{\"ok\":true,\"vehicles\":[{\"id\":\"sim-1\",\"executed\":[{\"name\":\"DOWN\",\"args\":[1]},"
                             "{\"name\":\"SNAPSHOT\",\"args\":[]},{\"name\":\"DOWN\",\"args\":[1]},{\"name\":\"SNAPSHOT\","
                             "\"args\":[]},{\"name\":\"DOWN\",\"args\":[1]},{\"name\":\"SNAPSHOT\",\"args\":[]}],"
                             "\"depth\":3,\"snapshots\":3}]",
                             0),
            0u)
      << json.str() << "\n" << out;
  EXPECT_NE(out.find("OK: the vehicle did exactly what the diver signed."), std::string::npos) << out;
}

TEST(SystemTest, AConsoleStartedLateGetsTheCurrentState) {
  System sys;
  sys.start({System::vehicle("sim-1"), System::interpreter()});
  sys.wait_ready({"sim-1"});
  sys.sign("A 4 D A 1 A thumb_down 1 B B");  // DEF 4: BEGIN 1 DO DOWN 1 END END
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    auto it = o.interpreters().find("interpreter");
    return it != o.interpreters().end() && has_function(&it->second, 4);
  }, 5s));
  sys.sign("A 2 E 5 B");  // SET variable 2 to 5
  sys.sign("A 1 A");      // a statement in progress: BEGIN 1 DO
  // The console starts now and must show all of it at once.
  const std::string out = run_console(sys.domain(), kRoot + "/deploy/afeis-profiles.xml", {"--quiet-frames"});
  EXPECT_NE(out.find("entered [A 1 A]"), std::string::npos) << out;
  EXPECT_NE(out.find("functions {4: A 4 D A 1 A thumb_down 1 B B}"), std::string::npos) << out;
  EXPECT_NE(out.find("variables {2=5}"), std::string::npos) << out;
  EXPECT_NE(out.find("vehicle sim-1 (sim) accepts"), std::string::npos) << out;
  EXPECT_NE(out.find("vehicle sim-1: IDLE"), std::string::npos) << out;
}

TEST(SystemTest, AnInterpreterKilledAndRestartedKeepsWhatTheDiverDefined) {
  System sys;
  sys.start({System::vehicle("sim-1"), System::interpreter()});
  sys.wait_ready({"sim-1"});
  sys.sign("A 3 D A 1 A thumb_down 1 D l_shape B B");  // DEF 3: DOWN 1; SNAPSHOT
  sys.sign("A 1 E 2 B");                               // variable 1 = 2
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    auto it = o.interpreters().find("interpreter");
    return it != o.interpreters().end() && has_function(&it->second, 3) && it->second.variables().size() == 1;
  }, 5s));
  ASSERT_TRUE(sys.launcher().kill("interpreter", SIGKILL).ok());
  ASSERT_TRUE(sys.wait_until([&](const Observer&) { return !sys.launcher().running("interpreter"); }, 5s));
  ASSERT_TRUE(sys.launcher().restart("interpreter").ok());
  ASSERT_TRUE(sys.wait_until([&](const Observer&) { return sys.log().find("restored 17 signals") != std::string::npos; },
                             10s))
      << sys.log();
  sys.wait_ready({"sim-1"}, 2);  // it rediscovers the camera and the vehicle
  // BEGIN 1 DO CALL 3 ; DOWN (variable 1) END: the function and the variable
  // from before the kill.
  sys.sign("A 1 A C 3 D thumb_down C 1 B");
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    return executed(o, "sim-1") == "DOWN 1; SNAPSHOT; DOWN 2";
  }, 20s)) << executed(sys.observer(), "sim-1");
  ASSERT_NE(sys.state(), nullptr);
  EXPECT_TRUE(has_function(sys.state(), 3));
  ASSERT_EQ(sys.state()->variables().size(), 1u);
  EXPECT_EQ(sys.state()->variables()[0].value(), 2.0);
  // Program ids stay unique across the restart.
  EXPECT_EQ(sys.observer().programs().count("interpreter/1"), 1u);
}

// An interpreter whose loop stalls (a slow card's fsync, a busy vehicle
// computer) while the diver signs: the camera's frames wait in its reader
// (keep last 100 per camera, docs/dds.md) and are read late, by their own
// stamps. It stops for 1.3 s here, two whole gestures: 84 frames, which a
// reader keeping 8 of them would have dropped.
TEST(SystemTest, AnInterpreterThatStallsWhileTheDiverSignsStillHearsEverySignal) {
  System sys;
  sys.start({System::vehicle("sim-1"), System::interpreter()});
  sys.wait_ready({"sim-1"});
  const std::size_t before = sys.observer().signals().size();
  ASSERT_TRUE(sys.launcher().kill("interpreter", SIGSTOP).ok());
  sys.show("A 1");  // BEGIN 1
  ASSERT_TRUE(sys.launcher().kill("interpreter", SIGCONT).ok());
  sys.expect_signals(before, "A 1");
  sys.sign("A thumb_down 2 B");  // DO DOWN 2 END
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return executed(o, "sim-1") == "DOWN 2"; }, 20s))
      << executed(sys.observer(), "sim-1");
  ASSERT_NE(sys.state(), nullptr);
  EXPECT_EQ(sys.state()->last_error(), "");
}

TEST(SystemTest, AVehicleRestartedDoesNotRunAFinishedProgramAgain) {
  System sys;
  sys.start({System::vehicle("sim-1"), System::interpreter()});
  sys.wait_ready({"sim-1"});
  sys.sign("A 1 A thumb_down 1 B");
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    const auto& v = o.vehicles().at("sim-1");
    return v.completed.size() == 1;
  }, 20s));
  ASSERT_TRUE(sys.launcher().kill("vehicle-sim-1", SIGKILL).ok());
  // The console and the interpreter notice that it is gone within about 2 s.
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return !o.vehicles().at("sim-1").alive; }, 4s));
  EXPECT_LT(std::chrono::steady_clock::now() - killed, 3s);
  ASSERT_TRUE(sys.launcher().restart("vehicle-sim-1").ok());
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return o.vehicles().at("sim-1").alive; }, 10s));
  // The restarted vehicle gets the last program again (durability) and must
  // not run it. It logs when it meets it and refuses it: the moment a rerun
  // would have started has passed.
  ASSERT_TRUE(sys.wait_until([&](const Observer&) {
    return sys.log().find("program interpreter/1 has been run already; not again") != std::string::npos;
  }, 10s)) << sys.log();
  // A status it published after that: depth back at 0 (a new simulation)
  // and still 0, nothing running.
  const std::int64_t refused_ns = now_ns();
  ASSERT_TRUE(sys.wait_until([&](const Observer& o) {
    const auto& s = o.vehicles().at("sim-1").status;
    return s && s->stamp_ns() > refused_ns;
  }, 5s));
  const msg::VehicleStatus& status = *sys.observer().vehicles().at("sim-1").status;
  EXPECT_NEAR(status.depth(), 0.0, 1e-9);
  EXPECT_EQ(status.mode(), msg::MODE_IDLE);
  // It ran once, before the kill: one "program interpreter/1: DOWN 1" line
  // from the vehicle, one ACCEPTED.
  EXPECT_EQ(System::count(sys.log(), "program interpreter/1: DOWN 1"), 1) << sys.log();
  const auto& acks = sys.observer().programs().at("interpreter/1").acks.at("sim-1");
  EXPECT_EQ(acks, (std::vector<msg::AckKind>{msg::ACK_ACCEPTED, msg::ACK_COMPLETED}));
}

TEST(SystemTest, AKilledVehicleIsGoneAndDoesNotComeBackByItself) {
  System sys;
  sys.start({System::vehicle("sim-1"), System::interpreter()});
  sys.wait_ready({"sim-1"});
  ASSERT_TRUE(sys.launcher().kill("vehicle-sim-1", SIGKILL).ok());
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return !o.vehicles().at("sim-1").alive; }, 4s));
  // Later its participant's lease runs out and Fast DDS removes its writer
  // (this used to be read as the vehicle coming "back").
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return o.vehicles().at("sim-1").writers_removed > 0; }, 45s));
  EXPECT_FALSE(sys.observer().vehicles().at("sim-1").alive);
  // The interpreter does not count it as alive either: a program finds no vehicle.
  sys.sign("A 1 A thumb_down 1 B");
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    auto it = o.interpreters().find("interpreter");
    return it != o.interpreters().end() && it->second.last_error().size() > 0;
  }, 10s));
  EXPECT_NE(sys.state()->last_error().to_string().find("no vehicle is connected"), std::string::npos)
      << sys.state()->last_error().to_string();
  EXPECT_EQ(sys.state()->programs_sent(), 0u);
}

// The synthetic diver starts once the interpreter listens, not when the
// first reader of gesture/frames matches (here the test's own; in the demo
// its view and the recorder, and with security the interpreter matches
// seconds after them): an interpreter that starts 6 s after the camera
// still gets the whole program.
TEST(SystemTest, TheSyntheticDiverWaitsForTheInterpreterNotForTheFirstReader) {
  System sys;
  const afeis::testing::TempDir dir("wait-for");
  const std::string config = dir.write("recognizer.yaml", "id: camera-1\nwait_for: interpreter\nlead_in_s: 1.0\n");
  ServiceSpec late;  // the interpreter, 6 s late
  late.name = "interpreter";
  late.exec = {"sh", "-c", "sleep 6 && exec \"$0\" \"$@\"", AFEIS_BINARY, "interpreter", "--domain",
               std::to_string(sys.domain()), "--profiles", kRoot + "/deploy/afeis-profiles.xml", "--keymaps",
               kRoot + "/keymaps/field", "--state-dir", sys.state_dir().path()};
  sys.start({System::vehicle("sim-1"),
             System::service("recognizer", {"recognizer", "--config", config, "--camera",
                                            "synthetic:" + kRoot + "/recognition/synth/scripts/task1_down_photo.script"}),
             late});
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return executed(o, "sim-1") == "DOWN 1; SNAPSHOT"; }, 60s))
      << executed(sys.observer(), "sim-1");
  ASSERT_NE(sys.state(), nullptr);
  EXPECT_EQ(sys.state()->last_error(), "");
  EXPECT_EQ(sys.state()->programs_sent(), 1u);
  EXPECT_NE(sys.log().find("waiting for interpreter to read gesture/frames and gesture/vocabulary"), std::string::npos)
      << sys.log();
}

TEST(SystemTest, TwoVehiclesShareOneGestureStreamAndEachRunsOnlyItsOwn) {
  System sys;
  const std::string config =
      sys.state_dir().write("interpreter.yaml", "targets:\n  variable: 9\n  vehicles: [sim-1, sim-2]\n");
  sys.start({System::vehicle("sim-1"), System::vehicle("sim-2"), System::interpreter("keymaps/field", config)});
  sys.wait_ready({"sim-1", "sim-2"});
  sys.sign("A 9 E 1 B");                   // target: vehicle 1 (sim-1)
  sys.sign("A 1 A thumb_down 1 B");        // DOWN 1
  sys.sign("A 9 E 2 B");                   // target: vehicle 2 (sim-2)
  sys.sign("A 1 A thumb_down 3 B");        // DOWN 3
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    return executed(o, "sim-1") == "DOWN 1" && executed(o, "sim-2") == "DOWN 3";
  }, 20s)) << executed(sys.observer(), "sim-1") << " / " << executed(sys.observer(), "sim-2");
  sys.sign("A 9 E 0 B");                   // all vehicles
  sys.sign("A 1 A l_shape B");             // SNAPSHOT on both
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    return executed(o, "sim-1") == "DOWN 1; SNAPSHOT" && executed(o, "sim-2") == "DOWN 3; SNAPSHOT";
  }, 20s)) << executed(sys.observer(), "sim-1") << " / " << executed(sys.observer(), "sim-2");
  // A vehicle number that does not exist: nothing is sent, the state says why.
  sys.sign("A 9 E 7 B");
  sys.sign("A 1 A l_shape B");
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    auto it = o.interpreters().find("interpreter");
    return it != o.interpreters().end() && it->second.last_error().to_string().find("no such vehicle") != std::string::npos;
  }, 5s));
  EXPECT_EQ(sys.state()->programs_sent(), 3u);
}

TEST(SystemTest, AProgramTheVehicleCannotRunIsNotSentAndTheStateSaysWhy) {
  System sys;
  sys.start({System::vehicle("sim-1"), System::interpreter()});
  sys.wait_ready({"sim-1"});
  sys.sign("A 1 A thumb_down 1 2 0 B");  // DOWN 120: beyond the sim's 100 m
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    auto it = o.interpreters().find("interpreter");
    return it != o.interpreters().end() && it->second.last_error().size() > 0;
  }, 5s));
  const std::string error = sys.state()->last_error().to_string();
  EXPECT_NE(error.find("program not sent (DOWN 120)"), std::string::npos) << error;
  EXPECT_NE(error.find("sim-1 cannot run it"), std::string::npos) << error;
  EXPECT_NE(error.find("maximum"), std::string::npos) << error;
  EXPECT_EQ(sys.state()->programs_sent(), 0u);
  EXPECT_TRUE(sys.observer().programs().empty());
  // The END that completed it is a rejected signal: the vehicle signs that
  // to the diver.
  ASSERT_FALSE(sys.observer().signals().empty());
  EXPECT_EQ(sys.observer().signals().back().gesture().to_string(), "B");
  EXPECT_EQ(sys.observer().signals().back().disposition(), msg::DISPOSITION_REJECTED);
}

TEST(SystemTest, AbortStopsTheVehicleAtOnceWhateverItIsDoing) {
  System sys;
  sys.start({System::vehicle("sim-1"), System::interpreter()});
  sys.wait_ready({"sim-1"});
  sys.sign("A 1 A thumb_down 9 B");  // DOWN 9: 30 s at 0.3 m/s (7.5 s at time scale 4)
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    const auto& s = o.vehicles().at("sim-1").status;
    return s && s->mode() == msg::MODE_EXECUTING && s->depth() > 0.5;
  }, 15s));
  sys.sign("palm");  // ABORT
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    const auto& v = o.vehicles().at("sim-1");
    return v.aborted.size() == 1 && v.status && v.status->mode() == msg::MODE_HOLDING;
  }, 5s));
  const msg::VehicleStatus held = *sys.observer().vehicles().at("sim-1").status;
  // The vehicle's own status a second later (4 simulated seconds: 1.2 m at
  // 0.3 m/s had it gone on) shows it where it stopped.
  ASSERT_TRUE(sys.wait_until([&](const Observer& o) {
    const auto& s = o.vehicles().at("sim-1").status;
    return s && s->stamp_ns() >= held.stamp_ns() + 1'000'000'000;
  }, 5s));
  const msg::VehicleStatus& later = *sys.observer().vehicles().at("sim-1").status;
  EXPECT_EQ(later.mode(), msg::MODE_HOLDING);
  EXPECT_NEAR(later.depth(), held.depth(), 1e-6);
  EXPECT_LT(held.depth(), 8.0);
  EXPECT_TRUE(sys.observer().vehicles().at("sim-1").completed.empty() ||
              sys.observer().vehicles().at("sim-1").completed.back() != "interpreter/1");
}

// The QoS lives in the profile file, read at start: a console given a copy
// whose vehicle/capabilities reader is VOLATILE instead of TRANSIENT_LOCAL
// no longer gets the capabilities a vehicle published before it started,
// without any rebuild.
TEST(SystemTest, AChangeInTheProfileFileTakesEffectWithoutRebuilding) {
  System sys;
  sys.start({System::vehicle("sim-1")});
  ASSERT_TRUE(sys.wait_until([](const Observer& o) {
    auto v = o.vehicles().find("sim-1");
    return v != o.vehicles().end() && v->second.capabilities && v->second.alive;
  }, 20s));
  std::ifstream in(kRoot + "/deploy/afeis-profiles.xml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = ss.str();
  const std::string reader = "<data_reader profile_name=\"vehicle/capabilities\">";
  const auto at = xml.find(reader);
  ASSERT_NE(at, std::string::npos);
  const auto durability = xml.find("TRANSIENT_LOCAL", at);
  ASSERT_NE(durability, std::string::npos);
  xml.replace(durability, std::string("TRANSIENT_LOCAL").size(), "VOLATILE");
  const std::string changed = sys.state_dir().write("profiles.xml", xml);
  const std::string as_shipped = run_console(sys.domain(), kRoot + "/deploy/afeis-profiles.xml");
  const std::string as_changed = run_console(sys.domain(), changed);
  EXPECT_NE(as_shipped.find("vehicle sim-1 (sim) accepts"), std::string::npos) << as_shipped;
  EXPECT_EQ(as_changed.find("vehicle sim-1 (sim) accepts"), std::string::npos) << as_changed;
  EXPECT_NE(as_changed.find("vehicle sim-1: IDLE"), std::string::npos) << as_changed;  // status still flows
}

// The two-host set-up (deploy/vehicle.yaml and deploy/topside.yaml) on one
// host: a Fast DDS discovery server as the topside runs it, and every
// participant a client of it (ROS_DISCOVERY_SERVER), as across the tether
// where multicast does not pass. A participant that is not a client does
// not see them: discovery really goes through the server.
TEST(SystemTest, ServicesFindEachOtherThroughADiscoveryServer) {
  const int port = 21000 + static_cast<int>(getpid() % 1000);
  const std::string server = "127.0.0.1:" + std::to_string(port);
  System sys(server);
  ServiceSpec discovery;
  discovery.name = "discovery";
  discovery.exec = {"fastdds", "discovery", "-i", "0", "-l", "127.0.0.1", "-p", std::to_string(port)};
  ServiceSpec vehicle = System::vehicle("sim-1");
  ServiceSpec interp = System::interpreter();
  vehicle.env = interp.env = {{"ROS_DISCOVERY_SERVER", server}};
  sys.start({discovery, vehicle, interp});
  sys.wait_ready({"sim-1"});
  sys.sign("A 1 A thumb_down 1 B");
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return executed(o, "sim-1") == "DOWN 1"; }, 20s))
      << executed(sys.observer(), "sim-1");
  // An ordinary console (multicast discovery) on the same domain discovers
  // nobody.
  const std::string out = run_console(sys.domain(), kRoot + "/deploy/afeis-profiles.xml");
  EXPECT_NE(out.find("summary:"), std::string::npos) << out;
  EXPECT_EQ(out.find("sim-1"), std::string::npos) << out;
  EXPECT_EQ(out.find("interpreter"), std::string::npos) << out;
}

// A robot in another language: the Cyclone DDS vehicle (tests/peers/cyclone,
// C, types generated by Cyclone's idlc from idl/afeis.idl) receives a
// program from our interpreter and acknowledges it; our console shows it.
TEST(SystemTest, ACycloneDdsVehicleInCRunsAProgramFromOurInterpreter) {
  System sys;
  ServiceSpec peer;
  peer.name = "cyclone-vehicle";
  peer.exec = {AFEIS_CYCLONE_PEER, "--id", "cyc-1", "--domain", std::to_string(sys.domain())};
  sys.start({peer, System::interpreter(),
             System::service("console", {"console", "--quiet-frames", "--duration", "60"})});
  sys.wait_ready({"cyc-1"});
  sys.sign("A 1 A thumb_down 2 D l_shape B");  // BEGIN 1 DO DOWN 2 ; SNAPSHOT END
  ASSERT_TRUE(sys.wait_until([](const Observer& o) { return executed(o, "cyc-1") == "DOWN 2; SNAPSHOT"; }, 15s))
      << executed(sys.observer(), "cyc-1");
  EXPECT_EQ(sys.observer().vehicles().at("cyc-1").capabilities->kind, "cyclone-c");
  // Our console, a separate process, showed the peer, the program and its acks.
  ASSERT_TRUE(sys.wait_until([&](const Observer&) {
    return sys.log().find("[console] ack cyc-1 interpreter/1: COMPLETED") != std::string::npos;
  }, 5s)) << sys.log();
  const std::string log = sys.log();
  EXPECT_NE(log.find("[console] vehicle cyc-1 (cyclone-c) accepts"), std::string::npos);
  EXPECT_NE(log.find("[console] program interpreter/1 → all vehicles: DOWN 2; SNAPSHOT"), std::string::npos);
  EXPECT_NE(log.find("[console] ack cyc-1 interpreter/1: ACCEPTED"), std::string::npos);
  EXPECT_NE(log.find("[cyclone-vehicle] program interpreter/1 for *: DOWN 2; SNAPSHOT"), std::string::npos) << log;
}

}  // namespace
}  // namespace afeis::services
