// The DDS figures docs/dds.md reports ("Benchmark"), in one run, printed as a table:
//   frame -> program  a real `afeis interpreter` process; this process plays
//                     the camera (gesture/frames, gesture/vocabulary) and a
//                     vehicle (vehicle/capabilities, vehicle/status every
//                     0.2 s, a reader of vehicle/programs), and writes
//                     camera/preview 4 times a second. Latency from the
//                     publication of the frame that confirms END to the
//                     program's take() at the vehicle: the confirmation
//                     window (a chosen delay) is not in it.
//   ... + console     the same, in alternating blocks of the same run, with
//                     a real `afeis console --http 127.0.0.1:0` beside the
//                     interpreter (same launcher, same domain) and N
//                     browser-like HTTP clients in this process (the page's
//                     requests, then its /events stream read to the end).
//   fan-out           one vehicle/programs writer and 1, 4, 16 subscribers,
//                     each its own participant in its own child process
//                     (--in-process: threads of this one); time until the
//                     last subscriber has taken the program.
//   --security compare  plain against DDS Security in alternating rounds of
//                     the same run (material from `afeis security init` in a
//                     temporary directory; each role its own identity): frame
//                     -> program, gesture/frames camera -> interpreter (100 a
//                     second, then a burst), fan-out, and each round's start
//                     (participants created, time to the first match).
// Steady clock throughout (CLOCK_MONOTONIC, the same in every process).
//
//   build/bench/dds_bench [--programs N] [--browsers N] [--samples N] [--domain N]
//                         [--security off|compare] [--in-process] [--profiles FILE] [--state-dir DIR]
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <fastrtps/config.h>

#include "afeis/common/flags.hpp"
#include "afeis/interpreter/confirmation.hpp"
#include "afeis/interpreter/keymap.hpp"
#include "afeis/msg/afeisPubSubTypes.h"
#include "convert.hpp"
#include "launch.hpp"
#include "node.hpp"
#include "afeis/synth/hand.hpp"
#include "afeis/synth/scene.hpp"
#include "afeis/vehicle/sim.hpp"

// Last: it defines macros that OpenCV's, Eigen's and Fast DDS's headers may trip over.
#include <httplib.h>

