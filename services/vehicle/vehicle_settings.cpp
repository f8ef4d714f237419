#include "vehicle_settings.hpp"

#include "afeis/common/config.hpp"
#include "afeis/common/journal.hpp"
#include "ids.hpp"
#include "vehicle_core.hpp"

namespace afeis::services {

Flags vehicle_flags() {
  Flags flags("afeis vehicle", "[--config FILE] [--adapter sim] [--id NAME] [FLAGS]",
              "The vehicle service: hosts one adapter for one vehicle, publishes its vehicle/capabilities and "
              "vehicle/status (every 0.2 s, with deadline and liveliness), runs the programs on vehicle/programs "
              "addressed to it (or to all: '*') one after another, and acknowledges each on vehicle/acks. ABORT "
              "stops it at once. Program ids are journalled in the state directory: a restarted service never "
              "runs a program again. Adapters: sim (the simulated vehicle). A robot on another DDS speaks the "
              "topics itself: docs/vehicle-contract.md.");
  flags.value("config", "FILE", "YAML configuration (deploy/config/vehicle-sim.yaml documents every key)")
      .value("id", "NAME", "the vehicle id (default: config 'id', else sim-1)")
      .value("adapter", "KIND", "the robot adapter (default: config 'adapter', else sim)")
      .value("state-dir", "DIR", "where the program journal lives (default: config 'state_dir', else " +
                                     default_state_dir() + ")")
      .value("time-scale", "X", "sim: simulated seconds per second (default: config sim.time_scale, else 1)")
      .toggle("fresh", "forget the program journal");
  return flags;
}

Result<VehicleSettings> read_vehicle_settings(const Flags& flags) {
  AFEIS_TRY(loaded, Config::load(flags.get("config").value_or("")));
  const Config& c = *loaded;
  AFEIS_CHECK(c.only({"id", "adapter", "state_dir", "status_period_s", "max_program_age_s", "sim"}));
  VehicleSettings s;
  AFEIS_TRY(id, c.text("id", "sim-1"));
  AFEIS_TRY(adapter, c.text("adapter", "sim"));
  AFEIS_TRY(state_dir, c.text("state_dir", default_state_dir()));
  AFEIS_TRY(period, c.number("status_period_s", 0.01, 0.9, 0.2));
  AFEIS_TRY(age, c.number("max_program_age_s", 0.1, 86400, 30));
  AFEIS_TRY(sim, c.section("sim"));
  AFEIS_CHECK(sim->only({"speed", "vertical_speed", "yaw_rate", "max_depth", "max_distance", "time_scale"}));
  AFEIS_TRY(speed, sim->number("speed", 0.01, 20, s.sim.speed));
  AFEIS_TRY(vertical, sim->number("vertical_speed", 0.01, 20, s.sim.vertical_speed));
  AFEIS_TRY(yaw, sim->number("yaw_rate", 0.1, 720, s.sim.yaw_rate));
  AFEIS_TRY(depth, sim->number("max_depth", 0.1, 11000, s.sim.max_depth));
  AFEIS_TRY(distance, sim->number("max_distance", 0.1, 100000, s.sim.max_distance));
  AFEIS_TRY(scale, sim->number("time_scale", 0.01, 1000, s.sim.time_scale));
  s.id = flags.get("id").value_or(*id);
  s.adapter = flags.get("adapter").value_or(*adapter);
  s.state_dir = flags.get("state-dir").value_or(*state_dir);
  s.fresh = flags.has("fresh");
  s.status_period_s = *period;
  s.max_program_age_s = *age;
  s.sim.speed = *speed;
  s.sim.vertical_speed = *vertical;
  s.sim.yaw_rate = *yaw;
  s.sim.max_depth = *depth;
  s.sim.max_distance = *distance;
  s.sim.time_scale = *scale;
  if (flags.has("time-scale")) {
    AFEIS_TRY(ts, flags.get_double("time-scale", 0.01, 1000));
    s.sim.time_scale = *ts;
  }
  const std::string id_from = flags.has("id") ? std::string("--id") : c.where("id");
  if (s.id == kAllVehicles) return Error{id_from + ": '*' addresses every vehicle; a vehicle's own id is a name"};
  AFEIS_CHECK(check_id(s.id, id_from));
  AFEIS_CHECK(check_adapter(s));
  return s;
}

}  // namespace afeis::services
