// The paper's worked example and tasks on the fake ArduSub (tests/peers/mavlink,
// node-mavlink) through the whole system over real DDS: `afeis demo` with
// tests/peers/mavlink/demo-fake-ardusub.yaml signs each script to the
// synthetic camera, and the recognizer, the interpreter and `afeis vehicle
// --adapter mavlink` carry it out on the fake autopilot. A demo mostly waits on
// the fake's real-time dive (about half a core), so two may run side by side
// (SHARES_CPU in CMakeLists.txt).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "fake_ardusub.hpp"  // json_number
#include "system.hpp"

namespace afeis::services {
namespace {

using namespace std::chrono_literals;

struct DemoCase {
  const char* script;   // recognition/synth/scripts/
  const char* keymaps;
  friend void PrintTo(const DemoCase& c, std::ostream* os) { *os << c.script << " with " << c.keymaps; }
};

class MavlinkDemoTest : public ::testing::TestWithParam<DemoCase> {};

// The worked example and the paper's tasks 1-6 and 8, each signed by the
// synthetic diver to the synthetic camera, end where the diver said, with the
// photos the diver asked for (the demo checks both against the signs).
TEST_P(MavlinkDemoTest, ThePapersTaskRunsOnTheFakeArduSubThroughTheWholeSystem) {
  const afeis::testing::TempDir dir("mavlink-demo");
  const std::string report = dir.file("report.json");
  ServiceSpec demo;
  demo.name = "demo";
  demo.exec = {AFEIS_BINARY, "demo", "--launch", "tests/peers/mavlink/demo-fake-ardusub.yaml", "--script",
               std::string("recognition/synth/scripts/") + GetParam().script, "--keymaps", GetParam().keymaps,
               "--depth-tolerance", "0.15", "--timeout", "170", "--report", report};
  const Finished r = run_until_exit(CommonFlags{}, demo, 180s);
  std::ifstream in(report);
  std::stringstream json;
  json << in.rdbuf();
  EXPECT_EQ(r.code, 0) << json.str() << "\n" << r.out;
  EXPECT_EQ(json.str().rfind("{\"ok\":true,\"vehicles\":[{\"id\":\"bluerov-fake\"", 0), 0u) << json.str();
  if (std::string(GetParam().script) == "paper_worked_example.script") {
    EXPECT_NEAR(afeis::testing::json_number(json.str(), "depth"), 3.0, 0.15) << json.str();
    EXPECT_EQ(afeis::testing::json_number(json.str(), "snapshots"), 3) << json.str();
  }
}

INSTANTIATE_TEST_SUITE_P(Tasks, MavlinkDemoTest,
                         ::testing::Values(DemoCase{"paper_worked_example.script", "keymaps/paper"},
                                           DemoCase{"task1_down_photo.script", "keymaps/field"},
                                           DemoCase{"task2_left_photo.script", "keymaps/field"},
                                           DemoCase{"task3_surface_photo_back.script", "keymaps/field"},
                                           DemoCase{"task4_circle_forward_photo_back.script", "keymaps/field"},
                                           DemoCase{"task5_down_photo_each_meter.script", "keymaps/field"},
                                           DemoCase{"task6_locations.script", "keymaps/field"},
                                           DemoCase{"task8_function.script", "keymaps/field"}),
                         [](const ::testing::TestParamInfo<DemoCase>& i) {
                           std::string n = i.param.script;
                           n = n.substr(0, n.find('.'));
                           for (char& c : n) if (c == '_') c = 'X';
                           return n;
                         });

}  // namespace
}  // namespace afeis::services