namespace {

// A benchmark whose DDS writes or takes fail measures nothing: say so and stop.
template <typename R>
void must(const R& r) {
  if (!r.ok()) {
    std::fprintf(stderr, "dds_bench: %s\n", r.error().message.c_str());
    std::exit(1);
  }
}


namespace fs = std::filesystem;
namespace ip = afeis::interpreter;
namespace msg = afeis::msg;
namespace sv = afeis::services;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

const std::string kRoot = AFEIS_SOURCE_DIR;

// The signing: BEGIN 1 DO DOWN 1 END in keymaps/field, each gesture held for
// kHoldFrames frames, then kGapFrames frames of no hand.
const std::vector<std::string> kGestures = {"A", "1", "A", "thumb_down", "1", "B"};
const char* const kGestureText = "A 1 A thumb_down 1 B";
const char* const kExpectedProgram = "DOWN 1";
constexpr auto kFramePeriod = 10ms;
constexpr int kHoldFrames = 30;  // 300 ms
constexpr int kGapFrames = 30;   // 300 ms
// The interpreter's configuration (written to the state directory). A 200 ms
// edge window instead of the default 400 ms leaves a wide margin in a 300 ms
// hold (accept after 14 frames, release after 12): the latency does not
// depend on it, since it is measured from the confirming frame. timeout_s 2
// drops a statement broken by a lost frame before the next one starts.
constexpr std::int64_t kEdgeWindowMs = 200;
constexpr int kStatementTimeoutS = 2;
// How long the frame stream waits for the program after the confirming frame.
constexpr auto kProgramWait = 2500ms;

constexpr int kWarmupPrograms = 10;  // fan-out: written first, not counted
const char* const kEndId = "dds_bench/end";

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Stats {
  std::size_t n = 0;
  double p50 = 0, p90 = 0, p99 = 0, max = 0;  // [ms]
};

// Nearest-rank percentiles: p99 of fewer than 100 samples is the maximum.
Stats stats_of(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto rank = [&](double p) {
    const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
    return v[std::min(v.size(), std::max<std::size_t>(k, 1)) - 1];
  };
  s.p50 = rank(0.50);
  s.p90 = rank(0.90);
  s.p99 = rank(0.99);
  s.max = v.back();
  return s;
}

// The DOWN 1 program, as the interpreter makes it from the signing.
msg::Program bench_program(std::uint64_t seq, const std::string& id) {
  msg::Program p;
  p.vehicle_id(sv::kAllVehicles);
  p.program_id(id);
  p.interpreter_id("dds_bench");
  p.seq(seq);
  p.stamp_ns(sv::now_ns());
  p.kind(msg::PROGRAM_EXECUTE);
  sv::to_msg(ip::Program{ip::Command{"DOWN", {ip::Value::of(1.0)}}}, &p.commands());
  return p;
}

// ---- plain or secure --------------------------------------------------------

// The participants' options of one set-up, per role. Plain: all the same,
// no security. Secure: each role its own identity of a directory made by
// `afeis security init` (recognizer camera-1, interpreter, vehicle sim-1),
// whose permissions allow what that role publishes here.
struct Setup {
  std::string name = "plain";
  std::string security_dir;  // "": plain
  sv::CommonOptions camera, interpreter, vehicle;
  // The flags that make a child process (a fan-out subscriber) take `identity`.
  std::vector<std::string> child_flags(const std::string& identity) const {
    if (security_dir.empty()) return {};
    return {"--security-dir", security_dir, "--identity", identity};
  }
};

Setup plain_setup(const sv::CommonOptions& common) {
  Setup s;
  s.camera = s.interpreter = s.vehicle = common;
  return s;
}

// Makes the material with `afeis security init DIR` and the set-up that uses it.
afeis::Result<Setup> secure_setup(const sv::CommonOptions& common, const fs::path& dir) {
  const std::string cmd = std::string("'") + AFEIS_BINARY + "' security init '" + dir.string() + "' 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return afeis::Error{"cannot run " + cmd};
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = ::pclose(p);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return afeis::Error{"afeis security init failed:\n" + out};
  Setup s = plain_setup(common);
  s.name = "secure";
  s.security_dir = dir.string();
  for (auto [options, identity] : {std::pair{&s.camera, "camera-1"}, std::pair{&s.interpreter, "interpreter"},
                                   std::pair{&s.vehicle, "sim-1"}}) {
    options->security_dir = s.security_dir;
    if (auto st = sv::use_identity(options, identity); !st.ok()) return afeis::Error{st.message()};
  }
  return s;
}

// ---- fan-out subscriber ---------------------------------------------------

// What a fan-out row sends: vehicle/programs from the interpreter to
// vehicles, or gesture/frames from the camera to the interpreter. Each
// knows its sample, its end marker and how its writer paces them.
struct ProgramsPath {
  using Msg = msg::Program;
  static constexpr const char* kName = "programs";
  static const auto& topic() { return sv::topic::kPrograms; }
  static Msg sample(std::uint64_t seq) { return bench_program(seq, "dds_bench/" + std::to_string(seq)); }
  static Msg end() { return bench_program(0, kEndId); }
  static bool is_end(const Msg& m) { return m.program_id().to_string() == kEndId; }
  static std::uint64_t seq(const Msg& m) { return m.seq(); }
  // 40–60 ms apart, far apart compared with the latency, so one sample is
  // taken everywhere before the next (keep last 1, at the writer and at each
  // reader, replaces one not yet acknowledged or taken), and not in step
  // with Fast DDS's periodic work.
  static constexpr int kGapMinUs = 40000, kGapMaxUs = 60000;
  static constexpr int kBurst = 0;  // no burst: the writer keeps the last one only
  static const char* writer_role() { return "interpreter"; }
  static const char* reader_identity() { return "sim-1"; }  // a vehicle
};

struct FramesPath {
  using Msg = msg::GestureFrame;
  static constexpr const char* kName = "frames";
  static const auto& topic() { return sv::topic::kFrames; }
  static Msg sample(std::uint64_t seq) {
    msg::GestureFrame f;
    f.source_id("dds_bench-camera");
    f.seq(seq);
    f.stamp_ns(sv::now_ns());
    f.class_index(static_cast<std::int16_t>(seq % 20));
    f.confidence(1.0f);
    f.width(640);
    f.height(480);
    return f;
  }
  static Msg end() {
    Msg f = sample(0);
    f.source_id(kEndId);
    return f;
  }
  static bool is_end(const Msg& m) { return m.source_id().to_string() == kEndId; }
  static std::uint64_t seq(const Msg& m) { return m.seq(); }
  static constexpr int kGapMinUs = 10000, kGapMaxUs = 10000;  // the camera's 100 frames a second
  // Then this many back to back: what the path can carry (best effort: the
  // reader takes what it can).
  static constexpr int kBurst = 2000;
  static const char* writer_role() { return "camera"; }
  static const char* reader_identity() { return "interpreter"; }
};

// Burst samples are numbered from here, apart from the paced ones.
constexpr std::uint64_t kBurstSeq = 1000000000;

// Takes the path's topic as a service does (wait, then take) and stamps
// each sample when taken, until the end marker. `on_ready` is called once
// the reader has matched a writer.
template <typename Path>
std::vector<std::pair<std::uint64_t, std::int64_t>> subscribe_until_end(
    sv::Node& node, sv::Reader<typename Path::Msg>& reader, const std::function<void()>& on_ready,
    const std::atomic<bool>& abandon) {
  std::vector<std::pair<std::uint64_t, std::int64_t>> got;
  got.reserve(4096);
  bool ready = false, done = false;
  const auto deadline = Clock::now() + 10min;
  while (!done && !abandon.load() && !sv::stop_requested() && Clock::now() < deadline) {
    node.wait(50ms);
    must(reader.take([&](const typename Path::Msg& p, const eprosima::fastdds::dds::SampleInfo&) {
      const std::int64_t t = steady_ns();
      if (Path::is_end(p)) {
        done = true;
      } else {
        got.emplace_back(Path::seq(p), t);
      }
    }));
    if (!ready) {
      eprosima::fastdds::dds::SubscriptionMatchedStatus m;
      reader.raw()->get_subscription_matched_status(m);
      if (m.current_count >= 1) {
        ready = true;
        on_ready();
      }
    }
  }
  return got;
}

// `dds_bench --fanout-child NAME [--path frames]`: one subscriber
// participant; prints "ready" once matched, then after the end marker
// "recv SEQ T_NS" per sample and "done".
template <typename Path>
int run_fanout_child(const std::string& name, const sv::CommonOptions& common) {
  sv::install_stop_handlers();
  auto node = sv::Node::create(common, "dds_bench " + name);
  if (!node.ok()) {
    std::fprintf(stderr, "%s\n", node.error().message.c_str());
    return afeis::kExitFailed;
  }
  auto reader = (*node)->open_reader(Path::topic());
  if (!reader.ok()) {
    std::fprintf(stderr, "%s\n", reader.error().message.c_str());
    return afeis::kExitFailed;
  }
  std::atomic<bool> abandon{false};
  auto got = subscribe_until_end<Path>(**node, **reader, [] {
    std::printf("ready\n");
    std::fflush(stdout);
  }, abandon);
  for (const auto& [seq, t] : got) std::printf("recv %llu %lld\n", static_cast<unsigned long long>(seq), static_cast<long long>(t));
  std::printf("done\n");
  std::fflush(stdout);
  return afeis::kExitOk;
}

// ---- fan-out --------------------------------------------------------------

struct FanoutResult {
  int readers = 0;
  std::vector<double> ms;   // per sample: last subscriber's take − write [ms]
  int incomplete = 0;       // samples some subscriber did not report
  std::vector<double> discovery_s;  // per round: start of the subscribers → all matched [s]
  int extra_matched = 0;    // readers matched beyond ours (a busy domain)
  // The burst (frames): samples written back to back, the time the writes
  // took, how many the (one) subscriber took and when it took the last.
  int burst_written = 0, burst_taken = 0;
  double burst_write_s = 0, burst_take_s = 0;  // first write → last write, → last take [s]
  std::string error;
  void add(const FanoutResult& o) {
    ms.insert(ms.end(), o.ms.begin(), o.ms.end());
    incomplete += o.incomplete;
    discovery_s.insert(discovery_s.end(), o.discovery_s.begin(), o.discovery_s.end());
    extra_matched = std::max(extra_matched, o.extra_matched);
    burst_written += o.burst_written, burst_taken += o.burst_taken;
    burst_write_s += o.burst_write_s, burst_take_s += o.burst_take_s;
    if (error.empty()) error = o.error;
  }
};

// One writer of the path (the writer role's options of `setup`) and
// `readers` subscribers (the reader's identity).
template <typename Path>
FanoutResult run_fanout(int readers, int samples, bool in_process, const Setup& setup, const std::string& self) {
  FanoutResult r;
  r.readers = readers;
  const sv::CommonOptions& wcommon = std::string(Path::writer_role()) == "camera" ? setup.camera : setup.interpreter;
  sv::CommonOptions rcommon = setup.camera;  // the domain and profiles; the identity below
  rcommon.security.reset();
  if (!setup.security_dir.empty()) {
    if (auto st = sv::use_identity(&rcommon, Path::reader_identity()); !st.ok()) {
      r.error = st.message();
      return r;
    }
  }
  auto wnode = sv::Node::create(wcommon, "dds_bench fan-out writer");
  if (!wnode.ok()) {
    r.error = wnode.error().message;
    return r;
  }
  auto writer = (*wnode)->open_writer(Path::topic());
  if (!writer.ok()) {
    r.error = writer.error().message;
    return r;
  }

  std::mutex m;
  std::map<std::string, std::vector<std::pair<std::uint64_t, std::int64_t>>> recv;
  std::set<std::string> ready, done;
  std::vector<std::string> child_errors;
  auto ready_count = [&] {
    std::lock_guard<std::mutex> lock(m);
    return ready.size();
  };
  auto done_count = [&] {
    std::lock_guard<std::mutex> lock(m);
    return done.size();
  };

  // Either child processes through the launcher, or nodes and threads here.
  std::unique_ptr<sv::Launcher> launcher;
  std::vector<std::unique_ptr<sv::Node>> nodes;
  std::vector<std::thread> threads;
  std::atomic<bool> abandon{false};
  const auto t0 = Clock::now();
  if (!in_process) {
    sv::LauncherOptions lo;
    lo.output = [&](const std::string& service, const std::string& line, bool is_stderr) {
      std::lock_guard<std::mutex> lock(m);
      if (is_stderr) {
        if (child_errors.size() < 10) child_errors.push_back(service + ": " + line);
      } else if (line == "ready") {
        ready.insert(service);
      } else if (line == "done") {
        done.insert(service);
      } else if (line.rfind("recv ", 0) == 0) {
        unsigned long long seq = 0;
        long long t = 0;
        if (std::sscanf(line.c_str(), "recv %llu %lld", &seq, &t) == 2) recv[service].emplace_back(seq, t);
      }
    };
    lo.events = [&](const std::string& message) {
      std::lock_guard<std::mutex> lock(m);
      if (child_errors.size() < 10) child_errors.push_back("launch: " + message);
    };
    launcher = std::make_unique<sv::Launcher>(self, sv::CommonFlags{}, lo);
    sv::LaunchFile file;
    for (int i = 1; i <= readers; ++i) {
      sv::ServiceSpec s;
      s.name = "sub-" + std::to_string(i);
      s.exec = {self, "--fanout-child", s.name, "--path", Path::kName, "--domain", std::to_string(rcommon.domain),
                "--profiles", rcommon.profiles};
      for (const auto& f : setup.child_flags(Path::reader_identity())) s.exec.push_back(f);
      file.services.push_back(s);
    }
    if (auto st = launcher->start(file); !st.ok()) {
      r.error = st.message();
      return r;
    }
  } else {
    for (int i = 1; i <= readers; ++i) {
      const std::string name = "sub-" + std::to_string(i);
      auto node = sv::Node::create(rcommon, "dds_bench " + name);
      if (!node.ok()) {
        r.error = node.error().message;
        break;
      }
      auto reader = (*node)->open_reader(Path::topic());
      if (!reader.ok()) {
        r.error = reader.error().message;
        break;
      }
      sv::Node* n = node->get();
      sv::Reader<typename Path::Msg>* rd = *reader;
      nodes.push_back(std::move(*node));
      threads.emplace_back([&, n, rd, name] {
        auto got = subscribe_until_end<Path>(*n, *rd, [&] {
          std::lock_guard<std::mutex> lock(m);
          ready.insert(name);
        }, abandon);
        std::lock_guard<std::mutex> lock(m);
        recv[name] = std::move(got);
        done.insert(name);
      });
    }
  }
  auto finish = [&] {
    if (launcher) launcher->stop(3s);
    abandon = true;
    for (auto& t : threads) t.join();
    nodes.clear();
  };
  if (!r.error.empty()) {
    finish();
    return r;
  }

  // Secure, 17 participants shake hands pair by pair: on a loaded 2-core
  // machine that took more than a minute.
  constexpr auto kDiscoveryLimit = 180s;
  const auto discovery_deadline = Clock::now() + kDiscoveryLimit;
  while (((*writer)->matched() < readers || ready_count() < static_cast<std::size_t>(readers)) &&
         Clock::now() < discovery_deadline) {
    std::this_thread::sleep_for(5ms);
  }
  r.discovery_s.push_back(seconds_since(t0));
  if ((*writer)->matched() < readers || ready_count() < static_cast<std::size_t>(readers)) {
    std::lock_guard<std::mutex> lock(m);
    r.error = std::to_string(readers) + " subscribers: only " + std::to_string((*writer)->matched()) +
              " matched and " + std::to_string(ready.size()) + " ready after " +
              std::to_string(kDiscoveryLimit.count()) + " s";
    for (const auto& e : child_errors) r.error += "\n  " + e;
  }
  if (!r.error.empty()) {
    finish();
    return r;
  }
  r.extra_matched = std::max(0, (*writer)->matched() - readers);
  std::this_thread::sleep_for(300ms);  // let both ends settle (heartbeats, acknacks)

  std::minstd_rand rng(12345);
  std::uniform_int_distribution<int> gap_us(Path::kGapMinUs, Path::kGapMaxUs);
  std::map<std::uint64_t, std::int64_t> written;
  const int total = kWarmupPrograms + samples;
  auto next = Clock::now();
  for (int i = 1; i <= total; ++i) {
    const auto seq = static_cast<std::uint64_t>(i);
    const typename Path::Msg p = Path::sample(seq);
    const std::int64_t t = steady_ns();
    must((*writer)->write(p));
    if (i > kWarmupPrograms) written[seq] = t;
    next += std::chrono::microseconds(gap_us(rng));
    std::this_thread::sleep_until(next);
  }
  std::int64_t burst_t0 = 0;
  if (Path::kBurst > 0) {
    std::this_thread::sleep_for(100ms);
    burst_t0 = steady_ns();
    for (int i = 0; i < Path::kBurst; ++i) must((*writer)->write(Path::sample(kBurstSeq + static_cast<std::uint64_t>(i))));
    r.burst_written = Path::kBurst;
    r.burst_write_s = static_cast<double>(steady_ns() - burst_t0) / 1e9;
  }
  std::this_thread::sleep_for(100ms);
  // Several times: a best-effort end marker may be lost.
  for (int i = 0; i < 5; ++i) {
    must((*writer)->write(Path::end()));
    std::this_thread::sleep_for(20ms);
  }
  const auto done_deadline = Clock::now() + 30s;
  while (done_count() < static_cast<std::size_t>(readers) && Clock::now() < done_deadline) {
    std::this_thread::sleep_for(10ms);
  }
  if (launcher) {
    // The children exit by themselves after "done"; wait for their output.
    const auto exit_deadline = Clock::now() + 5s;
    while (launcher->active() && Clock::now() < exit_deadline) std::this_thread::sleep_for(10ms);
  }
  finish();

  std::lock_guard<std::mutex> lock(m);
  std::map<std::uint64_t, std::pair<int, std::int64_t>> last;  // seq → (readers that have it, latest take)
  for (const auto& [name, got] : recv) {
    std::set<std::uint64_t> seen;
    for (const auto& [seq, t] : got) {
      if (seq >= kBurstSeq && seen.insert(seq).second) {
        ++r.burst_taken;
        r.burst_take_s = std::max(r.burst_take_s, static_cast<double>(t - burst_t0) / 1e9);
      }
      if (written.count(seq) == 0 || !seen.insert(seq).second) continue;
      auto& l = last[seq];
      ++l.first;
      l.second = std::max(l.second, t);
    }
  }
  for (const auto& [seq, t_write] : written) {
    auto it = last.find(seq);
    if (it == last.end() || it->second.first < readers) {
      ++r.incomplete;
      continue;
    }
    r.ms.push_back(static_cast<double>(it->second.second - t_write) / 1e6);
  }
  if (done.size() < static_cast<std::size_t>(readers)) {
    r.error = std::to_string(done.size()) + " of " + std::to_string(readers) + " subscribers reported";
    for (const auto& e : child_errors) r.error += "\n  " + e;
  }
  return r;
}

// ---- the camera's previews and the browsers --------------------------------

constexpr auto kPreviewPeriod = 250ms;     // 4 a second, the recognizer's default preview_fps
constexpr std::size_t kPreviewMaxBytes = 24000;  // the recognizer's default preview_max_bytes
constexpr int kBlockPrograms = 10;         // programs per block of the alternating phases

struct PreviewPicture {
  std::vector<std::uint8_t> jpeg;
  int width = 0, height = 0, quality = 0;
};

// The JPEG the camera role sends on camera/preview, made once: a real frame
// of the synthetic diver (gesture A under water, seed 1) rendered at 320x240,
// the size the recognizer reduces its frames to, and encoded with cv::imencode
// at the highest quality (95 at most) that fits the recognizer's 24000-byte
// limit: about 18 KB at 95, a realistic picture, not random bytes. The same
// bytes every time.
afeis::Result<PreviewPicture> make_preview_picture() {
  afeis::synth::SynthConfig config;
  config.width = 320;
  config.height = 240;
  const afeis::synth::SceneRenderer renderer(config);
  const auto gesture = afeis::synth::gesture_index("A");
  if (!gesture) return afeis::Error{"the synthetic diver has no gesture A"};
  const auto params = afeis::synth::draw_frame_params(config, *gesture, 1, 0);
  afeis::synth::FrameScratch scratch;
  cv::Mat3b frame;
  if (auto st = renderer.render(params, &scratch, &frame); !st.ok()) return afeis::Error{st.message()};
  for (int quality : {95, 90, 85, 80, 75, 60, 45, 30}) {
    std::vector<std::uint8_t> jpeg;
    if (!cv::imencode(".jpg", frame, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality})) {
      return afeis::Error{"cv::imencode failed"};
    }
    if (jpeg.size() <= kPreviewMaxBytes) return PreviewPicture{std::move(jpeg), frame.cols, frame.rows, quality};
  }
  return afeis::Error{"the preview does not fit " + std::to_string(kPreviewMaxBytes) + " bytes"};
}

