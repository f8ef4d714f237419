#include "web_server.hpp"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>

#include "afeis/interpreter/interpreter.hpp"
#include "afeis/synth/hand.hpp"
#include "afeis/synth/hand_render.hpp"
#include "web_assets.hpp"

// Last: it defines macros that OpenCV's and Eigen's headers trip over.
#include <httplib.h>

namespace afeis::services {

Result<HttpAddress> parse_http_address(const std::string& text, const std::string& what) {
  HttpAddress a;
  std::string port = text;
  const auto colon = text.rfind(':');
  if (colon != std::string::npos) {
    a.host = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (a.host.empty()) return Error{what + ": \"" + text + "\": no address before the ':' (e.g. 127.0.0.1:8080)"};
  }
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(port) > 65535) {
    return Error{what + ": \"" + text + "\": the port must be a number from 0 to 65535 (ADDR:PORT, e.g. 127.0.0.1:8080)"};
  }
  a.port = std::stoi(port);
  return a;
}

namespace {

constexpr int kGesturePx = 96;
constexpr auto kKeepAlive = std::chrono::seconds(2);

// The gesture pictures, rendered on first request.
class GesturePictures {
 public:
  // The PNG of gesture `name`; empty when the synthetic diver does not know it.
  std::string png(const std::string& name) {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = cache_.find(name);
    if (it != cache_.end()) return it->second;
    std::string out;
    if (auto index = synth::gesture_index(name)) {
      std::vector<std::uint8_t> buf;
      if (cv::imencode(".png", synth::gesture_thumbnail(*index, kGesturePx), buf)) out.assign(buf.begin(), buf.end());
    }
    if (cache_.size() < 512) cache_[name] = out;
    return out;
  }

 private:
  std::mutex mu_;
  std::map<std::string, std::string> cache_;
};

std::string event(const char* name, const std::string& json) {
  return std::string("event: ") + name + "\ndata: " + json + "\n\n";
}

}  // namespace

// Whether `given` is `token`, in a time that depends on their lengths only.
bool same_token(const std::string& given, const std::string& token) {
  unsigned char diff = given.size() == token.size() ? 0 : 1;
  for (std::size_t i = 0; i < given.size(); ++i) {
    diff |= static_cast<unsigned char>(given[i] ^ token[i % token.size()]);
  }
  return diff == 0;
}

struct WebServer::Impl {
  explicit Impl(std::unique_ptr<httplib::Server> s) : owned(std::move(s)) {}
  WebServerOptions options;
  std::unique_ptr<httplib::Server> owned;  // an httplib::SSLServer for HTTPS
  httplib::Server& server = *owned;
  std::thread thread;
  std::atomic<bool> listened{false};  // listen_after_bind returned
  int port = 0;

  // The newest snapshot and previews; `version` counts every publish.
  std::mutex mu;
  std::condition_variable changed;
  bool stopping = false;
  std::uint64_t version = 0;
  std::string state;
  std::uint64_t state_version = 0;
  struct Preview {
    std::string json;
    std::uint64_t version = 0;
  };
  std::map<std::string, Preview> previews;
  std::atomic<int> streams{0};

  GesturePictures pictures;

  // Per stream: what it has sent.
  struct Stream {
    std::uint64_t seen = 0;  // `version` when it last sent
    std::uint64_t state_sent = 0;
    std::map<std::string, std::uint64_t> previews_sent;
  };

  // Waits for news (or the keep-alive interval) and returns what `s` has not sent.
  std::string next(Stream& s) {
    std::unique_lock<std::mutex> lock(mu);
    changed.wait_for(lock, kKeepAlive, [&] { return stopping || version != s.seen; });
    if (stopping) return {};
    s.seen = version;
    std::string out;
    if (state_version != s.state_sent && !state.empty()) {
      out += event("state", state);
      s.state_sent = state_version;
    }
    for (const auto& [camera, p] : previews) {
      auto& sent = s.previews_sent[camera];
      if (sent != p.version) {
        out += event("preview", p.json);
        sent = p.version;
      }
    }
    return out.empty() ? std::string(": keep-alive\n\n") : out;
  }

  bool asset(const std::string& path, httplib::Response& res) {
    for (const auto& a : web_assets()) {
      if (a.path != path) continue;
      if (!options.asset_dir.empty()) {
        std::ifstream in(options.asset_dir + std::string(a.path), std::ios::binary);
        std::ostringstream body;
        body << in.rdbuf();
        if (!in) return false;
        res.set_content(body.str(), std::string(a.type).c_str());
      } else {
        res.set_content(a.body.data(), a.body.size(), std::string(a.type).c_str());
      }
      res.set_header("Cache-Control", "no-cache");
      return true;
    }
    return false;
  }

