// The launcher against real processes: /bin/sh scripts in a temp directory as
// `exec:` services, /bin/echo standing in for the afeis program. A test waits
// on what it expects (a line, a marker file a script writes, a process
// state) through eventually(), never on a fixed sleep; every wait is bounded.
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <iostream>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "eventually.hpp"
#include "launch.hpp"
#include "temp_dir.hpp"

namespace afeis::services {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

using afeis::testing::eventually;
using afeis::testing::TempDir;

// How long a test waits for what it expects before it fails.
constexpr std::chrono::milliseconds kWait{3000};

// What a Launcher reports, as it reports it.
class Capture {
 public:
  struct Line {
    std::string service, text;
    bool is_stderr;
    Clock::time_point at;
  };

  LauncherOptions options() {
    LauncherOptions o;
    o.output = [this](const std::string& service, const std::string& line, bool is_stderr) {
      std::lock_guard<std::mutex> lock(mutex_);
      lines_.push_back(Line{service, line, is_stderr, Clock::now()});
      changed_.notify_all();
    };
    o.events = [this](const std::string& message) {
      std::lock_guard<std::mutex> lock(mutex_);
      events_.push_back(message);
      changed_.notify_all();
    };
    o.stop_grace = 1s;
    return o;
  }

  bool wait_line(const std::string& service, const std::string& text, std::chrono::milliseconds timeout = kWait) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return find_line(service, text) != nullptr; });
  }
  bool has_line(const std::string& service, const std::string& text, bool is_stderr) {
    std::lock_guard<std::mutex> lock(mutex_);
    const Line* l = find_line(service, text);
    return l != nullptr && l->is_stderr == is_stderr;
  }
  std::vector<Line> lines(const std::string& service) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Line> out;
    for (const Line& l : lines_) {
      if (l.service == service) out.push_back(l);
    }
    return out;
  }
  std::vector<std::string> events() {
    std::lock_guard<std::mutex> lock(mutex_);
    return events_;
  }
  // Events that start with `prefix`, in order.
  std::vector<std::string> events_starting(const std::string& prefix) {
    std::vector<std::string> out;
    for (const std::string& e : events()) {
      if (e.rfind(prefix, 0) == 0) out.push_back(e);
    }
    return out;
  }
  bool has_event(const std::string& message) {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::find(events_.begin(), events_.end(), message) != events_.end();
  }

 private:
  const Line* find_line(const std::string& service, const std::string& text) const {
    for (const Line& l : lines_) {
      if (l.service == service && l.text == text) return &l;
    }
    return nullptr;
  }

  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Line> lines_;
  std::vector<std::string> events_;
};

// Whether `pid` is a live process (a zombie left for init counts as dead).
bool alive(pid_t pid) {
  if (::kill(pid, 0) != 0) return false;
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  std::getline(in, stat);
  const std::size_t close = stat.rfind(')');
  return close != std::string::npos && close + 2 < stat.size() && stat[close + 2] != 'Z';
}

ServiceSpec exec_service(const std::string& name, std::vector<std::string> exec,
                         RestartPolicy restart = RestartPolicy::kNever) {
  ServiceSpec s;
  s.name = name;
  s.exec = std::move(exec);
  s.restart = restart;
  return s;
}

// A shell loop that runs until signalled; prints "ready" once running.
const char* const kSleeper = "echo ready\nwhile :; do sleep 0.05; done";

// ---- launch files ----

std::string load_error(const TempDir& dir, const std::string& yaml) {
  const std::string path = dir.write("f.yaml", yaml);
  auto file = load_launch_file(path);
  return file.ok() ? "(loaded)" : file.error().message;
}

TEST(LaunchFileTest, ReadsEveryField) {
  TempDir dir("launch");
  const std::string path = dir.write("all.yaml",
                                     "# a comment\n"
                                     "domain: 7\n"
                                     "profiles: deploy/afeis-profiles.xml\n"
                                     "log_level: debug\n"
                                     "security: security/\n"
                                     "env: {ROS_DISCOVERY_SERVER: \"192.168.2.1:11811\"}\n"
                                     "restart_limit: {restarts: 3, within: 30}\n"
                                     "restart_backoff: {first: 0.25, max: 4, reset_after: 20}\n"
                                     "services:\n"
                                     "  - name: vehicle-sim-1\n"
                                     "    run: [vehicle, --adapter, sim, --id, sim-1]\n"
                                     "  - name: interpreter\n"
                                     "    run: [interpreter, --config, deploy/interpreter.yaml]\n"
                                     "    after: [vehicle-sim-1]\n"
                                     "    restart: on-failure\n"
                                     "  - name: peer\n"
                                     "    exec: [fastdds, discovery, -i, \"0\", -p, 11811]\n"
                                     "    env: {KEY: value, OTHER: 2}\n"
                                     "    after: interpreter\n"
                                     "    restart: always\n"
                                     "    restart_limit:\n"
                                     "      restarts: 10\n"
                                     "      within: 0.5\n");
  auto file = load_launch_file(path);
  ASSERT_TRUE(file.ok()) << file.error().message;
  EXPECT_EQ(file->path, path);
  EXPECT_EQ(file->domain, 7);
  EXPECT_EQ(file->profiles, "deploy/afeis-profiles.xml");
  EXPECT_EQ(file->log_level, "debug");
  EXPECT_EQ(file->security, "security/");
  EXPECT_EQ(file->env, (std::vector<std::pair<std::string, std::string>>{{"ROS_DISCOVERY_SERVER", "192.168.2.1:11811"}}));
  ASSERT_EQ(file->services.size(), 3u);
  const ServiceSpec& v = file->services[0];
  EXPECT_EQ(v.name, "vehicle-sim-1");
  EXPECT_EQ(v.run, (std::vector<std::string>{"vehicle", "--adapter", "sim", "--id", "sim-1"}));
  EXPECT_TRUE(v.exec.empty());
  EXPECT_TRUE(v.after.empty());
  EXPECT_EQ(v.restart, RestartPolicy::kNever);
  EXPECT_EQ(file->services[1].after, std::vector<std::string>{"vehicle-sim-1"});
  EXPECT_EQ(file->services[1].restart, RestartPolicy::kOnFailure);
  const ServiceSpec& p = file->services[2];
  EXPECT_EQ(p.exec, (std::vector<std::string>{"fastdds", "discovery", "-i", "0", "-p", "11811"}));
  EXPECT_EQ(p.env, (std::vector<std::pair<std::string, std::string>>{{"KEY", "value"}, {"OTHER", "2"}}));
  EXPECT_EQ(p.after, std::vector<std::string>{"interpreter"});
  EXPECT_EQ(p.restart, RestartPolicy::kAlways);
  ASSERT_TRUE(file->restart_limit.has_value());
  EXPECT_EQ(file->restart_limit->restarts, 3);
  EXPECT_EQ(file->restart_limit->within, 30s);
  EXPECT_EQ(file->restart_limit->origin, path + ":7: restart_limit");
  ASSERT_TRUE(file->restart_backoff.has_value());
  EXPECT_EQ(file->restart_backoff->first, 250ms);
  EXPECT_EQ(file->restart_backoff->max, 4s);
  EXPECT_EQ(file->restart_backoff->reset_after, 20s);
  EXPECT_FALSE(v.restart_limit.has_value());
  ASSERT_TRUE(p.restart_limit.has_value());
  EXPECT_EQ(p.restart_limit->restarts, 10);
  EXPECT_EQ(p.restart_limit->within, 500ms);
  EXPECT_EQ(p.restart_limit->origin, path + ":21: services[2].restart_limit");
}

