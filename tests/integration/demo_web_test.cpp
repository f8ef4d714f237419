// `afeis demo --web` as a new user runs it: the demo's own console serves the
// page while the services run (the paper's task 1 on the simulated vehicle),
// and what the page is fed — /api/state, the same JSON as the event stream —
// shows the program, the dive and the camera's previews before the demo
// exits 0. The page in a real browser is tests/browser/.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>

#include "run_afeis.hpp"
#include "temp_dir.hpp"

#include <httplib.h>

namespace {

using namespace std::chrono_literals;

constexpr int kDomain = 95;  // 91 snapshot_test, 92-93 the browser test, 94 topside_test

// A number after `key` in `json` ("\"depth\":" → 1.02), or -1.
double number_after(const std::string& json, const std::string& key, std::size_t from = 0) {
  const auto at = json.find(key, from);
  if (at == std::string::npos) return -1;
  return std::strtod(json.c_str() + at + key.size(), nullptr);
}

TEST(DemoWebTest, TheDemosPageShowsTheProgramTheDiveAndThePreviewsWhileItRuns) {
  const afeis::testing::TempDir dir("demo_web");
  const std::string report = dir.file("report.json");
  const std::string cmd = std::string("cd '") + AFEIS_SOURCE_DIR + "' && '" + AFEIS_BINARY +
                          "' demo --headless --web 127.0.0.1:0 --domain " + std::to_string(kDomain) +
                          " --script recognition/synth/scripts/task1_down_photo.script --keymaps keymaps/field"
                          " --report '" + report + "' 2>&1";
  std::mutex m;
  std::string out;
  std::atomic<int> port{0};
  std::atomic<int> code{-1};
  std::thread demo([&] {
    FILE* p = ::popen(cmd.c_str(), "r");
    if (p == nullptr) return;
    char line[4096];
    const std::string mark = "web console on http://127.0.0.1:";
    while (std::fgets(line, sizeof line, p) != nullptr) {
      std::lock_guard<std::mutex> lock(m);
      out += line;
      const auto at = out.find(mark);
      if (port == 0 && at != std::string::npos) port = std::atoi(out.c_str() + at + mark.size());
    }
    const int status = ::pclose(p);
    code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  });
  auto log = [&] {
    std::lock_guard<std::mutex> lock(m);
    return out;
  };

  // Until the demo ends: the page loads, and the snapshot shows what happens.
  bool page = false, program = false, previews = false;
  double deepest = 0;
  const auto give_up = std::chrono::steady_clock::now() + 100s;
  while (code == -1 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(200ms);
    if (port == 0) continue;
    httplib::Client client("127.0.0.1", port);
    client.set_read_timeout(2, 0);
    if (!page) {
      auto r = client.Get("/");
      page = r && r->status == 200 && r->body.find("<html") != std::string::npos;
    }
    auto s = client.Get("/api/state");
    if (!s || s->status != 200) continue;
    const std::string& j = s->body;
    program = program || j.find("\"commands\":[\"DOWN 1\",\"SNAPSHOT\"]") != std::string::npos;
    previews = previews || number_after(j, "\"previews\":") > 0;
    const auto vehicle = j.find("\"id\":\"sim-1\"");
    if (vehicle != std::string::npos) deepest = std::max(deepest, number_after(j, "\"depth\":", vehicle));
  }
  demo.join();
  const std::string text = log();
  ASSERT_NE(port.load(), 0) << text;
  EXPECT_EQ(code.load(), 0) << text;
  EXPECT_TRUE(page) << text;
  EXPECT_TRUE(program) << text;
  EXPECT_TRUE(previews) << text;
  EXPECT_GE(deepest, 0.9) << text;  // DOWN 1 (the last snapshots may come before the very end)
}

}  // namespace
