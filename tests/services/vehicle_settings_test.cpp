// The vehicle service's settings for the MAVLink adapter: the shipped YAML
// holds every key (with the adapter's defaults), flags win, and every bad
// value is named with its file, line and key.
#include <gtest/gtest.h>

#include "temp_dir.hpp"
#include "vehicle_settings.hpp"

namespace afeis::services {
namespace {

using testing::TempDir;

Result<VehicleSettings> settings(const std::vector<std::string>& args) {
  Flags flags = vehicle_flags();
  EXPECT_EQ(flags.parse(args), Flags::Outcome::kRun);
  return read_vehicle_settings(flags);
}

TEST(VehicleSettingsTest, TheShippedMavlinkConfigurationHoldsTheDefaults) {
  auto s = settings({"--config", std::string(AFEIS_SOURCE_DIR) + "/deploy/config/vehicle-mavlink.yaml"});
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->adapter, "mavlink");
  const vehicle::MavlinkConfig d;
  const vehicle::MavlinkConfig& m = s->mavlink;
  EXPECT_EQ(mavlink::to_string(m.link), "udp-listen:0.0.0.0:14550");
  EXPECT_EQ(m.sysid, d.sysid);
  EXPECT_EQ(m.target_sysid, d.target_sysid);
  EXPECT_FALSE(m.signing_key.has_value());
  EXPECT_EQ(m.depth_tolerance, d.depth_tolerance);
  EXPECT_EQ(m.max_thrust, d.max_thrust);
  EXPECT_EQ(m.timed_thrust, d.timed_thrust);
  EXPECT_EQ(m.calibrated_speed, d.calibrated_speed);
  EXPECT_EQ(m.command_timeout_factor, d.command_timeout_factor);
  EXPECT_EQ(m.use_position, d.use_position);
  EXPECT_EQ(m.turn_with, d.turn_with);
  EXPECT_EQ(m.abort_action, d.abort_action);
  EXPECT_EQ(m.lights.channel, d.lights.channel);
  EXPECT_TRUE(m.locations.empty());
  EXPECT_EQ(m.follow.target_height, d.follow.target_height);
  EXPECT_EQ(m.follow.yaw_gain, d.follow.yaw_gain);
  EXPECT_EQ(m.follow.lost_after_s, d.follow.lost_after_s);
}

TEST(VehicleSettingsTest, TheTestPeersConfigurationsLoad) {
  for (const char* file : {"tests/peers/mavlink/vehicle-fake.yaml", "tests/peers/ardusub-sitl/vehicle-sitl.yaml"}) {
    auto s = settings({"--config", std::string(AFEIS_SOURCE_DIR) + "/" + file});
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_EQ(s->adapter, "mavlink") << file;
    EXPECT_EQ(s->mavlink.link.kind, mavlink::LinkSpec::Kind::kTcp) << file;
  }
}

TEST(VehicleSettingsTest, MavlinkKeysFlagsAndASigningKeyFile) {
  const TempDir dir("vehicle_settings");
  const std::string key = dir.write("mavlink.key", std::string(64, 'a') + "\n");
  const std::string config = dir.write("v.yaml",
                                       "adapter: mavlink\n"
                                       "mavlink:\n"
                                       "  link: serial:/dev/ttyACM0:57600\n"
                                       "  signing: {key_file: " + key + ", link_id: 7}\n"
                                       "  abort_action: disarm\n"
                                       "  turn_with: stick\n"
                                       "  position: 'off'\n"
                                       "  lights: {channel: 9, on_pwm: 1800}\n"
                                       "  locations:\n"
                                       "    LOC1: {x: 10, y: -2, depth: 3}\n");
  auto s = settings({"--config", config});
  ASSERT_TRUE(s.ok()) << s.error().message;
  const auto& m = s->mavlink;
  EXPECT_EQ(mavlink::to_string(m.link), "serial:/dev/ttyACM0:57600");
  ASSERT_TRUE(m.signing_key.has_value());
  EXPECT_EQ(m.signing_key->bytes[0], 0xAA);
  EXPECT_EQ(m.signing_link_id, 7);
  EXPECT_EQ(m.abort_action, vehicle::MavlinkConfig::Action::kDisarm);
  EXPECT_EQ(m.turn_with, vehicle::MavlinkConfig::TurnWith::kStick);
  EXPECT_FALSE(m.use_position);
  EXPECT_EQ(m.lights.channel, 9);
  EXPECT_EQ(m.lights.on_pwm, 1800);
  EXPECT_EQ(m.lights.off_pwm, 1100);
  ASSERT_EQ(m.locations.count("LOC1"), 1u);
  EXPECT_EQ(m.locations.at("LOC1").y, -2);
  // --link wins over the file.
  auto f = settings({"--config", config, "--link", "tcp:127.0.0.1:5760"});
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_EQ(mavlink::to_string(f->mavlink.link), "tcp:127.0.0.1:5760");
}

TEST(VehicleSettingsTest, BadMavlinkSettingsAreNamedWithFileLineAndKey) {
  const TempDir dir("vehicle_settings");
  struct Case {
    std::string yaml;
    std::string says;
  };
  const std::string bad_key = dir.write("bad.key", "abc\n");
  for (const Case& c : std::vector<Case>{
           {"mavlink:\n  link: tcp:5760\n", "link 'tcp:5760' needs HOST:PORT"},
           {"mavlink:\n  max_thrust: 2\n", "v.yaml:3: mavlink.max_thrust"},
           {"mavlink:\n  turn_with: wiggle\n", "v.yaml:3: mavlink.turn_with: 'wiggle' is not one of attitude_target, stick"},
           {"mavlink:\n  abort_action: surface\n", "'surface' is not one of hold, disarm"},
           {"mavlink:\n  trust: 1\n", "unknown key 'mavlink.trust'"},
           {"mavlink:\n  signing: {key_file: " + bad_key + "}\n", bad_key + ": "},
           {"mavlink:\n  signing: {key_file: " + dir.file("none.key") + "}\n", "none.key"},
           {"mavlink:\n  timed_thrust: 0.9\n", "timed_thrust must be in (0, max_thrust 0.5], got 0.9"},
           {"mavlink:\n  locations: {LOC1: {x: 1, z: 2}}\n", "unknown key 'mavlink.locations.LOC1.z'"},
       }) {
    const std::string config = dir.write("v.yaml", "adapter: mavlink\n" + c.yaml);
    auto s = settings({"--config", config});
    ASSERT_FALSE(s.ok()) << c.yaml;
    EXPECT_NE(s.error().message.find(c.says), std::string::npos) << c.yaml << " -> " << s.error().message;
  }
  auto named = settings({"--adapter", "mavlink"});
  ASSERT_TRUE(named.ok()) << named.error().message;
  EXPECT_EQ(named->id, "mavlink-1");  // no id given: the adapter's name
  auto flag = settings({"--adapter", "mavlink", "--link", "udp:1.2.3.4:5"});
  ASSERT_FALSE(flag.ok());
  EXPECT_NE(flag.error().message.find("--link: link 'udp:1.2.3.4:5': unknown kind 'udp'"), std::string::npos)
      << flag.error().message;
}

TEST(VehicleSettingsTest, FollowsSectionReachesBothAdaptersAndItsErrorsNameFileLineAndKey) {
  const TempDir dir("vehicle_settings");
  auto s = settings({"--config", dir.write("v.yaml", "follow_camera: cam-2\nfollow:\n  target_height: 0.3\n  "
                                                     "lost_after_s: 5\n"),
                     "--follow-camera", "cam-3"});
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->follow_camera, "cam-3");  // the flag wins
  EXPECT_EQ(s->sim.follow.target_height, 0.3);
  EXPECT_EQ(s->mavlink.follow.lost_after_s, 5.0);
  struct Case {
    std::string yaml;
    std::string says;
  };
  for (const Case& c : std::vector<Case>{
           {"follow:\n  target_height: 2\n", "v.yaml:2: follow.target_height"},
           {"follow:\n  gain: 1\n", "unknown key 'follow.gain'"},
           {"follow:\n  coast_s: 4\n", "v.yaml:2: follow: coast_s must be in [0, lost_after_s] s, got 4"},
           {"follow_camera: ../x\n", "v.yaml:1: follow_camera"},
       }) {
    auto bad = settings({"--config", dir.write("v.yaml", c.yaml)});
    ASSERT_FALSE(bad.ok()) << c.yaml;
    EXPECT_NE(bad.error().message.find(c.says), std::string::npos) << c.yaml << " -> " << bad.error().message;
  }
}

}  // namespace
}  // namespace afeis::services