TEST(LaunchFileTest, ErrorsNameFileLineAndKey) {
  TempDir dir("launch");
  const std::string f = dir.file("f.yaml");
  struct Case {
    const char* yaml;
    std::string expected;
  };
  // One case per check of the reader, in the order it reads.
  const std::vector<Case> cases = {
      // The file as a whole.
      {"services:\n  - name: a\n   exec: x\n", f + ":3: end of sequence not found"},
      {"- name: a\n  exec: [x]\n", f + ":1: expected a mapping of keys to values"},
      {"domian: 1\nservices:\n  - {name: a, exec: [x]}\n",
       f + ":1: unknown key 'domian' (known: domain, env, log_level, profiles, restart_backoff, restart_limit, security, services)"},
      {"domain: 1\ndomain: 2\nservices:\n  - {name: a, exec: [x]}\n", f + ":2: domain: given twice (first at line 1)"},
      {"? [a, b]\n: 1\nservices:\n  - {name: a, exec: [x]}\n", f + ":1: a key must be a value, not a list or mapping"},
      {"domain:\nservices:\n  - {name: a, exec: [x]}\n", f + ":1: domain: has no value"},
      // Top-level settings.
      {"domain: 300\nservices:\n  - {name: a, exec: [x]}\n", f + ":1: domain: 300 is outside [0, 232]"},
      {"domain: one\nservices:\n  - {name: a, exec: [x]}\n", f + ":1: domain: 'one' is not a whole number"},
      {"domain: [1]\nservices:\n  - {name: a, exec: [x]}\n",
       f + ":1: domain: expected a value, not a list or mapping"},
      {"profiles: ''\nservices:\n  - {name: a, exec: [x]}\n", f + ":1: profiles: is empty"},
      {"log_level: {a: 1}\nservices:\n  - {name: a, exec: [x]}\n",
       f + ":1: log_level: expected a value, not a list or mapping"},
      {"env: [A]\nservices:\n  - {name: a, exec: [x]}\n", f + ":1: env: expected a mapping of keys to values"},
      {"env:\n  A: 1\n  A: 2\nservices:\n  - {name: a, exec: [x]}\n", f + ":3: env.A: given twice (first at line 2)"},
      {"env:\n  A: 1\n  B:\nservices:\n  - {name: a, exec: [x]}\n", f + ":3: env.B: has no value"},
      {"env:\n  A=B: 1\nservices:\n  - {name: a, exec: [x]}\n",
       f + ":2: env.A=B: a variable name cannot contain '='"},
      {"env: {'': 1}\nservices:\n  - {name: a, exec: [x]}\n", f + ":1: env: a variable name is empty"},
      {"env:\n  A: [1, 2]\nservices:\n  - {name: a, exec: [x]}\n",
       f + ":2: env.A: expected a value, not a list or mapping"},
      {"restart_limit: 5\nservices:\n  - {name: a, exec: [x]}\n",
       f + ":1: restart_limit: expected a mapping of keys to values"},
      {"restart_limit: {restarts: 5}\nservices:\n  - {name: a, exec: [x]}\n",
       f + ":1: restart_limit: needs 'within', like {restarts: 5, within: 60}"},
      {"restart_limit: {restarts: 0, within: 60}\nservices:\n  - {name: a, exec: [x]}\n",
       f + ":1: restart_limit.restarts: 0 is outside [1, 1000]"},
      {"restart_limit:\n  restarts: 5\n  within: 60\n  burst: 2\nservices:\n  - {name: a, exec: [x]}\n",
       f + ":4: unknown key 'restart_limit.burst' (known: restarts, within)"},
      {"restart_backoff: {first: 2, max: 1}\nservices:\n  - {name: a, exec: [x]}\n",
       f + ":1: restart_backoff.max: 1 is less than first (2)"},
      {"restart_backoff: {first: -1}\nservices:\n  - {name: a, exec: [x]}\n",
       f + ":1: restart_backoff.first: -1 is outside [0.001, 3600]"},
      // The list of services.
      {"", f + ":1: services: missing; a launch file lists its services"},
      {"domain: 1\n", f + ":1: services: missing; a launch file lists its services"},
      {"services:\n", f + ":1: services: has no value"},
      {"services: []\n", f + ":1: services: expected one or more services"},
      {"services: console\n", f + ":1: services: expected a list of mappings"},
      {"services:\n  - {name: a, exec: [x]}\n  - console\n",
       f + ":3: services[1]: expected a mapping of keys to values"},
      // One service.
      {"services:\n  - name: a\n    exec: [/bin/true]\n    aftr: [b]\n",
       f + ":4: unknown key 'services[0].aftr' (known: after, env, exec, name, restart, restart_backoff, restart_limit, run)"},
      {"services:\n  - name: a\n    exec: [/bin/true]\n    exec: [/bin/false]\n",
       f + ":4: services[0].exec: given twice (first at line 3)"},
      {"services:\n  - name: a\n    run:\n", f + ":3: services[0].run: has no value"},
      {"services:\n  - name: [a]\n    run: [console]\n",
       f + ":2: services[0].name: expected a value, not a list or mapping"},
      {"services:\n  - name: a\n    run: vehicle --id x\n",
       f + ":3: services[0].run: expected a list of strings, like [vehicle, --id, sim-1]"},
      {"services:\n  - name: a\n    run: []\n", f + ":3: services[0].run: is empty"},
      {"services:\n  - name: a\n    run: [vehicle, [--id, x]]\n",
       f + ":3: services[0].run[1]: expected a value, not a list or mapping"},
      {"services:\n  - name: a\n    exec: {program: x}\n", f + ":3: services[0].exec: expected a list"},
      {"services:\n  - name: a\n    exec: [/bin/true]\n    after: {b: 1}\n",
       f + ":4: services[0].after: expected a list"},
      {"services:\n  - name: a\n    exec: [/bin/true]\n    restart: sometimes\n",
       f + ":4: services[0].restart: 'sometimes' is not never, on-failure or always"},
      {"services:\n  - name: a\n    exec: [/bin/true]\n    restart: [always]\n",
       f + ":4: services[0].restart: expected a value, not a list or mapping"},
      {"services:\n  - name: a\n    exec: [/bin/true]\n    env: [A]\n",
       f + ":4: services[0].env: expected a mapping of keys to values"},
      {"services:\n  - name: a\n    exec: [/bin/echo, \"a\\0b\"]\n",
       f + ":3: services[0].exec[1]: contains a NUL character"},
      {"services:\n  - name: a\n    exec: [/bin/true]\n    env:\n      A: \"x\\0\"\n",
       f + ":5: services[0].env.A: contains a NUL character"},
      {"services:\n  - name: a\n    exec: [/bin/true]\n    restart_limit: {restarts: 5, within: 0}\n",
       f + ":4: services[0].restart_limit.within: 0 is outside [0.1, 86400]"},
      {"services:\n  - name: a\n    exec: [/bin/true]\n    restart_backoff: {first: soon}\n",
       f + ":4: services[0].restart_backoff.first: 'soon' is not a number"},
      // Across the services.
      {"services:\n  - name: a\n    exec: [/bin/true]\n  - exec: [/bin/true]\n", f + ":4: services[1]: has no 'name'"},
      {"services:\n  - name: a b\n    run: [console]\n",
       f + ":2: services[0].name: 'a b' must be letters, digits, '-', '_' or '.'"},
      {"services:\n  - name: a\n    exec: [/bin/true]\n  - name: a\n    run: [console]\n",
       f + ":4: services[1].name: 'a' is already the name of services[0]"},
      {"services:\n  - name: a\n    run: [console]\n    exec: [/bin/true]\n",
       f + ":4: services[0].exec: given with 'run'; give one of them"},
      {"services:\n  - name: a\n    restart: always\n",
       f + ":2: services[0]: needs 'run' (an afeis subcommand) or 'exec' (a program)"},
      {"services:\n  - name: a\n    exec: [/bin/true]\n    after:\n      - a0\n",
       f + ":5: services[0].after[0]: unknown service 'a0'"},
      // The entry's own line, not the first entry's.
      {"services:\n  - name: a\n    exec: [/bin/true]\n  - name: b\n    exec: [/bin/true]\n    after:\n"
       "      - a\n      - a0\n",
       f + ":8: services[1].after[1]: unknown service 'a0'"},
      {"services:\n"
       "  - name: a\n    exec: [/bin/true]\n    after: [c]\n"
       "  - name: b\n    exec: [/bin/true]\n    after: [a]\n"
       "  - name: c\n    exec: [/bin/true]\n    after: [b]\n",
       f + ":4: services[0].after: makes a cycle: a -> c -> b -> a"},
      {"services:\n  - name: a\n    exec: [/bin/true]\n    after: a\n",
       f + ":4: services[0].after: makes a cycle: a -> a"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.yaml);
    EXPECT_EQ(load_error(dir, c.yaml), c.expected);
  }
  auto missing = load_launch_file(dir.file("missing.yaml"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, dir.file("missing.yaml") + ": cannot open: No such file or directory");
  fs::create_directory(dir.file("a-directory"));
  auto directory = load_launch_file(dir.file("a-directory"));
  ASSERT_FALSE(directory.ok());
  EXPECT_EQ(directory.error().message, dir.file("a-directory") + ": is a directory, not a file");
  // Refused at once, not waited on (Config::load; bounded in ConfigItemsTest).
  ASSERT_EQ(::mkfifo(dir.file("a-fifo").c_str(), 0600), 0);
  auto fifo = load_launch_file(dir.file("a-fifo"));
  ASSERT_FALSE(fifo.ok());
  EXPECT_EQ(fifo.error().message, dir.file("a-fifo") + ": cannot open: not a regular file (a FIFO)");
}

TEST(LaunchFileTest, ShippedSetsLoad) {
  const std::pair<const char*, std::vector<std::string>> sets[] = {
      {"deploy/all-in-one.yaml", {"console", "vehicle-sim-1", "interpreter", "recognizer"}},
      {"deploy/vehicle.yaml", {"discovery", "vehicle", "interpreter", "recognizer"}},
      {"deploy/topside.yaml", {"discovery", "console"}},
      {"deploy/vehicle-bluerov2.yaml", {"discovery", "vehicle", "interpreter", "recognizer"}},
      {"tests/peers/mavlink/demo-fake-ardusub.yaml", {"fake-ardusub", "vehicle", "interpreter", "recognizer"}},
      {"tests/peers/ardusub-sitl/demo-sitl.yaml", {"vehicle", "interpreter", "recognizer"}},
  };
  for (const auto& [name, expected] : sets) {
    auto file = load_launch_file(std::string(AFEIS_SOURCE_DIR) + "/" + name);
    ASSERT_TRUE(file.ok()) << file.error().message;
    auto order = start_order(file.value());
    ASSERT_TRUE(order.ok()) << order.error().message;
    EXPECT_EQ(order.value(), expected) << name;
  }
}

TEST(LaunchFileTest, StartOrderFollowsAfterThenFileOrder) {
  LaunchFile file;
  file.services = {exec_service("c", {"/bin/true"}), exec_service("a", {"/bin/true"}),
                   exec_service("b", {"/bin/true"})};
  file.services[0].after = {"b"};
  auto order = start_order(file);
  ASSERT_TRUE(order.ok()) << order.error().message;
  EXPECT_EQ(order.value(), (std::vector<std::string>{"a", "b", "c"}));

  file.services[0].after = {"x"};
  order = start_order(file);
  ASSERT_FALSE(order.ok());
  EXPECT_EQ(order.error().message, "services[0].after[0]: unknown service 'x'");
}

TEST(LaunchFileTest, SelectsServicesAndDropsTheirOrderOnOthers) {
  LaunchFile file;
  file.services = {exec_service("c", {"/bin/true"}), exec_service("a", {"/bin/true"}),
                   exec_service("b", {"/bin/true"})};
  file.services[0].after = {"b", "a"};
  auto only = select_services(file, {"a", "c"});
  ASSERT_TRUE(only.ok()) << only.error().message;
  ASSERT_EQ(only->services.size(), 2u);
  EXPECT_EQ(only->services[0].name, "c");
  EXPECT_EQ(only->services[0].after, std::vector<std::string>{"a"});
  EXPECT_EQ(only->services[1].name, "a");

  auto unknown = select_services(file, {"a", "z"});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().message, "the launch file has no service 'z' (it has c, a, b)");
}

