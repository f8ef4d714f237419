// follow_table: FOLLOW's closed loop on every standard diver path, following
// (task 7's SNAPSHOT 1; FOLLOW) and, as the control, holding station
// (SNAPSHOT 1; HOVER), over a few scene seeds; prints a markdown table of the
// frames with the hand found and the distance kept (docs/follow.md).
//   build/tools/follow/follow_table [--seeds N] [--duration S]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "afeis/follow/follow_loop.hpp"

int main(int argc, char** argv) {
  int seeds = 3;
  double duration = 50.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--seeds" || a == "--duration") && i + 1 < argc) {
      char* end = nullptr;
      const double v = std::strtod(argv[++i], &end);
      if (*end != '\0' || !(v > 0)) {
        std::fprintf(stderr, "follow_table: %s wants a positive number, got '%s'\n", a.c_str(), argv[i]);
        return 2;
      }
      if (a == "--seeds") seeds = static_cast<int>(v);
      else duration = v;
    } else {
      std::fprintf(stderr, "usage: follow_table [--seeds N] [--duration S]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  using afeis::follow::LoopConfig;
  std::printf("| path | vehicle | seeds | frames | hand found | distance min / mean / max [m] | within 0.5-1.5 m | "
              "program at the end | vehicle travelled [m] |\n|---|---|---|---|---|---|---|---|---|\n");
  const auto started = std::chrono::steady_clock::now();
  for (const auto& path : afeis::follow::standard_paths()) {
    for (bool follow : {true, false}) {
      int frames = 0, found = 0, in_band = 0;
      double lo = 1e9, hi = 0, mean = 0, travel = 0;
      std::string ended;
      for (int s = 1; s <= seeds; ++s) {
        LoopConfig c;
        c.seed = static_cast<std::uint64_t>(s);
        c.duration_s = duration;
        if (!follow) {
          c.program = {afeis::interpreter::Command{"SNAPSHOT", {afeis::interpreter::Value::of(1.0)}},
                       afeis::interpreter::Command{"HOVER", {afeis::interpreter::Value::of(600.0)}}};
        }
        auto r = afeis::follow::run_follow_loop(c, path);
        if (!r.ok()) {
          std::fprintf(stderr, "follow_table: %s\n", r.error().message.c_str());
          return 1;
        }
        frames += r->frames;
        found += r->frames_with_hand;
        in_band += r->frames_in_band;
        lo = std::min(lo, r->min_distance);
        hi = std::max(hi, r->max_distance);
        mean += r->mean_distance / seeds;
        travel += r->vehicle_travel / seeds;
        const std::string e = r->ended.empty() ? "running" : r->ended;
        if (ended.find(e) == std::string::npos) ended += (ended.empty() ? "" : "; ") + e;
      }
      std::printf("| %s | %s | %d | %d | %.1f %% | %.2f / %.2f / %.2f | %.1f %% | %s | %.1f |\n", path.name.c_str(),
                  follow ? "FOLLOW" : "holds station", seeds, frames, 100.0 * found / frames, lo, mean, hi,
                  100.0 * in_band / frames, ended.c_str(), travel);
    }
  }
  std::printf("\n%.1f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  return 0;
}
