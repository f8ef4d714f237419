// The launcher: starts a named set of services on this host from a YAML
// launch file (deploy/*.yaml, docs/launch.md), prints their output prefixed
// with their names, restarts them per policy and stops them all cleanly.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "afeis/common/result.hpp"

namespace afeis::services {

// What the launcher does when a service's process ends by itself.
enum class RestartPolicy {
  kNever,      // leave it stopped (the default)
  kOnFailure,  // start it again after a non-zero exit code or a death by signal
  kAlways,     // start it again after any exit
};

// How often a service may be restarted automatically before the launcher
// gives up on it: at most `restarts` restarts in any window of `within`. The
// exit that would need one more ends the service's restarts for good.
struct RestartLimit {
  int restarts = 5;                             // [1, 1000]
  std::chrono::milliseconds within{60000};      // [ms] (0.1 s to 1 day)
  // Where it was set, for the give-up message ("f.yaml:9: restart_limit");
  // empty for the default or one set in code.
  std::string origin;
};

// The wait before an automatic restart: `first`, then twice the last one up
// to `max`; a run that lasted `reset_after` or longer starts again at `first`.
struct RestartBackoff {
  std::chrono::milliseconds first{500};         // [ms]
  std::chrono::milliseconds max{8000};          // [ms]
  std::chrono::milliseconds reset_after{10000}; // [ms]
};

// One entry of `services:`. Exactly one of `run` and `exec` is non-empty.
struct ServiceSpec {
  std::string name;               // letters, digits, '-', '_', '.'; unique in the file
  std::vector<std::string> run;   // an afeis subcommand and its arguments
  std::vector<std::string> exec;  // any program (found on PATH without a '/') and its arguments
  std::vector<std::string> after;  // services started before this one (order only, no readiness)
  RestartPolicy restart = RestartPolicy::kNever;
  std::vector<std::pair<std::string, std::string>> env;  // added to the inherited environment
  // Override the file's `restart_limit` and `restart_backoff`.
  std::optional<RestartLimit> restart_limit;
  std::optional<RestartBackoff> restart_backoff;
};

// A parsed launch file.
struct LaunchFile {
  std::string path;                      // for messages; empty when built in code
  std::optional<int> domain;             // `domain:`, the DDS domain id [0, 232]
  std::optional<std::string> profiles;   // `profiles:`, the Fast DDS XML profile file
  std::optional<std::string> log_level;  // `log_level:`
  std::optional<std::string> security;   // `security:`, the DDS Security directory (docs/security.md)
  // `env:`, added to every service's environment; a service's own `env` wins.
  std::vector<std::pair<std::string, std::string>> env;
  // `restart_limit:` and `restart_backoff:` for every service; unset: the
  // LauncherOptions' ones.
  std::optional<RestartLimit> restart_limit;
  std::optional<RestartBackoff> restart_backoff;
  std::vector<ServiceSpec> services;  // in file order
};

// Reads and checks a launch file through afeis::Config. Fails with a message
// naming the file, the line and the key, the Nth service as services[N-1]: a
// file that does not open, YAML syntax, an unknown key or one given twice, a
// key without a value, a service without a name or with a taken one, both or
// neither of run/exec, an `after` naming an unknown service or making a
// cycle, a bad restart value or domain, a restart_limit or restart_backoff
// out of range, a value of the wrong type
// ("launch.yaml:7: unknown key 'services[1].aftr' (known: ...)").
Result<LaunchFile> load_launch_file(const std::string& path);

// The service names in the order start() starts them: every service after
// the ones its `after` names, otherwise in file order. Fails on a duplicate
// or missing name, an unknown `after` entry or a cycle, naming the service
// by its index ("services[0].after[0]: unknown service 'x'").
Result<std::vector<std::string>> start_order(const LaunchFile& file);

// The file with only the services `names` lists (file order kept); `after`
// entries naming a dropped service are dropped too (they only order starts).
// Fails naming the first unknown name.
Result<LaunchFile> select_services(const LaunchFile& file, const std::vector<std::string>& names);

// The common flags every afeis service takes. Given to the Launcher they
// override the launch file's `domain`, `profiles`, `log_level` and `security`.
struct CommonFlags {
  std::optional<int> domain;             // --domain N
  std::optional<std::string> profiles;   // --profiles FILE
  std::optional<std::string> log_level;  // --log-level LEVEL
  std::optional<std::string> security;   // --security DIR
};

// One line a service wrote, without its newline, made safe to print as one
// line of a log: valid UTF-8 is kept (tabs too); every other control
// character (ESC, NUL, ...), U+0085, U+2028 and U+2029 (which some viewers
// take as line breaks) and every byte that is not valid UTF-8 is written as
// \xNN, a carriage return as \r. A line longer than 64 KiB is handed on in
// pieces. Called on the launcher's own thread, one call at a time.
using OutputSink =
    std::function<void(const std::string& service, const std::string& line, bool is_stderr)>;
// One message of the launcher's ("interpreter exited with code 1; restarting
// in 0.5 s"), without a prefix; called from the launcher's thread or from the
// thread that calls stop()/restart(), one call at a time.
using EventSink = std::function<void(const std::string& message)>;

// The default OutputSink: "[service] line" to stdout or stderr; to stderr
// too, after "[launch] cannot write to stdout (...)" the first time, while
// stdout fails.
void print_output(const std::string& service, const std::string& line, bool is_stderr);
// The default EventSink: "[launch] message" to stderr.
void print_event(const std::string& message);

struct LauncherOptions {
  OutputSink output;  // empty: print_output
  EventSink events;   // empty: print_event
  // Restart backoff: the first restart waits `backoff_initial`, each further
  // one twice as long up to `backoff_max`; a run that lasted `stable_after`
  // or longer resets it. A launch file's `restart_backoff` wins.
  std::chrono::milliseconds backoff_initial{500};
  std::chrono::milliseconds backoff_max{8000};
  std::chrono::milliseconds stable_after{10000};
  // The restart limit of a service whose launch file sets none.
  RestartLimit restart_limit;
  // The grace the destructor's stop() gives.
  std::chrono::milliseconds stop_grace{5000};
};

// Runs the services of a launch file as child processes of this one.
//
// Each child runs in its own process group with standard input from
// /dev/null, so Ctrl-C at the terminal reaches the launcher alone, which
// then stops the children in order; signals from the launcher go to the
// child's whole group (a shell script's own children too). Each child gets
// PR_SET_PDEATHSIG(SIGKILL): if the launcher's process dies without
// stopping them, the kernel kills them. Their stdout and stderr are read
// through pipes, line by line, and handed to the OutputSink.
//
// Restarts: a service is restarted per its policy after the backoff, for as
// long as its restart limit allows. The launcher gives up on a service (logs
// why, leaves it stopped, gave_up() turns true, the other services go on)
// when an exit would need more restarts than the limit allows in its window,
// when a restart's program does not execute that often, or at once when a
// `run:` service exits with code 2: an afeis program exits 2 for a bad flag,
// setting or input file, before it starts anything, so it would fail the
// same way every time.
//
// A background thread started by the constructor forks every child (the
// death signal is tied to the thread that forks), reads their output, reaps
// them and restarts them per policy. The host program must not reap these
// children itself (no waitpid(-1), no SIGCHLD set to SIG_IGN). All methods
// are thread-safe; stop() and restart() must not be called from a sink.
class Launcher {
 public:
  // `afeis_binary` is the program `run:` entries start (the caller passes
  // /proc/self/exe resolved, or argv[0]; a name without '/' is looked up on
  // PATH); `flags` override the launch file's common settings.
  explicit Launcher(std::string afeis_binary, CommonFlags flags = {}, LauncherOptions options = {});
  // stop(options.stop_grace): no child outlives the Launcher.
  ~Launcher();
  Launcher(const Launcher&) = delete;
  Launcher& operator=(const Launcher&) = delete;

