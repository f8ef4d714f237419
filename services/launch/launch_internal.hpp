// Shared between the launch sources; not part of the public API.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "launch.hpp"

namespace afeis::services {

// "never" | "on-failure" | "always"; nullopt for anything else.
std::optional<RestartPolicy> parse_restart_policy(const std::string& text);

// The file line of a service's field ("" for the service itself, "after#N"
// for its Nth `after` entry); 0 when unknown (a file built in code).
using Locate = std::function<int(std::size_t service, const std::string& field)>;

// Checks names, run/exec and `after` (unknown names, cycles); returns the
// indices of file.services in start order.
Result<std::vector<std::size_t>> check_services(const LaunchFile& file, const Locate& locate);

}  // namespace afeis::services
