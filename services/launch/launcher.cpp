// The Launcher: child processes, their output, their exits and restarts. One
// thread (the supervisor) forks every child, reads every pipe and reaps
// every exit; the public methods post work to it or wait for what it does.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <deque>
#include <future>
#include <iostream>
#include <mutex>
#include <thread>

#include "afeis/common/flags.hpp"
#include "launch.hpp"
#include "launch_internal.hpp"

extern char** environ;

#ifndef CLOSE_RANGE_CLOEXEC
#define CLOSE_RANGE_CLOEXEC (1U << 2)
#endif

namespace afeis::services {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr std::size_t kMaxLine = 64 * 1024;  // a longer line without a newline is cut here
constexpr milliseconds kTick{50};           // how often exits are polled without a pidfd
constexpr milliseconds kIdle{1000};         // the supervisor's longest sleep
constexpr milliseconds kKillWait{2000};     // how long stop() waits for SIGKILL to work
constexpr int kChunksPerWake = 16;          // reads of one pipe per wake-up, so none starves

std::mutex& print_mutex() {
  static std::mutex m;
  return m;
}

// 500 ms → "0.5", 8000 ms → "8".
std::string seconds_text(milliseconds ms) {
  const long long total = static_cast<long long>(ms.count());
  std::string text = std::to_string(total / 1000);
  if (const long long frac = total % 1000; frac != 0) {
    std::string f = std::to_string(frac);
    f.insert(0, 3 - f.size(), '0');
    while (f.back() == '0') f.pop_back();
    text += "." + f;
  }
  return text;
}

std::string signal_name(int sig) {
  switch (sig) {
    case SIGHUP: return "SIGHUP";
    case SIGINT: return "SIGINT";
    case SIGQUIT: return "SIGQUIT";
    case SIGILL: return "SIGILL";
    case SIGABRT: return "SIGABRT";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGKILL: return "SIGKILL";
    case SIGSEGV: return "SIGSEGV";
    case SIGPIPE: return "SIGPIPE";
    case SIGALRM: return "SIGALRM";
    case SIGTERM: return "SIGTERM";
    case SIGUSR1: return "SIGUSR1";
    case SIGUSR2: return "SIGUSR2";
    default: return "";
  }
}

// How a process ended, from waitid(): its exit code or the signal that killed it.
struct Ending {
  bool exited;  // false: killed by `value`, a signal
  int value;
};

std::string describe_exit(const std::string& name, Ending end) {
  if (end.exited) return name + " exited with code " + std::to_string(end.value);
  const std::string sig_name = signal_name(end.value);
  return name + " was killed by signal " + std::to_string(end.value) + (sig_name.empty() ? "" : " (" + sig_name + ")");
}

int exit_value(Ending end) { return end.exited ? end.value : 128 + end.value; }

// 1 → "1st", 2 → "2nd", 11 → "11th".
std::string ordinal(std::size_t n) {
  const std::size_t tens = n % 100;
  const char* suffix = "th";
  if (tens < 11 || tens > 13) {
    if (n % 10 == 1) suffix = "st";
    if (n % 10 == 2) suffix = "nd";
    if (n % 10 == 3) suffix = "rd";
  }
  return std::to_string(n) + suffix;
}

// The length of the UTF-8 sequence at `text[i]` when it is a valid encoding
// of a character that prints (not a C1 control, not U+2028/U+2029, which
// some log viewers take as line breaks); 0 otherwise.
std::size_t printable_utf8(const std::string& text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  std::size_t len = 0;
  std::uint32_t cp = 0;
  if (lead >= 0xC2 && lead <= 0xDF) {
    len = 2;
    cp = lead & 0x1Fu;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    len = 3;
    cp = lead & 0x0Fu;
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    len = 4;
    cp = lead & 0x07u;
  } else {
    return 0;
  }
  if (i + len > text.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    if ((byte(i + k) & 0xC0u) != 0x80u) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3Fu);
  }
  const bool overlong = (len == 3 && cp < 0x800) || (len == 4 && cp < 0x10000);
  const bool invalid = overlong || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF);
  const bool breaks_lines = (cp >= 0x80 && cp <= 0x9F) || cp == 0x2028 || cp == 0x2029;
  return invalid || breaks_lines ? 0 : len;
}

