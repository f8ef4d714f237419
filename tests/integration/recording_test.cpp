// afeis record and afeis replay over real DDS (docs/recording.md), their
// files read by readers no one here wrote (tests/peers/mcap/read_mcap.mjs:
// @mcap/core and @foxglove/omgidl-serialization, from the schema text in the
// file alone):
// - three real recorders (zstd, LZ4, no compression) hear samples this
//   process publishes on six topics; node decodes each and compares every field;
// - a recorder killed with SIGKILL leaves a file readable up to its last chunk;
// - `afeis demo --record` to a folder that is not there names the
//   recorder's error and claims no file;
// - `afeis demo --record` records the worked example; record info names its
//   program; dryrun --mcap finds it again without DDS; replayed --from
//   gesture/frames into a fresh interpreter and vehicle, the same program
//   reaches the vehicle; the file cut in half is read up to its last chunk.
// Domains 40-49. Needs `node` on PATH and `npm ci` in tests/peers/mcap.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "afeis/recording/mcap.hpp"
#include "convert.hpp"
#include "eventually.hpp"
#include "captured_launch.hpp"
#include "node.hpp"
#include "run_afeis.hpp"
#include "temp_dir.hpp"

extern char** environ;

namespace afeis::services {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

const std::string kRoot = AFEIS_SOURCE_DIR;
const std::string kProfiles = kRoot + "/deploy/afeis-profiles.xml";

std::string q(const std::string& s) { return "'" + s + "'"; }

// `node read_mcap.mjs FILE [EXPECTED]`, from the peer's folder.
testing::Outcome read_with_node(const std::string& file, const std::string& expected = "") {
  return testing::run_shell("cd " + q(kRoot + "/tests/peers/mcap") + " && node read_mcap.mjs " + q(file) +
                            (expected.empty() ? "" : " " + q(expected)) + " 2>&1");
}

// Messages our reader finds in `file` (-1 when it is unreadable).
std::int64_t messages_in(const std::string& file) {
  auto r = recording::read_mcap(file, {});
  return r.ok() ? static_cast<std::int64_t>(r->messages) : -1;
}

std::unique_ptr<Node> node_on(int domain, const std::string& name) {
  CommonOptions common;
  common.domain = domain;
  common.profiles = kProfiles;
  auto node = Node::create(common, name);
  EXPECT_TRUE(node.ok()) << node.error().message;
  return node.ok() ? std::move(*node) : nullptr;
}

// Waits until `w` has matched `n` readers (the recorders'), then for the
// reliable ones until the readers have acknowledged what was written.
template <typename T>
void wait_matched(Writer<T>* w, int n = 1) {
  ASSERT_TRUE(testing::eventually([&] { return w->matched() >= n; }, 20s)) << w->raw()->get_topic()->get_name();
}
// Waits until every file on disk holds `n` messages (a recorder closes a
// chunk every second).
void wait_recorded(const std::vector<std::string>& files, std::int64_t n) {
  for (const auto& f : files) {
    ASSERT_TRUE(testing::eventually([&] { return messages_in(f) >= n; }, 20s, 50ms))
        << f << " holds " << messages_in(f) << " messages, not " << n;
  }
}

// ---- Three recorders hear what this process publishes; node decodes it. ----

const std::vector<std::string> kCompressions = {"zstd", "lz4", "none"};

TEST(RecordPeerTest, NodeDecodesEveryFieldFromOurSchemaTextInEveryCompression) {
  const int domain = 40;
  testing::TempDir dir("record");
  auto node = node_on(domain, "record test");
  ASSERT_TRUE(node);
  auto frames = *node->open_writer(topic::kFrames);
  auto programs = *node->open_writer(topic::kPrograms);
  auto status = *node->open_writer(topic::kStatus);
  auto preview = *node->open_writer(topic::kPreview);
  auto keymaps = *node->open_writer(topic::kKeymaps);
  auto state = *node->open_writer(topic::kState);

  testing::CapturedLaunch services(AFEIS_BINARY, domain);
  for (const auto& c : kCompressions) {
    services.add("record-" + c, {"record", "--out", dir.file(c + ".mcap"), "--compression", c});
  }
  ASSERT_TRUE(services.start().ok());
  std::vector<std::string> files;
  for (const auto& c : kCompressions) files.push_back(dir.file(c + ".mcap"));
  const int n = static_cast<int>(kCompressions.size());
  wait_matched(programs, n);
  wait_matched(status, n);
  wait_matched(keymaps, n);
  wait_matched(state, n);
  wait_matched(frames, n);
  wait_matched(preview, n);

  std::ostringstream want;  // EXPECTED.json for the node script
  want << "[";
  // A program: nested sequences, a bool, a double, a named argument, an enum.
  msg::Program p;
  p.vehicle_id("sim-1");
  p.program_id("test/7");
  p.interpreter_id("test");
  p.seq(7);
  p.stamp_ns(1765000000123456789);
  p.kind(msg::PROGRAM_EXECUTE);
  msg::Command down;
  down.name("DOWN");
  msg::Argument metres;
  metres.is_number(true);
  metres.number(2.25);
  down.args().push_back(metres);
  msg::Command go;
  go.name("GOTO");
  msg::Argument loc;
  loc.is_number(false);
  loc.name("LOC1");
  go.args().push_back(loc);
  p.commands({down, go});
  ASSERT_TRUE(programs->write(p).ok());
  want << R"({"topic":"vehicle/programs","fields":{"vehicle_id":"sim-1","program_id":"test/7","seq":"7",)"
       << R"("stamp_ns":"1765000000123456789","kind":0,"commands":[{"name":"DOWN","args":[{"is_number":true,)"
       << R"("number":2.25,"name":""}]},{"name":"GOTO","args":[{"is_number":false,"number":0,"name":"LOC1"}]}]}})";
  msg::VehicleStatus s;
  s.vehicle_id("sim-1");
  s.seq(3);
  s.stamp_ns(1765000000200000000);
  s.depth(1.5);
  s.heading(-90.25);
  s.mode(msg::MODE_HOLDING);
  s.battery(0.75f);
  s.snapshots(2);
  s.faults({"thruster 3 hot"});
  ASSERT_TRUE(status->write(s).ok());
  want << R"(,{"topic":"vehicle/status","fields":{"vehicle_id":"sim-1","seq":"3","depth":1.5,"heading":-90.25,)"
       << R"("mode":2,"battery":0.75,"snapshots":2,"command_index":0,"faults":["thruster 3 hot"]}})";
  msg::InterpreterState st;
  st.interpreter_id("test");
  st.pending({"A", "3"});
  st.active_keymap(1);
  msg::FunctionInfo fn;
  fn.slot(1);
  fn.commands(2);
  fn.source({"B", "1"});
  st.functions().push_back(fn);
  msg::VariableInfo var;
  var.slot(4);
  var.value(-2.5);
  st.variables().push_back(var);
  st.last_error_index(-1);
  ASSERT_TRUE(state->write(st).ok());
  want << R"(,{"topic":"afeis/state","fields":{"interpreter_id":"test","pending":["A","3"],"active_keymap":1,)"
       << R"("functions":[{"slot":1,"commands":"2","source":["B","1"],"source_keymap":0}],)"
       << R"("variables":[{"slot":4,"value":-2.5}],"last_error_index":"-1"}})";
  wait_recorded(files, 3);
  // Best effort, once the recorders have the reliable ones.
  for (int i = 0; i < 3; ++i) {
    msg::GestureFrame f;
    f.source_id("cam-9");
    f.seq(100 + i);
    f.stamp_ns(1765000000300000000 + i * 33000000ll);
    f.class_index(static_cast<std::int16_t>(i == 1 ? -1 : 12 + i));
    f.confidence(i == 1 ? 0.0f : 0.5f);
    msg::ClassProbability top;
    top.class_index(static_cast<std::int16_t>(12 + i));
    top.probability(0.5f);
    f.top({top});
    f.hand().x(10 + i);
    f.hand().width(64);
    f.width(640);
    f.height(480);
    f.segment_ms(1.25f);
    f.handedness(i == 1 ? "" : "left");
    ASSERT_TRUE(frames->write(f).ok());
    want << R"(,{"topic":"gesture/frames","fields":{"source_id":"cam-9","seq":")" << 100 + i << R"(","stamp_ns":")"
         << 1765000000300000000 + i * 33000000ll << R"(","class_index":)" << (i == 1 ? -1 : 12 + i)
         << R"(,"confidence":)" << (i == 1 ? "0" : "0.5") << R"(,"top":[{"class_index":)" << 12 + i
         << R"(,"probability":0.5}],"hand":{"x":)" << 10 + i << R"(,"y":0,"width":64,"height":0},"width":640,)"
         << R"("height":480,"segment_ms":1.25,"handedness":")" << (i == 1 ? "" : "left") << R"("}})";
  }
  msg::CameraPreview pv;
  pv.source_id("cam-9");
  pv.seq(101);
  pv.width(4);
  pv.frame_width(640);
  pv.jpeg({0xFF, 0xD8, 0x00, 0x7F, 0x80, 0xFF, 0xD9});
  ASSERT_TRUE(preview->write(pv).ok());
  want << R"(,{"topic":"camera/preview","fields":{"source_id":"cam-9","seq":"101","width":4,"frame_width":640,)"
       << R"("jpeg":[255,216,0,127,128,255,217]}})";
  // Last, reliable: once it is on disk, the best-effort samples before it are there too.
  msg::KeymapSet km;
  km.interpreter_id("test");
  msg::KeymapTable table;
  table.slot(0);
  table.name("0.ini");
  msg::KeymapEntry e;
  e.gesture("A");
  e.meaning("BEGIN");
  table.entries().push_back(e);
  km.keymaps().push_back(table);
  ASSERT_TRUE(keymaps->write(km).ok());
  want << R"(,{"topic":"afeis/keymaps","fields":{"interpreter_id":"test","keymaps":[{"slot":0,"name":"0.ini",)"
       << R"("entries":[{"gesture":"A","meaning":"BEGIN"}]}]}})";
  want << "]";
  wait_recorded(files, 8);
  const std::string expected = dir.write("expected.json", want.str());

  services.stop();
  for (const auto& c : kCompressions) {
    SCOPED_TRACE(c);
    EXPECT_NE(services.log().find("record-" + c + " exited with code 0"), std::string::npos) << services.log();
    EXPECT_NE(services.log().find("[record-" + c + "] recorded 8 messages"), std::string::npos) << services.log();
    const auto node_says = read_with_node(dir.file(c + ".mcap"), expected);  // the file as closed
    EXPECT_EQ(node_says.code, 0) << node_says.out;
    const std::string chunks = c == "none" ? "" : c;
    EXPECT_NE(node_says.out.find(R"("ok":true,"messages":8,)"), std::string::npos) << node_says.out;
    EXPECT_NE(node_says.out.find(R"("compression":[")" + chunks + R"("])"), std::string::npos) << node_says.out;
  }
}

