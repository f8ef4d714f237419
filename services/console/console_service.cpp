// afeis console: the text-mode topside view (docs/dds.md).
#include <chrono>
#include <iostream>

#include "afeis/common/flags.hpp"
#include "node.hpp"
#include "observer.hpp"
#include "services.hpp"

namespace afeis::services {

int run_console(const std::vector<std::string>& args) {
  Flags flags("afeis console", "[FLAGS]",
              "The topside view, in text: every camera's gesture stream, what the diver has entered and what may "
              "come next, every vehicle's status and liveliness, programs and acks, one line per change. Start it "
              "before or after the others: the durable topics bring it up to date. Ctrl-C prints a summary and "
              "exits.");
  flags.value("summary-every", "S", "also print the whole picture every S seconds; 0: only at the end", "0")
      .value("duration", "S", "exit after S seconds; 0: run until stopped", "0")
      .toggle("quiet-frames", "do not print the cameras' gesture changes");
  CommonOptions common;
  if (auto exit = parse_service_flags(flags, args, &common)) return *exit;
  auto every = flags.get_double("summary-every", 0, 86400);
  if (!every.ok()) return flags.usage_error(every.error().message);
  auto duration = flags.get_double("duration", 0, 1e9);
  if (!duration.ok()) return flags.usage_error(duration.error().message);
  const bool quiet_frames = flags.has("quiet-frames");
  set_log("console", common.log_level);
  install_stop_handlers();
  auto node = Node::create(common, "afeis console");
  if (!node.ok()) return failed(node.error().message);
  auto observer = Observer::create(**node);
  if (!observer.ok()) return failed(observer.error().message);
  std::cout << "console on domain " << common.domain << std::endl;
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto next_summary = start + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(*every));
  while (!stop_requested()) {
    (*node)->wait(std::chrono::milliseconds(100));
    for (const auto& line : (*observer)->poll()) {
      if (quiet_frames && line.rfind("camera ", 0) == 0 && line.find(": model ") == std::string::npos) continue;
      std::cout << line << "\n";
    }
    std::cout.flush();
    const auto now = clock::now();
    if (*every > 0 && now >= next_summary) {
      for (const auto& line : (*observer)->summary()) std::cout << "| " << line << "\n";
      std::cout.flush();
      next_summary = now + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(*every));
    }
    if (*duration > 0 && now - start >= std::chrono::duration<double>(*duration)) break;
  }
  std::cout << "summary:\n";
  for (const auto& line : (*observer)->summary()) std::cout << "| " << line << "\n";
  std::cout.flush();
  return kExitOk;
}

}  // namespace afeis::services