// ---- the launcher ----

TEST(LauncherTest, HandsEachLineToTheSinkWithItsService) {
  TempDir dir("launch");
  Capture capture;
  Launcher launcher("/bin/false", {}, capture.options());
  LaunchFile file;
  file.services = {exec_service("a", {dir.script("a.sh", "echo one\necho oops >&2\necho two")}),
                   exec_service("b", {dir.script("b.sh", "printf 'first\\r\\nno newline'")})};
  ASSERT_TRUE(launcher.start(file).ok());
  ASSERT_TRUE(eventually([&] { return launcher.exit_code("a") && launcher.exit_code("b"); }, kWait));
  // An exit is reported after the output the process wrote before it.
  EXPECT_TRUE(capture.has_line("a", "one", false));
  EXPECT_TRUE(capture.has_line("a", "oops", true));
  EXPECT_TRUE(capture.has_line("b", "first", false));
  EXPECT_TRUE(capture.has_line("b", "no newline", false));
  std::vector<std::string> a_out;
  for (const Capture::Line& l : capture.lines("a")) {
    if (!l.is_stderr) a_out.push_back(l.text);
  }
  EXPECT_EQ(a_out, (std::vector<std::string>{"one", "two"}));
  EXPECT_EQ(launcher.exit_code("a"), 0);
  EXPECT_TRUE(capture.has_event("a exited with code 0"));
}