// ---- A recorder killed mid-dive. ----

TEST(RecordCrashTest, AKilledRecordersFileIsReadUpToItsLastChunk) {
  const int domain = 43;
  testing::TempDir dir("record");
  const std::string file = dir.file("crash.mcap");
  auto node = node_on(domain, "record crash test");
  ASSERT_TRUE(node);
  auto frames = *node->open_writer(topic::kFrames);
  const std::vector<std::string> args = {AFEIS_BINARY, "record", "--out", file, "--domain", std::to_string(domain),
                                         "--profiles", kProfiles, "--log-level", "warn"};
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, AFEIS_BINARY, nullptr, nullptr, argv.data(), environ), 0);
  wait_matched(frames);
  // A camera at ~60 fps until the file on disk holds 40 frames (a chunk
  // closes every second), then the recorder dies without a word.
  std::uint64_t seq = 0;
  const bool written = testing::eventually([&] {
    msg::GestureFrame f;
    f.source_id("cam-crash");
    f.seq(++seq);
    f.stamp_ns(now_ns());
    EXPECT_TRUE(frames->write(f).ok());
    return messages_in(file) >= 40;
  }, 30s, 15ms);
  ASSERT_TRUE(written) << messages_in(file) << " messages in " << file;
  const std::int64_t before = messages_in(file);
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_GE(messages_in(file), before);
  const auto info = testing::run_afeis("record info " + q(file));
  EXPECT_EQ(info.code, 0) << info.out;
  EXPECT_NE(info.out.find("cut: the file ends"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("read up to the last complete chunk"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("gesture/frames"), std::string::npos) << info.out;
}

// ---- A recorder that cannot write: the demo says why, and claims no file. ----

TEST(DemoRecordingTest, ARecorderThatCannotWriteIsNamedWithItsError) {
  testing::TempDir dir("record-demo-bad");
  const std::string file = dir.file("no-such-folder/dive.mcap");
  const auto demo = testing::run_afeis("demo --headless --domain 44 --timeout 30 --record " + q(file));
  EXPECT_EQ(demo.code, 1) << demo.out;
  EXPECT_NE(demo.out.find("[record] afeis record: --out " + file + ": the folder " + dir.file("no-such-folder") +
                          " does not exist"),
            std::string::npos)
      << demo.out;
  EXPECT_NE(demo.out.find("FAILED: service record exited with code 2"), std::string::npos) << demo.out;
  EXPECT_NE(demo.out.find("the run is not recorded in full: the recorder exited with code 2"), std::string::npos)
      << demo.out;
  EXPECT_EQ(demo.out.find("the run is recorded in"), std::string::npos) << demo.out;
}

// ---- The worked example, recorded by the demo and replayed. ----

const char* const kWorkedExample = "DOWN 1; SNAPSHOT; DOWN 1; SNAPSHOT; DOWN 1; SNAPSHOT";

// One test, one demo run (40 s): every check on the file it records.
TEST(DemoRecordingTest, RecordsTheWorkedExampleAndReplaysIt) {
  testing::TempDir dir("record-demo");
  const std::string file = dir.file("dive.mcap");
  const auto demo = testing::run_afeis("demo --headless --domain 41 --record " + q(file));
  ASSERT_EQ(demo.code, 0) << demo.out;
  EXPECT_NE(demo.out.find("the run is recorded in " + file), std::string::npos) << demo.out;

  {
    SCOPED_TRACE("record info, and the reference reader on a real dive");
    const auto info = testing::run_afeis("record info " + q(file));
    ASSERT_EQ(info.code, 0) << info.out;
    EXPECT_EQ(info.out.find("cut:"), std::string::npos) << info.out;
    for (const char* t : {"gesture/frames", "gesture/vocabulary", "camera/preview", "afeis/signals", "afeis/state",
                          "vehicle/programs", "afeis/keymaps", "vehicle/capabilities", "vehicle/status",
                          "vehicle/acks", "vehicle/snapshots"}) {
      EXPECT_NE(info.out.find("  " + std::string(t) + " "), std::string::npos) << t << "\n" << info.out;
    }
    EXPECT_NE(info.out.find("programs sent: 1\n"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find(std::string(": ") + kWorkedExample + "\n"), std::string::npos) << info.out;
    const auto node_says = read_with_node(file);
    EXPECT_EQ(node_says.code, 0) << node_says.out;
    EXPECT_NE(node_says.out.find(R"("vehicle/programs":1)"), std::string::npos) << node_says.out;
  }
  {
    SCOPED_TRACE("dryrun --mcap: the recorded frames through the filter and the interpreter, no DDS");
    const auto dry = testing::run_afeis("dryrun --keymaps keymaps/paper --mcap " + q(file));
    ASSERT_EQ(dry.code, 0) << dry.out;
    const std::string program = R"({"kind":"program","commands":[{"name":"DOWN","args":[1]},{"name":"SNAPSHOT","args":[]},)"
                                R"({"name":"DOWN","args":[1]},{"name":"SNAPSHOT","args":[]},{"name":"DOWN","args":[1]},)"
                                R"({"name":"SNAPSHOT","args":[]}]})";
    EXPECT_NE(dry.out.find(program + "\n"), std::string::npos) << dry.out;
  }
  {
    SCOPED_TRACE("replay --from gesture/frames into a fresh interpreter and vehicle");
    const int domain = 42;
    testing::TempDir state("record-replay");
    testing::CapturedLaunch services(AFEIS_BINARY, domain);
    services.add("vehicle", {"vehicle", "--config", "deploy/config/vehicle-sim.yaml", "--fresh", "--state-dir",
                             state.path(), "--time-scale", "4"});
    services.add("interpreter", {"interpreter", "--config", "deploy/config/interpreter.yaml", "--keymaps",
                                 "keymaps/paper", "--fresh", "--state-dir", state.path()});
    ASSERT_TRUE(services.start().ok());
    // The fresh interpreter knows the vehicle before the frames come.
    ASSERT_TRUE(testing::eventually(
        [&] { return services.log().find("vehicle sim-1 is alive") != std::string::npos; }, 30s))
        << services.log();
    const auto replay = testing::run_afeis("replay " + q(file) + " --from gesture/frames --domain 42 --speed 4 "
                                           "--wait-readers 20 --log-level warn");
    ASSERT_EQ(replay.code, 0) << replay.out;
    EXPECT_NE(replay.out.find("replaying 3 topics"), std::string::npos) << replay.out;
    // The vehicle says what it got, and the interpreter that the vehicle accepted it.
    EXPECT_TRUE(testing::eventually([&] {
      return services.log().find("program interpreter/1: " + std::string(kWorkedExample)) != std::string::npos &&
             services.log().find("sim-1 accepted interpreter/1") != std::string::npos;
    }, 30s)) << services.log();
  }
  {
    SCOPED_TRACE("the file cut in half");
    std::ifstream in(file, std::ios::binary);
    const std::string whole{std::istreambuf_iterator<char>(in), {}};
    const std::string cut = dir.write("cut.mcap", whole.substr(0, whole.size() / 2));
    const auto info = testing::run_afeis("record info " + q(cut));
    ASSERT_EQ(info.code, 0) << info.out;
    EXPECT_NE(info.out.find("cut: the file ends inside a record at byte"), std::string::npos) << info.out;
    EXPECT_GT(messages_in(cut), 0);
    EXPECT_LT(messages_in(cut), messages_in(file));
    const auto dry = testing::run_afeis("dryrun --keymaps keymaps/paper --mcap " + q(cut));
    EXPECT_NE(dry.out.find("read up to the last complete chunk"), std::string::npos) << dry.out;
    EXPECT_NE(dry.out.find(R"("kind":"signal")"), std::string::npos) << dry.out;
    // Not an MCAP file at all: a usage error naming the file.
    const std::string junk = dir.write("junk.mcap", "no magic here");
    const auto bad = testing::run_afeis("record info " + q(junk));
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.out.find(junk + ": not an MCAP file"), std::string::npos) << bad.out;
  }
}

}  // namespace
}  // namespace afeis::services
