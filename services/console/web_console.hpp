// The web console on a ConsoleCore (docs/web-console.md): a WebServer fed
// with snapshots of the core after each poll, and the ABORT button's
// writer. `afeis console --http` and `afeis demo --web` both run one.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "console_core.hpp"
#include "node.hpp"
#include "web_server.hpp"
#include "web_state.hpp"

namespace afeis::services {

struct WebConsoleOptions {
  HttpAddress address;
  bool allow_abort = false;  // the ABORT button works (a vehicle/abort writer)
  std::string console_id = "console";  // ABORT program ids are "<console_id>/<unix ms>"
  int domain = 0;
  std::string asset_dir;  // WebServerOptions::asset_dir
  std::string token;      // WebServerOptions::token: ABORT needs it
  std::string tls_dir;    // HTTPS with TLS_DIR/cert.pem and TLS_DIR/key.pem; "": HTTP
};

// The options for `address`; the page's files come from $AFEIS_WEB_DIR when it is set.
WebConsoleOptions web_options(const HttpAddress& address, bool allow_abort, const std::string& console_id, int domain);

class WebConsole {
 public:
  // Starts the server; with allow_abort opens a vehicle/abort writer on
  // `node`. `core` and `node` must outlive it.
  static Result<std::unique_ptr<WebConsole>> start(Node& node, const ConsoleCore& core, WebConsoleOptions options);

  // After each poll of the core: a new snapshot when the picture moved (at
  // most 5 a second), and every new preview.
  void update();

  int port() const { return server_->port(); }
  std::string url() const;  // http:// or https://
  const WebServer& server() const { return *server_; }

 private:
  WebConsole(const ConsoleCore& core, WebConsoleOptions options) : core_(core), options_(std::move(options)) {}
  Result<std::string> abort();

  const ConsoleCore& core_;
  WebConsoleOptions options_;
  std::unique_ptr<WebServer> server_;
  Writer<msg::Program>* abort_out_ = nullptr;
  std::mutex abort_mu_;
  std::int64_t last_abort_ms_ = 0;
  std::int64_t start_ns_ = 0;
  std::uint64_t core_version_ = ~0ull;
  std::uint64_t snapshots_ = 0;
  std::chrono::steady_clock::time_point last_publish_;
  std::map<std::string, std::uint64_t> previews_sent_;  // camera → previews count
};

}  // namespace afeis::services
