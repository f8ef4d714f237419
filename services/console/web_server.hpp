// The web console's HTTP side (docs/web-console.md): serves the page, the
// gesture pictures and a Server-Sent Events stream of the newest snapshot
// and previews, and takes the ABORT button's POST. It knows nothing of DDS:
// the console hands it JSON (web_state.hpp) and an abort function.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "afeis/common/result.hpp"

namespace afeis::services {

struct HttpAddress {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port
};

// "ADDR:PORT" or "PORT" (on 127.0.0.1). Errors name `what` (the flag).
Result<HttpAddress> parse_http_address(const std::string& text, const std::string& what);

struct WebServerOptions {
  HttpAddress address;
  // POST /api/abort: sends ABORT to every vehicle and returns its program
  // id. Null: the button is refused (403), as without --allow-abort.
  std::function<Result<std::string>()> abort;
  // Serve the page's files from this folder instead of the copy compiled
  // into the program (for working on the page: $AFEIS_WEB_DIR). "": the copy.
  std::string asset_dir;
  int max_streams = 32;  // event streams at once; more get 503
  // Not empty: POST /api/abort needs the header `X-AFEIS-Token: <token>`
  // (compared in constant time; without it or wrong: 401).
  std::string token;
  // Both set: serve HTTPS with this certificate and key (PEM files).
  std::string tls_cert, tls_key;
};

class WebServer {
 public:
  // Binds and starts serving on threads of its own. An error names the
  // address (in use, not an address of this host), or the TLS files that
  // OpenSSL refused.
  static Result<std::unique_ptr<WebServer>> start(WebServerOptions options);
  ~WebServer();  // stops: closes every stream and joins the threads
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  int port() const;  // the bound port (the chosen one for port 0)
  bool tls() const;  // serves HTTPS
  // The newest `state` snapshot: every stream sends it next (an older one
  // not yet sent is skipped).
  void publish_state(std::string json);
  // The newest `preview` of `camera` (its JSON): likewise, per camera.
  void publish_preview(const std::string& camera, std::string json);
  int streams() const;  // event streams open now

  struct Impl;

 private:
  explicit WebServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace afeis::services