// `line` as one printable line (see OutputSink): printable ASCII, tabs and
// valid UTF-8 kept, "\r" for a carriage return, \xNN for any other byte.
std::string printable_line(const std::string& line) {
  static const char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(line.size());
  for (std::size_t i = 0; i < line.size();) {
    const auto c = static_cast<unsigned char>(line[i]);
    if (c >= 0x80) {
      if (const std::size_t len = printable_utf8(line, i); len > 0) {
        out.append(line, i, len);
        i += len;
        continue;
      }
    } else if (c == '\t' || (c >= 0x20 && c != 0x7F)) {
      out += static_cast<char>(c);
      ++i;
      continue;
    } else if (c == '\r') {
      out += "\\r";
      ++i;
      continue;
    }
    out += "\\x";
    out += kHex[c >> 4];
    out += kHex[c & 0x0Fu];
    ++i;
  }
  return out;
}

// Signals the service's process group; the process alone if it left the group.
int signal_service(pid_t pid, int sig) {
  if (::kill(-pid, sig) == 0) return 0;
  return ::kill(pid, sig);
}

bool has_flag(const std::vector<std::string>& args, const std::string& flag) {
  return std::any_of(args.begin(), args.end(),
                     [&](const std::string& a) { return a == flag || a.rfind(flag + "=", 0) == 0; });
}

// The program execve() runs: `program` itself when it has a '/', else the
// first executable file of that name on `path_var`.
std::optional<std::string> find_program(const std::string& program, const std::string& path_var) {
  if (program.find('/') != std::string::npos) return program;
  std::size_t begin = 0;
  while (begin <= path_var.size()) {
    std::size_t end = path_var.find(':', begin);
    if (end == std::string::npos) end = path_var.size();
    std::string dir = path_var.substr(begin, end - begin);
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + program;
    struct stat st {};
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
    begin = end + 1;
  }
  return std::nullopt;
}

// This process's environment with `extra` set on top.
std::vector<std::string> child_environment(const std::vector<std::pair<std::string, std::string>>& extra) {
  std::vector<std::string> env;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string entry(*e);
    const std::string name = entry.substr(0, entry.find('='));
    const bool replaced = std::any_of(extra.begin(), extra.end(), [&](const auto& kv) { return kv.first == name; });
    if (!replaced) env.push_back(entry);
  }
  for (const auto& [name, value] : extra) env.push_back(name + "=" + value);
  return env;
}

std::optional<std::string> env_value(const std::vector<std::string>& env, const std::string& name) {
  for (const std::string& entry : env) {
    if (entry.size() > name.size() && entry.compare(0, name.size(), name) == 0 && entry[name.size()] == '=') {
      return entry.substr(name.size() + 1);
    }
  }
  return std::nullopt;
}

// Moves a descriptor above 0..2 so that the child's dup2 onto 0..2 never
// meets it there (a host with stdin closed hands out fd 0 to pipes).
int above_stdio(int fd) {
  if (fd > 2 || fd < 0) return fd;
  const int moved = ::fcntl(fd, F_DUPFD_CLOEXEC, 3);
  ::close(fd);
  return moved;
}

int open_max() {
  const long m = ::sysconf(_SC_OPEN_MAX);
  return (m <= 0 || m > 65536) ? 65536 : static_cast<int>(m);
}

// In the child between fork and exec: async-signal-safe calls only.
[[noreturn]] void exec_child(const char* program, char* const* argv, char* const* envp, int in, int out,
                             int err, int status, pid_t parent, int max_fd) {
  ::setpgid(0, 0);  // its own group: Ctrl-C at the terminal reaches the launcher only
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // dies with the launcher's thread that forked it
  if (::getppid() != parent) ::_exit(127);  // the launcher died before prctl
  struct sigaction dfl;
  std::memset(&dfl, 0, sizeof dfl);
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  for (int sig = 1; sig < NSIG; ++sig) ::sigaction(sig, &dfl, nullptr);
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);  // run_launch blocks SIGINT; the child must not inherit that
  int e = 0;
  if (::dup2(in, 0) < 0 || ::dup2(out, 1) < 0 || ::dup2(err, 2) < 0) {
    e = errno;
  } else {
#ifdef SYS_close_range
    if (::syscall(SYS_close_range, 3U, ~0U, CLOSE_RANGE_CLOEXEC) != 0)
#endif
    {
      for (int fd = 3; fd < max_fd; ++fd) ::fcntl(fd, F_SETFD, FD_CLOEXEC);
    }
    ::execve(program, argv, envp);
    e = errno;
  }
  ssize_t ignored = ::write(status, &e, sizeof e);
  (void)ignored;
  ::_exit(127);
}