// One browser, as the page behaves (services/console/web/app.js): GET /,
// /app.js, /style.css and the pictures of the gestures it shows, then GET
// /events held open and read to the end, counting bytes and events. Its own
// thread; an HTTP client of this process, not a browser engine.
class Browser {
 public:
  explicit Browser(int port) : thread_([this, port] { run(port); }) {}
  ~Browser() { stop(); }
  Browser(const Browser&) = delete;
  Browser& operator=(const Browser&) = delete;

  // Ends the stream (at its next data: previews come 4 times a second, a
  // keep-alive comment every 2 s) and joins the thread.
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  std::int64_t page_bytes() const { return page_bytes_; }
  std::int64_t event_bytes() const { return event_bytes_; }
  int states() const { return states_; }
  int previews() const { return previews_; }
  bool failed() const { return failed_; }
  // Why it failed; read after stop().
  const std::string& error() const { return error_; }

 private:
  void run(int port) {
    httplib::Client c("127.0.0.1", port);
    c.set_connection_timeout(5, 0);
    c.set_read_timeout(5, 0);  // the stream sends a keep-alive comment every 2 s
    for (const char* path : {"/", "/app.js", "/style.css", "/gesture/A.png", "/gesture/1.png",
                             "/gesture/thumb_down.png", "/gesture/B.png"}) {
      auto r = c.Get(path);
      if (!r || r->status != 200) {
        fail(std::string("GET ") + path + ": " + (r ? "HTTP " + std::to_string(r->status) : httplib::to_string(r.error())));
        return;
      }
      page_bytes_ += static_cast<std::int64_t>(r->body.size());
    }
    std::string line;  // the current line's beginning: enough to tell "event: state" from "event: preview"
    auto r = c.Get("/events", [&](const char* data, std::size_t n) {
      event_bytes_ += static_cast<std::int64_t>(n);
      for (std::size_t i = 0; i < n; ++i) {
        if (data[i] != '\n') {
          if (line.size() < 32) line.push_back(data[i]);
          continue;
        }
        if (line == "event: state") ++states_;
        if (line == "event: preview") ++previews_;
        line.clear();
      }
      return !stop_.load();
    });
    if (!stop_) fail(std::string("GET /events ended: ") + (r ? "HTTP " + std::to_string(r->status) : httplib::to_string(r.error())));
  }
  void fail(const std::string& why) {
    error_ = why;
    failed_ = true;
  }

  std::atomic<bool> stop_{false}, failed_{false};
  std::atomic<std::int64_t> page_bytes_{0}, event_bytes_{0};
  std::atomic<int> states_{0}, previews_{0};
  std::string error_;
  std::thread thread_;  // last: starts once the counters exist
};

// What one browser got over every block of the console phase.
struct BrowserTotals {
  std::int64_t page_bytes = 0, event_bytes = 0;
  int states = 0, previews = 0, streams = 0;
  int min_states = -1;  // the fewest state events in one stream
};

// ---- frame -> program at the vehicle ---------------------------------------

// One phase of frame -> program: 0 without the console, 1 with it and its browsers.
struct PhaseResult {
  std::vector<double> ms;   // per program [ms]
  // The same, split at the Program's stamp_ns (the interpreter's clock just
  // before it writes): frame → written, written → taken [ms]. System clock,
  // which every process on the host shares.
  std::vector<double> interpreter_ms, delivery_ms;
  int blocks = 0;           // blocks of at most kBlockPrograms programs
};

struct LatencyResult {
  PhaseResult phase[2];
  int triggers = 0;         // END confirmations the frame stream expected
  int missing = 0;          // ... after which no program came within kProgramWait
  int between = 0;          // programs of a trigger in a phase change: in neither row
  int unmatched = 0;        // programs that came when none was expected
  int wrong = 0;            // programs that were not DOWN 1
  std::vector<double> discovery_s;  // per round: interpreter start → it knows our camera and vehicle [s]
  std::vector<double> create_ms;    // Node::create of our camera and vehicle participants [ms]
  // When the interpreter logged: it listens, our vocabulary, capabilities,
  // first status [s after its start]; -1 never.
  double listening_s = -1, camera_s = -1, capabilities_s = -1, alive_s = -1;
  // The console phase: its starts, each start → every browser has a state
  // and a preview event [s], the time the browsers streamed [s].
  int console_starts = 0;
  std::vector<double> console_ready_s;
  double streaming_s = 0;
  std::vector<BrowserTotals> browsers;
  PreviewPicture preview;   // what the camera sent on camera/preview
  std::int64_t previews_written = 0;
  std::vector<std::string> warnings;  // the interpreter's and the console's warnings and errors
  std::string error;
};

class LatencyBench {
 public:
  LatencyBench(const Setup& setup, int programs, int browsers, fs::path state_dir)
      : setup_(setup), programs_(programs), browsers_(browsers), state_dir_(std::move(state_dir)) {}

