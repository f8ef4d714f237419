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
  int port;             // the fake's TCP port and (port - 15680) the DDS domain, 81-88: its own
                        // per task, so that two tasks can run at once
  friend void PrintTo(const DemoCase& c, std::ostream* os) { *os << c.script << " with " << c.keymaps; }
};

class MavlinkDemoTest : public ::testing::TestWithParam<DemoCase> {};

// The worked example and the paper's tasks 1-6 and 8, each signed by the
// synthetic diver to the synthetic camera, end where the diver said, with the
// photos the diver asked for (the demo checks both against the signs).
TEST_P(MavlinkDemoTest, ThePapersTaskRunsOnTheFakeArduSubThroughTheWholeSystem) {
  const afeis::testing::TempDir dir("mavlink-demo");
  const std::string report = dir.file("report.json");
  // The shipped launch file with this task's port for the fake and the vehicle's link.
  std::ifstream shipped("tests/peers/mavlink/demo-fake-ardusub.yaml");
  std::stringstream text;
  text << shipped.rdbuf();
  std::string launch = text.str();
  const std::string port = std::to_string(GetParam().port);
  const std::string fake = "--tcp, \"15760\"";
  const std::string vehicle = "tests/peers/mavlink/vehicle-fake.yaml]";
  ASSERT_NE(launch.find(fake), std::string::npos) << launch;
  ASSERT_NE(launch.find(vehicle), std::string::npos) << launch;
  launch.replace(launch.find(fake), fake.size(), "--tcp, \"" + port + "\"");
  launch.replace(launch.find(vehicle), vehicle.size(),
                 "tests/peers/mavlink/vehicle-fake.yaml, --link, \"tcp:127.0.0.1:" + port + "\"]");
  const std::string launch_file = dir.file("demo-fake-ardusub.yaml");
  std::ofstream(launch_file) << launch;
  ServiceSpec demo;
  demo.name = "demo";
  demo.exec = {AFEIS_BINARY, "demo", "--launch", launch_file, "--script",
               std::string("recognition/synth/scripts/") + GetParam().script, "--keymaps", GetParam().keymaps,
               "--domain", std::to_string(GetParam().port - 15680), "--depth-tolerance", "0.15", "--timeout", "170", "--report", report};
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
                         ::testing::Values(DemoCase{"paper_worked_example.script", "keymaps/paper", 15761},
                                           DemoCase{"task1_down_photo.script", "keymaps/field", 15762},
                                           DemoCase{"task2_left_photo.script", "keymaps/field", 15763},
                                           DemoCase{"task3_surface_photo_back.script", "keymaps/field", 15764},
                                           DemoCase{"task4_circle_forward_photo_back.script", "keymaps/field", 15765},
                                           DemoCase{"task5_down_photo_each_meter.script", "keymaps/field", 15766},
                                           DemoCase{"task6_locations.script", "keymaps/field", 15767},
                                           DemoCase{"task8_function.script", "keymaps/field", 15768}),
                         [](const ::testing::TestParamInfo<DemoCase>& i) {
                           std::string n = i.param.script;
                           n = n.substr(0, n.find('.'));
                           for (char& c : n) if (c == '_') c = 'X';
                           return n;
                         });

}  // namespace
}  // namespace afeis::services
