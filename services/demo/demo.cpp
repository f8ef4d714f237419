// afeis demo: the main job. Starts the all-in-one set (deploy/all-in-one.yaml)
// on a private DDS domain: the synthetic diver signs a gesture script in
// front of the recognizer's camera, the interpreter turns the signals into a
// program, the simulated vehicle runs it. Watches every topic as the console
// does, prints what each stage sees, and checks at the end that the vehicle
// did exactly what the diver signed: the script's gestures, read through the
// same keymaps without any camera, give the programs it must have run.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "afeis/common/data_dir.hpp"
#include "afeis/common/flags.hpp"
#include "afeis/interpreter/interpreter.hpp"
#include "convert.hpp"
#include "launch.hpp"
#include "node.hpp"
#include "options.hpp"
#include "observer.hpp"
#include "services.hpp"
#include "web_console.hpp"
#include "afeis/synth/script.hpp"

namespace afeis::services {
namespace {

namespace ip = afeis::interpreter;
namespace fs = std::filesystem;

// What the diver signed: the script's gestures read by the grammar.
Result<std::vector<ip::Program>> signed_programs(const std::string& script_path, const std::string& keymaps_dir) {
  auto script = synth::read_script(script_path);
  if (!script.ok()) return script.error();
  auto keymaps = ip::load_keymap_set(keymaps_dir);
  if (!keymaps.ok()) return keymaps.error();
  ip::Interpreter interp(std::move(*keymaps));
  std::vector<ip::Program> out;
  for (const auto& step : script->steps) {
    if (step.gesture == "-") continue;
    for (const auto& e : interp.feed(step.gesture).events) {
      if (e.kind == ip::Event::Kind::kProgram) out.push_back(e.program);
      if (e.kind == ip::Event::Kind::kError) {
        return Error{script_path + ": the script itself breaks the grammar: " + ip::to_json(e)};
      }
    }
  }
  if (out.empty()) return Error{script_path + ": the script signs no program for " + keymaps_dir};
  return out;
}

std::string program_json(const ip::Program& p) {
  std::string s = "[";
  for (std::size_t i = 0; i < p.size(); ++i) {
    s += (i ? "," : "") + std::string("{\"name\":") + ip::json_string(p[i].name) + ",\"args\":[";
    for (std::size_t j = 0; j < p[i].args.size(); ++j) {
      const auto& a = p[i].args[j];
      s += (j ? "," : "") + (a.is_number ? ip::json_number(a.number) : ip::json_string(a.name));
    }
    s += "]}";
  }
  return s + "]";
}

// Depth after `program` from `start` (DOWN, UP, SURFACE), and the photos it
// takes (-1: interval photos, not counted).
void expected_effect(const ip::Program& program, double* depth, int* photos) {
  for (const auto& c : program) {
    const double d = !c.args.empty() && c.args[0].is_number ? c.args[0].number : 0.0;
    if (c.name == "DOWN") *depth += d;
    if (c.name == "UP") *depth = std::max(0.0, *depth - d);
    if (c.name == "SURFACE") *depth = 0.0;
    if (c.name == "SNAPSHOT" && *photos >= 0) *photos = c.args.empty() ? *photos + 1 : (d > 0 ? -1 : *photos);
  }
}

std::string seconds_text(double s) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << s;
  return o.str();
}

}  // namespace

