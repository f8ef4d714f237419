// fault_soak: kill -9 a service of the real system at a random moment while
// the synthetic diver programs the vehicle — a uniform moment, one while the
// vehicle runs a program, or one while a statement is half signed — let the
// launcher restart it, and check from the services' own records that nothing
// was lost or done twice (docs/faults.md, "The fault soak"). One trial per
// kill; tables of counts per killed service and per aim at the end; exit 1 on
// any loss, duplicate or wrong program, 2 for bad flags.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "afeis/common/flags.hpp"
#include "afeis/interpreter/interpreter.hpp"
#include "afeis/interpreter/keymap.hpp"
#include "afeis/synth/script.hpp"
#include "captured_launch.hpp"
#include "convert.hpp"
#include "launch.hpp"
#include "node.hpp"
#include "observer.hpp"
#include "signal_journal.hpp"

namespace afeis::services {
namespace {

namespace ip = afeis::interpreter;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

const char* const kVehicle = "sim-1";
const std::vector<std::string> kServices = {"recognizer", "interpreter", "vehicle"};

// Where a trial's kill is aimed. kUniform: a uniform moment of the script's
// length plus 4 s. kRunning: when the vehicle's status says it is executing
// a program, at a command index drawn from that program's. kSigning: when
// the interpreter's state holds a statement in progress of at least 1 to 3
// signals, a moment before the next one.
enum class Aim { kUniform, kRunning, kSigning };
const char* const kAimNames[] = {"uniform", "running", "signing"};

struct Options {
  int trials = 50;
  std::uint64_t seed = 1;
  int domain = 50;
  std::string script = "tools/fault_soak/calls.script";
  std::string keymaps = "keymaps/field";
  std::vector<std::string> kill;  // the services to choose from
  std::string aim = "mixed";       // any (= uniform), running, signing, mixed
  std::string afeis;
  bool verbose = false;
};

// The complete lines of a journal file (a torn last line is no line).
std::vector<std::string> complete_lines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::vector<std::string> out;
  std::size_t begin = 0;
  for (std::size_t nl = text.find('\n'); nl != std::string::npos; nl = text.find('\n', begin)) {
    out.push_back(text.substr(begin, nl - begin));
    begin = nl + 1;
  }
  return out;
}

// What the interpreter's journal says the diver did: the programs it sent
// (by sequence number), the ones whose last signal was refused, and the
// functions defined. Replayed here through the AFEIS library itself, apart
// from the service's own restore, as a second reading of the same record.
struct Signed {
  std::map<std::uint64_t, std::string> sent;  // seq → describe(program)
  int refused = 0;                            // completed, not sent (no vehicle, ...)
  std::map<int, std::vector<std::string>> functions;
  std::vector<std::string> unreadable;
};

Signed replay(const std::string& path, const ip::KeymapSet& keymaps) {
  Signed out;
  ip::Interpreter interp(keymaps);
  std::optional<std::string> unnamed;  // a program an old "program SEQ" line may name
  for (const std::string& line : complete_lines(path)) {
    auto entry = parse_signal_journal_line(line);
    if (!entry.ok()) {
      out.unreadable.push_back(entry.error().message);
      continue;
    }
    if (const auto* s = std::get_if<SignalEntry>(&*entry)) {
      interp.tick(s->t_ms);
      std::optional<std::string> program;
      for (const auto& e : interp.feed(s->gesture, s->t_ms).events) {
        if (e.kind == ip::Event::Kind::kProgram) program = describe(e.program);
        if (e.kind == ip::Event::Kind::kAbort) program = "ABORT";
      }
      unnamed.reset();
      if (program && s->program_seq > 0) out.sent[s->program_seq] = *program;
      else if (program) unnamed = program, ++out.refused;
    } else if (unnamed) {
      out.sent[std::get<ProgramEntry>(*entry).seq] = *unnamed;
      --out.refused;
      unnamed.reset();
    }
  }
  for (const auto& [slot, fn] : interp.functions()) out.functions[slot] = fn.source;
  return out;
}

// What the vehicle's journal holds: per program id, its "accepted" and "done" lines.
struct VehicleRecord {
  std::map<std::string, int> accepted, done;
};

VehicleRecord read_vehicle_journal(const std::string& path) {
  VehicleRecord r;
  for (const std::string& line : complete_lines(path)) {
    const std::size_t sp = line.find(' ');
    if (sp == std::string::npos) continue;
    const std::string word = line.substr(0, sp), id = line.substr(sp + 1);
    if (word == "accepted") ++r.accepted[id];
    if (word == "done") ++r.done[id];
  }
  return r;
}

// The counts of one trial, and of all trials that killed one service.
struct Counts {
  int trials = 0;
  int completed = 0;    // programs the diver completed (the journal's replay): executed + interrupted + refused + lost
  int executed = 0;     // ... accepted once by the vehicle and run to their end
  int interrupted = 0;  // ... accepted once, then stopped by a kill of the vehicle (acked ABORTED)
  int refused = 0;      // completed by the diver, refused by the interpreter (no vehicle alive)
  int lost = 0;         // sent, never accepted by the vehicle or never finished: skipped
  int duplicated = 0;   // accepted twice, or a program nobody signed, or the sim did more
  int wrong = 0;        // the vehicle got other commands than those signed
  int definitions_lost = 0;
  int ack_lost = 0;     // interrupted, but its ABORTED ack never came (the diver is not told)
  int missed = 0;       // aimed trials whose aim never came (killed at the window's end)
  void add(const Counts& c) {
    trials += c.trials, completed += c.completed, executed += c.executed, interrupted += c.interrupted;
    refused += c.refused, lost += c.lost, duplicated += c.duplicated, wrong += c.wrong;
    definitions_lost += c.definitions_lost, ack_lost += c.ack_lost, missed += c.missed;
  }
  bool bad() const { return lost + duplicated + wrong + definitions_lost + ack_lost > 0; }
};

class Trial {
 public:
  Trial(const Options& o, int number, std::mt19937_64& rng, Aim aim, std::string killed)
      : o_(o), number_(number), rng_(rng), aim_(aim), killed_(std::move(killed)) {}

