// How the topics name vehicles and interpreters.
#pragma once

namespace afeis::services {

// The vehicle id that addresses every vehicle (Program.vehicle_id).
inline constexpr const char* kAllVehicles = "*";

}  // namespace afeis::services