// What execve() gets for one service.
struct Command {
  std::string program;
  std::vector<std::string> argv;
  std::vector<std::string> env;  // "NAME=value", the whole environment
};

struct Service {
  ServiceSpec spec;
  Command command;
  pid_t pid = -1;  // -1 when not running
  int pidfd = -1;  // readable when the process exits; -1 without pidfd_open
  std::optional<int> exit_code;
  std::size_t starts = 0;
  Clock::time_point started_at;
  std::optional<Clock::time_point> restart_at;  // a pending automatic restart, until its process runs
  milliseconds backoff{0};                      // the next automatic restart's delay
  RestartBackoff backoff_policy;
  RestartLimit limit;
  std::deque<Clock::time_point> needed;  // when restarts were needed, within limit.within
  bool held = false;        // stopped by the launcher: no automatic restart
  bool restarting = false;  // restart() is stopping and starting it
  bool gave_up = false;     // no more automatic restarts (restart limit, exit code 2)
};

// One pipe from a child; owned by the supervisor thread.
struct Stream {
  int fd;
  std::string service;
  bool is_stderr;
  std::string buffer;  // a line not yet ended
};

}  // namespace

class Launcher::Impl {
 public:
  Impl(std::string binary, CommonFlags flags, LauncherOptions options)
      : binary_(std::move(binary)), flags_(std::move(flags)), options_(std::move(options)) {
    if (!options_.output) options_.output = print_output;
    if (!options_.events) options_.events = print_event;
    options_.backoff_initial = std::max(options_.backoff_initial, milliseconds(1));
    if (::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0) {
      init_error_ = std::string("cannot create the launcher's wake-up pipe: ") + std::strerror(errno);
      return;
    }
    thread_ = std::thread([this] { loop(); });
  }

  ~Impl() {
    stop(options_.stop_grace);
    if (thread_.joinable()) {
      quit_ = true;
      wake();
      thread_.join();
    }
    for (int fd : wake_) {
      if (fd >= 0) ::close(fd);
    }
  }