  // Runs the trial: returns its counts; `problems` gets a line per fault.
  Counts run(std::vector<std::string>* problems) {
    dir_ = fs::temp_directory_path() / ("afeis_fault_soak_" + std::to_string(getpid()) + "_" + std::to_string(number_));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::size_t before = problems->size();
    Counts c = run_in_dir(problems);
    if (problems->size() > before || o_.verbose) {
      std::cerr << "---- trial " << number_ << " output ----\n" << log_ << "---- state kept in " << dir_.string() << "\n";
    } else {
      fs::remove_all(dir_);
    }
    return c;
  }

  const std::string& killed() const { return killed_; }
  const std::string& moment() const { return moment_; }

 private:
  Counts run_in_dir(std::vector<std::string>* problems) {
    auto problem = [&](const std::string& p) { problems->push_back("trial " + std::to_string(number_) + ": " + p); };
    Counts c;
    c.trials = 1;
    CommonOptions common;
    common.domain = o_.domain;
    common.profiles = "deploy/afeis-profiles.xml";
    auto node = Node::create(common, "fault soak");
    if (!node.ok()) {
      problem(node.error().message);
      ++c.lost;
      return c;
    }
    auto observer = Observer::create(**node);
    if (!observer.ok()) {
      problem(observer.error().message);
      ++c.lost;
      return c;
    }
    Observer& obs = **observer;
    afeis::testing::CapturedLaunch captured(o_.afeis, o_.domain, common.profiles);
    Launcher& launcher = captured.launcher();
    // The output is kept for the report on every way out of this function.
    struct KeepLog {
      afeis::testing::CapturedLaunch& from;
      std::string& to;
      ~KeepLog() { to = from.log(); }
    } keep{captured, log_};
    auto started = captured.start(launch_file());
    if (!started.ok()) {
      problem(started.message());
      ++c.lost;
      return c;
    }
    auto poll_until = [&](const std::function<bool()>& done, std::chrono::milliseconds timeout) {
      const auto end = Clock::now() + timeout;
      while (Clock::now() < end) {
        obs.poll();
        note_functions(obs);
        if (done()) return true;
        (*node)->wait(50ms);
      }
      return false;
    };

    // The script starts when the recognizer sees its readers: its first frame.
    if (!poll_until([&] { return obs.frames() > 0; }, 60s)) {
      problem("no frame from the recognizer within 60 s");
      ++c.lost;
      return c;
    }
    const auto first_frame = Clock::now();
    const bool hit = wait_for_aim(obs, poll_until);
    if (!hit) ++c.missed;
    moment_ = describe_moment(obs, std::chrono::duration<double>(Clock::now() - first_frame).count());
    if (!hit) moment_ += " (the aim never came: killed at the window's end)";
    const std::string interp_journal = (dir_ / "interpreter.signals").string();
    const std::string vehicle_journal = (dir_ / (std::string(kVehicle) + ".programs")).string();
    if (auto st = launcher.kill(killed_, SIGKILL); !st.ok()) {
      // The recognizer ends with its script: a moment after that kills nothing.
      moment_ += " (" + killed_ + " had ended: nothing killed)";
      killed_ = "none";
    } else if (killed_ == "vehicle") {
      // What the kill interrupted: accepted and not done in the dead
      // vehicle's journal (read 0.1 s after the kill, before the restart's
      // backoff of 0.2 s is over).
      poll_until([] { return false; }, 100ms);
      const VehicleRecord at_kill = read_vehicle_journal(vehicle_journal);
      for (const auto& [id, n] : at_kill.accepted) {
        if (at_kill.done.count(id) == 0) interrupted_at_kill_.insert(id);
      }
    }
    // Done when the diver has finished (the recognizer ends at the script's
    // end, after any restart), every program sent has an end (an ack or the
    // vehicle's journal; the ABORTED ack for those the kill interrupted) and
    // the vehicle is idle.
    const bool quiet = poll_until([&] {
      if (launcher.running("recognizer") || launcher.exit_code("recognizer") != 0) return false;
      if (!launcher.running("interpreter") || !launcher.running("vehicle")) return false;
      auto st = obs.interpreters().find("interpreter");
      auto v = obs.vehicles().find(kVehicle);
      if (st == obs.interpreters().end() || v == obs.vehicles().end() || !v->second.status) return false;
      if (v->second.status->mode() == msg::MODE_EXECUTING) return false;
      const VehicleRecord rec = read_vehicle_journal(vehicle_journal);
      for (std::uint64_t seq = 1; seq <= st->second.programs_sent(); ++seq) {
        const std::string id = "interpreter/" + std::to_string(seq);
        if (rec.done.count(id) == 0 && !ended(obs, id)) return false;
      }
      for (const auto& id : interrupted_at_kill_) {
        if (!ended(obs, id)) return false;
      }
      return true;
    }, 120s);
    if (!quiet) problem("the system did not settle within 120 s of the kill (" + killed_ + " " + moment_ + ")");
    obs.poll();
    note_functions(obs);
    std::map<int, std::vector<std::string>> final_functions;
    if (auto st = obs.interpreters().find("interpreter"); st != obs.interpreters().end()) {
      for (const auto& fn : st->second.functions()) {
        std::vector<std::string> source;
        for (const auto& g : fn.source()) source.push_back(g.to_string());
        final_functions[fn.slot()] = source;
      }
    }
    std::optional<msg::VehicleStatus> status;
    if (auto v = obs.vehicles().find(kVehicle); v != obs.vehicles().end()) status = v->second.status;
    captured.stop();
    check(obs, replay(interp_journal, keymaps_), read_vehicle_journal(vehicle_journal), final_functions, status, c,
          problem);
    return c;
  }