  LatencyResult run() {
    if (auto st = open(); !st.ok()) {
      result_.error = st.message();
      return result_;
    }
    if (auto st = start_interpreter(); !st.ok()) {
      result_.error = st.message();
      return finish();
    }
    const bool up = pump_until([&] { return interpreter_ready() && programs_matched(); }, 60s);
    result_.discovery_s.push_back(seconds_since(t0_));
    if (!up) {
      result_.error = "the interpreter did not hear our camera and vehicle within 60 s:\n" + output_tail();
      return finish();
    }
    std::this_thread::sleep_for(200ms);

    std::thread frames([this] { stream_frames(); });
    std::thread previews([this] { stream_previews(); });
    // A bound for a run where programs keep going missing.
    const int phases = browsers_ > 0 ? 2 : 1;
    const int blocks = phases * ((programs_ + kBlockPrograms - 1) / kBlockPrograms);
    const auto program_s = static_cast<double>(kGestures.size() * (kHoldFrames + kGapFrames)) * 0.010;
    const auto limit = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                                          program_s * 2.0 * programs_ * phases + 60.0 + 40.0 * blocks));
    // Alternating blocks: with the console first (it started beside the
    // interpreter), then without, and so on, until each phase has its count.
    int phase = browsers_ > 0 ? 1 : 0;
    while (result_.error.empty()) {
      if (count(phase) >= programs_) phase = 1 - phase;
      if (count(phase) >= programs_ || phase >= phases) break;
      if (auto st = phase == 1 ? console_up() : console_down(); !st.ok()) {
        result_.error = st.message();
        break;
      }
      const int target = std::min(programs_, count(phase) + kBlockPrograms);
      {
        std::lock_guard<std::mutex> lock(m_);
        phase_ = phase;
        ++result_.phase[phase].blocks;
      }
      pump_until([&] { return count(phase) >= target || !launcher_->running("interpreter"); }, limit - Clock::now());
      {
        std::lock_guard<std::mutex> lock(m_);
        phase_ = -1;
      }
      if (!launcher_->running("interpreter")) {
        result_.error = "the interpreter stopped:\n" + output_tail();
      } else if (count(phase) < target) {
        result_.error = "frame -> program did not finish within its time limit (" + std::to_string(result_.missing) +
                        " programs missing)";
      }
      if (phase == 1) {
        if (auto st = console_down(); !st.ok() && result_.error.empty()) result_.error = st.message();
      }
      phase = 1 - phase;
    }
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    frames.join();
    previews.join();
    stop_browsers();
    return finish();
  }

 private:
  afeis::Status open() {
    auto names = ip::read_vocabulary(kRoot + "/keymaps/vocabulary.txt");
    if (!names.ok()) return afeis::Error{names.error().message};
    vocabulary_ = *names;
    for (const auto& g : kGestures) {
      auto it = std::find(vocabulary_.begin(), vocabulary_.end(), g);
      if (it == vocabulary_.end()) return afeis::Error{"keymaps/vocabulary.txt has no gesture '" + g + "'"};
      classes_.push_back(static_cast<int>(it - vocabulary_.begin()));
    }
    auto created = [&](const sv::CommonOptions& options, const char* name,
                       std::unique_ptr<sv::Node>* out) -> afeis::Status {
      const auto t = Clock::now();
      auto node = sv::Node::create(options, name);
      if (!node.ok()) return afeis::Error{node.error().message};
      result_.create_ms.push_back(seconds_since(t) * 1000.0);
      *out = std::move(*node);
      return afeis::Status::Ok();
    };
    if (auto st = created(setup_.vehicle, "dds_bench vehicle", &vehicle_node_); !st.ok()) return st;
    if (auto st = created(setup_.camera, "dds_bench camera", &camera_node_); !st.ok()) return st;

    auto programs = vehicle_node_->open_reader(sv::topic::kPrograms);
    auto caps = vehicle_node_->open_writer(sv::topic::kCapabilities);
    auto status = vehicle_node_->open_writer(sv::topic::kStatus);
    auto frames = camera_node_->open_writer(sv::topic::kFrames);
    auto vocab = camera_node_->open_writer(sv::topic::kVocabulary);
    auto preview = camera_node_->open_writer(sv::topic::kPreview);
    for (const afeis::Error* e : {programs.ok() ? nullptr : &programs.error(), caps.ok() ? nullptr : &caps.error(),
                                  status.ok() ? nullptr : &status.error(), frames.ok() ? nullptr : &frames.error(),
                                  vocab.ok() ? nullptr : &vocab.error(), preview.ok() ? nullptr : &preview.error()}) {
      if (e != nullptr) return *e;
    }
    programs_in_ = *programs;
    status_out_ = *status;
    frames_out_ = *frames;
    preview_out_ = *preview;
    auto picture = make_preview_picture();
    if (!picture.ok()) return afeis::Error{"the preview picture: " + picture.error().message};
    result_.preview = std::move(*picture);

    // Both durable (transient local): the interpreter gets them when it joins.
    msg::VehicleCapabilities c;
    sv::to_msg(afeis::vehicle::make_sim()->capabilities(), &c);
    c.vehicle_id(vehicle_id_);
    c.kind("sim");
    c.stamp_ns(sv::now_ns());
    must((*caps)->write(c));
    msg::GestureVocabulary v;
    v.source_id(camera_id_);
    v.model("dds_bench (no model: class_index by name)");
    for (const auto& n : vocabulary_) v.classes().push_back(n);
    must((*vocab)->write(v));

    ip::ConfirmationConfig cc;
    cc.edge_window_ms = kEdgeWindowMs;
    auto filter = ip::make_confirmation_filter(cc);
    if (!filter.ok()) return afeis::Error{filter.error().message};
    mirror_ = std::move(*filter);
    return afeis::Status::Ok();
  }

  afeis::Status start_interpreter() {
    const fs::path config = state_dir_ / "interpreter.yaml";
    std::ofstream out(config);
    out << "# written by dds_bench: a shorter edge window than the default, and a\n"
           "# short statement timeout, so a lost frame costs one program only\n"
        << "timeout_s: " << kStatementTimeoutS << "\n"
        << "confirmation:\n  edge_window_ms: " << kEdgeWindowMs << "\n";
    out.close();
    if (!out) return afeis::Error{config.string() + ": cannot write"};

    sv::CommonFlags flags;
    flags.domain = setup_.interpreter.domain;
    flags.profiles = setup_.interpreter.profiles;
    flags.log_level = "info";
    if (!setup_.security_dir.empty()) flags.security = setup_.security_dir;  // its identity: "interpreter"
    sv::LauncherOptions lo;
    lo.output = [this](const std::string& service, const std::string& line, bool) { on_output(service, line); };
    lo.events = [this](const std::string& message) { on_output("launch", "[launch] " + message); };
    launcher_ = std::make_unique<sv::Launcher>(AFEIS_BINARY, flags, lo);
    sv::ServiceSpec s;
    s.name = "interpreter";
    s.run = {"interpreter", "--keymaps", kRoot + "/keymaps/field", "--config", config.string(), "--fresh",
             "--state-dir", state_dir_.string()};
    sv::LaunchFile file;
    file.services.push_back(s);
    if (browsers_ > 0) {
      // The web console, on a free port of the loopback (it prints which).
      // It starts with the interpreter, for the first block; between blocks
      // it is stopped and started again through the same launcher.
      sv::ServiceSpec c;
      c.name = "console";
      c.run = {"console", "--http", "127.0.0.1:0"};
      c.after = {"interpreter"};
      file.services.push_back(c);
      ++result_.console_starts;
      console_t0_ = Clock::now();
    }
    t0_ = Clock::now();
    return launcher_->start(file);
  }

  // Programs counted in `phase` so far.
  int count(int phase) {
    std::lock_guard<std::mutex> lock(m_);
    return static_cast<int>(result_.phase[phase].ms.size());
  }
  int console_port() {
    std::lock_guard<std::mutex> lock(out_m_);
    return console_port_;
  }

  // The console running and every browser served (a state and a preview
  // event each), the vehicle's loop going on meanwhile.
  afeis::Status console_up() {
    if (!launcher_->running("console")) {
      {
        std::lock_guard<std::mutex> lock(out_m_);
        console_port_ = 0;
      }
      ++result_.console_starts;
      console_t0_ = Clock::now();
      if (auto st = launcher_->restart("console", 3s); !st.ok()) return afeis::Error{"console: " + st.message()};
    }
    if (!pump_until([&] { return console_port() > 0 || !launcher_->running("console"); }, 30s) ||
        console_port() == 0) {
      return afeis::Error{"the console did not say its port within 30 s:\n" + output_tail()};
    }
    for (int i = 0; i < browsers_; ++i) browsers_on_.push_back(std::make_unique<Browser>(console_port()));
    auto served = [&] {
      for (const auto& b : browsers_on_) {
        if (b->failed()) return true;
        if (b->states() == 0 || b->previews() == 0) return false;
      }
      return true;
    };
    const bool ok = pump_until(served, 30s);
    for (std::size_t i = 0; i < browsers_on_.size(); ++i) {
      Browser& b = *browsers_on_[i];
      if (b.failed() || !ok) {
        b.stop();  // its error() may be read now
        const std::string why = b.failed() ? b.error() : "no state and preview event within 30 s";
        stop_browsers();
        return afeis::Error{"browser " + std::to_string(i + 1) + " was not served: " + why + "\n" + output_tail()};
      }
    }
    result_.console_ready_s.push_back(seconds_since(console_t0_));
    streaming_t0_ = Clock::now();
    return afeis::Status::Ok();
  }

  // The browsers gone (their counts added up) and the console stopped.
  afeis::Status console_down() {
    if (!browsers_on_.empty()) result_.streaming_s += seconds_since(streaming_t0_);
    if (auto st = stop_browsers(); !st.ok()) return st;
    if (!launcher_->running("console")) return afeis::Status::Ok();
    if (auto st = launcher_->kill("console", SIGINT); !st.ok() && launcher_->running("console")) {
      return afeis::Error{"console: " + st.message()};
    }
    if (!pump_until([&] { return !launcher_->running("console"); }, 10s)) {
      return afeis::Error{"the console did not stop within 10 s of SIGINT"};
    }
    return afeis::Status::Ok();
  }

  // Stops the browsers and adds up what they got; fails when one was not
  // served all along (its stream ended, or it had no state event).
  afeis::Status stop_browsers() {
    std::string error;
    result_.browsers.resize(static_cast<std::size_t>(browsers_));
    for (std::size_t i = 0; i < browsers_on_.size(); ++i) {
      Browser& b = *browsers_on_[i];
      b.stop();
      BrowserTotals& t = result_.browsers[i];
      t.page_bytes += b.page_bytes();
      t.event_bytes += b.event_bytes();
      t.states += b.states();
      t.previews += b.previews();
      ++t.streams;
      t.min_states = t.min_states < 0 ? b.states() : std::min(t.min_states, b.states());
      if (error.empty() && b.failed()) error = "browser " + std::to_string(i + 1) + ": " + b.error();
      if (error.empty() && b.states() == 0) error = "browser " + std::to_string(i + 1) + " got no state event";
    }
    browsers_on_.clear();
    if (!error.empty()) return afeis::Error{error};
    return afeis::Status::Ok();
  }

  LatencyResult finish() {
    if (launcher_) launcher_->stop(3s);
    launcher_.reset();
    camera_node_.reset();
    vehicle_node_.reset();
    return result_;
  }

  // The interpreter's log, on the launcher's thread.
  // The console's too: its port, its warnings.
  void on_output(const std::string& service, const std::string& raw) {
    std::lock_guard<std::mutex> lock(out_m_);
    const std::string line = service == "console" ? "[console] " + raw : raw;
    // The console's own start and stop (SIGINT, exit code 0) are the bench's doing.
    const bool expected = line.rfind("[launch] started ", 0) == 0 || line == "[launch] console exited with code 0";
    const bool launch_news = line.rfind("[launch]", 0) == 0 && !expected;
    if (line.find(" warn: ") != std::string::npos || line.find(" error: ") != std::string::npos || launch_news) {
      if (result_warnings_.size() < 20) result_warnings_.push_back(line);
    }
    if (service == "console") {
      int port = 0;
      if (std::sscanf(raw.c_str(), "web console on http://127.0.0.1:%d/", &port) == 1) console_port_ = port;
      tail_.push_back(line);
      if (tail_.size() > 30) tail_.erase(tail_.begin());
      return;
    }
    auto mark = [&](const std::string& text, bool* heard, double* at) {
      if (*heard || line.find(text) == std::string::npos) return;
      *heard = true;
      *at = seconds_since(t0_);
    };
    bool listening = result_.listening_s >= 0;
    mark("ready on domain", &listening, &result_.listening_s);
    mark("recognizer " + camera_id_ + ":", &heard_camera_, &result_.camera_s);
    mark("vehicle " + vehicle_id_ + " (", &heard_capabilities_, &result_.capabilities_s);
    mark("vehicle " + vehicle_id_ + " is alive", &heard_alive_, &result_.alive_s);
    tail_.push_back(line);
    if (tail_.size() > 30) tail_.erase(tail_.begin());
  }
  bool interpreter_ready() {
    std::lock_guard<std::mutex> lock(out_m_);
    result_.warnings = result_warnings_;
    return heard_camera_ && heard_capabilities_ && heard_alive_ && frames_out_->matched() >= 1;
  }
  bool programs_matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus s;
    programs_in_->raw()->get_subscription_matched_status(s);
    return s.current_count >= 1;
  }
  std::string output_tail() {
    std::lock_guard<std::mutex> lock(out_m_);
    std::string s;
    for (const auto& l : tail_) s += "  " + l + "\n";
    return s;
  }

  // The vehicle's loop, on the calling thread: takes programs (stamping
  // each as taken) and publishes status every 0.2 s, until `done` or `timeout`.
  bool pump_until(const std::function<bool()>& done, Clock::duration timeout) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      const auto now = Clock::now();
      if (now >= next_status_) {
        publish_status();
        next_status_ = now + 200ms;
      }
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next_status_ - Clock::now());
      vehicle_node_->wait(std::clamp(wait, 1ms, 200ms));
      must(programs_in_->take([&](const msg::Program& p, const eprosima::fastdds::dds::SampleInfo&) {
        on_program(p, steady_ns());
      }));
      if (done()) {
        std::lock_guard<std::mutex> lock(out_m_);
        result_.warnings = result_warnings_;
        return true;
      }
    }
    std::lock_guard<std::mutex> lock(out_m_);
    result_.warnings = result_warnings_;
    return false;
  }

  void publish_status() {
    msg::VehicleStatus st;
    st.vehicle_id(vehicle_id_);
    st.seq(++status_seq_);
    st.stamp_ns(sv::now_ns());
    st.mode(msg::MODE_IDLE);
    st.command_index(-1);
    st.battery(1.0f);
    must(status_out_->write(st));
  }

  void on_program(const msg::Program& p, std::int64_t t) {
    const std::int64_t t_sys = sv::now_ns();
    const bool right = p.kind() == msg::PROGRAM_EXECUTE && sv::describe(sv::from_msg(p.commands())) == kExpectedProgram;
    std::lock_guard<std::mutex> lock(m_);
    if (!right) {
      ++result_.wrong;
      return;
    }
    if (!awaiting_ || arrived_) {
      ++result_.unmatched;
      return;
    }
    arrived_ = true;
    cv_.notify_all();
    // A trigger and its program both inside one block count in its phase.
    if (trigger_phase_ < 0 || trigger_phase_ != phase_) {
      ++result_.between;
      return;
    }
    PhaseResult& r = result_.phase[phase_];
    if (static_cast<int>(r.ms.size()) >= programs_) return;
    r.ms.push_back(static_cast<double>(t - trigger_ns_) / 1e6);
    r.interpreter_ms.push_back(static_cast<double>(p.stamp_ns() - trigger_stamp_ns_) / 1e6);
    r.delivery_ms.push_back(static_cast<double>(t_sys - p.stamp_ns()) / 1e6);
  }

  // The camera's previews, on their own thread (as the recognizer's come
  // from its frame loop, but here never in the way of the frame stream): the
  // same ~20 KB JPEG 4 times a second, named after the newest frame, in
  // both phases.
  void stream_previews() {
    msg::CameraPreview p;
    p.source_id(camera_id_);
    p.width(static_cast<std::uint16_t>(result_.preview.width));
    p.height(static_cast<std::uint16_t>(result_.preview.height));
    p.frame_width(640);
    p.frame_height(480);
    p.jpeg(result_.preview.jpeg);
    auto next = Clock::now();
    std::unique_lock<std::mutex> lock(m_);
    while (!stop_) {
      if (cv_.wait_until(lock, next, [&] { return stop_; })) break;
      next += kPreviewPeriod;
      p.seq(frame_seq_.load());
      p.stamp_ns(sv::now_ns());
      lock.unlock();
      must(preview_out_->write(p));
      lock.lock();
      ++result_.previews_written;
    }
  }

  // The camera, on its own thread: a frame every 10 ms, each also pushed
  // through a filter configured as the interpreter's, which names the frame
  // that confirms END. There the stream waits until the program arrives, so
  // that frame is also the last one published before it.
  void stream_frames() {
    auto next = Clock::now();
    std::uint64_t seq = 0;
    std::int64_t last_t_ms = 0;
    struct Sent {
      std::int64_t t = 0;         // publication, steady clock [ns]
      std::int64_t stamp_ns = 0;  // its stamp_ns, system clock
      bool confirmed = false;     // the mirror filter confirmed a signal on it
    };
    auto frame = [&](int class_index) -> Sent {
      std::this_thread::sleep_until(next);
      next += kFramePeriod;
      if (Clock::now() > next + 50ms) next = Clock::now();  // starved: no burst to catch up
      msg::GestureFrame f;
      f.source_id(camera_id_);
      f.seq(++seq);
      frame_seq_ = seq;
      f.stamp_ns(sv::now_ns());
      f.class_index(static_cast<std::int16_t>(class_index));
      f.confidence(class_index >= 0 ? 1.0f : 0.0f);
      f.width(640);
      f.height(480);
      const std::int64_t t = steady_ns();
      must(frames_out_->write(f));
      ip::Recognition r;  // as the interpreter reads it
      r.t_ms = std::max(last_t_ms, f.stamp_ns() / 1000000);
      last_t_ms = r.t_ms;
      if (class_index >= 0) {
        r.gesture = vocabulary_[static_cast<std::size_t>(class_index)];
        r.confidence = 1.0;
      }
      return {t, f.stamp_ns(), !mirror_->push(r).empty()};
    };
    auto stopped = [&] {
      std::lock_guard<std::mutex> lock(m_);
      return stop_;
    };
    while (!stopped()) {
      for (std::size_t g = 0; g < kGestures.size() && !stopped(); ++g) {
        const bool last = g + 1 == kGestures.size();
        for (int i = 0; i < kHoldFrames; ++i) {
          const Sent sent = frame(classes_[g]);
          if (sent.confirmed && last) {
            std::unique_lock<std::mutex> lock(m_);
            ++result_.triggers;
            awaiting_ = true;
            arrived_ = false;
            trigger_ns_ = sent.t;
            trigger_stamp_ns_ = sent.stamp_ns;
            trigger_phase_ = phase_;
            cv_.wait_for(lock, kProgramWait, [&] { return arrived_ || stop_; });
            if (!arrived_ && !stop_) ++result_.missing;
            awaiting_ = false;
            next = Clock::now() + kFramePeriod;
          }
        }
        for (int i = 0; i < kGapFrames; ++i) frame(-1);
      }
    }
  }

  Setup setup_;
  int programs_;
  int browsers_;  // 0: no console phase
  fs::path state_dir_;
  const std::string camera_id_ = "dds_bench-camera";
  const std::string vehicle_id_ = "dds_bench-vehicle";
  std::vector<std::string> vocabulary_;
  std::vector<int> classes_;  // of kGestures
  std::unique_ptr<sv::Node> vehicle_node_, camera_node_;
  sv::Reader<msg::Program>* programs_in_ = nullptr;
  sv::Writer<msg::VehicleStatus>* status_out_ = nullptr;
  sv::Writer<msg::GestureFrame>* frames_out_ = nullptr;
  sv::Writer<msg::CameraPreview>* preview_out_ = nullptr;
  std::atomic<std::uint64_t> frame_seq_{0};
  std::unique_ptr<ip::ConfirmationFilter> mirror_;
  std::unique_ptr<sv::Launcher> launcher_;
  Clock::time_point t0_ = Clock::now();  // the interpreter's start
  Clock::time_point next_status_ = Clock::now();
  std::uint64_t status_seq_ = 0;

  // Between the frame thread and the vehicle loop.
  std::mutex m_;
  std::condition_variable cv_;
  bool awaiting_ = false, arrived_ = false, stop_ = false;
  std::int64_t trigger_ns_ = 0, trigger_stamp_ns_ = 0;
  int phase_ = -1, trigger_phase_ = -1;  // the block's phase; -1 between blocks

  // The console phase, on the vehicle loop's thread.
  std::vector<std::unique_ptr<Browser>> browsers_on_;
  Clock::time_point console_t0_, streaming_t0_;

  // The interpreter's output.
  std::mutex out_m_;
  bool heard_camera_ = false, heard_capabilities_ = false, heard_alive_ = false;
  int console_port_ = 0;  // from its "web console on ..." line; 0 until then
  std::vector<std::string> tail_, result_warnings_;

  LatencyResult result_;
};

