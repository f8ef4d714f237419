// The tether tests' two hosts (docs/tether.md): a vehicle host and a topside
// host, each a network namespace running its shipped launch file through
// `afeis launch`, joined by the userspace tether (tools/tether_link). The
// test process is a third participant on the topside host: it watches every
// topic, writes the ABORT, and reads both hosts' output as it comes. Every
// wait is bounded; namespaces, processes and the link are cleaned up
// however the test ends (a killed run's namespaces at the next start).
#pragma once

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "afeis/msg/afeisPubSubTypes.h"
#include "eventually.hpp"
#include "ids.hpp"
#include "launch.hpp"
#include "node.hpp"
#include "observer.hpp"
#include "temp_dir.hpp"
#include "tether_link.hpp"

namespace afeis::tether_test {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

inline const std::string kRoot = AFEIS_SOURCE_DIR;
inline constexpr const char* kVehicleAddress = "10.77.0.2";
inline constexpr const char* kTopsideAddress = "10.77.0.1";

// The shipped files the hosts run, relative to the source root: the secure
// sets (docs/security.md), as a field engineer deploys them across a tether,
// or the plain ones.
struct HostFiles {
  bool secure = true;
  std::string vehicle_launch = "deploy/vehicle-secure.yaml";
  std::string topside_launch = "deploy/topside-secure.yaml";
  std::string camera_config = "deploy/config/recognizer-camera.yaml";  // the recognizer's in vehicle_launch
  std::string profiles = "deploy/afeis-profiles.xml";

  static HostFiles plain() {
    HostFiles f;
    f.secure = false;
    f.vehicle_launch = "deploy/vehicle.yaml";
    f.topside_launch = "deploy/topside.yaml";
    return f;
  }
  // The secure sets, or with AFEIS_TETHER_PLAIN set the plain ones
  // (tools/tether_soak.sh --plain, for comparison).
  static HostFiles from_environment() { return std::getenv("AFEIS_TETHER_PLAIN") != nullptr ? plain() : HostFiles{}; }
};

// Runs `argv` (no shell) to its end: exit code (-1: did not run or died by
// a signal) and what it wrote to stdout and stderr.
struct Ran {
  int code = -1;
  std::string out;
};
inline Ran run(const std::vector<std::string>& argv) {
  Ran r;
  // Built before fork: the child of a process with threads may not allocate.
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) return r;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(pipe_fds[1], 1);
    ::dup2(pipe_fds[1], 2);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  char buf[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buf, sizeof buf)) > 0;) r.out.append(buf, static_cast<std::size_t>(n));
  ::close(pipe_fds[0]);
  int status = 0;
  if (pid > 0 && ::waitpid(pid, &status, 0) == pid && WIFEXITED(status)) r.code = WEXITSTATUS(status);
  return r;
}

// ---- Namespaces, and the guard that deletes them when the test is stopped

// What `ip netns delete NAME` does, with async-signal-safe calls only.
inline void delete_netns_raw(const char* name) noexcept {
  char path[96] = "/run/netns/";
  std::size_t n = std::strlen(path);
  for (std::size_t i = 0; name[i] != '\0' && n + 1 < sizeof path; ++i) path[n++] = name[i];
  path[n] = '\0';
  ::umount2(path, MNT_DETACH);
  ::unlink(path);
}

// The namespaces alive in this process, for the signal handler.
class NetnsRegistry {
 public:
  static void add(const std::string& name) {
    install();
    const int i = count_.fetch_add(1);
    if (i >= kMax) return;
    std::strncpy(names_[i], name.c_str(), sizeof names_[i] - 1);
  }
  static void remove(const std::string& name) {
    for (int i = 0; i < std::min(count_.load(), kMax); ++i) {
      if (name == names_[i]) names_[i][0] = '\0';
    }
  }

 private:
  static void install() {
    static bool done = false;
    if (done) return;
    done = true;
    for (int s : {SIGTERM, SIGINT, SIGHUP}) ::signal(s, on_signal);
  }
  // ctest's timeout, Ctrl-C: the namespaces go, then the signal does what
  // it would have done (the services die with us: PR_SET_PDEATHSIG).
  static void on_signal(int sig) {
    for (int i = 0; i < std::min(count_.load(), kMax); ++i) {
      if (names_[i][0] != '\0') delete_netns_raw(names_[i]);
    }
    ::signal(sig, SIG_DFL);
    ::raise(sig);
  }
  static constexpr int kMax = 8;
  static inline char names_[kMax][64] = {};
  static inline std::atomic<int> count_{0};
};