  // Waits for the moment of the kill; false when an aimed moment did not
  // come within the window (the kill then comes at its end).
  template <typename PollUntil>
  bool wait_for_aim(const Observer& obs, PollUntil& poll_until) {
    const auto window = std::chrono::milliseconds(static_cast<int>(window_s_ * 1000));
    if (aim_ == Aim::kUniform) {
      const double at_s = std::uniform_real_distribution<double>(0.0, window_s_)(rng_);
      poll_until([] { return false; }, std::chrono::milliseconds(static_cast<int>(at_s * 1000)));
      return true;
    }
    if (aim_ == Aim::kRunning) {
      // A fraction of the program: its command is the first whose index is
      // at least that fraction of the program's length (status every 50 ms;
      // one older than 100 ms, from a vehicle starved of CPU, may be about
      // a command already done).
      const double fraction = std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
      return poll_until([&] {
        auto v = obs.vehicles().find(kVehicle);
        if (v == obs.vehicles().end() || !v->second.status) return false;
        const auto& s = *v->second.status;
        if (s.mode() != msg::MODE_EXECUTING || now_ns() - s.stamp_ns() > 100000000) return false;
        auto p = obs.programs().find(s.program_id().to_string());
        const std::size_t n = p == obs.programs().end() ? 1 : std::max<std::size_t>(1, p->second.program.commands().size());
        return s.command_index() >= static_cast<int>(fraction * static_cast<double>(n));
      }, window);
    }
    const std::size_t signals = std::uniform_int_distribution<std::size_t>(1, 3)(rng_);
    const int delay_ms = std::uniform_int_distribution<int>(0, 500)(rng_);
    const bool hit = poll_until([&] {
      auto st = obs.interpreters().find("interpreter");
      return st != obs.interpreters().end() && st->second.pending().size() >= signals;
    }, window);
    // Within the gesture after it (a signal is held 0.6 s and more).
    if (hit) poll_until([] { return false; }, std::chrono::milliseconds(delay_ms));
    return hit;
  }