// Times `n` appends + fdatasync in `dir`, as the interpreter's journal does
// twice on the measured path (the END signal, then the program) [ms].
void time_fdatasync(const fs::path& dir, int n, std::vector<double>* v) {
  const std::string path = (dir / "fdatasync-probe").string();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return;
  const char line[] = "signal 1700000000000 B\n";
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    if (::write(fd, line, sizeof line - 1) < 0 || ::fdatasync(fd) != 0) break;
    v->push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  ::close(fd);
  ::unlink(path.c_str());
}

// The text between the first `open` and the next `close` at or after `from`.
std::string between(const std::string& s, const std::string& open, const std::string& close, std::size_t from = 0) {
  const std::size_t a = s.find(open, from);
  if (a == std::string::npos) return "";
  const std::size_t b = s.find(close, a + open.size());
  return b == std::string::npos ? "" : s.substr(a + open.size(), b - a - open.size());
}

// The user transports the profile file gives its participant ("shared
// memory + UDPv4"), read with string search (enough for our own file).
std::string transports_of(const std::string& profiles) {
  std::ifstream in(profiles);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string xml = ss.str();
  std::map<std::string, std::string> types;  // transport_id → type
  for (std::size_t pos = xml.find("<transport_descriptor>"); pos != std::string::npos;
       pos = xml.find("<transport_descriptor>", pos + 1)) {
    const std::string block = between(xml, "<transport_descriptor>", "</transport_descriptor>", pos);
    types[between(block, "<transport_id>", "</transport_id>")] = between(block, "<type>", "</type>");
  }
  const std::string user = between(xml, "<userTransports>", "</userTransports>");
  std::string s;
  for (std::size_t pos = user.find("<transport_id>"); pos != std::string::npos; pos = user.find("<transport_id>", pos + 1)) {
    const std::string type = types[between(user, "<transport_id>", "</transport_id>", pos)];
    s += (s.empty() ? "" : " + ") + (type == "SHM" ? std::string("shared memory") : type);
  }
  if (xml.find("<useBuiltinTransports>false</useBuiltinTransports>") == std::string::npos) {
    s += (s.empty() ? "" : " + ") + std::string("built-in transports");
  }
  return s;
}