  // Starts every service of `file` in start_order(). A `run:` entry runs as
  // `<afeis binary> ARGS --domain N --profiles P --log-level L --security D`,
  // each of the four added when set (flags first, then the file) and not already in
  // ARGS; an `exec:` entry runs as written. Each child gets this process's
  // environment (as at start()) plus the file's and its own `env`. Fails, with every service it had
  // started stopped again, on an invalid file, a program that is not found
  // or does not execute, or while services of an earlier start() still run.
  Status start(const LaunchFile& file);

  // Sends SIGINT to every running service (in reverse start order), waits up
  // to `grace` for them all to exit, then sends SIGKILL to the rest and reaps
  // them. Cancels pending restarts. Safe to call twice.
  void stop(std::chrono::milliseconds grace = std::chrono::seconds(5));

  // The names of the services of the last start(), in start order.
  std::vector<std::string> services() const;
  // Whether the service's process is running (false for an unknown name).
  bool running(const std::string& name) const;
  // The running process's id; nullopt when not running.
  std::optional<pid_t> pid(const std::string& name) const;
  // How the last run ended: its exit code, or 128 + the signal that killed
  // it; nullopt while it runs or before it first ended.
  std::optional<int> exit_code(const std::string& name) const;
  // How many times the service was started (restarts included).
  std::size_t starts(const std::string& name) const;
  // Whether any service runs or waits to be restarted (including while a
  // restart is being carried out).
  bool active() const;
  // Whether the launcher gave up restarting the service (see the class
  // comment) since the last start() or restart() of it.
  bool gave_up(const std::string& name) const;

  // Sends `sig` to the service's process group. The exit that follows is
  // handled like any other: restarted if the policy says so. Fails for an
  // unknown name or a service that is not running.
  Status kill(const std::string& name, int sig);
  // Stops the service if it runs (SIGINT, SIGKILL after `grace`) and starts
  // it again now, with a fresh backoff and restart count (also one the
  // launcher gave up on). Fails for an unknown name or when its program does
  // not execute.
  Status restart(const std::string& name, std::chrono::milliseconds grace = std::chrono::seconds(5));

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

// This program's own executable (/proc/self/exe resolved), for Launcher.
Result<std::string> current_executable();

// The exit code of `afeis launch` when it gave up on a service (restart
// limit, or a `run:` service that exited 2), whether it then ended by itself
// or was stopped.
inline constexpr int kExitServiceGaveUp = 3;

// `afeis launch FILE [--domain N] [--profiles FILE] [--log-level L]
// [--only a,b] [--grace S]`: starts the file's services and runs until
// SIGINT, SIGTERM or SIGHUP, then stops them all (a second signal kills them
// at once). It also ends when no service is left running or due to restart.
// Returns kExitServiceGaveUp (3) when it gave up on a
// service along the way; else 2 for bad flags or a bad file (the message
// names file and line), 1 when a service does not start, or when every
// service has ended by itself and one of them failed; 0 when they all ended
// by themselves with exit code 0, or after a stop signal. A stdout that
// cannot be written (a closed pipe: SIGPIPE is ignored; a full disk) does
// not end it: print_output sends the services' stdout lines to stderr then,
// and says so once.
int run_launch(const std::vector<std::string>& args);

}  // namespace afeis::services