  void check(const Observer& obs, const Signed& signed_, const VehicleRecord& rec,
             const std::map<int, std::vector<std::string>>& final_functions,
             const std::optional<msg::VehicleStatus>& status, Counts& c,
             const std::function<void(const std::string&)>& problem) {
    for (const auto& u : signed_.unreadable) problem("interpreter journal: " + u);
    c.completed = static_cast<int>(signed_.sent.size()) + signed_.refused;
    c.refused = signed_.refused;
    int snapshots_expected = 0;
    for (const auto& [seq, program] : signed_.sent) {
      const std::string id = "interpreter/" + std::to_string(seq);
      const auto pv = obs.programs().find(id);
      const int accepted = rec.accepted.count(id) ? rec.accepted.at(id) : 0;
      int accepted_acks = 0;
      bool completed = false, interrupted = false;
      std::string why;
      if (pv != obs.programs().end()) {
        for (const auto& a : pv->second.ack_log) {
          if (a.vehicle_id().to_string() != kVehicle) continue;
          accepted_acks += a.kind() == msg::ACK_ACCEPTED;
          completed |= a.kind() == msg::ACK_COMPLETED;
          const std::string reason = a.reason().to_string();
          interrupted |= a.kind() == msg::ACK_ABORTED && reason.find("interrupted by a restart") != std::string::npos;
          if (a.kind() == msg::ACK_REJECTED || a.kind() == msg::ACK_ABORTED) why = reason;
        }
        const std::string got = describe(from_msg(pv->second.program.commands()));
        if (got != program && !(program == "ABORT" && pv->second.program.kind() == msg::PROGRAM_ABORT)) {
          ++c.wrong;
          problem(id + ": the vehicle got '" + got + "', the diver signed '" + program + "'");
        }
      }
      if (interrupted_at_kill_.count(id) && !interrupted) {
        // The vehicle's journal says the kill interrupted it; its restart
        // must say so on vehicle/acks.
        ++c.ack_lost;
        problem(id + " was interrupted by the kill, and no ABORTED ack \"interrupted by a restart\" came" +
                (completed ? " (it was acked COMPLETED)" : ""));
      }
      if (accepted > 1 || accepted_acks > 1) {
        ++c.duplicated;
        problem(id + " accepted " + std::to_string(std::max(accepted, accepted_acks)) + " times");
      } else if (accepted == 0) {
        ++c.lost;
        problem(id + " (" + program + ") was never accepted by the vehicle" + (why.empty() ? "" : ": " + why));
      } else if (interrupted || interrupted_at_kill_.count(id)) {
        ++c.interrupted;
      } else if (completed || rec.done.count(id)) {
        ++c.executed;
        for (auto p = program.find("SNAPSHOT"); p != std::string::npos; p = program.find("SNAPSHOT", p + 1)) {
          ++snapshots_expected;
        }
      } else {
        ++c.lost;
        problem(id + " was accepted but never finished" + (why.empty() ? "" : ": " + why));
      }
    }
    // A program the vehicle ran that nobody signed: a duplicate under another id.
    for (const auto& [id, n] : rec.accepted) {
      const bool ours = id.rfind("interpreter/", 0) == 0;
      const std::uint64_t seq = ours ? std::strtoull(id.c_str() + 12, nullptr, 10) : 0;
      if (signed_.sent.count(seq) == 0) {
        ++c.duplicated;
        problem(id + " was accepted by the vehicle, but the interpreter's journal never sent it");
      }
    }
    // The sim's own count: a vehicle that was not restarted took exactly the
    // photos of the programs it completed.
    if (killed_ != "vehicle" && status && static_cast<int>(status->snapshots()) != snapshots_expected) {
      const int got = static_cast<int>(status->snapshots());
      (got > snapshots_expected ? c.duplicated : c.lost) += 1;
      problem("the sim took " + std::to_string(got) + " photos; the completed programs hold " +
              std::to_string(snapshots_expected));
    }
    // Definitions: every function the interpreter ever showed is still
    // there, and what it shows is what its journal defines.
    for (const auto& [slot, source] : ever_defined_) {
      if (final_functions.count(slot) == 0) {
        ++c.definitions_lost;
        problem("function " + std::to_string(slot) + " was defined and is gone");
      }
    }
    if (final_functions != signed_.functions) {
      ++c.definitions_lost;
      problem("the interpreter's functions differ from those its journal defines");
    }
  }