// `afeis-veh-<pid>` and `afeis-top-<pid>` namespaces of processes that no
// longer exist (a run killed by SIGKILL) are deleted; returns their names.
inline std::vector<std::string> delete_stale_namespaces() {
  std::vector<std::string> deleted;
  std::istringstream list(run({"ip", "netns", "list"}).out);
  for (std::string line; std::getline(list, line);) {
    const std::string name = line.substr(0, line.find(' '));
    // No <regex>: GCC 12 warns inside it at -O1 (the sanitizer build).
    std::string digits;
    for (const char* prefix : {"afeis-veh-", "afeis-top-"}) {
      if (name.rfind(prefix, 0) == 0) digits = name.substr(std::strlen(prefix));
    }
    if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;
    if (run({"ip", "netns", "delete", name}).code == 0) deleted.push_back(name);
  }
  return deleted;
}

// A network namespace with its loopback up; deleted with the object.
class Netns {
 public:
  static Result<std::unique_ptr<Netns>> create(const std::string& name) {
    const Ran add = run({"ip", "netns", "add", name});
    if (add.code != 0) return Error{"ip netns add " + name + ": " + add.out};
    std::unique_ptr<Netns> ns(new Netns(name));
    const Ran lo = run({"ip", "-n", name, "link", "set", "lo", "up"});
    if (lo.code != 0) return Error{"ip -n " + name + " link set lo up: " + lo.out};
    return ns;
  }
  ~Netns() {
    run({"ip", "netns", "delete", name_});
    NetnsRegistry::remove(name_);
  }
  Netns(const Netns&) = delete;
  Netns& operator=(const Netns&) = delete;
  const std::string& name() const { return name_; }

 private:
  explicit Netns(std::string name) : name_(std::move(name)) { NetnsRegistry::add(name_); }
  std::string name_;
};

// Moves the calling thread into namespace `name` (threads it starts later
// are born there).
inline Status enter_netns(const std::string& name) {
  const std::string path = "/run/netns/" + name;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Error{"cannot open " + path + ": " + std::strerror(errno)};
  const int rc = ::setns(fd, CLONE_NEWNET);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return Error{"setns " + name + ": " + std::strerror(err)};
  return Status::Ok();
}

// ---- The copies of the shipped files

// The file `path` (relative to the source root) with each `from` replaced by
// its `to`; fails naming the file and the text when a `from` is not in it,
// so a change to the shipped file cannot silently leave the test behind.
inline Result<std::string> adjusted(const std::string& path,
                                    const std::vector<std::pair<std::string, std::string>>& changes) {
  std::ifstream in(kRoot + "/" + path, std::ios::binary);
  if (!in) return Error{path + ": cannot open"};
  std::stringstream buf;
  buf << in.rdbuf();
  std::string text = buf.str();
  for (const auto& [from, to] : changes) {
    const auto at = text.find(from);
    if (at == std::string::npos) {
      return Error{path + ": the tether test's copy replaces '" + from + "', which is not in the file"};
    }
    text.replace(at, from.size(), to);
  }
  return text;
}

// ---- The two hosts

struct TwoHostsOptions {
  int domain = 70;                      // 70-79: the tether tests'
  std::string script;                   // what the synthetic diver signs (recognition/synth/scripts format)
  tether::Impairment impairment;        // the link from the start
  std::uint64_t seed = 1;               // the link's loss
  bool previews = false;                // this test reads camera/preview too (a second web console)
  HostFiles files = HostFiles::from_environment();
};

class TwoHosts {
 public:
  explicit TwoHosts(TwoHostsOptions options) : o_(std::move(options)) {}

  ~TwoHosts() {
    if (launcher_) launcher_->stop(8s);
    if (link_) std::cout << "link: " << tether::describe(link_->stats()) << std::endl;
    if (::testing::Test::HasFailure() || std::getenv("AFEIS_TETHER_VERBOSE") != nullptr) {
      std::cerr << "---- the hosts' output (domain " << o_.domain << ") ----\n" << log() << "----\n";
      if (observer_) {
        for (const auto& line : observer_->summary()) std::cerr << "| " << line << "\n";
      }
    }
  }

