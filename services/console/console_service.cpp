// afeis console: the text-mode topside view (docs/dds.md). The shell prints
// the lines the Observer (a ConsoleCore fed from every topic) returns.
#include <chrono>
#include <cstdlib>
#include <iostream>

#include "console_settings.hpp"
#include "observer.hpp"
#include "service.hpp"
#include "services.hpp"
#include "web_console.hpp"

namespace afeis::services {
namespace {

class ConsoleService : public Service {
 public:
  explicit ConsoleService(ConsoleSettings settings) : s_(settings) {}

  Status open(Node& node) override {
    AFEIS_TRY(observer, Observer::create(node, s_.http.has_value()));
    observer_ = std::move(*observer);
    std::cout << "console on domain " << domain_ << std::endl;
    if (s_.http) {
      WebConsoleOptions options = web_options(*s_.http, s_.allow_abort, s_.id, domain_);
      options.token = s_.token;
      options.tls_dir = s_.tls_dir;
      AFEIS_TRY(web, WebConsole::start(node, *observer_, options));
      web_ = std::move(*web);
      std::cout << "web console on " << web_->url() << (s_.allow_abort ? (s_.token.empty() ? " (ABORT button enabled)" : " (ABORT button enabled, with the token)") : "")
                << std::endl;
    }
    start_ = clock::now();
    next_summary_ = start_ + seconds(s_.summary_every_s);
    return Status::Ok();
  }

  std::chrono::milliseconds period() const override { return std::chrono::milliseconds(100); }

  Result<bool> turn() override {
    for (const auto& line : observer_->poll()) {
      if (s_.quiet_frames && line.rfind("camera ", 0) == 0 && line.find(": model ") == std::string::npos) continue;
      std::cout << line << "\n";
    }
    std::cout.flush();
    if (web_) web_->update();
    const auto now = clock::now();
    if (s_.summary_every_s > 0 && now >= next_summary_) {
      print_summary();
      next_summary_ = now + seconds(s_.summary_every_s);
    }
    // Its output is the console's whole job: once it cannot be written (a
    // full disk, the reader of its pipe gone) the console stops, and main
    // reports why.
    if (!std::cout) return Error{"the standard output cannot be written; stopping"};
    return !(s_.duration_s > 0 && now - start_ >= seconds(s_.duration_s));
  }

  void close() override {
    web_.reset();
    if (!observer_) return;
    std::cout << "summary:\n";
    print_summary();
  }

  void set_domain(int domain) { domain_ = domain; }

 private:
  using clock = std::chrono::steady_clock;
  static clock::duration seconds(double s) {
    return std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(s));
  }
  void print_summary() {
    for (const auto& line : observer_->summary()) std::cout << "| " << line << "\n";
    std::cout.flush();
  }

  ConsoleSettings s_;
  int domain_ = 0;
  std::unique_ptr<Observer> observer_;
  std::unique_ptr<WebConsole> web_;
  clock::time_point start_, next_summary_;
};

}  // namespace

int run_console(const std::vector<std::string>& args) {
  ServiceDef<ConsoleSettings> def{
      console_flags(), read_console_settings, [](const ConsoleSettings&) { return std::string("console"); },
      [](ConsoleSettings&& s, const CommonOptions& common) -> Result<std::unique_ptr<Service>> {
        auto service = std::make_unique<ConsoleService>(s);
        service->set_domain(common.domain);
        return std::unique_ptr<Service>(std::move(service));
      },
      [](const ConsoleSettings& s) { return s.id; }};
  return run_service(std::move(def), args);
}

}  // namespace afeis::services
