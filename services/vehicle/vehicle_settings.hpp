// The vehicle service's settings: its YAML file (deploy/config/vehicle-sim.yaml
// and vehicle-mavlink.yaml document every key) and its flags, merged here and nowhere else.
#pragma once

#include <string>

#include "afeis/common/flags.hpp"
#include "afeis/common/result.hpp"
#include "afeis/vehicle/mavlink.hpp"
#include "afeis/vehicle/sim.hpp"

namespace afeis::services {

struct VehicleSettings {
  std::string id = "sim-1";
  std::string adapter = "sim";  // one of the adapters this build hosts (make_adapter)
  std::string state_dir;
  bool fresh = false;                // forget the program journal
  double status_period_s = 0.2;      // [s]
  double max_program_age_s = 30.0;   // older programs are refused as stale [s]
  std::string follow_camera;         // FOLLOW's camera (gesture/frames source_id); "": the first heard
  vehicle::SimConfig sim;            // adapter "sim"
  vehicle::MavlinkConfig mavlink;    // adapter "mavlink" (docs/mavlink.md)
  // sim.follow and mavlink.follow are the config's `follow:` section (docs/follow.md).

  // The program journal: <state_dir>/<id>.programs.
  std::string journal_path() const { return state_dir + "/" + id + ".programs"; }
};

// The command line of `afeis vehicle`.
Flags vehicle_flags();
// Reads --config's file and the flags; checks the adapter's own settings.
// Errors name the file, line and key, or the flag.
Result<VehicleSettings> read_vehicle_settings(const Flags& flags);

}  // namespace afeis::services
