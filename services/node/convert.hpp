// Between the IDL types (afeis::msg, generated) and the libraries' plain
// C++ types: the one place where the two meet.
#pragma once

#include <string>
#include <vector>

#include "afeis/interpreter/interpreter.hpp"
#include "afeis/interpreter/program.hpp"
#include "afeis/msg/afeis.h"
#include "afeis/vehicle/adapter.hpp"
#include "plain_types.hpp"

namespace afeis::services {

void to_msg(const interpreter::Program& program, std::vector<msg::Command>* out);
interpreter::Program from_msg(const std::vector<msg::Command>& commands);

void to_msg(const vehicle::Capabilities& capabilities, msg::VehicleCapabilities* out);
vehicle::Capabilities from_msg(const msg::VehicleCapabilities& capabilities);

msg::Disposition to_msg(interpreter::Disposition disposition);
interpreter::Disposition from_msg(msg::Disposition disposition);
msg::AckKind to_msg(AckKind kind);
AckKind from_msg(msg::AckKind kind);
msg::VehicleMode to_msg(VehicleMode mode);

// "DOWN 1; SNAPSHOT" — a program as a person reads it.
std::string describe(const interpreter::Program& program);
// An IDL sequence of bounded strings as std::strings.
template <typename Seq>
std::vector<std::string> to_strings(const Seq& seq) {
  std::vector<std::string> out;
  for (const auto& x : seq) out.push_back(x.to_string());
  return out;
}
std::string describe(const interpreter::Command& command);

}  // namespace afeis::services
