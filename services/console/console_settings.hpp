// The console's settings: its flags (it has no YAML file).
#pragma once

#include <optional>
#include <string>

#include "afeis/common/flags.hpp"
#include "afeis/common/result.hpp"
#include "web_server.hpp"

namespace afeis::services {

struct ConsoleSettings {
  double summary_every_s = 0;  // also print the whole picture this often; 0: only at the end [s]
  double duration_s = 0;       // exit after this long; 0: until stopped [s]
  bool quiet_frames = false;   // do not print the cameras' gesture changes
  std::string id = "console";  // names its ABORT programs ("<id>/<unix ms>")
  std::optional<HttpAddress> http;  // serve the web console here (docs/web-console.md)
  bool allow_abort = false;    // the web page's ABORT button works
  std::string token;           // from --token-file: ABORT needs it; "": no token asked
  std::string tls_dir;         // --tls DIR: HTTPS with DIR/cert.pem, DIR/key.pem
};

// The command line of `afeis console`.
Flags console_flags();
// Errors name the flag.
Result<ConsoleSettings> read_console_settings(const Flags& flags);

}  // namespace afeis::services
