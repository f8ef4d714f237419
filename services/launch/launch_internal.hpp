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

// Where a message about a service's `key` points ("" for the service
// itself; `index` for an entry of the list `key`): Config::where() for a file
// read ("f.yaml:5: services[0].after[0]"), in_code() for one built in code.
using Locate =
    std::function<std::string(std::size_t service, const std::string& key, std::optional<std::size_t> index)>;

// "services[0].after[0]": the same names, without file and line.
std::string in_code(std::size_t service, const std::string& key, std::optional<std::size_t> index);

// Checks names, run/exec and `after` (unknown names, cycles); returns the
// indices of file.services in start order.
Result<std::vector<std::size_t>> check_services(const LaunchFile& file, const Locate& locate = in_code);

}  // namespace afeis::services