  // Makes the namespaces and the link, writes the copies of the launch
  // files, joins the topside host, and starts both hosts. Fails naming the
  // step.
  Status start() {
    if (::geteuid() != 0) {
      return Error{"the tether tests need root (network namespaces, TUN devices); run ctest as root, as CI does"};
    }
    for (const auto& n : delete_stale_namespaces()) std::cout << "deleted the stale namespace " << n << std::endl;
    const std::string pid = std::to_string(::getpid());
    AFEIS_TRY(veh, Netns::create("afeis-veh-" + pid));
    vehicle_ns_ = std::move(*veh);
    AFEIS_TRY(top, Netns::create("afeis-top-" + pid));
    topside_ns_ = std::move(*top);
    AFEIS_TRY(link, tether::TetherLink::open({vehicle_ns_->name(), kVehicleAddress, kTopsideAddress},
                                             {topside_ns_->name(), kTopsideAddress, kVehicleAddress},
                                             o_.impairment, o_.seed));
    link_ = std::move(*link);
    opened_at_ = Clock::now();
    std::cout << "link seed " << o_.seed << std::endl;

    // The vehicle host: the vehicle's launch file with the synthetic diver
    // for the camera and journals here; the topside host: the web console on
    // any free port.
    const std::string script = dir_.write("diver.script", o_.script);
    AFEIS_TRY(camera, adjusted(o_.files.camera_config, {{"camera: bluerov:5600", "camera: synthetic:" + script}}));
    // The diver starts once the interpreter, the console and this test read
    // gesture/frames (and the first two gesture/vocabulary), after a second.
    const std::string camera_file =
        dir_.write("recognizer.yaml", *camera + "wait_for: interpreter, console\nwait_for_readers: 3\nlead_in_s: 1.0\n");
    std::vector<std::pair<std::string, std::string>> vehicle_changes = {
        {"deploy/config/vehicle.yaml]", "deploy/config/vehicle.yaml, --state-dir, " + dir_.file("vehicle-state") + "]"},
        {"deploy/config/interpreter.yaml]",
         "deploy/config/interpreter.yaml, --state-dir, " + dir_.file("vehicle-state") + "]"},
        {o_.files.camera_config, camera_file}};
    std::vector<std::pair<std::string, std::string>> topside_changes;
    if (o_.files.secure) {
      // The deployment's security material, as `afeis security init` makes
      // it, and an identity of its own for this test: role console, so it
      // reads every topic and writes nothing but the ABORT (docs/security.md).
      security_ = dir_.file("security");
      for (const std::vector<std::string>& argv :
           {std::vector<std::string>{AFEIS_BINARY, "security", "init", security_},
            std::vector<std::string>{AFEIS_BINARY, "security", "issue", security_, "--role", "console", "--name",
                                     kTestIdentity}}) {
        const Ran r = run(argv);
        if (r.code != 0) return Error{"afeis security " + argv[1] + " " + security_ + ": " + r.out};
      }
      vehicle_changes.push_back({"security: security", "security: " + security_});
      topside_changes = {{"security: security", "security: " + security_},
                         {"\"127.0.0.1:8443\"", "\"127.0.0.1:0\""},
                         {"security/web/127.0.0.1", security_ + "/web/127.0.0.1"},
                         {"security/web-token", security_ + "/web-token"}};
    } else {
      // The topside's discovery server at its address on this link.
      vehicle_changes.push_back({"192.168.2.1:11811", std::string(kTopsideAddress) + ":11811"});
      topside_changes = {{"\"127.0.0.1:8080\"", "\"127.0.0.1:0\""}};
    }
    AFEIS_TRY(vehicle, adjusted(o_.files.vehicle_launch, vehicle_changes));
    AFEIS_TRY(topside, adjusted(o_.files.topside_launch, topside_changes));
    const std::string vehicle_file = dir_.write("vehicle.yaml", *vehicle);
    const std::string topside_file = dir_.write("topside.yaml", *topside);
    // The shipped profile, as the services load it.
    const std::string profiles_file = kRoot + "/" + o_.files.profiles;

    // This process joins the topside host and discovers like the console:
    // secure with an identity of its own, or plain as a client of the
    // topside's discovery server (id 1).
    AFEIS_CHECK(enter_netns(topside_ns_->name()));
    services::CommonOptions common;
    common.domain = o_.domain;
    common.profiles = profiles_file;
    if (o_.files.secure) {
      AFEIS_TRY(identity, services::security_files(security_, kTestIdentity));
      common.security = *identity;
    } else {
      ::setenv("ROS_DISCOVERY_SERVER", ";127.0.0.1:11811", 1);
    }
    auto node = services::Node::create(common, "tether test");
    ::unsetenv("ROS_DISCOVERY_SERVER");
    if (!node.ok()) return node.error();
    node_ = std::move(*node);
    AFEIS_TRY(obs, services::Observer::create(*node_, o_.previews));
    observer_ = std::move(*obs);
    AFEIS_TRY(abort_out, node_->open_writer(services::topic::kAbort));
    abort_out_ = *abort_out;

    services::LauncherOptions lo;
    lo.output = [this](const std::string& host, const std::string& line, bool) {
      std::lock_guard<std::mutex> lock(mu_);
      lines_.push_back({host, line, Clock::now()});
    };
    lo.events = [this](const std::string& m) {
      std::lock_guard<std::mutex> lock(mu_);
      lines_.push_back({"launch", m, Clock::now()});
    };
    launcher_ = std::make_unique<services::Launcher>(AFEIS_BINARY, services::CommonFlags{}, lo);
    services::LaunchFile f;
    f.services.push_back(host("topside", topside_ns_->name(), topside_file));
    f.services.push_back(host("vehicle", vehicle_ns_->name(), vehicle_file));
    return launcher_->start(f);
  }

