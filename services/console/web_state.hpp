// What the web console sends to browsers (docs/web-console.md, "Events"):
// the `state` snapshot and the `preview` pictures, as JSON, rendered from a
// ConsoleCore. Pure functions: no server, no DDS.
#pragma once

#include <cstdint>
#include <string>

#include "console_core.hpp"

namespace afeis::services {

struct WebStateInfo {
  std::string console_id = "console";
  int domain = 0;
  bool allow_abort = false;
  bool token_required = false;  // ABORT needs the token (--token-file): the page asks for it
  std::int64_t start_ns = 0;  // the console's start: history times count from it
  std::int64_t now_ns = 0;
  std::uint64_t version = 0;  // counts the snapshots sent
};

// The `state` event's JSON object (one line).
std::string web_state_json(const ConsoleCore& core, const WebStateInfo& info);

// The `preview` event's JSON object for `camera`'s last preview; "" if it has none.
std::string web_preview_json(const std::string& camera, const CameraView& view);

// `bytes` in base64 (RFC 4648, with padding).
std::string base64(const std::uint8_t* bytes, std::size_t n);

}  // namespace afeis::services