// A service's output is text for a log: whatever bytes it writes, each line
// it ends reaches the sink as one printable line (a terminal, journald and a
// log viewer see one line after each prefix), what is valid UTF-8 kept.
TEST(LauncherTest, KeepsBinaryOutputToOneEscapedLinePerLine) {
  TempDir dir("launch");
  Capture capture;
  Launcher launcher("/bin/false", {}, capture.options());
  LaunchFile file;
  // Every byte but '\n', 256 times over, then a last line.
  std::string every_byte;
  for (int k = 0; k < 256; ++k) {
    for (int b = 0; b < 256; ++b) {
      if (b != '\n') every_byte += static_cast<char>(b);
    }
  }
  every_byte += "\nlast\n";
  // dash's printf: \ooo is the byte ooo (octal).
  file.services = {
      exec_service("text", {dir.script("text.sh",
                                       "printf 'a\\tb \\303\\251 \\033[2Jx\\ry\\000z\\377\\376 "
                                       "\\302\\205 \\342\\200\\250 \\355\\240\\200 \\300\\257 end\\n'")}),
      exec_service("binary", {"/bin/cat", dir.write("bytes", every_byte)})};
  ASSERT_TRUE(launcher.start(file).ok());
  ASSERT_TRUE(eventually([&] { return !launcher.active(); }, kWait));
  EXPECT_TRUE(capture.has_line("text",
                               "a\tb \xc3\xa9 \\x1b[2Jx\\ry\\x00z\\xff\\xfe \\xc2\\x85 \\xe2\\x80\\xa8 "
                               "\\xed\\xa0\\x80 \\xc0\\xaf end",
                               false));
  const std::vector<Capture::Line> lines = capture.lines("binary");
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back().text, "last");
  std::size_t bytes = 0, controls = 0;
  for (const Capture::Line& l : lines) {
    bytes += l.text.size();
    for (char c : l.text) {
      const auto u = static_cast<unsigned char>(c);
      if ((u < 0x20 && u != '\t') || u == 0x7F) ++controls;  // >= 0x80: parts of valid UTF-8 characters
    }
  }
  EXPECT_EQ(controls, 0u);
  // Nothing dropped: 255 bytes x 256 in, more out (the escapes), cut in pieces of at most 64 KiB.
  EXPECT_GT(bytes, 255u * 256u);
  for (const Capture::Line& l : lines) EXPECT_LE(l.text.size(), 4u * 64u * 1024u);
}

TEST(LauncherTest, DefaultSinksPrefixLines) {
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  print_output("vehicle-sim-1", "ready", false);
  print_output("interpreter", "bad keymap", true);
  print_event("interpreter exited with code 1; restarting in 0.5 s");
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "[vehicle-sim-1] ready\n");
  EXPECT_EQ(err, "[interpreter] bad keymap\n[launch] interpreter exited with code 1; restarting in 0.5 s\n");
}

TEST(LauncherTest, StartsInAfterOrder) {
  TempDir dir("launch");
  Capture capture;
  Launcher launcher("/bin/false", {}, capture.options());
  const std::string sleeper = dir.script("sleeper.sh", kSleeper);
  LaunchFile file;
  file.services = {exec_service("console", {sleeper}), exec_service("vehicle", {sleeper}),
                   exec_service("interpreter", {sleeper})};
  file.services[0].after = {"interpreter"};
  file.services[2].after = {"vehicle"};
  ASSERT_TRUE(launcher.start(file).ok());
  EXPECT_EQ(launcher.services(), (std::vector<std::string>{"vehicle", "interpreter", "console"}));
  const std::vector<std::string> started = capture.events_starting("started ");
  ASSERT_EQ(started.size(), 3u);
  EXPECT_EQ(started[0], "started vehicle (pid " + std::to_string(*launcher.pid("vehicle")) + ")");
  EXPECT_EQ(started[1], "started interpreter (pid " + std::to_string(*launcher.pid("interpreter")) + ")");
  EXPECT_EQ(started[2], "started console (pid " + std::to_string(*launcher.pid("console")) + ")");
  launcher.stop(1s);
  // Stop signals go out in reverse start order.
  EXPECT_TRUE(capture.has_event("stopping console, interpreter, vehicle"));
}

TEST(LauncherTest, PassesCommonFlagsToRunEntriesOnly) {
  Capture capture;
  // /bin/echo stands in for the afeis program: it prints the arguments it gets.
  Launcher launcher("/bin/echo", CommonFlags{7, std::string("p.xml"), std::nullopt, std::string("flag-sec")},
                    capture.options());
  LaunchFile file;
  file.domain = 3;
  file.security.emplace("file-sec");
  file.log_level = "debug";
  ServiceSpec plain;
  plain.name = "plain";
  plain.run = {"vehicle", "--id", "sim-1"};
  ServiceSpec own;
  own.name = "own";
  own.run = {"console", "--domain=9"};
  ServiceSpec env = exec_service("env", {"/bin/sh", "-c", "echo \"$GREETING $FROM_FILE $HOME_IS_KEPT\""});
  env.env = {{"GREETING", "hello"}};
  file.env = {{"GREETING", "from the file"}, {"FROM_FILE", "yes"}};
  file.services = {plain, own, exec_service("other", {"echo", "as", "written"}), env};
  ::setenv("HOME_IS_KEPT", "inherited", 1);
  ASSERT_TRUE(launcher.start(file).ok());
  ASSERT_TRUE(eventually([&] { return !launcher.active(); }, kWait));
  ::unsetenv("HOME_IS_KEPT");
  EXPECT_TRUE(capture.has_line("plain", "vehicle --id sim-1 --domain 7 --profiles p.xml --log-level debug --security flag-sec", false));
  EXPECT_TRUE(capture.has_line("own", "console --domain=9 --profiles p.xml --log-level debug --security flag-sec", false));
  EXPECT_TRUE(capture.has_line("other", "as written", false));
  EXPECT_TRUE(capture.has_line("env", "hello yes inherited", false));

  // Without flags, the file's settings are passed.
  Capture capture2;
  Launcher launcher2("echo", {}, capture2.options());
  file.services = {plain};
  ASSERT_TRUE(launcher2.start(file).ok());
  ASSERT_TRUE(eventually([&] { return !launcher2.active(); }, kWait));
  EXPECT_TRUE(capture2.has_line("plain", "vehicle --id sim-1 --domain 3 --log-level debug --security file-sec", false));
}