std::string fmt(double v, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

void print_row(const std::string& path, const Stats& s, const std::string& vs_p50, const std::string& vs_p99) {
  std::printf("%-40s %-5zu %-8s %-8s %-8s %-9s %s\n", path.c_str(), s.n, fmt(s.p50, 2).c_str(), fmt(s.p99, 2).c_str(),
              fmt(s.max, 2).c_str(), vs_p50.c_str(), vs_p99.c_str());
}

// ---- plain against secure ---------------------------------------------------

// Adds one round's frame -> program figures to a set-up's totals.
void add_round(LatencyResult* to, const LatencyResult& r) {
  PhaseResult& t = to->phase[0];
  const PhaseResult& f = r.phase[0];
  t.ms.insert(t.ms.end(), f.ms.begin(), f.ms.end());
  t.blocks += f.blocks;
  to->triggers += r.triggers, to->missing += r.missing, to->between += r.between;
  to->unmatched += r.unmatched, to->wrong += r.wrong;
  to->discovery_s.insert(to->discovery_s.end(), r.discovery_s.begin(), r.discovery_s.end());
  to->create_ms.insert(to->create_ms.end(), r.create_ms.begin(), r.create_ms.end());
  for (const auto& w : r.warnings) {
    if (to->warnings.size() < 20) to->warnings.push_back(w);
  }
  if (to->error.empty()) to->error = r.error;
}

std::vector<double> times_ms(const std::vector<double>& s) {
  std::vector<double> v;
  for (double x : s) v.push_back(x * 1000.0);
  return v;
}

// A plain row and its secure row, with the secure/plain ratios of p50, p90 and max.
void print_pair(const std::string& path, const Stats& plain, const Stats& secure) {
  auto row = [&](const char* setup, const Stats& st, const std::string& ratios) {
    std::printf("%-44s %-6s %-5zu %-8s %-8s %-8s %s\n", path.c_str(), setup, st.n, fmt(st.p50, 2).c_str(),
                fmt(st.p90, 2).c_str(), fmt(st.max, 2).c_str(), ratios.c_str());
  };
  row("plain", plain, "");
  const bool ok = plain.n > 0 && secure.n > 0 && plain.p50 > 0 && plain.p90 > 0 && plain.max > 0;
  row("secure", secure,
      ok ? fmt(secure.p50 / plain.p50, 2) + " " + fmt(secure.p90 / plain.p90, 2) + " " + fmt(secure.max / plain.max, 2)
         : "-");
}

// `--security compare`: each measurement in rounds that alternate plain and
// secure (plain first), every round a fresh set of participants (and a
// fresh interpreter process) of its set-up. The table compares them.
int run_compare(const sv::CommonOptions& common, int programs, int samples, bool in_process,
                const fs::path& state_dir, const std::string& self) {
  auto secure = secure_setup(common, state_dir / "security");
  if (!secure.ok()) {
    std::fprintf(stderr, "dds_bench: %s\n", secure.error().message.c_str());
    return afeis::kExitFailed;
  }
  const Setup setups[2] = {plain_setup(common), *secure};
  std::fprintf(stderr, "dds_bench: domain %d; plain against secure: frame -> program (%d programs each, rounds of %d,"
               " about %.0f s), then frames and fan-out...\n", common.domain, programs, kBlockPrograms,
               2 * (3.6 * programs + 4.0 * programs / kBlockPrograms));
  bool ok = true;
  LatencyResult lat[2];
  for (int round = 0; ok; ++round) {
    const int k = round % 2;
    const int need = programs - static_cast<int>(lat[k].phase[0].ms.size());
    const int other = programs - static_cast<int>(lat[1 - k].phase[0].ms.size());
    if (need <= 0 && other <= 0) break;
    if (need <= 0) continue;
    std::fprintf(stderr, "dds_bench: frame -> program, %s round %d...\n", setups[k].name.c_str(), round + 1);
    LatencyBench bench(setups[k], std::min(kBlockPrograms, need), 0, state_dir);
    const LatencyResult r = bench.run();
    add_round(&lat[k], r);
    if (!r.error.empty()) {
      std::fprintf(stderr, "dds_bench: frame -> program, %s: %s\n", setups[k].name.c_str(), r.error.c_str());
      ok = false;
    }
  }
  // Two rounds of each set-up per row, half the samples each.
  constexpr int kRounds = 2;
  const int frame_samples = 5 * samples;  // 100 a second: as long as a fan-out row
  auto rounds = [&](auto run_one) {
    FanoutResult out[2];
    for (int round = 0; round < 2 * kRounds; ++round) {
      const int k = round % 2;
      FanoutResult r = run_one(setups[k]);
      if (!r.error.empty()) {
        std::fprintf(stderr, "dds_bench: %s: %s\n", setups[k].name.c_str(), r.error.c_str());
        ok = false;
      }
      out[k].readers = r.readers;
      out[k].add(r);
    }
    return std::pair{out[0], out[1]};
  };
  std::fprintf(stderr, "dds_bench: gesture/frames camera -> interpreter...\n");
  const auto frames = rounds([&](const Setup& s) {
    return run_fanout<FramesPath>(1, std::max(1, frame_samples / kRounds), in_process, s, self);
  });
  std::vector<std::pair<FanoutResult, FanoutResult>> fan;
  for (int n : {1, 4, 16}) {
    std::fprintf(stderr, "dds_bench: fan-out to %d...\n", n);
    fan.push_back(rounds([&](const Setup& s) {
      return run_fanout<ProgramsPath>(n, std::max(1, samples / kRounds), in_process, s, self);
    }));
  }

  std::printf("dds_bench --security compare (domain %d, Fast DDS %s, %s, this machine)\n", common.domain,
              FASTRTPS_VERSION_STR, transports_of(common.profiles).c_str());
  std::printf("%-44s %-6s %-5s %-8s %-8s %-8s %s\n", "path", "setup", "n", "p50 ms", "p90 ms", "max ms",
              "secure/plain p50 p90 max");
  print_pair("frame -> program at vehicle", stats_of(lat[0].phase[0].ms), stats_of(lat[1].phase[0].ms));
  print_pair("gesture/frames camera -> interpreter", stats_of(frames.first.ms), stats_of(frames.second.ms));
  for (const auto& [p, q] : fan) {
    print_pair("fan-out vehicle/programs " + std::to_string(p.readers) + (p.readers == 1 ? " reader" : " readers"),
               stats_of(p.ms), stats_of(q.ms));
  }
  print_pair("start: Node::create (camera, vehicle)", stats_of(lat[0].create_ms), stats_of(lat[1].create_ms));
  print_pair("start: interpreter start -> matched", stats_of(times_ms(lat[0].discovery_s)),
             stats_of(times_ms(lat[1].discovery_s)));
  for (const auto& [p, q] : fan) {
    print_pair("start: " + std::to_string(p.readers) + " subscriber process(es) -> matched",
               stats_of(times_ms(p.discovery_s)), stats_of(times_ms(q.discovery_s)));
  }
  std::printf("\n");
  const FanoutResult* fr[2] = {&frames.first, &frames.second};
  for (int k = 0; k < 2; ++k) {
    const FanoutResult& f = *fr[k];
    const double per_write_us = f.burst_written > 0 ? f.burst_write_s * 1e6 / f.burst_written : 0;
    const double taken_per_s = f.burst_take_s > 0 ? f.burst_taken / f.burst_take_s : 0;
    std::printf("frames burst, %-6s: %d written back to back (%d bursts), %.1f us per write(); the interpreter's\n"
                "  reader took %d (%.0f a second: best effort, keep last 8)\n", setups[k].name.c_str(),
                f.burst_written, kRounds, per_write_us, f.burst_taken, taken_per_s);
  }
  for (int k = 0; k < 2; ++k) {
    std::printf("frame -> program, %-6s: %d rounds; %zu of %d confirmations gave a program in the row; %d missing, "
                "%d unexpected, %d wrong; %d frames and %d fan-out samples missed a subscriber\n",
                setups[k].name.c_str(), lat[k].phase[0].blocks, lat[k].phase[0].ms.size(), lat[k].triggers,
                lat[k].missing, lat[k].unmatched, lat[k].wrong, fr[k]->incomplete,
                k == 0 ? fan[0].first.incomplete + fan[1].first.incomplete + fan[2].first.incomplete
                       : fan[0].second.incomplete + fan[1].second.incomplete + fan[2].second.incomplete);
  }
  std::printf("Rounds alternate plain and secure, plain first, each with new participants: frame -> program\n"
              "  %d programs a round (a real `afeis interpreter`, started each round; --security DIR secure);\n"
              "  gesture/frames and fan-out %d rounds each (frames: %d a round, %d a second, then a burst of %d;\n"
              "  fan-out: %d programs a round, 40-60 ms apart), subscribers %s. Secure: `afeis security init`\n"
              "  in a temporary directory; camera-1 (recognizer) writes frames, interpreter writes programs and\n"
              "  reads frames, sim-1 (vehicle) reads programs; governance: frames signed (metadata SIGN),\n"
              "  programs encrypted (docs/security.md). start: Node::create of this process's two participants;\n"
              "  interpreter start -> matched: its process start until it heard our camera and vehicle and our\n"
              "  vehicle matched its programs writer (discovery and, secure, the handshakes).\n",
              kBlockPrograms, kRounds, std::max(1, frame_samples / kRounds), 1000000 / FramesPath::kGapMinUs,
              FramesPath::kBurst, std::max(1, samples / kRounds), in_process ? "threads of this process" : "child processes");
  for (int k = 0; k < 2; ++k) {
    if (lat[k].warnings.empty()) continue;
    std::printf("interpreter warnings, %s:\n", setups[k].name.c_str());
    for (const auto& w : lat[k].warnings) std::printf("  %s\n", w.c_str());
  }
  std::printf("p90 of fewer than 10 samples is the maximum. The machine is shared and loaded: compare ratios.\n");
  for (const auto& l : lat) ok = ok && !l.phase[0].ms.empty();
  ok = ok && !frames.first.ms.empty() && !frames.second.ms.empty();
  for (const auto& [p, q] : fan) ok = ok && !p.ms.empty() && !q.ms.empty();
  return ok ? afeis::kExitOk : afeis::kExitFailed;
}

}  // namespace

