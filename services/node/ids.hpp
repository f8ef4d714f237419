// How the topics name vehicles, interpreters and cameras. An id is a name,
// never a path: it appears in topics (string<64> keys), in logs and in the
// journals' file names (<state_dir>/<id>.signals, <id>.programs), so its
// alphabet and length are defined once, here, and checked at every entry:
// flags, YAML files and the DDS samples that name one.
#pragma once

#include <cstddef>
#include <string>

#include "afeis/common/result.hpp"

namespace afeis::services {

// The vehicle id that addresses every vehicle (Program.vehicle_id).
inline constexpr const char* kAllVehicles = "*";

// An id: 1 to kMaxIdLength characters of A-Z a-z 0-9 and . _ -, starting
// with a letter or a digit (so never ".", "..", a hidden file or an option).
inline constexpr std::size_t kMaxIdLength = 64;  // the IDL's string<64>

// Ok, or an error "`what`: ID: RULE" naming the rule the id breaks;
// `what` says where it came from ("--id", "interpreter.yaml:2: id",
// "a vehicle/status sample's vehicle_id"). The id is quoted escaped.
Status check_id(const std::string& id, const std::string& what);

// A program id: "<interpreter id>/<n>", n a decimal number from 1 without
// leading zeros. Ok, or an error naming `what` and the rule.
Status check_program_id(const std::string& id, const std::string& what);

}  // namespace afeis::services