TEST(LauncherTest, StopSendsSigintAndKillsWhatIgnoresItAfterGrace) {
  TempDir dir("launch");
  Capture capture;
  Launcher launcher("/bin/false", {}, capture.options());
  LaunchFile file;
  file.services = {
      exec_service("polite", {dir.script("polite.sh", "trap 'echo got INT; exit 0' INT\n" + std::string(kSleeper))}),
      exec_service("stubborn", {dir.script("stubborn.sh", "trap '' INT\n" + std::string(kSleeper))})};
  ASSERT_TRUE(launcher.start(file).ok());
  ASSERT_TRUE(capture.wait_line("polite", "ready"));
  ASSERT_TRUE(capture.wait_line("stubborn", "ready"));
  const pid_t stubborn = *launcher.pid("stubborn");
  const Clock::time_point t0 = Clock::now();
  launcher.stop(300ms);
  const auto took = Clock::now() - t0;
  EXPECT_GE(took, 300ms);
  EXPECT_LT(took, 2500ms);
  EXPECT_TRUE(capture.has_line("polite", "got INT", false));
  EXPECT_EQ(launcher.exit_code("polite"), 0);
  EXPECT_EQ(launcher.exit_code("stubborn"), 128 + SIGKILL);
  EXPECT_TRUE(capture.has_event("stopping stubborn, polite"));
  EXPECT_TRUE(capture.has_event("stubborn did not stop within 0.3 s; killing it"));
  EXPECT_TRUE(capture.has_event("stubborn was killed by signal 9 (SIGKILL)"));
  EXPECT_FALSE(launcher.running("polite"));
  EXPECT_FALSE(launcher.running("stubborn"));
  EXPECT_FALSE(alive(stubborn));
  EXPECT_FALSE(launcher.active());
}

TEST(LauncherTest, RestartsPerPolicyWithDoublingBackoff) {
  TempDir dir("launch");
  Capture capture;
  LauncherOptions options = capture.options();
  options.backoff_initial = 100ms;
  options.backoff_max = 400ms;
  Launcher launcher("/bin/false", {}, options);
  const std::string fail = dir.script("fail.sh", "echo run\nexit 3");
  const std::string succeed = dir.script("succeed.sh", "echo run\nexit 0");
  LaunchFile file;
  file.services = {exec_service("flaky", {fail}, RestartPolicy::kOnFailure),
                   exec_service("once", {fail}, RestartPolicy::kNever),
                   exec_service("done", {succeed}, RestartPolicy::kOnFailure),
                   exec_service("again", {succeed}, RestartPolicy::kAlways)};
  ASSERT_TRUE(launcher.start(file).ok());
  ASSERT_TRUE(eventually([&] { return launcher.starts("flaky") >= 5; }, 4s));
  launcher.stop(1s);

  std::vector<std::string> exits = capture.events_starting("flaky exited");
  ASSERT_GE(exits.size(), 4u);
  exits.resize(4);  // a fifth exit may race the stop
  EXPECT_EQ(exits,
            (std::vector<std::string>{"flaky exited with code 3; restarting in 0.1 s",
                                      "flaky exited with code 3; restarting in 0.2 s",
                                      "flaky exited with code 3; restarting in 0.4 s",
                                      "flaky exited with code 3; restarting in 0.4 s"}));
  const std::vector<Capture::Line> runs = capture.lines("flaky");
  ASSERT_GE(runs.size(), 4u);
  const std::chrono::milliseconds delays[] = {100ms, 200ms, 400ms};
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_GE(runs[k + 1].at - runs[k].at, delays[k]) << "restart " << k + 1;
  }
  EXPECT_EQ(launcher.starts("once"), 1u);
  EXPECT_EQ(launcher.exit_code("once"), 3);
  EXPECT_TRUE(capture.has_event("once exited with code 3"));
  EXPECT_EQ(launcher.starts("done"), 1u);
  EXPECT_GE(launcher.starts("again"), 3u);
}

// active() is what `afeis launch` polls to decide that every service has
// ended: it must not read false in the moment between a restart falling due
// and the new process existing, however many restarts there are.
TEST(LauncherTest, StaysActiveWhileAServiceIsBeingRestarted) {
  TempDir dir("launch");
  Capture capture;
  LauncherOptions options = capture.options();
  options.backoff_initial = 1ms;
  options.backoff_max = 1ms;
  options.restart_limit = RestartLimit{1000, 60s, ""};
  Launcher launcher("/bin/false", {}, options);
  LaunchFile file;
  file.services = {exec_service("flaky", {"/bin/false"}, RestartPolicy::kOnFailure)};
  ASSERT_TRUE(launcher.start(file).ok());
  std::size_t inactive_seen = 0;
  const Clock::time_point end = Clock::now() + 10s;
  while (launcher.starts("flaky") < 150 && Clock::now() < end) {
    if (!launcher.active()) ++inactive_seen;
  }
  EXPECT_GE(launcher.starts("flaky"), 150u);
  EXPECT_EQ(inactive_seen, 0u) << "active() read false while flaky was due to restart";
}

