// The system of the integration tests over real DDS: real `afeis` service
// processes on a private domain, started by the launcher; the test process is
// a real DDS peer that plays the camera (it publishes gesture/frames as a
// recognizer does) and watches every topic through the console's Observer.
// Every wait is bounded. Used by system_test.cpp and mavlink_system_test.cpp.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <mutex>
#include <optional>
#include <sstream>

#include "afeis/interpreter/keymap.hpp"
#include "afeis/msg/afeisPubSubTypes.h"
#include "convert.hpp"
#include "eventually.hpp"
#include "launch.hpp"
#include "node.hpp"
#include "observer.hpp"
#include "temp_dir.hpp"

namespace afeis::services {

using namespace std::chrono_literals;

inline const std::string kRoot = AFEIS_SOURCE_DIR;

// One test's system: a private domain, a state directory, the services.
class System {
 public:
  // `discovery_server` ("127.0.0.1:PORT"): this process's participant is a
  // client of that Fast DDS discovery server (ROS_DISCOVERY_SERVER) instead
  // of discovering by multicast.
  // `domain`: the test file's own DDS domain, else one of 200-229.
  explicit System(const std::string& discovery_server = "", std::optional<int> domain = std::nullopt) {
    // A domain per test process and test, away from 0 and from the other
    // suites' ranges (peers: 100-199).
    static int counter = 0;
    domain_ = domain ? *domain : 200 + static_cast<int>((getpid() * 7 + counter++) % 30);
    if (!discovery_server.empty()) setenv("ROS_DISCOVERY_SERVER", discovery_server.c_str(), 1);
    CommonOptions common;
    common.domain = domain_;
    common.profiles = kRoot + "/deploy/afeis-profiles.xml";
    auto node = Node::create(common, "system test");
    unsetenv("ROS_DISCOVERY_SERVER");
    EXPECT_TRUE(node.ok()) << node.error().message;
    node_ = std::move(*node);
    auto obs = Observer::create(*node_);
    EXPECT_TRUE(obs.ok());
    observer_ = std::move(*obs);
    frames_ = *node_->open_writer(topic::kFrames);
    vocabulary_out_ = *node_->open_writer(topic::kVocabulary);
    auto names = interpreter::read_vocabulary(kRoot + "/keymaps/vocabulary.txt");
    EXPECT_TRUE(names.ok());
    vocabulary_ = *names;
    msg::GestureVocabulary v;
    v.source_id("test-camera");
    v.model("the test's own");
    for (const auto& n : vocabulary_) v.classes().push_back(n);
    EXPECT_TRUE(vocabulary_out_->write(v).ok());

    CommonFlags flags;
    flags.domain = domain_;
    flags.profiles = common.profiles;
    flags.log_level = "info";
    LauncherOptions options;
    options.output = [this](const std::string& service, const std::string& line, bool) {
      std::lock_guard<std::mutex> lock(log_mutex_);
      log_ += "[" + service + "] " + line + "\n";
    };
    options.events = [this](const std::string& m) {
      std::lock_guard<std::mutex> lock(log_mutex_);
      log_ += "[launch] " + m + "\n";
    };
    launcher_ = std::make_unique<Launcher>(AFEIS_BINARY, flags, options);
  }

  ~System() {
    launcher_->stop(3s);
    if (::testing::Test::HasFailure()) {
      std::lock_guard<std::mutex> lock(log_mutex_);
      std::cerr << "---- service output (domain " << domain_ << ") ----\n" << log_ << "----\n";
      for (const auto& line : observer_->summary()) std::cerr << "| " << line << "\n";
    }
  }

  // `run` arguments of one afeis service; the state directory is ours.
  static ServiceSpec service(const std::string& name, std::vector<std::string> run) {
    ServiceSpec s;
    s.name = name;
    s.run = std::move(run);
    return s;
  }
  void start(std::vector<ServiceSpec> services) {
    LaunchFile f;
    for (auto& s : services) {
      if (!s.run.empty() && (s.run[0] == "interpreter" || s.run[0] == "vehicle")) {
        s.run.insert(s.run.end(), {"--state-dir", state_dir_.path()});
      }
      f.services.push_back(s);
    }
    auto st = launcher_->start(f);
    ASSERT_TRUE(st.ok()) << st.message();
  }
  static ServiceSpec interpreter(const std::string& keymaps = "keymaps/field", const std::string& config = "") {
    std::vector<std::string> run = {"interpreter", "--keymaps", kRoot + "/" + keymaps};
    if (!config.empty()) run.insert(run.end(), {"--config", config});
    return service("interpreter", run);
  }
  static ServiceSpec vehicle(const std::string& id) {
    return service("vehicle-" + id, {"vehicle", "--adapter", "sim", "--id", id, "--time-scale", "4"});
  }

  // Polls the observer until `done` holds or `timeout` passes.
  bool wait_until(const std::function<bool(const Observer&)>& done, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      observer_->poll();
      if (done(*observer_)) return true;
      node_->wait(50ms);
    }
    observer_->poll();
    return done(*observer_);
  }