  Status start(const LaunchFile& file) {
    if (!init_error_.empty()) return Error{init_error_};
    const std::string where = file.path.empty() ? "" : file.path + ": ";
    auto order = check_services(file);
    if (!order.ok()) return Error{where + order.error().message};
    std::vector<Service> services;
    for (std::size_t i : order.value()) {
      Service s;
      s.spec = file.services[i];
      auto command = command_for(s.spec, file);
      if (!command.ok()) return command.error();
      s.command = std::move(command.value());
      s.backoff_policy = s.spec.restart_backoff.value_or(file.restart_backoff.value_or(
          RestartBackoff{options_.backoff_initial, options_.backoff_max, options_.stable_after}));
      s.backoff_policy.first = std::max(s.backoff_policy.first, milliseconds(1));
      s.backoff_policy.max = std::max(s.backoff_policy.max, s.backoff_policy.first);
      s.backoff = s.backoff_policy.first;
      s.limit = s.spec.restart_limit.value_or(file.restart_limit.value_or(options_.restart_limit));
      s.limit.restarts = std::max(s.limit.restarts, 1);
      if (s.limit.origin.empty()) {
        s.limit.origin = file.path.empty() ? "the default" : "the default; restart_limit in " + file.path + " sets it";
      }
      services.push_back(std::move(s));
    }
    bool replaced = false;
    Status started = on_thread([&]() -> Status {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (const Service& s : services_) {
          if (s.pid > 0 || s.restart_at) {
            return Error{"the services of an earlier start() still run; stop() them first"};
          }
        }
        services_ = std::move(services);
        replaced = true;
      }
      for (std::size_t i = 0; i < services_.size(); ++i) {
        Status s = spawn(i);
        if (!s.ok()) return s;
      }
      return Status::Ok();
    });
    if (!started.ok() && replaced) stop(options_.stop_grace);
    return started;
  }

  void stop(milliseconds grace) {
    std::vector<std::string> signalled;
    on_thread([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      for (Service& s : services_) {
        s.held = true;
        s.restart_at.reset();
      }
      for (auto s = services_.rbegin(); s != services_.rend(); ++s) {
        if (s->pid <= 0) continue;
        signal_service(s->pid, SIGINT);
        signalled.push_back(s->spec.name);
      }
      return Status::Ok();
    });
    if (signalled.empty()) return;
    std::string names;
    for (const std::string& n : signalled) names += (names.empty() ? "" : ", ") + n;
    event("stopping " + names);
    auto all_stopped = [this] {
      return std::none_of(services_.begin(), services_.end(), [](const Service& s) { return s.pid > 0; });
    };
    if (wait_until(Clock::now() + grace, all_stopped)) return;
    std::vector<std::string> killed;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const Service& s : services_) {
        if (s.pid <= 0) continue;
        signal_service(s.pid, SIGKILL);
        killed.push_back(s.spec.name);
      }
    }
    for (const std::string& n : killed) {
      event(n + " did not stop within " + seconds_text(grace) + " s; killing it");
    }
    if (!wait_until(Clock::now() + kKillWait, all_stopped)) {
      std::vector<std::string> stuck;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (const Service& s : services_) {
          if (s.pid > 0) stuck.push_back(s.spec.name + " (pid " + std::to_string(s.pid) + ") did not die after SIGKILL");
        }
      }
      for (const std::string& m : stuck) event(m);
    }
  }

  std::vector<std::string> services() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> names;
    for (const Service& s : services_) names.push_back(s.spec.name);
    return names;
  }

  // Calls `read` with the named service under the lock; `fallback` if unknown.
  template <typename T, typename F>
  T with_service(const std::string& name, T fallback, F read) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Service& s : services_) {
      if (s.spec.name == name) return read(s);
    }
    return fallback;
  }

  bool active() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::any_of(services_.begin(), services_.end(), [](const Service& s) {
      return s.pid > 0 || s.restart_at.has_value() || s.restarting;
    });
  }

  Status kill(const std::string& name, int sig) {
    std::lock_guard<std::mutex> lock(mutex_);  // held while signalling: the pid cannot be reaped and reused
    const Service* s = find(name);
    if (s == nullptr) return Error{"no service '" + name + "'"};
    if (s->pid <= 0) return Error{"service '" + name + "' is not running"};
    if (signal_service(s->pid, sig) != 0) {
      return Error{"cannot signal service '" + name + "': " + std::strerror(errno)};
    }
    return Status::Ok();
  }

  Status restart(const std::string& name, milliseconds grace) {
    if (std::this_thread::get_id() == thread_.get_id()) {
      return Error{"restart() must not be called from an output or event sink"};
    }
    pid_t old = -1;
    Status found = on_thread([&]() -> Status {
      std::lock_guard<std::mutex> lock(mutex_);
      Service* s = find(name);
      if (s == nullptr) return Error{"no service '" + name + "'"};
      s->held = true;
      s->restarting = true;
      s->restart_at.reset();
      if (s->pid > 0) {
        old = s->pid;
        signal_service(s->pid, SIGINT);
      }
      return Status::Ok();
    });
    if (!found.ok()) return found;
    if (old > 0) {
      auto gone = [&] {
        const Service* s = find(name);
        return s == nullptr || s->pid != old;
      };
      if (!wait_until(Clock::now() + grace, gone)) {
        event(name + " did not stop within " + seconds_text(grace) + " s; killing it");
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (const Service* s = find(name); s != nullptr && s->pid == old) signal_service(old, SIGKILL);
        }
        if (!wait_until(Clock::now() + kKillWait, gone)) {
          on_thread([&] {
            std::lock_guard<std::mutex> lock(mutex_);
            if (Service* s = find(name); s != nullptr) s->restarting = false;
            return Status::Ok();
          });
          return Error{"service '" + name + "' (pid " + std::to_string(old) + ") did not die after SIGKILL"};
        }
      }
    }
    return on_thread([&]() -> Status {
      std::size_t index = 0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        Service* s = find(name);
        if (s == nullptr) return Error{"no service '" + name + "'"};
        if (s->pid > 0) {  // started again meanwhile
          s->restarting = false;
          return Status::Ok();
        }
        s->held = false;
        s->gave_up = false;
        s->needed.clear();
        s->backoff = s->backoff_policy.first;
        index = static_cast<std::size_t>(s - services_.data());
      }
      Status started = spawn(index);
      std::lock_guard<std::mutex> lock(mutex_);
      services_[index].restarting = false;
      return started;
    });
  }

 private:
  Service* find(const std::string& name) {
    for (Service& s : services_) {
      if (s.spec.name == name) return &s;
    }
    return nullptr;
  }
  const Service* find(const std::string& name) const { return const_cast<Impl*>(this)->find(name); }

  template <typename Pred>
  bool wait_until(Clock::time_point deadline, Pred pred) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_until(lock, deadline, pred);
  }

  // Messages name programs and paths from the launch file: printable too.
  void event(const std::string& message) {
    std::lock_guard<std::mutex> lock(event_mutex_);
    options_.events(printable_line(message));
  }

  void wake() {
    const char c = 1;
    ssize_t ignored = ::write(wake_[1], &c, 1);
    (void)ignored;
  }

  // Runs `fn` on the supervisor thread and returns its result.
  Status on_thread(std::function<Status()> fn) {
    if (!thread_.joinable() || std::this_thread::get_id() == thread_.get_id()) return fn();
    std::packaged_task<Status()> task(std::move(fn));
    std::future<Status> result = task.get_future();
    {
      std::lock_guard<std::mutex> lock(task_mutex_);
      tasks_.push_back(std::move(task));
    }
    wake();
    return result.get();
  }

  Result<Command> command_for(const ServiceSpec& spec, const LaunchFile& file) const {
    Command c;
    std::vector<std::pair<std::string, std::string>> extra = file.env;
    for (const auto& kv : spec.env) {
      extra.erase(std::remove_if(extra.begin(), extra.end(), [&](const auto& e) { return e.first == kv.first; }),
                  extra.end());
      extra.push_back(kv);
    }
    c.env = child_environment(extra);
    const std::string path_var = env_value(c.env, "PATH").value_or("/usr/local/bin:/usr/bin:/bin");
    if (!spec.run.empty()) {
      if (binary_.empty()) return Error{"service '" + spec.name + "': no afeis program to run"};
      auto program = find_program(binary_, path_var);
      if (!program) return Error{"service '" + spec.name + "': the afeis program '" + binary_ + "' is not on PATH"};
      c.program = *program;
      c.argv.push_back(binary_);
      c.argv.insert(c.argv.end(), spec.run.begin(), spec.run.end());
      const std::optional<int> domain = flags_.domain ? flags_.domain : file.domain;
      const std::optional<std::string> profiles = flags_.profiles ? flags_.profiles : file.profiles;
      const std::optional<std::string> log_level = flags_.log_level ? flags_.log_level : file.log_level;
      const std::optional<std::string> security = flags_.security ? flags_.security : file.security;
      if (domain && !has_flag(spec.run, "--domain")) c.argv.insert(c.argv.end(), {"--domain", std::to_string(*domain)});
      if (profiles && !has_flag(spec.run, "--profiles")) c.argv.insert(c.argv.end(), {"--profiles", *profiles});
      if (log_level && !has_flag(spec.run, "--log-level")) c.argv.insert(c.argv.end(), {"--log-level", *log_level});
      if (security && !has_flag(spec.run, "--security")) c.argv.insert(c.argv.end(), {"--security", *security});
    } else {
      auto program = find_program(spec.exec.front(), path_var);
      if (!program) return Error{"service '" + spec.name + "': program '" + spec.exec.front() + "' is not on PATH"};
      c.program = *program;
      c.argv = spec.exec;
    }
    return c;
  }

  // Forks and execs services_[index]; on the supervisor thread only. Returns
  // once exec has happened (or failed: then the error names the program).
  Status spawn(std::size_t index) {
    Command cmd;
    std::string name;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      cmd = services_[index].command;
      name = services_[index].spec.name;
    }
    std::vector<char*> argv, envp;
    for (std::string& a : cmd.argv) argv.push_back(a.data());
    argv.push_back(nullptr);
    for (std::string& e : cmd.env) envp.push_back(e.data());
    envp.push_back(nullptr);

    int out[2] = {-1, -1}, err[2] = {-1, -1}, status[2] = {-1, -1};
    const int in = above_stdio(::open("/dev/null", O_RDONLY | O_CLOEXEC));
    auto close_all = [&] {
      for (int fd : {out[0], out[1], err[0], err[1], status[0], status[1], in}) {
        if (fd >= 0) ::close(fd);
      }
    };
    if (in < 0 || ::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0 || ::pipe2(status, O_CLOEXEC) != 0) {
      const std::string why = std::strerror(errno);
      close_all();
      return Error{"service '" + name + "': cannot create pipes: " + why};
    }
    for (int* fd : {&out[0], &out[1], &err[0], &err[1], &status[0], &status[1]}) *fd = above_stdio(*fd);
    const pid_t parent = ::getpid();
    const int max_fd = open_max();
    const pid_t pid = ::fork();
    if (pid == 0) {
      exec_child(cmd.program.c_str(), argv.data(), envp.data(), in, out[1], err[1], status[1], parent, max_fd);
    }
    const int fork_errno = errno;
    for (int* fd : {&out[1], &err[1], &status[1]}) {
      ::close(*fd);
      *fd = -1;
    }
    if (pid < 0) {
      close_all();
      return Error{"service '" + name + "': cannot fork: " + std::strerror(fork_errno)};
    }
    int child_errno = 0;
    ssize_t n = 0;
    do {
      n = ::read(status[0], &child_errno, sizeof child_errno);
    } while (n < 0 && errno == EINTR);
    if (n == static_cast<ssize_t>(sizeof child_errno)) {
      while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
      }
      close_all();
      return Error{"service '" + name + "': cannot run '" + cmd.program + "': " + std::strerror(child_errno)};
    }
    ::close(status[0]);
    ::close(in);
    for (int fd : {out[0], err[0]}) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    streams_.push_back(Stream{out[0], name, false, {}});
    streams_.push_back(Stream{err[0], name, true, {}});
