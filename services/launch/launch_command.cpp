// afeis launch FILE: the command around Launcher. Waits for SIGINT, SIGTERM
// or SIGHUP with sigtimedwait (blocked in every thread of the process, so no
// handler runs), then stops the set.
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <iostream>
#include <thread>

#include "afeis/common/flags.hpp"
#include "launch.hpp"

namespace afeis::services {

namespace {

// Blocks the stop signals in the calling thread (and the threads it starts
// later: the launcher's) and ignores SIGPIPE, for its lifetime; then drains
// what arrived and restores the mask and SIGPIPE's disposition.
class SignalScope {
 public:
  SignalScope() {
    sigemptyset(&set_);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set_, sig);
    pthread_sigmask(SIG_BLOCK, &set_, &old_mask_);
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    sigaction(SIGPIPE, &ignore, &old_pipe_);
  }
  ~SignalScope() {
    while (wait(std::chrono::milliseconds(0)) > 0) {
    }
    sigaction(SIGPIPE, &old_pipe_, nullptr);
    pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr);
  }
  SignalScope(const SignalScope&) = delete;
  SignalScope& operator=(const SignalScope&) = delete;

  // The stop signal that arrived within `timeout`, or 0.
  int wait(std::chrono::milliseconds timeout) const {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(timeout.count() / 1000);
    ts.tv_nsec = static_cast<long>(timeout.count() % 1000) * 1000000L;
    const int sig = sigtimedwait(&set_, nullptr, &ts);
    return sig > 0 ? sig : 0;
  }

 private:
  sigset_t set_{};
  sigset_t old_mask_{};
  struct sigaction old_pipe_ {};
};

const char* signal_text(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "a signal";
  }
}

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> names;
  std::string current;
  for (char c : text + ",") {
    if (c == ',') {
      if (!current.empty()) names.push_back(current);
      current.clear();
    } else if (c != ' ') {
      current += c;
    }
  }
  return names;
}

}  // namespace

int run_launch(const std::vector<std::string>& args) {
  Flags flags("afeis launch",
              "FILE [--domain N] [--profiles FILE] [--log-level L] [--security DIR] [--only a,b] [--grace S]",
              "Starts the services a launch file names (deploy/*.yaml) on this host, prints\n"
              "their output line by line prefixed with [name], restarts them per their\n"
              "'restart' policy, and runs until Ctrl-C (SIGINT), SIGTERM or SIGHUP. Then\n"
              "it sends SIGINT to every service, waits --grace seconds and kills what is\n"
              "left (a second Ctrl-C kills at once). --domain, --profiles, --log-level and\n"
              "--security are passed to every 'run:' service, overriding the file's settings.\n"
              "A service is restarted at most 'restart_limit' times in its window (default\n"
              "5 per 60 s); one more exit, or exit code 2 from a 'run:' service (a bad\n"
              "flag or file), and the launcher gives up on it; the others go on.\n"
              "Exit code: 3 when it gave up on a service; else 0 after a stop signal, or\n"
              "when every service ended by itself with code 0; 1 when a service does not\n"
              "start, or when every service ended and one failed; 2 for bad flags or a\n"
              "bad file. See docs/launch.md.");
  flags.value("domain", "N", "DDS domain id for every afeis service (overrides the file's 'domain')")
      .value("profiles", "FILE", "Fast DDS XML profiles for every afeis service")
      .value("log-level", "LEVEL", "log level for every afeis service")
      .value("security", "DIR", "DDS Security directory for every afeis service (overrides 'security'; docs/security.md)")
      .value("only", "a,b", "start only these services (comma-separated names)")
      .value("grace", "S", "seconds a service gets to exit after SIGINT before SIGKILL", "5")
      .positionals("FILE", 1);
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  CommonFlags common;
  if (flags.has("domain")) {
    auto domain = flags.get_int("domain", 0, 232);
    if (!domain.ok()) return flags.usage_error(domain.error().message);
    common.domain = static_cast<int>(domain.value());
  }
  if (flags.has("profiles")) common.profiles = flags.get("profiles");
  if (flags.has("log-level")) common.log_level = flags.get("log-level");
  if (flags.has("security")) common.security = flags.get("security");
  auto grace_s = flags.get_double("grace", 0, 3600);
  if (!grace_s.ok()) return flags.usage_error(grace_s.error().message);
  const auto grace = std::chrono::milliseconds(std::llround(grace_s.value() * 1000));

  auto file = load_launch_file(flags.args().front());
  if (!file.ok()) {
    std::cerr << "afeis launch: " << file.error().message << "\n";
    return kExitUsage;
  }
  if (flags.has("only")) {
    const std::vector<std::string> names = split_names(*flags.get("only"));
    if (names.empty()) return flags.usage_error("--only needs one or more service names");
    auto selected = select_services(file.value(), names);
    if (!selected.ok()) return flags.usage_error("--only: " + selected.error().message);
    file = std::move(selected.value());
  }
  auto exe = current_executable();
  if (!exe.ok()) {
    std::cerr << "afeis launch: " << exe.error().message << "\n";
    return kExitFailed;
  }

  SignalScope signals;  // before the Launcher, so that its thread inherits the mask
  LauncherOptions options;
  options.stop_grace = grace;
  Launcher launcher(exe.value(), common, options);
  if (Status started = launcher.start(file.value()); !started.ok()) {
    std::cerr << "afeis launch: " << started.message() << "\n";
    return kExitFailed;
  }
  // The services the launcher gave up on, for the last message and the exit code.
  auto given_up = [&launcher] {
    std::string names;
    for (const std::string& name : launcher.services()) {
      if (launcher.gave_up(name)) names += (names.empty() ? "" : ", ") + name;
    }
    return names;
  };
  int sig = 0;
  while ((sig = signals.wait(std::chrono::milliseconds(100))) == 0) {
    if (launcher.active()) continue;
    if (const std::string names = given_up(); !names.empty()) {
      print_event("every service has ended; gave up on " + names + " (exit code " +
                  std::to_string(kExitServiceGaveUp) + ")");
      return kExitServiceGaveUp;
    }
    bool all_ok = true;
    for (const std::string& name : launcher.services()) all_ok = all_ok && launcher.exit_code(name) == 0;
    print_event(std::string("every service has ended") + (all_ok ? "" : "; one or more failed"));
    return all_ok ? kExitOk : kExitFailed;
  }
  print_event(std::string("got ") + signal_text(sig) + "; stopping (again to kill at once)");
  std::atomic<bool> stopped{false};
  std::thread stopper([&] {
    launcher.stop(grace);
    stopped = true;
  });
  while (!stopped) {
    if (signals.wait(std::chrono::milliseconds(50)) == 0) continue;
    print_event("killing every service");
    for (const std::string& name : launcher.services()) launcher.kill(name, SIGKILL);
  }
  stopper.join();
  if (const std::string names = given_up(); !names.empty()) {
    print_event("all services stopped; gave up on " + names + " earlier (exit code " +
                std::to_string(kExitServiceGaveUp) + ")");
    return kExitServiceGaveUp;
  }
  print_event("all services stopped");
  return kExitOk;
}

}  // namespace afeis::services