  // Polls the test's view of the topics until `done` holds or `timeout`
  // passes; notes when each ack was first seen here.
  bool wait_until(const std::function<bool(const services::Observer&)>& done, std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    for (;;) {
      observer_->poll();
      note_news();
      if (done(*observer_)) return true;
      if (Clock::now() >= end) return false;
      node_->wait(10ms);
    }
  }

  // The first output line of `host` ("vehicle", "topside") containing
  // `text`, waiting up to `timeout` for it (serving the observer
  // meanwhile); nullopt if none came.
  struct Line {
    std::string host, text;
    Clock::time_point at;
  };
  std::optional<Line> wait_line(const std::string& host, const std::string& text, std::chrono::milliseconds timeout,
                                std::size_t skip = 0) {
    std::optional<Line> found;
    wait_until([&](const services::Observer&) {
      found = find_line(host, text, skip);
      return found.has_value();
    }, timeout);
    return found;
  }
  std::optional<Line> find_line(const std::string& host, const std::string& text, std::size_t skip = 0) {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& l : lines_) {
      if (l.host == host && l.text.find(text) != std::string::npos && skip-- == 0) return l;
    }
    return std::nullopt;
  }
  std::vector<Line> lines_with(const std::string& host, const std::string& text) {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<Line> out;
    for (const auto& l : lines_) {
      if (l.host == host && l.text.find(text) != std::string::npos) out.push_back(l);
    }
    return out;
  }
  std::string log() {
    std::lock_guard<std::mutex> lock(mu_);
    std::string out;
    char at[32];
    for (const auto& l : lines_) {  // seconds since the link was opened
      std::snprintf(at, sizeof at, "%7.3f ", std::chrono::duration<double>(l.at - opened_at_).count());
      out += at + ("[" + l.host + "] ") + l.text + "\n";
    }
    return out;
  }

  // Writes an ABORT to every vehicle from the topside on vehicle/abort, as
  // the web console's button does (the console role may write nothing else); returns the sample written (its stamp_ns is the moment).
  Result<msg::Program> abort() {
    msg::Program p;
    const std::int64_t now = services::now_ns();
    last_abort_ms_ = std::max(now / 1'000'000, last_abort_ms_ + 1);  // a vehicle runs an id once
    p.vehicle_id(services::kAllVehicles);
    p.program_id("tether-test/" + std::to_string(last_abort_ms_));
    p.interpreter_id("tether-test");
    p.seq(static_cast<std::uint64_t>(last_abort_ms_));
    p.stamp_ns(now);
    p.kind(msg::PROGRAM_ABORT);
    AFEIS_CHECK(abort_out_->write(p));
    return p;
  }

  // The acks of `program_id` from `vehicle_id` as seen here, in order.
  std::vector<msg::ProgramAck> acks(const std::string& program_id, const std::string& vehicle_id = "vehicle-1") const {
    std::vector<msg::ProgramAck> out;
    auto it = observer_->programs().find(program_id);
    if (it == observer_->programs().end()) return out;
    for (const auto& a : it->second.ack_log) {
      if (a.vehicle_id().to_string() == vehicle_id) out.push_back(a);
    }
    return out;
  }
  // When this process first saw the ack (program, kind) [ns, system clock].
  std::optional<std::int64_t> seen_ns(const std::string& program_id, msg::AckKind kind) const {
    auto it = ack_seen_ns_.find({program_id, kind});
    if (it == ack_seen_ns_.end()) return std::nullopt;
    return it->second;
  }

  // How old each vehicle/status, gesture/frames and camera/preview sample was when this
  // process took it [ms], in arrival order (at most one a poll).
  const std::vector<double>& status_ages_ms() const { return status_age_ms_; }
  const std::vector<double>& preview_ages_ms() const { return preview_age_ms_; }
  const std::vector<double>& frame_ages_ms() const { return frame_age_ms_; }
  // Since the link was opened [s].
  double seconds_up() const { return std::chrono::duration<double>(Clock::now() - opened_at_).count(); }

  tether::TetherLink& link() { return *link_; }
  services::Observer& observer() { return *observer_; }
  const afeis::testing::TempDir& dir() const { return dir_; }
  std::string vehicle_journal() const { return dir_.file("vehicle-state/vehicle-1.programs"); }

 private:
  // `afeis launch FILE` in namespace `ns` with a /dev/shm of its own: a
  // second computer shares no memory with the first.
  services::ServiceSpec host(const std::string& name, const std::string& ns, const std::string& file) const {
    services::ServiceSpec s;
    s.name = name;
    s.exec = {"ip", "netns", "exec", ns, "unshare", "--mount", "sh", "-c",
              "mount -t tmpfs -o size=256m,mode=1777 afeis-shm /dev/shm && exec \"$@\"", name,
              AFEIS_BINARY, "launch", file, "--domain", std::to_string(o_.domain)};
    return s;
  }
  // When acks were first seen; how old each new status and preview was
  // when it was seen (the writer's stamp against this machine's one clock).
  void note_news() {
    const std::int64_t now = services::now_ns();
    for (const auto& [id, pv] : observer_->programs()) {
      for (const auto& a : pv.ack_log) ack_seen_ns_.emplace(std::make_pair(id, a.kind()), now);
    }
    for (const auto& [id, v] : observer_->vehicles()) {
      if (v.status && v.status->stamp_ns() != last_status_ns_[id]) {
        last_status_ns_[id] = v.status->stamp_ns();
        status_age_ms_.push_back(static_cast<double>(now - v.status->stamp_ns()) / 1e6);
      }
    }
    for (const auto& [id, c] : observer_->cameras()) {
      if (c.frame && c.frames != frames_seen_[id]) {
        frames_seen_[id] = c.frames;
        frame_age_ms_.push_back(static_cast<double>(now - c.frame->stamp_ns()) / 1e6);
      }
      if (c.preview && c.previews != previews_seen_[id]) {
        previews_seen_[id] = c.previews;
        preview_age_ms_.push_back(static_cast<double>(now - c.preview->stamp_ns()) / 1e6);
      }
    }
  }

  // The test's own identity in the deployment's security directory.
  static constexpr const char* kTestIdentity = "tether-test";

  TwoHostsOptions o_;
  afeis::testing::TempDir dir_{"tether"};
  std::string security_;  // secure: dir_/security, made by `afeis security init`
  // Destroyed in reverse: the launcher first, the namespaces last.
  std::unique_ptr<Netns> vehicle_ns_, topside_ns_;
  std::unique_ptr<tether::TetherLink> link_;
  std::unique_ptr<services::Node> node_;
  std::unique_ptr<services::Observer> observer_;
  services::Writer<msg::Program>* abort_out_ = nullptr;
  std::unique_ptr<services::Launcher> launcher_;
  std::mutex mu_;
  std::vector<Line> lines_;
  std::map<std::pair<std::string, msg::AckKind>, std::int64_t> ack_seen_ns_;
  std::int64_t last_abort_ms_ = 0;
  Clock::time_point opened_at_;
  std::map<std::string, std::int64_t> last_status_ns_;
  std::map<std::string, std::uint64_t> previews_seen_, frames_seen_;
  std::vector<double> status_age_ms_, preview_age_ms_, frame_age_ms_;
};

}  // namespace afeis::tether_test