int run_demo(const std::vector<std::string>& args) {
  const std::string root = data_dir();
  Flags flags("afeis demo", "[--report FILE] [--headless] [FLAGS]",
              "The main job: starts the all-in-one set of services (deploy/all-in-one.yaml) on a private DDS "
              "domain. The synthetic diver performs a gesture script (default: the paper's worked example: define "
              "function 1, dive 1 m and take a photo, then call it three times) in front of the recognizer's "
              "camera; the interpreter turns the signals into a program; the simulated vehicle runs it. Prints "
              "what each stage sees and a summary; exits 0 only if the vehicle did exactly what the diver signed.");
  flags.value("script", "FILE", "the gesture script", root + "/recognition/synth/scripts/paper_worked_example.script")
      .value("keymaps", "DIR", "the keymaps the diver signs with", root + "/keymaps/paper")
      .value("launch", "FILE", "the service set", root + "/deploy/all-in-one.yaml")
      .value("report", "FILE", "write the summary as JSON")
      .value("record", "FILE",
             "record the whole run (every topic) to the MCAP file FILE with afeis record (docs/recording.md)")
      .value("timeout", "S", "give up after S seconds", "120")
      .value("depth-tolerance", "M",
             "how far the vehicle's final depth may be from the signed one (a real autopilot's depth hold "
             "settles within its own tolerance)", "0.05")
      .value("web", "ADDR:PORT",
             "serve the web console on ADDR:PORT while the demo runs (PORT alone: on 127.0.0.1), e.g. "
             "127.0.0.1:8080; open it in a browser (docs/web-console.md)")
      .toggle("allow-abort", "with --web: the page's ABORT button works (the demo then fails: the vehicle stopped)")
      .toggle("headless", "no interactive display (the demo prints lines only; for CI)")
      .toggle("verbose", "also print every line the services write");
  // The common flags, with the demo's own defaults: a private domain, quieter services.
  CommonDefaults defaults;
  defaults.domain = std::nullopt;
  defaults.domain_help = "DDS domain id (default: 100 + this process id modulo 100, a private one)";
  defaults.log_level = "warn";
  CommonOptions common;
  if (auto exit = parse_service_flags(flags, args, &common, defaults, 100 + static_cast<int>(getpid() % 100))) {
    return *exit;
  }
  const int domain = common.domain;
  // The demo's own participant watches as a console does: the console's identity.
  if (auto st = use_identity(&common, "console"); !st.ok()) return flags.usage_error(st.message());
  const std::string security_dir = common.security_dir.empty() ? "" : fs::absolute(common.security_dir).string();
  auto timeout = flags.get_double("timeout", 1, 3600);
  if (!timeout.ok()) return flags.usage_error(timeout.error().message);
  auto depth_tolerance = flags.get_double("depth-tolerance", 0, 10);
  if (!depth_tolerance.ok()) return flags.usage_error(depth_tolerance.error().message);
  const std::string script = fs::absolute(*flags.get("script")).string();
  const std::string keymaps = fs::absolute(*flags.get("keymaps")).string();
  const std::string profiles = fs::absolute(*flags.get("profiles")).string();
  const bool verbose = flags.has("verbose");
  const std::string report = flags.has("report") ? fs::absolute(*flags.get("report")).string() : "";
  const std::string record = flags.has("record") ? fs::absolute(*flags.get("record")).string() : "";
  std::optional<HttpAddress> web_address;
  if (flags.has("web")) {
    auto a = parse_http_address(*flags.get("web"), "--web");
    if (!a.ok()) return flags.usage_error(a.error().message);
    web_address = *a;
  }
  if (flags.has("allow-abort") && !web_address) return flags.usage_error("--allow-abort: only with --web");

  auto expected = signed_programs(script, keymaps);
  if (!expected.ok()) return flags.usage_error(expected.error().message);
  auto file = load_launch_file(*flags.get("launch"));
  if (!file.ok()) return flags.usage_error(file.error().message);
  // The demo is its own console; the script and keymaps go to the services.
  std::vector<std::string> keep;
  std::vector<std::string> vehicles;
  for (auto& s : file->services) {
    keep.push_back(s.name);
    if (s.run.empty()) continue;  // an `exec:` peer (a fake autopilot) runs as written
    if (s.run[0] == "console") {
      keep.pop_back();
      continue;
    }
    if (s.run[0] == "recognizer") {
      s.run.insert(s.run.end(), {"--camera", "synthetic:" + script});
      // The recorder must hear the first sign, so the script waits for it
      // too: it can match the camera up to 3 s after the interpreter, and
      // once in CI the file lacked the first sign (docs/recording.md).
      if (!record.empty()) s.run.insert(s.run.end(), {"--wait-for", "interpreter, record"});
    }
    if (s.run[0] == "interpreter") s.run.insert(s.run.end(), {"--keymaps", keymaps, "--fresh"});
    if (s.run[0] == "vehicle") s.run.push_back("--fresh");
  }
  if (!record.empty()) {
    // First, so that it hears every topic from the start; stopped last by
    // SIGINT like the others, when it closes the file.
    ServiceSpec recorder;
    recorder.name = "record";
    recorder.run = {"record", "--out", record};
    file->services.insert(file->services.begin(), recorder);
    keep.insert(keep.begin(), recorder.name);
  }
  auto selected = select_services(*file, keep);
  if (!selected.ok()) return flags.usage_error(selected.error().message);

  // A fresh state directory, so a demo never restores an earlier one.
  char state_template[] = "/tmp/afeis-demo-XXXXXX";
  const char* state_dir = mkdtemp(state_template);
  if (state_dir == nullptr) {
    std::cerr << "afeis demo: cannot create a state directory in /tmp\n";
    return kExitFailed;
  }
  setenv("AFEIS_STATE_DIR", state_dir, 1);
  // Paths in deploy files are relative to the project root.
  std::error_code ec;
  fs::current_path(root, ec);

  set_log("demo", LogLevel::kWarn);
  install_stop_handlers();
  common.profiles = profiles;
  auto node = Node::create(common, "afeis demo");
  if (!node.ok()) {
    std::cerr << "afeis demo: " << node.error().message << "\n";
    return kExitFailed;
  }
  auto observer = Observer::create(**node, web_address.has_value());
  if (!observer.ok()) {
    std::cerr << "afeis demo: " << observer.error().message << "\n";
    return kExitFailed;
  }
  std::unique_ptr<WebConsole> web;
  if (web_address) {
    auto w = WebConsole::start(**node, **observer, web_options(*web_address, flags.has("allow-abort"), "demo", domain));
    if (!w.ok()) {
      std::cerr << "afeis demo: " << w.error().message << "\n";
      return kExitFailed;
    }
    web = std::move(*w);
    std::cout << "afeis demo: web console on " << web->url() << std::endl;
  }
  std::cout << "afeis demo: DDS domain " << domain << (security_dir.empty() ? "" : " (secure: " + security_dir + ")")
            << ", script " << fs::path(script).filename().string()
            << ", keymaps " << keymaps << "\n";
  std::cout << "the diver will sign " << expected->size() << " program(s):";
  for (const auto& p : *expected) std::cout << " [" << describe(p) << "]";
  std::cout << std::endl;

  auto exe = current_executable();
  if (!exe.ok()) {
    std::cerr << "afeis demo: " << exe.error().message << "\n";
    return kExitFailed;
  }
  CommonFlags cf;
  cf.domain = domain;
  cf.profiles = profiles;
  cf.log_level = *flags.get("log-level");
  if (!security_dir.empty()) cf.security = security_dir;
  LauncherOptions lo;
  lo.output = [verbose](const std::string& service, const std::string& line, bool is_stderr) {
    // Warnings and errors always, and a command's own error on stderr
    // ("afeis record: --out ...: the folder ... does not exist"); the rest
    // with --verbose.
    if (verbose || line.find(" error: ") != std::string::npos || line.find(" warn: ") != std::string::npos ||
        (is_stderr && line.rfind("afeis ", 0) == 0)) {
      (is_stderr ? std::cerr : std::cout) << "  [" << service << "] " << line << std::endl;
    }
  };
  lo.events = [](const std::string& m) { std::cerr << "  [launch] " << m << std::endl; };
  Launcher launcher(*exe, cf, lo);
  if (auto st = launcher.start(*selected); !st.ok()) {
    std::cerr << "afeis demo: " << st.message() << "\n";
    return kExitFailed;
  }

  ip::Program want;
  for (const auto& p : *expected) want.insert(want.end(), p.begin(), p.end());
  double want_depth = 0.0;
  int want_photos = 0;
  expected_effect(want, &want_depth, &want_photos);

  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto since = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  std::string failure;
  bool done = false;
  while (!done && failure.empty()) {
    if (stop_requested()) {
      failure = "interrupted";
      break;
    }
    (*node)->wait(std::chrono::milliseconds(100));
    for (const auto& line : (*observer)->poll()) {
      std::cout << "[" << seconds_text(since()) << " s] " << line << std::endl;
    }
    if (web) web->update();
    for (const auto& name : launcher.services()) {
      if (!launcher.running(name) && launcher.exit_code(name)) {
        failure = "service " + name + " exited with code " + std::to_string(*launcher.exit_code(name));
      }
    }
    // Done when every vehicle that was addressed is idle with the whole
    // program behind it, or has run more than was signed.
    for (const auto& [id, v] : (*observer)->vehicles()) {
      const ip::Program ran = (*observer)->executed(id);
      if (ran.size() > want.size()) failure = "vehicle " + id + " ran more than the diver signed";
      if (ran == want && v.status && v.status->mode() != msg::MODE_EXECUTING) done = true;
      // An ABORT (the web console's button, a fault) ends the run: the rest will not come.
      if (!v.aborted.empty()) failure = "vehicle " + id + " aborted " + v.aborted.front();
    }
    if (since() > *timeout) failure = "timed out after " + seconds_text(*timeout) + " s";
  }
  // One last look: the final status of each vehicle.
  const auto settle = clock::now() + std::chrono::milliseconds(500);
  while (clock::now() < settle) {
    (*node)->wait(std::chrono::milliseconds(100));
    for (const auto& line : (*observer)->poll()) std::cout << "[" << seconds_text(since()) << " s] " << line << std::endl;
    if (web) web->update();
  }
  const double took = since();
  launcher.stop();

  // The verdict and the report.
  bool ok = failure.empty();
  std::string vehicles_json;
  std::cout << "\nsummary after " << seconds_text(took) << " s:\n";
  for (const auto& line : (*observer)->summary()) std::cout << "  " << line << "\n";
  std::cout << "  signed:   " << describe(want) << "\n";
  for (const auto& [id, v] : (*observer)->vehicles()) {
    const ip::Program ran = (*observer)->executed(id);
    const double depth = v.status ? v.status->depth() : 0.0;
    const int photos = v.status ? v.status->snapshots() : 0;
    std::cout << "  " << id << " ran: " << describe(ran) << "\n";
    std::cout << "  " << id << " depth " << depth << " m (signed: " << want_depth << "), photos " << photos
              << " (signed: " << want_photos << ")\n";
    if (ran != want) {
      ok = false;
      if (failure.empty()) failure = "vehicle " + id + " did not run what the diver signed";
    } else if (std::abs(depth - want_depth) > *depth_tolerance || (want_photos >= 0 && photos != want_photos)) {
      ok = false;
      if (failure.empty()) failure = "vehicle " + id + " ran the program but did not end where it should";
    }
    vehicles_json += (vehicles_json.empty() ? "" : ",") + std::string("{\"id\":") + ip::json_string(id) +
                     ",\"executed\":" + program_json(ran) + ",\"depth\":" + ip::json_number(std::round(depth * 1000) / 1000) +
                     ",\"snapshots\":" + std::to_string(photos) + "}";
  }
  if ((*observer)->vehicles().empty()) {
    ok = false;
    if (failure.empty()) failure = "no vehicle appeared";
  }
  if (ok) {
    std::cout << "\nOK: the vehicle did exactly what the diver signed.\n";
  } else {
    std::cout << "\nFAILED: " << failure << "\n";
  }
  if (!record.empty()) {
    const auto recorder = launcher.exit_code("record");
    if (recorder == 0) {
      std::cout << "the run is recorded in " << record << " (afeis record info " << record << ")\n";
    } else {
      std::cout << "the run is not recorded in full: the recorder "
                << (recorder ? "exited with code " + std::to_string(*recorder) : std::string("did not stop"))
                << " (its error is above)\n";
    }
  }
  if (!report.empty()) {
    std::ofstream out(report);
    out << "{\"ok\":" << (ok ? "true" : "false") << ",\"vehicles\":[" << vehicles_json << "],\"signed\":" << program_json(want)
        << ",\"signals\":" << (*observer)->signals().size() << ",\"seconds\":" << ip::json_number(std::round(took * 10) / 10)
        << (ok ? "" : ",\"failure\":" + ip::json_string(failure)) << "}\n";
    if (!out) std::cerr << "afeis demo: cannot write " << report << "\n";
  }
  fs::remove_all(state_dir, ec);
  return ok ? kExitOk : kExitFailed;
}

}  // namespace afeis::services