#ifdef SYS_pidfd_open
    const int pidfd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
#else
    const int pidfd = -1;
#endif
    {
      std::lock_guard<std::mutex> lock(mutex_);
      Service& s = services_[index];
      s.pid = pid;
      s.pidfd = pidfd >= 0 ? above_stdio(pidfd) : -1;  // pidfd_open sets close-on-exec itself
      ++s.starts;
      s.started_at = Clock::now();
      s.exit_code.reset();
      s.restart_at.reset();
    }
    changed_.notify_all();
    event("started " + name + " (pid " + std::to_string(pid) + ")");
    return Status::Ok();
  }

  // Hands complete lines of `s` to the sink, made printable; all of it
  // when `flush`. A line longer than kMaxLine is handed on in pieces, each
  // cut before a UTF-8 character rather than inside one.
  void emit_lines(Stream& s, bool flush) {
    std::size_t begin = 0;
    for (std::size_t nl; (nl = s.buffer.find('\n', begin)) != std::string::npos; begin = nl + 1) {
      std::size_t end = nl;
      if (end > begin && s.buffer[end - 1] == '\r') --end;
      options_.output(s.service, printable_line(s.buffer.substr(begin, end - begin)), s.is_stderr);
    }
    s.buffer.erase(0, begin);
    while (s.buffer.size() >= kMaxLine) {
      std::size_t cut = kMaxLine;
      for (std::size_t back = 0; back < 3 && (static_cast<unsigned char>(s.buffer[cut]) & 0xC0u) == 0x80u; ++back) {
        --cut;
      }
      options_.output(s.service, printable_line(s.buffer.substr(0, cut)), s.is_stderr);
      s.buffer.erase(0, cut);
    }
    if (flush && !s.buffer.empty()) {
      options_.output(s.service, printable_line(s.buffer), s.is_stderr);
      s.buffer.clear();
    }
  }

  // Reads what the pipe holds (up to `chunks` reads); closes it at EOF.
  void read_stream(Stream& s, int chunks) {
    char buf[4096];
    for (int k = 0; k < chunks && s.fd >= 0; ++k) {
      const ssize_t n = ::read(s.fd, buf, sizeof buf);
      if (n > 0) {
        s.buffer.append(buf, static_cast<std::size_t>(n));
        emit_lines(s, false);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
      emit_lines(s, true);
      ::close(s.fd);
      s.fd = -1;
    }
  }

  void remove_closed_streams() {
    streams_.erase(std::remove_if(streams_.begin(), streams_.end(), [](const Stream& s) { return s.fd < 0; }),
                   streams_.end());
  }

  // Reaps the services that exited. What a watcher sees comes in this
  // order: the output the process wrote, the event saying how it ended (and
  // whether it restarts), then running() false and exit_code() set.
  void sweep() {
    std::vector<std::pair<std::size_t, pid_t>> live;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (std::size_t i = 0; i < services_.size(); ++i) {
        if (services_[i].pid > 0) live.emplace_back(i, services_[i].pid);
      }
    }
    for (const auto& [i, pid] : live) {
      siginfo_t info;
      std::memset(&info, 0, sizeof info);
      // WNOWAIT: it stays a zombie, so neither its pid nor its group id can be reused yet.
      if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid == 0) {
        continue;
      }
      const Ending end{info.si_code == CLD_EXITED, info.si_status};
      ::kill(-pid, SIGKILL);  // whatever the service left behind in its group
      const std::string& name = services_[i].spec.name;
      for (Stream& s : streams_) {
        if (s.service == name) read_stream(s, 256);
      }
      remove_closed_streams();
      std::string message = describe_exit(name, end);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        Service& s = services_[i];
        const bool failed = !(end.exited && end.value == 0);
        const bool again = !s.held && (s.spec.restart == RestartPolicy::kAlways ||
                                       (s.spec.restart == RestartPolicy::kOnFailure && failed));
        const bool will_not_start = !s.spec.run.empty() && end.exited && end.value == kExitUsage;
        if (again) message += restart_or_give_up(s, will_not_start, " ");
      }
      event(message);
      while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        Service& s = services_[i];
        s.pid = -1;
        if (s.pidfd >= 0) ::close(s.pidfd);
        s.pidfd = -1;
        s.exit_code = exit_value(end);
      }
      changed_.notify_all();
    }
  }

  // For a service whose policy asks for a restart (after an exit, or after
  // a restart whose program did not execute): schedules it, or gives up on
  // the service when `will_not_start` or when this is one more than its
  // restart limit allows in the window. Returns what to add to the message
  // about the exit; `space` goes before " for the Nth time". Called with
  // mutex_ held.
  std::string restart_or_give_up(Service& s, bool will_not_start, const std::string& space) {
    if (will_not_start) {
      s.gave_up = true;
      s.restart_at.reset();
      return "; giving up: an afeis program exits " + std::to_string(kExitUsage) +
             " for a bad flag, setting or input file (its output above says which), so every restart would fail "
             "the same way";
    }
    const Clock::time_point now = Clock::now();
    while (!s.needed.empty() && now - s.needed.front() >= s.limit.within) s.needed.pop_front();
    s.needed.push_back(now);
    if (s.needed.size() > static_cast<std::size_t>(s.limit.restarts)) {
      s.gave_up = true;
      s.restart_at.reset();
      const std::string window = seconds_text(s.limit.within) + " s";
      return space + "for the " + ordinal(s.needed.size()) + " time within " + window +
             "; giving up: restart limit " + std::to_string(s.limit.restarts) + " per " + window + " (" +
             s.limit.origin + ")";
    }
    return "; restarting in " + schedule_restart(s) + " s";
  }

  // Sets the service's next restart time; returns the delay as text.
  // Called with mutex_ held.
  std::string schedule_restart(Service& s) {
    const Clock::time_point now = Clock::now();
    if (now - s.started_at >= s.backoff_policy.reset_after) s.backoff = s.backoff_policy.first;
    const milliseconds delay = s.backoff;
    s.restart_at = now + delay;
    s.backoff = std::min(delay * 2, s.backoff_policy.max);
    return seconds_text(delay);
  }

  void fire_restarts() {
    std::vector<std::size_t> due;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const Clock::time_point now = Clock::now();
      for (std::size_t i = 0; i < services_.size(); ++i) {
        Service& s = services_[i];
        // restart_at stays set until spawn() has a process: active() must
        // not read false in between (`afeis launch` would end).
        if (s.restart_at && *s.restart_at <= now && !s.held && s.pid <= 0) due.push_back(i);
      }
    }
    for (std::size_t i : due) {
      Status started = spawn(i);
      if (started.ok()) continue;
      std::string message;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        message = started.message() + restart_or_give_up(services_[i], false, ", ");
      }
      changed_.notify_all();
      event(message);
    }
  }

  void run_tasks() {
    for (;;) {
      std::packaged_task<Status()> task;
      {
        std::lock_guard<std::mutex> lock(task_mutex_);
        if (tasks_.empty()) return;
        task = std::move(tasks_.front());
        tasks_.pop_front();
      }
      task();
    }
  }

  void loop() {
    for (;;) {
      run_tasks();
      if (quit_) break;
      std::vector<pollfd> fds;
      fds.push_back(pollfd{wake_[0], POLLIN, 0});
      for (const Stream& s : streams_) fds.push_back(pollfd{s.fd, POLLIN, 0});
      milliseconds timeout = kIdle;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        const Clock::time_point now = Clock::now();
        for (const Service& s : services_) {
          if (s.pid > 0 && s.pidfd >= 0) fds.push_back(pollfd{s.pidfd, POLLIN, 0});
          if (s.pid > 0 && s.pidfd < 0) timeout = std::min(timeout, kTick);
          if (s.restart_at) {
            const auto left = std::chrono::ceil<milliseconds>(*s.restart_at - now);
            timeout = std::min(timeout, std::max(left, milliseconds(0)));
          }
        }
      }
      ::poll(fds.data(), static_cast<nfds_t>(fds.size()), static_cast<int>(timeout.count()));
      if (fds[0].revents != 0) {
        char buf[64];
        while (::read(wake_[0], buf, sizeof buf) > 0) {
        }
      }
      for (std::size_t k = 0; k < streams_.size(); ++k) {
        if (fds[k + 1].revents != 0) read_stream(streams_[k], kChunksPerWake);
      }
      remove_closed_streams();
      sweep();
      fire_restarts();
    }
    for (Stream& s : streams_) {
      read_stream(s, 256);
      if (s.fd >= 0) {
        emit_lines(s, true);
        ::close(s.fd);
      }
    }
    streams_.clear();
  }

  const std::string binary_;
  const CommonFlags flags_;
  LauncherOptions options_;
  std::string init_error_;

  mutable std::mutex mutex_;  // guards services_; written on the supervisor thread only
  std::condition_variable changed_;
  std::vector<Service> services_;  // in start order

  std::mutex event_mutex_;  // one event sink call at a time

  std::mutex task_mutex_;
  std::deque<std::packaged_task<Status()>> tasks_;
  int wake_[2] = {-1, -1};
  std::atomic<bool> quit_{false};
  std::vector<Stream> streams_;  // supervisor thread only
  std::thread thread_;
};

