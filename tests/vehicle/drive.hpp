// Test helpers for the vehicle tests: commands written briefly, and an
// executor driven in simulated time (dt per tick, never a clock).
#pragma once

#include <string>
#include <vector>

#include "afeis/vehicle/executor.hpp"
#include "afeis/vehicle/sim.hpp"

namespace afeis::vehicle::testing {

inline interpreter::Command cmd(std::string name) { return interpreter::Command{std::move(name), {}}; }
inline interpreter::Command cmd(std::string name, double arg) {
  return interpreter::Command{std::move(name), {interpreter::Value::of(arg)}};
}
inline interpreter::Command cmd(std::string name, const char* arg) {
  return interpreter::Command{std::move(name), {interpreter::Value::of(std::string(arg))}};
}

// An event and the simulated time at the end of the tick that produced it.
struct Timed {
  ExecEvent event;
  double t = 0.0;  // [s]
};

// Ticks `exec` by `dt` [s] until it is idle, or `max_ticks`; returns the events.
inline std::vector<Timed> run_until_idle(Executor& exec, const SimVehicle& sim, double dt = 0.05,
                                         int max_ticks = 100000) {
  std::vector<Timed> out;
  for (int i = 0; i < max_ticks && !exec.idle(); ++i) {
    for (ExecEvent& e : exec.tick(dt)) out.push_back(Timed{std::move(e), sim.sim_time()});
  }
  return out;
}

// Ticks `n` times; returns the events.
inline std::vector<ExecEvent> run_ticks(Executor& exec, int n, double dt = 0.05) {
  std::vector<ExecEvent> out;
  for (int i = 0; i < n; ++i) {
    for (ExecEvent& e : exec.tick(dt)) out.push_back(std::move(e));
  }
  return out;
}

// Event lines ("started p #0", ...), for whole-sequence comparisons.
inline std::vector<std::string> lines(const std::vector<Timed>& events) {
  std::vector<std::string> out;
  for (const Timed& e : events) out.push_back(to_string(e.event));
  return out;
}
inline std::vector<std::string> lines(const std::vector<ExecEvent>& events) {
  std::vector<std::string> out;
  for (const ExecEvent& e : events) out.push_back(to_string(e));
  return out;
}

}  // namespace afeis::vehicle::testing