// An afeis program exits 2 for a bad flag, setting or input file, before it
// starts anything: restarting it would only fail again, so the launcher gives
// up at once. Any other program's exit code 2 is a failure like any other.
TEST(LauncherTest, GivesUpAtOnceOnARunServiceThatExitsTwo) {
  TempDir dir("launch");
  Capture capture;
  LauncherOptions options = capture.options();
  options.backoff_initial = 10ms;
  // Stands in for the afeis program: refuses its flag as run_service does.
  const std::string afeis = dir.script("afeis", "echo \"afeis $1: unknown flag '$2'\" >&2\nexit 2");
  Launcher launcher(afeis, {}, options);
  ServiceSpec vehicle;
  vehicle.name = "vehicle";
  vehicle.run = {"vehicle", "--bogus"};
  vehicle.restart = RestartPolicy::kOnFailure;
  LaunchFile file;
  file.services = {vehicle, exec_service("other", {"/bin/sh", "-c", "exit 2"}, RestartPolicy::kOnFailure)};
  ASSERT_TRUE(launcher.start(file).ok());
  ASSERT_TRUE(eventually([&] { return !launcher.active(); }, kWait));
  EXPECT_TRUE(capture.has_line("vehicle", "afeis vehicle: unknown flag '--bogus'", true));
  EXPECT_TRUE(capture.has_event(
      "vehicle exited with code 2; giving up: an afeis program exits 2 for a bad flag, setting or input file (its "
      "output above says which), so every restart would fail the same way"));
  EXPECT_EQ(launcher.starts("vehicle"), 1u);
  EXPECT_TRUE(launcher.gave_up("vehicle"));
  // `other` is restarted up to the default limit, 5 per 60 s, then given up on too.
  EXPECT_EQ(launcher.starts("other"), 6u);
  EXPECT_TRUE(capture.has_event(
      "other exited with code 2 for the 6th time within 60 s; giving up: restart limit 5 per 60 s (the default)"));
  EXPECT_TRUE(launcher.gave_up("other"));

  // restart() starts it afresh, the count of restarts too.
  ASSERT_TRUE(launcher.restart("other").ok());
  EXPECT_FALSE(launcher.gave_up("other"));
  ASSERT_TRUE(eventually([&] { return !launcher.active(); }, kWait));
  EXPECT_EQ(launcher.starts("other"), 12u);
}

TEST(LauncherTest, KillThenRestartOneService) {
  TempDir dir("launch");
  Capture capture;
  Launcher launcher("/bin/false", {}, capture.options());
  const std::string sleeper = dir.script("sleeper.sh", kSleeper);
  LaunchFile file;
  file.services = {exec_service("a", {sleeper}), exec_service("b", {sleeper})};
  ASSERT_TRUE(launcher.start(file).ok());
  const pid_t a = *launcher.pid("a");
  const pid_t b = *launcher.pid("b");

  ASSERT_TRUE(launcher.kill("a", SIGKILL).ok());
  ASSERT_TRUE(eventually([&] { return !launcher.running("a"); }, kWait));
  EXPECT_EQ(launcher.exit_code("a"), 128 + SIGKILL);
  EXPECT_TRUE(capture.has_event("a was killed by signal 9 (SIGKILL)"));
  EXPECT_FALSE(alive(a));
  EXPECT_EQ(launcher.pid("b"), b);

  ASSERT_TRUE(launcher.restart("a").ok());
  ASSERT_TRUE(launcher.running("a"));
  EXPECT_NE(launcher.pid("a"), a);
  EXPECT_EQ(launcher.starts("a"), 2u);
  EXPECT_FALSE(launcher.exit_code("a").has_value());

  // A running service is stopped first, then started again.
  ASSERT_TRUE(launcher.restart("b", 1s).ok());
  EXPECT_NE(launcher.pid("b"), b);
  EXPECT_FALSE(alive(b));
  EXPECT_EQ(launcher.starts("b"), 2u);

  EXPECT_EQ(launcher.kill("nope", SIGTERM).message(), "no service 'nope'");
  EXPECT_EQ(launcher.restart("nope").message(), "no service 'nope'");
  launcher.stop(1s);
  EXPECT_EQ(launcher.kill("a", SIGTERM).message(), "service 'a' is not running");
}

TEST(LauncherTest, StartFailsWithNothingLeftRunning) {
  TempDir dir("launch");
  Capture capture;
  Launcher launcher("/bin/false", {}, capture.options());
  LaunchFile file;
  file.services = {exec_service("first", {dir.script("sleeper.sh", kSleeper)}),
                   exec_service("missing", {dir.file("no-such-program")})};
  Status started = launcher.start(file);
  ASSERT_FALSE(started.ok());
  EXPECT_EQ(started.message(),
            "service 'missing': cannot run '" + dir.file("no-such-program") + "': No such file or directory");
  EXPECT_FALSE(launcher.running("first"));
  EXPECT_FALSE(launcher.active());

  file.services = {exec_service("x", {"no-such-program-afeis"})};
  started = launcher.start(file);
  EXPECT_EQ(started.message(), "service 'x': program 'no-such-program-afeis' is not on PATH");

  file.services = {exec_service("x", {"/bin/true"}), exec_service("x", {"/bin/true"})};
  EXPECT_EQ(launcher.start(file).message(), "services[1].name: 'x' is already the name of services[0]");
}

TEST(LauncherTest, NoProcessOutlivesTheLauncher) {
  TempDir dir("launch");
  Capture capture;
  std::vector<pid_t> pids;
  pid_t grandchild = -1;
  {
    LauncherOptions options = capture.options();
    options.stop_grace = 200ms;
    Launcher launcher("/bin/false", {}, options);
    LaunchFile file;
    // `parent` leaves a grandchild that ignores SIGINT (a background job of
    // a non-interactive shell); only the SIGKILL to its group ends it.
    file.services = {exec_service("plain", {dir.script("plain.sh", kSleeper)}),
                     exec_service("stubborn", {dir.script("stubborn.sh", "trap '' INT\n" + std::string(kSleeper))}),
                     exec_service("parent", {dir.script("parent.sh", "sleep 30 &\necho \"child $!\"\nwait")})};
    ASSERT_TRUE(launcher.start(file).ok());
    ASSERT_TRUE(capture.wait_line("plain", "ready"));
    ASSERT_TRUE(capture.wait_line("stubborn", "ready"));
    ASSERT_TRUE(eventually([&] { return !capture.lines("parent").empty(); }, kWait));
    grandchild = std::stoi(capture.lines("parent").front().text.substr(6));
    for (const std::string& name : launcher.services()) pids.push_back(*launcher.pid(name));
    ASSERT_TRUE(alive(grandchild));
  }
  for (pid_t pid : pids) {
    errno = 0;
    EXPECT_EQ(::kill(pid, 0), -1) << "pid " << pid;
    EXPECT_EQ(errno, ESRCH) << "pid " << pid;
  }
  EXPECT_TRUE(eventually([&] { return !alive(grandchild); }, 2s)) << "grandchild " << grandchild;
}