void print_output(const std::string& service, const std::string& line, bool is_stderr) {
  std::lock_guard<std::mutex> lock(print_mutex());
  // Whether the last write to stdout failed; under print_mutex().
  static bool stdout_failed = false;
  if (!is_stderr) {
    // A closed pipe (the reader of `afeis launch | ...` has gone: EPIPE, with
    // SIGPIPE ignored by run_launch) or a full disk must neither end the
    // launcher nor lose the line: it goes to stderr, and the first time says why.
    std::cout.clear();
    errno = 0;
    std::cout << "[" << service << "] " << line << std::endl;
    if (std::cout) {
      stdout_failed = false;
      return;
    }
    const int error = errno;
    if (!stdout_failed) {
      std::cerr << "[launch] cannot write to stdout (" << (error != 0 ? std::strerror(error) : "write failed")
                << "); the services' stdout lines go to stderr until it works again" << std::endl;
    }
    stdout_failed = true;
  }
  std::cerr << "[" << service << "] " << line << std::endl;
}

void print_event(const std::string& message) {
  std::lock_guard<std::mutex> lock(print_mutex());
  std::cerr << "[launch] " << message << std::endl;
}

Launcher::Launcher(std::string afeis_binary, CommonFlags flags, LauncherOptions options)
    : impl_(std::make_unique<Impl>(std::move(afeis_binary), std::move(flags), std::move(options))) {}