  // Whether `id` has an ack that ends it.
  static bool ended(const Observer& obs, const std::string& id) {
    auto pv = obs.programs().find(id);
    if (pv == obs.programs().end()) return false;
    for (const auto& a : pv->second.ack_log) {
      const auto k = a.kind();
      if (k == msg::ACK_COMPLETED || k == msg::ACK_ABORTED || k == msg::ACK_REJECTED) return true;
    }
    return false;
  }

  void note_functions(const Observer& obs) {
    auto st = obs.interpreters().find("interpreter");
    if (st == obs.interpreters().end()) return;
    for (const auto& fn : st->second.functions()) ever_defined_[fn.slot()] = true;
  }

  // What the system was doing at the kill, for the trial's line.
  std::string describe_moment(const Observer& obs, double at_s) const {
    std::ostringstream m;
    m << std::fixed << std::setprecision(1) << at_s << " s into the script";
    if (auto st = obs.interpreters().find("interpreter"); st != obs.interpreters().end()) {
      m << ", " << obs.signals().size() << " signals, " << st->second.pending().size() << " pending, "
        << st->second.programs_sent() << " sent";
    }
    if (auto v = obs.vehicles().find(kVehicle); v != obs.vehicles().end() && v->second.status) {
      const auto& s = *v->second.status;
      if (s.mode() == msg::MODE_EXECUTING) {
        m << ", vehicle running " << s.program_id().to_string() << " command " << s.command_index() + 1;
      }
    }
    return m.str();
  }

  LaunchFile launch_file() {
    const std::string state = dir_.string();
    std::ofstream(dir_ / "recognizer.yaml") << "camera: synthetic:" << o_.script
                                            << "\nwait_for: interpreter\nwait_for_readers: 2\nlead_in_s: 0.5\nexit_at_end: true\n"
                                               "preview_fps: 0\n";
    auto spec = [](const std::string& name, std::vector<std::string> run, std::vector<std::string> after) {
      ServiceSpec s;
      s.name = name;
      s.run = std::move(run);
      s.after = std::move(after);
      s.restart = RestartPolicy::kOnFailure;
      return s;
    };
    // A status every 50 ms and time scale 4: a running aim sees each command
    // of a program while it runs (a DOWN 1 runs 0.83 s, a SNAPSHOT 0.125 s).
    std::ofstream(dir_ / "vehicle.yaml") << "status_period_s: 0.05\n";
    LaunchFile f;
    f.restart_limit = RestartLimit{20, 60s, ""};
    f.restart_backoff = RestartBackoff{200ms, 1000ms, 10000ms};
    f.services.push_back(
        spec("vehicle", {"vehicle", "--config", state + "/vehicle.yaml", "--adapter", "sim", "--id", kVehicle, "--time-scale", "4",
                  "--state-dir", state}, {}));
    f.services.push_back(spec("interpreter", {"interpreter", "--keymaps", o_.keymaps, "--state-dir", state}, {"vehicle"}));
    f.services.push_back(spec("recognizer", {"recognizer", "--config", state + "/recognizer.yaml"}, {"interpreter"}));
    return f;
  }