  void routes() {
    server.Get("/", [this](const httplib::Request&, httplib::Response& res) {
      if (!asset("/index.html", res)) res.status = 500;
    });
    server.Get(R"(/([a-z]+\.(js|css)))", [this](const httplib::Request& req, httplib::Response& res) {
      if (!asset("/" + std::string(req.matches[1]), res)) res.status = 404;
    });
    server.Get(R"(/gesture/([^/]{1,64})\.png)", [this](const httplib::Request& req, httplib::Response& res) {
      const std::string png = pictures.png(req.matches[1]);
      if (png.empty()) {
        res.status = 404;
        res.set_content("no gesture called " + std::string(req.matches[1]) + "\n", "text/plain");
        return;
      }
      res.set_content(png, "image/png");
      res.set_header("Cache-Control", "max-age=86400");
    });
    server.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
      std::lock_guard<std::mutex> lock(mu);
      res.set_content(state.empty() ? std::string("{}") : state, "application/json");
      res.set_header("Cache-Control", "no-store");
    });
    server.Get("/events", [this](const httplib::Request& req, httplib::Response& res) {
      if (streams.fetch_add(1) >= options.max_streams) {
        streams.fetch_sub(1);
        res.status = 503;
        res.set_content("too many event streams (at most " + std::to_string(options.max_streams) + ")\n",
                        "text/plain");
        return;
      }
      // cpp-httplib would gzip a text/* stream for a browser that accepts it,
      // holding events back until its buffer fills: the stream goes uncompressed.
      // (The request is the server's own non-const object, handed in as const.)
      const_cast<httplib::Request&>(req).headers.erase("Accept-Encoding");
      res.set_header("Cache-Control", "no-store");
      auto stream = std::make_shared<Stream>();
      res.set_chunked_content_provider(
          "text/event-stream",
          [this, stream](std::size_t, httplib::DataSink& sink) {
            const std::string out = next(*stream);
            if (out.empty()) return false;  // stopping
            return sink.write(out.data(), out.size());
          },
          [this](bool) { streams.fetch_sub(1); });
    });
    server.Post("/api/abort", [this](const httplib::Request& req, httplib::Response& res) {
      if (req.get_header_value("X-AFEIS-Confirm") != "ABORT") {
        res.status = 400;
        res.set_content("{\"error\":\"the header X-AFEIS-Confirm: ABORT is missing\"}", "application/json");
        return;
      }
      if (!options.abort) {
        res.status = 403;
        res.set_content("{\"error\":\"this console was started without --allow-abort\"}", "application/json");
        return;
      }
      if (!options.token.empty() && !same_token(req.get_header_value("X-AFEIS-Token"), options.token)) {
        res.status = 401;
        res.set_content("{\"error\":\"ABORT needs the console's token (the header X-AFEIS-Token; --token-file)\"}",
                        "application/json");
        return;
      }
      auto id = options.abort();
      if (!id.ok()) {
        res.status = 500;
        res.set_content("{\"error\":" + interpreter::json_string(id.error().message) + "}", "application/json");
        return;
      }
      res.set_content("{\"program_id\":" + interpreter::json_string(*id) + "}", "application/json");
    });
  }

  void stop() {
    {
      std::lock_guard<std::mutex> lock(mu);
      stopping = true;
    }
    changed.notify_all();
    server.stop();
    if (thread.joinable()) thread.join();
  }

  void publish(std::string* slot, std::uint64_t* slot_version, std::string json) {
    {
      std::lock_guard<std::mutex> lock(mu);
      *slot = std::move(json);
      *slot_version = ++version;
    }
    changed.notify_all();
  }
};

WebServer::WebServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

WebServer::~WebServer() { impl_->stop(); }

Result<std::unique_ptr<WebServer>> WebServer::start(WebServerOptions options) {
  std::unique_ptr<httplib::Server> server;
  if (!options.tls_cert.empty()) {
    auto ssl = std::make_unique<httplib::SSLServer>(options.tls_cert.c_str(), options.tls_key.c_str());
    if (!ssl->is_valid()) {
      return Error{"--tls: OpenSSL refused the certificate " + options.tls_cert + " or the key " + options.tls_key +
                   " (not PEM, or not a pair)"};
    }
    server = std::move(ssl);
  } else {
    server = std::make_unique<httplib::Server>();
  }
  auto impl = std::make_unique<Impl>(std::move(server));
  impl->options = std::move(options);
  const HttpAddress& a = impl->options.address;
  // Event streams hold a thread each; the rest are short requests.
  const int threads = impl->options.max_streams + 16;
  impl->server.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  impl->server.set_keep_alive_timeout(1);
  // SO_REUSEADDR only: cpp-httplib's default also sets SO_REUSEPORT, with
  // which a second console on the same port would share it, not fail.
  impl->server.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  impl->server.set_payload_max_length(4096);
  impl->routes();
  const std::string where = a.host + ":" + std::to_string(a.port);
  errno = 0;
  if (a.port == 0) {
    impl->port = impl->server.bind_to_any_port(a.host);
    if (impl->port <= 0) return Error{"--http " + where + ": cannot listen: " + std::strerror(errno)};
  } else {
    if (!impl->server.bind_to_port(a.host, a.port)) {
      return Error{"--http " + where + ": cannot listen" + (errno ? std::string(": ") + std::strerror(errno) : "") +
                   " (in use, or not an address of this host?)"};
    }
    impl->port = a.port;
  }
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] {
    raw->server.listen_after_bind();
    raw->listened = true;
  });
  // Until it runs, stop() would not reach it (and the join in ~WebServer would wait forever).
  while (!impl->server.is_running() && !impl->listened) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return std::unique_ptr<WebServer>(new WebServer(std::move(impl)));
}

int WebServer::port() const { return impl_->port; }

bool WebServer::tls() const { return !impl_->options.tls_cert.empty(); }

void WebServer::publish_state(std::string json) { impl_->publish(&impl_->state, &impl_->state_version, std::move(json)); }

void WebServer::publish_preview(const std::string& camera, std::string json) {
  std::string* slot = nullptr;
  std::uint64_t* version = nullptr;
  {
    std::lock_guard<std::mutex> lock(impl_->mu);
    auto& p = impl_->previews[camera];
    slot = &p.json;
    version = &p.version;
  }
  impl_->publish(slot, version, std::move(json));
}

int WebServer::streams() const { return impl_->streams.load(); }

}  // namespace afeis::services
