// Waiting in tests: poll a condition until it holds or a deadline passes.
// Tests wait on what they expect, never on a fixed sleep; this is the one
// place that sleeps, between polls.
#pragma once

#include <chrono>
#include <functional>
#include <thread>

namespace afeis::testing {

// Calls `done` every `every` until it returns true (then returns true) or
// `timeout` has passed (then returns false, after one last call).
inline bool eventually(const std::function<bool()>& done, std::chrono::milliseconds timeout,
                       std::chrono::milliseconds every = std::chrono::milliseconds(10)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(every);
  }
  return done();
}

}  // namespace afeis::testing