int main(int argc, char** argv) {
  afeis::Flags flags(
      "dds_bench",
      "[--programs N] [--browsers N] [--samples N] [--domain N] [--security off|compare] [--in-process] "
      "[--profiles FILE] [--state-dir DIR]",
      "The DDS benchmark: the latency from a gesture frame's publication to the program's "
      "arrival at a vehicle through a real `afeis interpreter` process (confirmation window excluded), the same "
      "in alternating blocks with a real `afeis console --http` serving N browser-like clients beside it, and the "
      "cost of fanning vehicle/programs out to 1, 4 and 16 subscribers, printed as a table. Takes a few "
      "minutes; see docs/dds.md, \"Benchmark\".");
  flags.value("programs", "N", "programs to collect for each latency row (about 3.6 s each)", "50")
      .value("browsers", "N", "browser-like clients of the web console for the second latency row; 0: no console "
             "row (at most 32, the console's limit of event streams)", "10")
      .value("samples", "N", "programs written per fan-out row", "200")
      .value("domain", "N", "DDS domain id (default: 200 + pid % 30)")
      .value("profiles", "FILE", "Fast DDS QoS profile file", kRoot + "/deploy/afeis-profiles.xml")
      .value("state-dir", "DIR", "where the interpreter's journal goes, in a new subdirectory (e.g. /dev/shm to take "
             "the disk out)", fs::temp_directory_path().string())
      .value("security", "MODE", "off: plain DDS; compare: plain against DDS Security in alternating rounds of the "
             "same run (no console row; docs/security.md, \"What it costs\")", "off")
      .toggle("in-process", "fan-out subscribers as participants in this process (default: child processes)")
      .value("fanout-child", "NAME", "internal: run as one fan-out subscriber")
      .value("path", "TOPIC", "internal: the fan-out subscriber's topic, programs or frames", "programs")
      .value("security-dir", "DIR", "internal: the fan-out subscriber's security directory")
      .value("identity", "NAME", "internal: the fan-out subscriber's identity in it");
  std::vector<std::string> args(argv + 1, argv + argc);
  switch (flags.parse(args)) {
    case afeis::Flags::Outcome::kHelp: return afeis::kExitOk;
    case afeis::Flags::Outcome::kError: return afeis::kExitUsage;
    case afeis::Flags::Outcome::kRun: break;
  }
  auto programs = flags.get_int("programs", 1, 100000);
  auto browsers = flags.get_int("browsers", 0, 32);
  auto samples = flags.get_int("samples", 1, 100000);
  auto domain = flags.has("domain") ? flags.get_int("domain", 0, 232) : afeis::Result<std::int64_t>(200 + getpid() % 30);
  for (const auto* r : {&programs, &browsers, &samples, &domain}) {
    if (!r->ok()) return flags.usage_error(r->error().message);
  }
  sv::CommonOptions common;
  common.domain = static_cast<int>(*domain);
  common.profiles = *flags.get("profiles");
  common.log_level = sv::LogLevel::kWarn;
  if (!fs::is_regular_file(common.profiles)) return flags.usage_error("--profiles " + common.profiles + ": no such file");
  sv::set_log("dds_bench", sv::LogLevel::kWarn);

  if (flags.has("fanout-child")) {
    if (flags.has("security-dir")) {
      common.security_dir = *flags.get("security-dir");
      if (auto st = sv::use_identity(&common, flags.get("identity").value_or("")); !st.ok()) {
        return flags.usage_error("--security-dir: " + st.message());
      }
    }
    const std::string path = *flags.get("path");
    if (path == "frames") return run_fanout_child<FramesPath>(*flags.get("fanout-child"), common);
    if (path != "programs") return flags.usage_error("--path: '" + path + "' is neither programs nor frames");
    return run_fanout_child<ProgramsPath>(*flags.get("fanout-child"), common);
  }
  const std::string security = *flags.get("security");
  if (security != "off" && security != "compare") {
    return flags.usage_error("--security: '" + security + "' is neither off nor compare");
  }

  auto self = sv::current_executable();
  if (!self.ok()) {
    std::fprintf(stderr, "dds_bench: %s\n", self.error().message.c_str());
    return afeis::kExitFailed;
  }
  const bool in_process = flags.has("in-process");
  const fs::path state_dir = fs::path(*flags.get("state-dir")) / ("dds_bench-" + std::to_string(getpid()));
  std::error_code ec;
  fs::remove_all(state_dir, ec);
  if (!fs::create_directories(state_dir, ec)) {
    return flags.usage_error("--state-dir: cannot create " + state_dir.string() + ": " + ec.message());
  }
  if (security == "compare") {
    const int rc = run_compare(common, static_cast<int>(*programs), static_cast<int>(*samples), in_process, state_dir,
                               *self);
    fs::remove_all(state_dir, ec);
    return rc;
  }
  const Setup plain = plain_setup(common);

  const int phases = *browsers > 0 ? 2 : 1;
  std::fprintf(stderr, "dds_bench: domain %d; frame -> program (%lld programs%s, about %.0f s), then fan-out...\n",
               common.domain, static_cast<long long>(*programs),
               phases == 2 ? (", and as many with the console and " + std::to_string(*browsers) + " browsers").c_str()
                           : "",
               3.6 * static_cast<double>(*programs * phases) + (phases == 2 ? 4.0 * static_cast<double>(*programs) / 10.0 : 0.0));
  std::vector<double> syncs;
  time_fdatasync(state_dir, 20, &syncs);
  LatencyBench latency(plain, static_cast<int>(*programs), static_cast<int>(*browsers), state_dir);
  const LatencyResult lr = latency.run();
  if (!lr.error.empty()) std::fprintf(stderr, "dds_bench: frame -> program: %s\n", lr.error.c_str());
  time_fdatasync(state_dir, 20, &syncs);
  fs::remove_all(state_dir);

  std::vector<FanoutResult> fan;
  for (int n : {1, 4, 16}) {
    std::fprintf(stderr, "dds_bench: fan-out to %d...\n", n);
    fan.push_back(run_fanout<ProgramsPath>(n, static_cast<int>(*samples), in_process, plain, *self));
    if (!fan.back().error.empty()) std::fprintf(stderr, "dds_bench: fan-out %d: %s\n", n, fan.back().error.c_str());
  }

  std::printf("dds_bench (domain %d, Fast DDS %s, %s, this machine)\n", common.domain, FASTRTPS_VERSION_STR,
              transports_of(common.profiles).c_str());
  std::printf("%-40s %-5s %-8s %-8s %-8s %-9s %s\n", "path", "n", "p50 ms", "p99 ms", "max ms", "p50 vs", "p99 vs");
  const Stats without = stats_of(lr.phase[0].ms), with = stats_of(lr.phase[1].ms);
  const bool console_ratio = without.n > 0 && with.n > 0 && without.p50 > 0 && without.p99 > 0;
  print_row("frame -> program at vehicle", without, phases == 2 ? "1.00" : "", phases == 2 ? "1.00" : "");
  if (phases == 2) {
    print_row("frame -> program, console + " + std::to_string(*browsers) + " browsers", with,
              console_ratio ? fmt(with.p50 / without.p50, 2) : "-", console_ratio ? fmt(with.p99 / without.p99, 2) : "-");
  }
  const Stats one = stats_of(fan.front().ms);
  for (const auto& f : fan) {
    const Stats s = stats_of(f.ms);
    const std::string path = "fan-out vehicle/programs " + std::to_string(f.readers) +
                             (f.readers == 1 ? " reader" : " readers");
    const bool ratio = one.n > 0 && s.n > 0 && one.p50 > 0 && one.p99 > 0;
    print_row(path, s, ratio ? fmt(s.p50 / one.p50, 2) : "-", ratio ? fmt(s.p99 / one.p99, 2) : "-");
  }
  std::printf("\n");
  std::printf("frame -> program: a real `afeis interpreter` (keymaps/field, --fresh) configured by dds_bench with\n"
              "  edge_window_ms %lld (default 400) and timeout_s %d; \"%s\" (BEGIN 1 DO DOWN 1 END) signed\n"
              "  repeatedly, each gesture %d frames then %d no-hand frames, a frame every %lld ms; from the\n"
              "  publication of the frame that confirms END (the stream waits there) to the program's take() at\n"
              "  the fake vehicle. The camera also writes camera/preview %d times a second (one %zu-byte JPEG,\n"
              "  a %dx%d synthetic frame at quality %d; %lld written). %zu + %zu of %d confirmations gave a program\n"
              "  counted in a row (%d in a change of phase); %d missing, %d unexpected, %d wrong.\n",
              static_cast<long long>(kEdgeWindowMs), kStatementTimeoutS, kGestureText, kHoldFrames, kGapFrames,
              static_cast<long long>(kFramePeriod.count()), static_cast<int>(1000ms / kPreviewPeriod),
              lr.preview.jpeg.size(), lr.preview.width, lr.preview.height, lr.preview.quality,
              static_cast<long long>(lr.previews_written), lr.phase[0].ms.size(), lr.phase[1].ms.size(), lr.triggers,
              lr.between, lr.missing, lr.unmatched, lr.wrong);
  for (int ph = 0; ph < phases; ++ph) {
    const PhaseResult& r = lr.phase[ph];
    if (r.ms.empty()) continue;
    const Stats in = stats_of(r.interpreter_ms), out = stats_of(r.delivery_ms);
    std::printf("  Split at the program's stamp_ns (system clock)%s: frame -> program written by the\n"
                "  interpreter p50 %s ms, p99 %s ms; written -> taken at the vehicle p50 %s ms, p99 %s ms.\n",
                ph == 0 ? "" : ", console + browsers", fmt(in.p50, 2).c_str(), fmt(in.p99, 2).c_str(),
                fmt(out.p50, 2).c_str(), fmt(out.p99, 2).c_str());
  }
  if (phases == 2) {
    std::printf("console + %lld browsers: the same measurement, in alternating blocks of at most %d programs\n"
                "  (%d with, %d without, with first), with a real `afeis console --http 127.0.0.1:0` beside the\n"
                "  interpreter, started %d time(s) through the same launcher (%s s from its start until every\n"
                "  browser had a state and a preview event), and %lld browser-like HTTP clients in this process:\n"
                "  each GETs /, /app.js, /style.css and 4 gesture pictures, then reads /events to the end.\n",
                static_cast<long long>(*browsers), kBlockPrograms, lr.phase[1].blocks, lr.phase[0].blocks,
                lr.console_starts,
                lr.console_ready_s.empty()
                    ? "-"
                    : (fmt(*std::min_element(lr.console_ready_s.begin(), lr.console_ready_s.end()), 1) + "-" +
                       fmt(*std::max_element(lr.console_ready_s.begin(), lr.console_ready_s.end()), 1))
                          .c_str(),
                static_cast<long long>(*browsers));
    std::printf("  Served over %.0f s of streams (per browser: page and pictures, /events bytes, state and\n"
                "  preview events, fewest state events in one block):\n",
                lr.streaming_s);
    for (std::size_t i = 0; i < lr.browsers.size(); ++i) {
      const BrowserTotals& b = lr.browsers[i];
      std::printf("  browser %2zu: %7.1f kB, %8.1f kB, %5d state, %5d preview, min %d\n", i + 1,
                  static_cast<double>(b.page_bytes) / 1000.0, static_cast<double>(b.event_bytes) / 1000.0, b.states,
                  b.previews, b.min_states);
    }
    if (console_ratio) {
      std::printf("  console + %lld browsers / without, same run: p50 %s, p99 %s.\n",
                  static_cast<long long>(*browsers), fmt(with.p50 / without.p50, 2).c_str(),
                  fmt(with.p99 / without.p99, 2).c_str());
    }
  }
  if (!syncs.empty()) {
    const Stats sy = stats_of(syncs);
    std::printf("  The interpreter fdatasyncs its journal twice on this path (END signal, program); one append +\n"
                "  fdatasync in its state directory (%s) took p50 %s ms, max %s ms (%zu, before and after).\n",
                state_dir.parent_path().string().c_str(), fmt(sy.p50, 2).c_str(), fmt(sy.max, 2).c_str(), sy.n);
  }
  std::printf("fan-out: subscribers are %s,\n"
              "  one participant each, taking as a vehicle service does; %d programs written 40-60 ms apart\n"
              "  after %d not counted; from write() to the last subscriber's take(). vs: ratio to the\n"
              "  1-reader row of this run (and the console row's to the frame -> program row's).\n",
              in_process ? "threads of this process (Fast DDS delivers intra-process)" : "child processes",
              static_cast<int>(*samples), kWarmupPrograms);
  std::printf("discovery: after its start the interpreter listened at %.2f s, had our vocabulary at %.2f s,\n"
              "  capabilities at %.2f s, status at %.2f s, and was matched with all of us at %.2f s;\n"
              "  subscribers matched",
              lr.listening_s, lr.camera_s, lr.capabilities_s, lr.alive_s,
              lr.discovery_s.empty() ? -1.0 : lr.discovery_s.front());
  for (std::size_t i = 0; i < fan.size(); ++i) {
    std::printf("%s %d: %.2f s", i == 0 ? "" : ",", fan[i].readers,
                fan[i].discovery_s.empty() ? -1.0 : fan[i].discovery_s.front());
  }
  std::printf(" after their start%s.\n", in_process ? "" : " (process start included)");
  for (const auto& f : fan) {
    if (f.incomplete > 0) {
      std::printf("fan-out %d: %d samples did not reach every subscriber and are not in the row (keep last 1:\n"
                  "  a subscriber that has not taken or acknowledged one when the next comes loses it)\n",
                  f.readers, f.incomplete);
    }
    if (f.extra_matched > 0) {
      std::printf("fan-out %d: %d readers not ours matched: domain %d is in use, try --domain\n", f.readers,
                  f.extra_matched, common.domain);
    }
  }
  if (!lr.warnings.empty()) {
    std::printf("interpreter and console warnings:\n");
    for (const auto& w : lr.warnings) std::printf("  %s\n", w.c_str());
  }
  std::printf("p99 of fewer than 100 samples is the maximum. The machine is shared and loaded: compare ratios.\n");
  bool ok = lr.error.empty() && !lr.phase[0].ms.empty() && (phases == 1 || !lr.phase[1].ms.empty());
  if (phases == 2) {
    for (const auto& b : lr.browsers) ok = ok && b.streams > 0 && b.min_states > 0;
    if (lr.browsers.size() != static_cast<std::size_t>(*browsers)) ok = false;
  }
  for (const auto& f : fan) ok = ok && f.error.empty() && !f.ms.empty();
  return ok ? afeis::kExitOk : afeis::kExitFailed;
}