  // Waits until the interpreter (its `starts`-th run) has our camera's
  // vocabulary and the vehicles are up.
  void wait_ready(const std::vector<std::string>& vehicles, int starts = 1) {
    ASSERT_TRUE(wait_until([&](const Observer& o) {
      if (o.interpreters().empty() || count(log(), "recognizer test-camera: 50 gestures") < starts) return false;
      for (const auto& id : vehicles) {
        auto v = o.vehicles().find(id);
        if (v == o.vehicles().end() || !v->second.alive || !v->second.capabilities) return false;
        if (count(log(), "vehicle " + id + " is alive") < starts) return false;  // the interpreter knows it
      }
      return true;
    }, 20s)) << "services did not come up";
  }
  static std::vector<std::string> words(const std::string& text) {
    std::istringstream in(text);
    std::vector<std::string> out;
    for (std::string w; in >> w;) out.push_back(w);
    return out;
  }
  static int count(const std::string& text, const std::string& what) {
    int n = 0;
    for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
    return n;
  }

  // Signs `gestures` (names) as a camera would: each held for 330 ms, then
  // 300 ms of no hand, a frame every 15 ms; then waits until the interpreter
  // has reported a signal for each.
  void sign(const std::string& text) {
    const std::size_t before = observer_->signals().size();
    show(text);
    expect_signals(before, text);
  }
  // The first half of sign(): the frames, without waiting for the signals.
  void show(const std::string& text) {
    for (const auto& g : words(text)) {
      auto it = std::find(vocabulary_.begin(), vocabulary_.end(), g);
      ASSERT_NE(it, vocabulary_.end()) << g;
      publish_for(static_cast<int>(it - vocabulary_.begin()), 330ms);
      publish_for(-1, 300ms);
    }
  }
  // The second half: waits until the interpreter has reported a signal for
  // each gesture of `text` since the observer had `before` signals.
  void expect_signals(std::size_t before, const std::string& text) {
    const std::size_t n = words(text).size();
    ASSERT_TRUE(wait_until([&](const Observer& o) { return o.signals().size() >= before + n; }, 10s))
        << "the interpreter confirmed " << observer_->signals().size() - before << " of " << n << " signals of '"
        << text << "'";
  }

  // One frame of the test's camera ("test-camera"), numbered and stamped
  // `stamp_ns` (default now): `f` says what it saw (a hand's box for
  // FOLLOW, a gesture, or nothing).
  void publish_frame(msg::GestureFrame f, std::optional<std::int64_t> stamp_ns = std::nullopt) {
    f.source_id("test-camera");
    f.seq(++seq_);
    f.stamp_ns(stamp_ns.value_or(now_ns()));
    ASSERT_TRUE(frames_->write(f).ok());
  }

  Launcher& launcher() { return *launcher_; }
  Observer& observer() { return *observer_; }
  const afeis::testing::TempDir& state_dir() const { return state_dir_; }
  int domain() const { return domain_; }
  std::string log() {
    std::lock_guard<std::mutex> lock(log_mutex_);
    return log_;
  }
  const msg::InterpreterState* state() const {
    auto it = observer_->interpreters().find("interpreter");
    return it == observer_->interpreters().end() ? nullptr : &it->second;
  }

 private:
  // The camera: a frame every 15 ms for `hold`, each stamped with the time
  // it was due, as the recognizer stamps a frame with its capture time:
  // frames this process sends late (a loaded machine) keep their spacing.
  // Between frames it serves the observer, woken by its news; the frame
  // clock is the camera's rate, not a wait for anything.
  void publish_for(int class_index, std::chrono::milliseconds hold) {
    using Clock = std::chrono::steady_clock;
    auto next = Clock::now();
    const auto end = next + hold;
    const std::int64_t first_ns = now_ns();
    for (std::int64_t k = 0; next < end; ++k) {
      msg::GestureFrame f;
      f.class_index(static_cast<int16_t>(class_index));
      f.confidence(class_index >= 0 ? 0.99f : 0.0f);
      publish_frame(f, first_ns + k * 15'000'000);
      next += 15ms;
      for (auto now = Clock::now(); now < next; now = Clock::now()) {
        node_->wait(std::chrono::ceil<std::chrono::milliseconds>(next - now));
        observer_->poll();
      }
    }
  }

  int domain_ = 0;
  afeis::testing::TempDir state_dir_{"it"};  // the interpreter's and the vehicles' journals
  std::unique_ptr<Node> node_;
  std::unique_ptr<Observer> observer_;
  Writer<msg::GestureFrame>* frames_ = nullptr;
  Writer<msg::GestureVocabulary>* vocabulary_out_ = nullptr;
  std::vector<std::string> vocabulary_;
  std::unique_ptr<Launcher> launcher_;
  std::mutex log_mutex_;
  std::string log_;
  std::uint64_t seq_ = 0;
};

inline std::string executed(const Observer& o, const std::string& id) { return describe(o.executed(id)); }

struct Finished {
  std::optional<int> code;  // none: still running at the timeout
  std::string out;          // what it printed
};

// Runs the one service `spec` with `flags` until it exits (at most `timeout`).
inline Finished run_until_exit(const CommonFlags& flags, const ServiceSpec& spec, std::chrono::seconds timeout) {
  Finished r;
  std::mutex m;
  LauncherOptions options;
  options.output = [&](const std::string&, const std::string& line, bool) {
    std::lock_guard<std::mutex> lock(m);
    r.out += line + "\n";
  };
  Launcher launcher(AFEIS_BINARY, flags, options);
  LaunchFile f;
  f.services.push_back(spec);
  EXPECT_TRUE(launcher.start(f).ok());
  afeis::testing::eventually([&] { return !launcher.running(spec.name); }, timeout, 100ms);
  r.code = launcher.exit_code(spec.name);
  launcher.stop();
  std::lock_guard<std::mutex> lock(m);
  return r;
}

}  // namespace afeis::services
