// Two hosts over a bad tether (docs/tether.md): the vehicle host and the
// topside host as deploy/vehicle-secure.yaml and deploy/topside-secure.yaml
// run them (DDS Security), in two network namespaces joined by the userspace link; the link loses,
// delays, is cut, or is slow. The synthetic diver signs on the vehicle's
// camera; this test is a participant on the topside host. Figures are
// printed; every wait is bounded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "two_hosts.hpp"

namespace afeis::tether_test {
namespace {

// keymaps/paper (deploy/config/interpreter.yaml), slot 0: A BEGIN, B END,
// 0 FORWARD, 1 LEFT, 2 RIGHT, digits 0-3. Each gesture held 0.8 s.
constexpr const char* kLeft1 = "A\n1\nA\n1\n1\nB\n";     // BEGIN 1 DO LEFT 1 END (2 s)
constexpr const char* kRight1 = "A\n1\nA\n2\n1\nB\n";    // BEGIN 1 DO RIGHT 1 END (2 s)
constexpr const char* kForward9 = "A\n3\nA\n0\n3\nB\n";  // BEGIN 3 DO FORWARD 3 END (18 s)

double ms(std::int64_t ns) { return static_cast<double>(ns) / 1e6; }

// "n 12, p50 3 ms, p90 30 ms, max 40 ms" of `v` (empty: "none").
std::string spread(std::vector<double> v) {
  if (v.empty()) return "none";
  std::sort(v.begin(), v.end());
  char buf[160];
  std::snprintf(buf, sizeof buf, "n %zu, p50 %.0f ms, p90 %.0f ms, max %.0f ms", v.size(), v[v.size() / 2],
                v[v.size() * 9 / 10], v.back());
  return buf;
}

// The program ids the vehicle journalled as accepted, in order, from its
// journal file ("accepted ID" lines; vehicle_adapters/src/journal.cpp).
std::vector<std::string> journalled(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> ids;
  for (std::string word, id; in >> word >> id;) {
    if (word == "accepted") ids.push_back(id);
  }
  return ids;
}

// Waits for the vehicle's ack `kind` of `id` at the topside; returns it.
std::optional<msg::ProgramAck> wait_ack(TwoHosts& h, const std::string& id, msg::AckKind kind,
                                        std::chrono::milliseconds timeout) {
  std::optional<msg::ProgramAck> got;
  h.wait_until([&](const services::Observer&) {
    for (const auto& a : h.acks(id)) {
      if (a.kind() == kind) got = a;
    }
    return got.has_value();
  }, timeout);
  return got;
}

// ABORT from the topside to the vehicle running `id`: the vehicle's ack of
// the ABORT (stamped when it had stopped) against the write's stamp, both on
// this machine's one clock. Prints both figures; returns the one-way one [ms].
double abort_running(TwoHosts& h, const std::string& id) {
  // The diver starts once its readers topside are matched: secure discovery
  // over the 20 % link took up to 27 s of this (docs/tether.md), the diver's
  // three programs 21 s.
  auto running = h.wait_line("vehicle", "program " + id + ": FORWARD 3", 90s);
  EXPECT_TRUE(running.has_value()) << "the vehicle never started " << id;
  auto abort = h.abort();
  EXPECT_TRUE(abort.ok()) << abort.error().message;
  if (!abort.ok()) return 1e9;
  const auto written = Clock::now();
  const std::string abort_id = abort->program_id().to_string();
  auto stopped = wait_ack(h, abort_id, msg::ACK_COMPLETED, 15s);
  EXPECT_TRUE(stopped.has_value()) << "no ack of " << abort_id << " reached the topside";
  if (!stopped) return 1e9;
  const double one_way = ms(stopped->stamp_ns() - abort->stamp_ns());
  const double round_trip = std::chrono::duration<double, std::milli>(Clock::now() - written).count();
  std::printf("ABORT %s: topside write -> vehicle stopped %.0f ms; -> its ack seen topside %.0f ms\n",
              abort_id.c_str(), one_way, round_trip);
  auto aborted = wait_ack(h, id, msg::ACK_ABORTED, 10s);
  EXPECT_TRUE(aborted.has_value()) << id << " was not acknowledged ABORTED";
  return one_way;
}

// Every program the diver completed was executed once: interpreter/1..n
// sent, each journalled once, `completed` of them ACCEPTED then COMPLETED
// once at the topside; prints each one's latency (sent -> accepted on the
// vehicle, and its completion's ack written -> seen topside).
void expect_each_once(TwoHosts& h, int sent, int completed) {
  ASSERT_TRUE(h.wait_until([&](const services::Observer& o) {
    auto s = o.interpreters().find("interpreter");
    if (s == o.interpreters().end() || static_cast<int>(s->second.programs_sent()) < sent) return false;
    for (int i = 1; i <= completed; ++i) {
      const auto acks = h.acks("interpreter/" + std::to_string(i));
      if (acks.empty() || acks.back().kind() != msg::ACK_COMPLETED) return false;
    }
    return true;
  }, 30s)) << "the topside did not see " << completed << " programs completed";
  EXPECT_EQ(h.observer().interpreters().at("interpreter").programs_sent(), static_cast<std::uint64_t>(sent));
  std::vector<std::string> expected;
  for (int i = 1; i <= sent; ++i) expected.push_back("interpreter/" + std::to_string(i));
  std::vector<std::string> ids = journalled(h.vehicle_journal());
  ids.erase(std::remove_if(ids.begin(), ids.end(), [](const std::string& id) { return id.rfind("interpreter/", 0) != 0; }),
            ids.end());
  EXPECT_EQ(ids, expected) << "the vehicle's journal " << h.vehicle_journal();
  for (int i = 1; i <= completed; ++i) {
    const std::string id = "interpreter/" + std::to_string(i);
    const auto acks = h.acks(id);
    std::vector<msg::AckKind> kinds;
    for (const auto& a : acks) kinds.push_back(a.kind());
    EXPECT_EQ(kinds, (std::vector<msg::AckKind>{msg::ACK_ACCEPTED, msg::ACK_COMPLETED})) << id;
    EXPECT_EQ(h.lines_with("vehicle", "program " + id + ":").size(), 1u) << id << " was not started exactly once";
    const auto& program = h.observer().programs().at(id).program;
    const auto seen = h.seen_ns(id, msg::ACK_COMPLETED);
    if (acks.size() == 2 && seen && program.stamp_ns() != 0) {
      std::printf("program %s: sent -> accepted on the vehicle %.1f ms; completed ack -> seen topside %.0f ms\n",
                  id.c_str(), ms(acks[0].stamp_ns() - program.stamp_ns()), ms(*seen - acks[1].stamp_ns()));
    }
  }
}

TEST(TetherTest, TwentyPercentLossAnd200msDelayRunEveryProgramOnceAndAbortWithinASecond) {
  TwoHostsOptions o;
  o.domain = 70;
  o.script = std::string(kLeft1) + kRight1 + kForward9 + "- 30\n";
  o.impairment.loss = 0.20;
  o.impairment.delay = 200ms;
  o.seed = std::getenv("AFEIS_TETHER_SEED") ? std::strtoull(std::getenv("AFEIS_TETHER_SEED"), nullptr, 10) : 14;
  TwoHosts h(o);
  ASSERT_TRUE(h.start().ok());
  ASSERT_TRUE(h.wait_line("vehicle", "waiting for 3 reader(s) of gesture/frames", 20s)) << h.log();
  const double one_way = abort_running(h, "interpreter/3");
  EXPECT_LT(one_way, 1000.0) << "ABORT took " << one_way << " ms to stop the vehicle";
  expect_each_once(h, 3, 2);
  // More ABORTs to the idle vehicle: each must arrive within the second too
  // (AFEIS_TETHER_ABORTS=N for more: tools/tether_soak.sh).
  const char* more = std::getenv("AFEIS_TETHER_ABORTS");
  std::vector<double> all = {one_way};
  for (int i = 0; i < (more ? std::atoi(more) : 5); ++i) {
    auto a = h.abort();
    ASSERT_TRUE(a.ok()) << a.error().message;
    auto stopped = wait_ack(h, a->program_id().to_string(), msg::ACK_COMPLETED, 15s);
    ASSERT_TRUE(stopped.has_value()) << "ABORT " << i << " was not acknowledged";
    all.push_back(ms(stopped->stamp_ns() - a->stamp_ns()));
    EXPECT_LT(all.back(), 1000.0) << "ABORT " << a->program_id().to_string();
  }
  std::printf("ABORT topside write -> vehicle stopped: %s\n", spread(all).c_str());
  std::printf("link: %s\n", tether::describe(h.link().stats()).c_str());
}

// Milliseconds from `from` to `to`.
double between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

TEST(TetherTest, ACutOf10sLosesTheVehicleTopsideButNothingOnTheVehicleSideAndTheConsoleCatchesUp) {
  TwoHostsOptions o;
  o.domain = 71;
  o.script = std::string(kLeft1) + kRight1 + "- 30\n";
  TwoHosts h(o);
  ASSERT_TRUE(h.start().ok());
  ASSERT_TRUE(h.wait_line("topside", "program interpreter/1 → all vehicles: LEFT 1", 40s)) << "no program before the cut";
  // The cut comes as the diver signs the second program's RIGHT (the first
  // 2 of the script): its count and END are signed during the cut. Early
  // enough that the interpreter, killed once the program is accepted, has
  // 8 s of the cut to find the others again (secure, UDP only: 0.8-3.5 s
  // after the kill in 15 runs, docs/tether.md).
  ASSERT_TRUE(h.wait_line("vehicle", ": 2 accepted", 15s));
  h.link().cut();
  const auto cut_at = Clock::now();
  const tether::LinkStats at_cut = h.link().stats();

  // Topside: the vehicle is lost. Vehicle side: the program signed now runs;
  // then the interpreter is killed, and restarted by the vehicle host's
  // launcher it finds the vehicle and the camera again without the topside
  // (the announcements every participant also sends to its host's loopback).
  const auto lost = h.wait_line("topside", "vehicle vehicle-1: LOST", 5s);
  const auto accepted = h.wait_line("vehicle", "info: accepted interpreter/2", 9s);
  ASSERT_TRUE(lost.has_value()) << "the console did not show the vehicle lost";
  ASSERT_TRUE(accepted.has_value()) << "the vehicle did not get the program signed during the cut";
  EXPECT_LT(accepted->at, cut_at + 10s);
  const auto started = h.find_line("vehicle", "[launch] started interpreter (pid ");
  ASSERT_TRUE(started.has_value());
  const pid_t pid = static_cast<pid_t>(std::stol(started->text.substr(started->text.find("(pid ") + 5)));
  ASSERT_EQ(::kill(pid, SIGKILL), 0) << "interpreter pid " << pid;
  const auto killed_at = Clock::now();
  const auto rest_of_cut = [&] {
    return std::max(0ms, std::chrono::duration_cast<std::chrono::milliseconds>(cut_at + 10s - Clock::now()));
  };
  const auto found_vehicle = h.wait_line("vehicle", "info: vehicle vehicle-1 is alive", rest_of_cut(), 1);
  const auto found_camera = h.wait_line("vehicle", "info: recognizer camera-1: 50 gestures", rest_of_cut(), 1);
  ASSERT_TRUE(found_vehicle && found_camera)
      << "the restarted interpreter did not find the vehicle and the camera during the cut";
  EXPECT_LT(found_vehicle->at, cut_at + 10s) << "the restarted interpreter needed the tether to find the vehicle";
  EXPECT_LT(found_camera->at, cut_at + 10s) << "the restarted interpreter needed the tether to find the camera";
  // The rest of the 10 s: the length of the cut is the scenario itself.
  h.wait_until([](const services::Observer&) { return false; }, rest_of_cut());
  const auto completed = h.find_line("vehicle", "info: completed interpreter/2");
  const tether::LinkStats at_restore = h.link().stats();
  h.link().restore();
  const auto restored_at = Clock::now();
  EXPECT_EQ(at_restore.a_to_b.delivered, at_cut.a_to_b.delivered) << "packets crossed the cut link";
  EXPECT_EQ(at_restore.b_to_a.delivered, at_cut.b_to_a.delivered) << "packets crossed the cut link";
  EXPECT_GT(at_restore.a_to_b.cut, at_cut.a_to_b.cut) << "the vehicle sent nothing during the cut";
  const auto lost_line = h.find_line("topside", "vehicle vehicle-1: LOST");
  EXPECT_TRUE(lost_line && lost_line->at < restored_at);

  // After it: the console shows the vehicle back and what it did meanwhile:
  // the vehicle's acks and the interpreter's state. (Not the program sample
  // itself: the interpreter that wrote it was killed before the tether came
  // back, with it its writer's history; docs/tether.md.)
  const auto back = h.wait_line("topside", "vehicle vehicle-1: back", 15s);
  const auto done = h.wait_line("topside", "ack vehicle-1 interpreter/2: COMPLETED", 15s);
  const auto state = h.wait_line("topside", "programs sent 2", 15s);
  ASSERT_TRUE(back && done && state) << "the console did not catch up after the cut";
  EXPECT_GT(done->at, restored_at) << "the console saw an ack written during the cut before the cut ended";
  std::printf("cut: vehicle LOST at the console %.0f ms after the cut; program accepted on the vehicle %.0f ms and "
              "completed %s after it; the interpreter killed then, found the vehicle again %.0f ms after the cut, "
              "%.0f ms after the kill, and the camera %.0f ms after the kill (all during the cut)\n",
              between(cut_at, lost->at), between(cut_at, accepted->at),
              completed ? (std::to_string(static_cast<int>(between(cut_at, completed->at))) + " ms").c_str() : "after the cut",
              between(cut_at, found_vehicle->at), between(killed_at, found_vehicle->at),
              between(killed_at, found_camera->at));
  std::printf("restore: console shows the vehicle back after %.0f ms, the program's COMPLETED ack after %.0f ms, the "
              "interpreter's state after %.0f ms\n",
              between(restored_at, back->at), between(restored_at, done->at), between(restored_at, state->at));
  expect_each_once(h, 2, 2);
}

TEST(TetherTest, A1MbitLinkCarriesPreviewsWithoutStarvingProgramsOrAbort) {
  TwoHostsOptions o;
  o.domain = 72;
  o.script = std::string(kLeft1) + kRight1 + kForward9 + "- 30\n";
  o.impairment.rate_bps = 1'000'000;
  o.impairment.delay = 20ms;
  o.previews = true;  // two web consoles topside: the console's and this test's previews share the link
  TwoHosts h(o);
  ASSERT_TRUE(h.start().ok());
  const double one_way = abort_running(h, "interpreter/3");
  EXPECT_LT(one_way, 1000.0) << "ABORT took " << one_way << " ms to stop the vehicle";
  expect_each_once(h, 3, 2);
  const tether::LinkStats s = h.link().stats();
  const double up_s = h.seconds_up();
  std::printf("1 Mbit/s: vehicle -> topside %.0f kbit/s on average over %.0f s, %llu packets dropped by the full "
              "queue; topside -> vehicle %.0f kbit/s\n",
              static_cast<double>(s.a_to_b.bytes) * 8 / 1000 / up_s, up_s,
              static_cast<unsigned long long>(s.a_to_b.overflow), static_cast<double>(s.b_to_a.bytes) * 8 / 1000 / up_s);
  std::printf("vehicle/status age when seen topside: %s\n", spread(h.status_ages_ms()).c_str());
  std::printf("gesture/frames age when seen topside: %s\n", spread(h.frame_ages_ms()).c_str());
  std::printf("camera/preview age when seen topside: %s\n", spread(h.preview_ages_ms()).c_str());
  // The previews came, and the vehicle's status kept coming through them.
  EXPECT_GT(h.preview_ages_ms().size(), 10u);
  EXPECT_GT(h.status_ages_ms().size(), 20u);
}

}  // namespace
}  // namespace afeis::tether_test