Launcher::~Launcher() = default;

Status Launcher::start(const LaunchFile& file) { return impl_->start(file); }

void Launcher::stop(std::chrono::milliseconds grace) { impl_->stop(grace); }

std::vector<std::string> Launcher::services() const { return impl_->services(); }

bool Launcher::running(const std::string& name) const {
  return impl_->with_service(name, false, [](const Service& s) { return s.pid > 0; });
}

std::optional<pid_t> Launcher::pid(const std::string& name) const {
  return impl_->with_service(name, std::optional<pid_t>(), [](const Service& s) {
    return s.pid > 0 ? std::optional<pid_t>(s.pid) : std::nullopt;
  });
}

std::optional<int> Launcher::exit_code(const std::string& name) const {
  return impl_->with_service(name, std::optional<int>(), [](const Service& s) { return s.exit_code; });
}

std::size_t Launcher::starts(const std::string& name) const {
  return impl_->with_service(name, std::size_t{0}, [](const Service& s) { return s.starts; });
}

bool Launcher::active() const { return impl_->active(); }

bool Launcher::gave_up(const std::string& name) const {
  return impl_->with_service(name, false, [](const Service& s) { return s.gave_up; });
}

Status Launcher::kill(const std::string& name, int sig) { return impl_->kill(name, sig); }

Status Launcher::restart(const std::string& name, std::chrono::milliseconds grace) {
  return impl_->restart(name, grace);
}

Result<std::string> current_executable() {
  std::string buf(4096, '\0');
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size());
  if (n <= 0 || static_cast<std::size_t>(n) >= buf.size()) {
    return Error{std::string("cannot resolve /proc/self/exe: ") + (n < 0 ? std::strerror(errno) : "too long")};
  }
  buf.resize(static_cast<std::size_t>(n));
  return buf;
}

}  // namespace afeis::services
