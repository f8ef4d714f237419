#include "web_console.hpp"

#include <algorithm>
#include <cstdlib>

#include "log.hpp"

namespace afeis::services {

namespace {
constexpr auto kMinInterval = std::chrono::milliseconds(200);  // 5 snapshots a second at most
}

WebConsoleOptions web_options(const HttpAddress& address, bool allow_abort, const std::string& console_id, int domain) {
  WebConsoleOptions o;
  o.address = address;
  o.allow_abort = allow_abort;
  o.console_id = console_id;
  o.domain = domain;
  if (const char* dir = std::getenv("AFEIS_WEB_DIR")) o.asset_dir = dir;
  return o;
}

Result<std::unique_ptr<WebConsole>> WebConsole::start(Node& node, const ConsoleCore& core, WebConsoleOptions options) {
  std::unique_ptr<WebConsole> w(new WebConsole(core, std::move(options)));
  w->start_ns_ = now_ns();
  if (w->options_.allow_abort) AFEIS_CHECK(node.open(topic::kAbort, &w->abort_out_));
  WebServerOptions so;
  so.address = w->options_.address;
  so.asset_dir = w->options_.asset_dir;
  so.token = w->options_.token;
  if (!w->options_.tls_dir.empty()) {
    so.tls_cert = w->options_.tls_dir + "/cert.pem";
    so.tls_key = w->options_.tls_dir + "/key.pem";
  }
  WebConsole* raw = w.get();
  if (w->options_.allow_abort) so.abort = [raw] { return raw->abort(); };
  AFEIS_TRY(server, WebServer::start(std::move(so)));
  w->server_ = std::move(*server);
  w->update();
  return w;
}

std::string WebConsole::url() const {
  const std::string host = options_.address.host.find(':') != std::string::npos ? "[" + options_.address.host + "]"
                                                                                  : options_.address.host;
  return std::string(server_->tls() ? "https://" : "http://") + host + ":" + std::to_string(port()) + "/";
}

void WebConsole::update() {
  const auto now = std::chrono::steady_clock::now();
  if (core_.version() != core_version_ && now - last_publish_ >= kMinInterval) {
    core_version_ = core_.version();
    last_publish_ = now;
    WebStateInfo info;
    info.console_id = options_.console_id;
    info.domain = options_.domain;
    info.allow_abort = options_.allow_abort;
    info.token_required = !options_.token.empty();
    info.start_ns = start_ns_;
    info.now_ns = now_ns();
    info.version = ++snapshots_;
    server_->publish_state(web_state_json(core_, info));
  }
  for (const auto& [id, camera] : core_.cameras()) {
    auto& sent = previews_sent_[id];
    if (camera.previews == sent) continue;
    sent = camera.previews;
    server_->publish_preview(id, web_preview_json(id, camera));
  }
}

// On a server thread: the DDS writer is safe to share, the id's clock is ours.
Result<std::string> WebConsole::abort() {
  std::lock_guard<std::mutex> lock(abort_mu_);
  // Unique across restarts of the console: vehicles run a program id once.
  const std::int64_t ms = std::max(now_ns() / 1'000'000, last_abort_ms_ + 1);
  last_abort_ms_ = ms;
  msg::Program p;
  p.vehicle_id(kAllVehicles);
  p.program_id(options_.console_id + "/" + std::to_string(ms));
  p.interpreter_id(options_.console_id);
  p.seq(static_cast<std::uint64_t>(ms));
  p.stamp_ns(now_ns());
  p.kind(msg::PROGRAM_ABORT);
  AFEIS_CHECK(abort_out_->write(p));
  log_warn("ABORT " + p.program_id().to_string() + " sent to every vehicle from the web console");
  return p.program_id().to_string();
}

}  // namespace afeis::services