TEST(LauncherTest, ChildrenDieWhenTheLauncherProcessIsKilled) {
  TempDir dir("launch");
  const std::string pid_file = dir.file("service.pid");
  const std::string script =
      dir.script("service.sh", "echo $$ > '" + pid_file + ".tmp'\nmv '" + pid_file + ".tmp' '" + pid_file +
                                   "'\nexec sleep 30");
  const pid_t host = ::fork();
  ASSERT_GE(host, 0);
  if (host == 0) {
    // A host process with a Launcher, killed below before it can stop anything.
    LauncherOptions quiet;
    quiet.output = [](const std::string&, const std::string&, bool) {};
    quiet.events = [](const std::string&) {};
    Launcher launcher("/bin/false", {}, quiet);
    LaunchFile file;
    file.services = {exec_service("service", {script})};
    if (!launcher.start(file).ok()) ::_exit(1);
    for (;;) ::pause();
  }
  pid_t service = -1;
  const bool wrote = eventually([&] {
    std::ifstream in(pid_file);
    return static_cast<bool>(in >> service);
  }, kWait);
  ::kill(host, SIGKILL);
  ::waitpid(host, nullptr, 0);
  ASSERT_TRUE(wrote);
  EXPECT_TRUE(eventually([&] { return !alive(service); }, 2s)) << "service " << service;
}

// ---- afeis launch ----

// run_launch(args) with stdout and stderr captured.
struct CommandRun {
  int code;
  std::string out, err;
};
CommandRun run_command(const std::vector<std::string>& args) {
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const int code = run_launch(args);
  return {code, ::testing::internal::GetCapturedStdout(), ::testing::internal::GetCapturedStderr()};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// run_command(args) while `driver` runs on a thread of its own, for a test
// that signals the launcher. SIGTERM and SIGINT are blocked here (and so in
// the driver, which inherits the mask): what the driver sends waits for
// run_launch's sigtimedwait instead of ending the test process. The driver
// must end by itself (send the stop signal even when what it waits for does
// not come), so that run_launch returns.
CommandRun run_command_while(const std::vector<std::string>& args, const std::function<void()>& driver) {
  sigset_t stop, old;
  sigemptyset(&stop);
  sigaddset(&stop, SIGTERM);
  sigaddset(&stop, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop, &old);
  std::thread thread(driver);
  const CommandRun run = run_command(args);
  thread.join();
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return run;
}

// The lines of a file (a marker a script appends to).
std::size_t line_count(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

TEST(LaunchCommandTest, StopsEverythingOnSigtermAndExitsZero) {
  TempDir dir("launch");
  // Each service touches its marker once it has printed what the test expects.
  const std::string a_ready = dir.file("a.ready");
  const std::string b_ready = dir.file("b.ready");
  const std::string path = dir.write(
      "set.yaml",
      "services:\n"
      "  - name: a\n"
      "    exec: [" + dir.script("a.sh", "trap 'echo bye; exit 0' INT\necho hello from a\ntouch '" + a_ready +
                                         "'\nwhile :; do sleep 0.05; done") + "]\n"
      "  - name: b\n"
      "    exec: [" + dir.script("b.sh", "echo ready\ntouch '" + b_ready + "'\nwhile :; do sleep 0.05; done") + "]\n"
      "    after: [a]\n");
  bool both_ready = false;
  Clock::time_point signalled;
  const CommandRun run = run_command_while({path, "--grace", "1"}, [&] {
    both_ready = eventually([&] { return fs::exists(a_ready) && fs::exists(b_ready); }, kWait);
    signalled = Clock::now();
    ::kill(::getpid(), SIGTERM);
  });
  // Both exit on SIGINT at once: well within the second of grace.
  EXPECT_LT(Clock::now() - signalled, 1s);
  EXPECT_TRUE(both_ready) << run.err;
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_TRUE(contains(run.out, "[a] hello from a\n")) << run.out;
  EXPECT_TRUE(contains(run.out, "[a] bye\n")) << run.out;
  EXPECT_TRUE(contains(run.out, "[b] ready\n")) << run.out;
  EXPECT_TRUE(contains(run.err, "[launch] got SIGTERM; stopping (again to kill at once)\n")) << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] stopping b, a\n")) << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] all services stopped\n")) << run.err;
}

// The grace is a bound: a service that ignores SIGINT is killed when it is
// over, and a second stop signal kills every service at once.
TEST(LaunchCommandTest, KillsWhatIgnoresTheStopAfterTheGraceOrASecondSignal) {
  TempDir dir("launch");
  const std::string ready = dir.file("ready");
  const std::string got_int = dir.file("got-int");
  const std::string path = dir.write(
      "set.yaml",
      "services:\n"
      "  - name: stubborn\n"
      "    exec: [" + dir.script("stubborn.sh", "trap 'touch \"" + got_int + "\"' INT\ntouch '" + ready +
                                                "'\nwhile :; do sleep 0.05; done") + "]\n");
  Clock::time_point signalled;
  CommandRun run = run_command_while({path, "--grace", "0.3"}, [&] {
    eventually([&] { return fs::exists(ready); }, kWait);
    signalled = Clock::now();
    ::kill(::getpid(), SIGTERM);
  });
  const auto took = Clock::now() - signalled;
  EXPECT_GE(took, 300ms);
  EXPECT_LT(took, 2s);
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] stubborn did not stop within 0.3 s; killing it\n")) << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] stubborn was killed by signal 9 (SIGKILL)\n")) << run.err;

  // With a grace of an hour, the second SIGTERM is what ends it.
  fs::remove(ready);
  fs::remove(got_int);
  run = run_command_while({path, "--grace", "3600"}, [&] {
    eventually([&] { return fs::exists(ready); }, kWait);
    ::kill(::getpid(), SIGTERM);
    eventually([&] { return fs::exists(got_int); }, kWait);  // it has had the SIGINT, and ignored it
    signalled = Clock::now();
    ::kill(::getpid(), SIGTERM);
  });
  EXPECT_LT(Clock::now() - signalled, 2s);
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] killing every service\n")) << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] stubborn was killed by signal 9 (SIGKILL)\n")) << run.err;
}