 public:
  ip::KeymapSet keymaps_;
  double window_s_ = 20;  // the kill comes this long after the first frame at most [s]

 private:
  const Options& o_;
  int number_;
  std::mt19937_64& rng_;
  Aim aim_;
  fs::path dir_;
  std::string killed_, moment_;
  std::set<std::string> interrupted_at_kill_;  // program ids
  std::map<int, bool> ever_defined_;
  std::string log_;  // the services' and the launcher's output
};

// One row per key (a killed service, or an aim), and their sum.
void print_table(const char* key, const std::map<std::string, Counts>& rows) {
  const char* const head[] = {key,       "trials", "completed",  "executed", "interrupted",      "refused",
                              "lost",    "duplicated", "wrong",  "definitions lost", "ack lost", "aim missed"};
  constexpr int kColumns = 12;
  std::printf("\n| %-11s |", head[0]);
  for (int i = 1; i < kColumns; ++i) std::printf(" %s |", head[i]);
  std::printf("\n|-------------|");
  for (int i = 1; i < kColumns; ++i) std::printf("%s|", std::string(std::string(head[i]).size() + 2, '-').c_str());
  std::printf("\n");
  Counts all;
  auto row = [&](const std::string& name, const Counts& c) {
    const int v[] = {c.trials,     c.completed, c.executed,         c.interrupted, c.refused,
                     c.lost,       c.duplicated, c.wrong,           c.definitions_lost, c.ack_lost, c.missed};
    std::printf("| %-11s |", name.c_str());
    for (int i = 0; i + 1 < kColumns; ++i) {
      std::printf(" %*d |", static_cast<int>(std::string(head[i + 1]).size()), v[i]);
    }
    std::printf("\n");
  };
  for (const auto& [name, c] : rows) {
    row(name, c);
    all.add(c);
  }
  row("all", all);
}

int run(const std::vector<std::string>& args) {
  Flags flags("fault_soak",
              "[--trials N] [--seed S] [--aim any|running|signing|mixed] [--domain D] [--script FILE] "
              "[--keymaps DIR]",
              "Kills a service (kill -9) of the real recognizer + interpreter + simulated vehicle while the "
              "synthetic diver signs a script, once per trial, at a uniform moment, while the vehicle runs a "
              "program or while a statement is half signed; the launcher restarts it. Checks that every program "
              "the interpreter journalled is run exactly once and no function is lost. Run it from the source "
              "tree (docs/faults.md).");
  flags.value("trials", "N", "trials, one kill each", "50")
      .value("seed", "S", "the random moments and services", "1")
      .value("domain", "D", "DDS domain id", "50")
      .value("script", "FILE", "what the diver signs", "tools/fault_soak/calls.script")
      .value("keymaps", "DIR", "the script's keymap set", "keymaps/field")
      .value("kill", "LIST", "services to choose from", "recognizer,interpreter,vehicle")
      .value("aim", "WHEN",
             "any: a uniform moment; running: while the vehicle executes a program; signing: while a statement "
             "is in progress; mixed: trial 1 uniform, 2 signing, 3 running, ..., each with each service in turn",
             "mixed")
      .value("afeis", "FILE", "the afeis program", AFEIS_BINARY)
      .toggle("verbose", "print every trial's service output");
  if (auto outcome = flags.parse(args); outcome != Flags::Outcome::kRun) {
    return outcome == Flags::Outcome::kHelp ? kExitOk : kExitUsage;
  }
  Options o;
  auto trials = flags.get_int("trials", 1, 100000);
  auto seed = flags.get_int("seed", 0, INT64_MAX);
  auto domain = flags.get_int("domain", 0, 232);
  for (const auto* r : {&trials, &seed, &domain}) {
    if (!r->ok()) return flags.usage_error(r->error().message);
  }
  o.trials = static_cast<int>(*trials);
  o.seed = static_cast<std::uint64_t>(*seed);
  o.domain = static_cast<int>(*domain);
  o.script = *flags.get("script");
  o.keymaps = *flags.get("keymaps");
  o.afeis = *flags.get("afeis");
  o.verbose = flags.has("verbose");
  o.aim = *flags.get("aim");
  const std::vector<std::string> aims = {"any", "running", "signing", "mixed"};
  if (std::find(aims.begin(), aims.end(), o.aim) == aims.end()) {
    return flags.usage_error("--aim: unknown aim '" + o.aim + "' (any, running, signing, mixed)");
  }
  std::stringstream list(*flags.get("kill"));
  for (std::string name; std::getline(list, name, ',');) {
    if (std::find(kServices.begin(), kServices.end(), name) == kServices.end()) {
      return flags.usage_error("--kill: unknown service '" + name + "' (recognizer, interpreter, vehicle)");
    }
    o.kill.push_back(name);
  }
  if (o.kill.empty()) return flags.usage_error("--kill: no service named");
  auto script = synth::read_script(o.script);
  if (!script.ok()) return flags.usage_error("--script: " + script.error().message);
  auto keymaps = ip::load_keymap_set(o.keymaps);
  if (!keymaps.ok()) return flags.usage_error("--keymaps: " + keymaps.error().message);

  std::mt19937_64 rng(o.seed);
  std::map<std::string, Counts> by_service, by_aim;
  std::vector<std::string> problems;
  const auto start = Clock::now();
  for (int i = 1; i <= o.trials; ++i) {
    // mixed: the aims in turn (uniform, signing, running) and the services
    // shifted by one every round of three, so that nine trials meet every
    // pair and the slice's three kill each service once.
    Aim aim = o.aim == "running" ? Aim::kRunning : o.aim == "signing" ? Aim::kSigning : Aim::kUniform;
    std::string service = o.kill[std::uniform_int_distribution<std::size_t>(0, o.kill.size() - 1)(rng)];
    if (o.aim == "mixed") {
      const Aim order[] = {Aim::kUniform, Aim::kSigning, Aim::kRunning};
      const std::size_t k = static_cast<std::size_t>(i - 1);
      aim = order[k % 3];
      service = o.kill[(k + k / 3) % o.kill.size()];
    }
    Trial trial(o, i, rng, aim, service);
    trial.keymaps_ = *keymaps;
    // A kill anywhere from the first signal to the end of the last program's run.
    trial.window_s_ = script->duration_s() + 4.0;
    const std::size_t before = problems.size();
    const Counts c = trial.run(&problems);
    by_service[trial.killed()].add(c);
    by_aim[kAimNames[static_cast<int>(aim)]].add(c);
    std::printf("trial %d: kill -9 %s (%s) at %s: %d completed, %d executed, %d interrupted, %d refused%s\n", i,
                trial.killed().c_str(), kAimNames[static_cast<int>(aim)], trial.moment().c_str(), c.completed,
                c.executed, c.interrupted, c.refused, problems.size() > before ? "  FAULT" : "");
    for (std::size_t k = before; k < problems.size(); ++k) std::printf("  %s\n", problems[k].c_str());
    std::fflush(stdout);
  }
  print_table("killed", by_service);
  print_table("aim", by_aim);
  std::printf("\n%d trials in %.0f s, seed %llu, aim %s, script %s\n", o.trials,
              std::chrono::duration<double>(Clock::now() - start).count(), static_cast<unsigned long long>(o.seed),
              o.aim.c_str(), o.script.c_str());
  Counts all;
  for (const auto& [name, c] : by_service) all.add(c);
  if (all.bad()) {
    std::printf("FAULTS: %zu (listed above)\n", problems.size());
    return kExitFailed;
  }
  std::printf("OK: no program lost, none run twice, no definition lost\n");
  return kExitOk;
}

}  // namespace
}  // namespace afeis::services

int main(int argc, char** argv) { return afeis::services::run(std::vector<std::string>(argv + 1, argv + argc)); }