// A service that keeps failing is restarted with the backoff until its
// restart limit is reached, then given up on, saying why and where the limit
// is set; the launcher's exit code says it gave up.
TEST(LaunchCommandTest, GivesUpOnAServiceThatKeepsFailingAndSaysWhy) {
  TempDir dir("launch");
  const std::string path = dir.write("set.yaml",
                                     "restart_backoff: {first: 0.01, max: 0.04}\n"
                                     "services:\n"
                                     "  - name: own-limit\n"
                                     "    exec: [/bin/sh, -c, 'echo run; exit 1']\n"
                                     "    restart: on-failure\n"
                                     "    restart_limit: {restarts: 3, within: 30}\n"
                                     "  - name: default-limit\n"
                                     "    exec: [/bin/sh, -c, 'kill -SEGV $$']\n"
                                     "    restart: always\n");
  const CommandRun run = run_command({path});
  EXPECT_EQ(run.code, kExitServiceGaveUp) << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] own-limit exited with code 1; restarting in 0.01 s\n")) << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] own-limit exited with code 1; restarting in 0.04 s\n")) << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] own-limit exited with code 1 for the 4th time within 30 s; giving up: "
                                "restart limit 3 per 30 s (" + path + ":6: services[0].restart_limit)\n"))
      << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] default-limit was killed by signal 11 (SIGSEGV) for the 6th time within "
                                "60 s; giving up: restart limit 5 per 60 s (the default; restart_limit in " + path +
                                " sets it)\n"))
      << run.err;
  EXPECT_TRUE(contains(run.err,
                       "[launch] every service has ended; gave up on own-limit, default-limit (exit code 3)\n"))
      << run.err;
  std::size_t runs = 0;
  for (std::size_t at = 0; (at = run.out.find("[own-limit] run\n", at)) != std::string::npos; ++at) ++runs;
  EXPECT_EQ(runs, 4u) << run.out;
}

// The limit is per window: a service that fails less often than its limit
// allows is restarted for as long as it keeps failing. Each run here lasts
// 0.2 s, so no 0.3 s window holds more than 2 exits: never over 2 restarts.
TEST(LaunchCommandTest, KeepsRestartingAServiceThatFailsSlowerThanItsLimit) {
  TempDir dir("launch");
  const std::string runs = dir.file("runs");
  const std::string path = dir.write(
      "set.yaml",
      "services:\n"
      "  - name: slow-crash\n"
      "    exec: [" + dir.script("slow.sh", "echo run >> '" + runs + "'\nsleep 0.2\nexit 1") + "]\n"
      "    restart: on-failure\n"
      "    restart_limit: {restarts: 2, within: 0.3}\n"
      "    restart_backoff: {first: 0.01, max: 0.01}\n");
  bool many = false;
  const CommandRun run = run_command_while({path, "--grace", "1"}, [&] {
    many = eventually([&] { return line_count(runs) >= 7; }, 10s);
    ::kill(::getpid(), SIGTERM);
  });
  EXPECT_TRUE(many) << run.err;
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_FALSE(contains(run.err, "giving up")) << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] all services stopped\n")) << run.err;
}

TEST(LaunchCommandTest, EndsWhenEveryServiceHasEnded) {
  TempDir dir("launch");
  const std::string ok = dir.write("ok.yaml",
                                   "services:\n"
                                   "  - {name: a, exec: [/bin/sh, -c, 'echo a']}\n"
                                   "  - {name: b, exec: [/bin/true]}\n");
  CommandRun run = run_command({ok});
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_TRUE(contains(run.out, "[a] a\n")) << run.out;
  EXPECT_TRUE(contains(run.err, "[launch] every service has ended\n")) << run.err;

  const std::string failed = dir.write("failed.yaml",
                                       "services:\n"
                                       "  - {name: a, exec: [/bin/true]}\n"
                                       "  - {name: b, exec: [/bin/sh, -c, 'exit 4']}\n");
  run = run_command({failed});
  EXPECT_EQ(run.code, 1) << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] b exited with code 4\n")) << run.err;
  EXPECT_TRUE(contains(run.err, "[launch] every service has ended; one or more failed\n")) << run.err;

  // --only leaves the failing service out.
  run = run_command({failed, "--only", "a"});
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_FALSE(contains(run.err, "started b")) << run.err;
}

// `afeis launch ... | head` when head has gone: the launcher's stdout is a
// pipe without a reader. It must not die of SIGPIPE (the services would die
// with it) nor drop the lines: they go to stderr, and it says so once.
TEST(LaunchCommandTest, KeepsRunningAndKeepsTheLinesWhenItsStdoutIsClosed) {
  TempDir dir("launch");
  const std::string path = dir.write("set.yaml",
                                     "services:\n"
                                     "  - {name: a, exec: [/bin/sh, -c, 'echo one; echo two; echo three >&2']}\n");
  std::fflush(stdout);
  const int saved = ::dup(1);
  int broken[2];
  ASSERT_EQ(::pipe(broken), 0);
  ::close(broken[0]);  // no reader: a write gets EPIPE (or SIGPIPE)
  ::dup2(broken[1], 1);
  ::close(broken[1]);
  ::testing::internal::CaptureStderr();
  const int code = run_launch({path});
  const std::string err = ::testing::internal::GetCapturedStderr();
  ::dup2(saved, 1);
  ::close(saved);
  std::cout.clear();
  EXPECT_EQ(code, 0) << err;
  EXPECT_TRUE(contains(err, "[launch] cannot write to stdout (Broken pipe); the services' stdout lines go to "
                            "stderr until it works again\n")) << err;
  EXPECT_TRUE(contains(err, "[a] one\n")) << err;
  EXPECT_TRUE(contains(err, "[a] two\n")) << err;
  EXPECT_TRUE(contains(err, "[a] three\n")) << err;
  EXPECT_TRUE(contains(err, "[launch] every service has ended\n")) << err;
  std::size_t notices = 0;
  for (std::size_t at = 0; (at = err.find("cannot write to stdout", at)) != std::string::npos; ++at) ++notices;
  EXPECT_EQ(notices, 1u) << err;
}

TEST(LaunchCommandTest, BadFilesAndFlagsExitTwo) {
  TempDir dir("launch");
  const std::string bad = dir.write("bad.yaml", "services:\n  - name: a\n    exec: [/bin/true]\n    restart: often\n");
  CommandRun run = run_command({bad});
  EXPECT_EQ(run.code, 2);
  EXPECT_EQ(run.err, "afeis launch: " + bad + ":4: services[0].restart: 'often' is not never, on-failure or always\n");
  EXPECT_EQ(run.out, "");

  run = run_command({});
  EXPECT_EQ(run.code, 2);
  EXPECT_TRUE(contains(run.err, "afeis launch: missing FILE\n")) << run.err;

  const std::string good = dir.write("good.yaml", "services:\n  - {name: a, exec: [/bin/true]}\n");
  run = run_command({good, "--only", "a,zz"});
  EXPECT_EQ(run.code, 2);
  EXPECT_TRUE(contains(run.err, "afeis launch: --only: " + good + " has no service 'zz' (it has a)\n")) << run.err;

  run = run_command({good, "--domain", "999"});
  EXPECT_EQ(run.code, 2);
  EXPECT_TRUE(contains(run.err, "--domain must be a whole number from 0 to 232, got '999'")) << run.err;

  run = run_command({"--help"});
  EXPECT_EQ(run.code, 0);
  EXPECT_TRUE(contains(run.out, "usage: afeis launch FILE")) << run.out;
}

}  // namespace
}  // namespace afeis::services
