// A Launcher of real afeis services on one DDS domain whose output (and its
// own events) the test keeps as text, for asserting on logs and for saying
// what happened when a wait fails. Header-only; link afeis_launch.
#pragma once

#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "launch.hpp"

namespace afeis::testing {

class CapturedLaunch {
 public:
  // Services of `binary` on `domain`, at log level info, with the Fast DDS
  // profiles `profiles` ("": the services' default).
  CapturedLaunch(const std::string& binary, int domain, const std::string& profiles = "") {
    services::LauncherOptions options;
    options.output = [this](const std::string& service, const std::string& line, bool) {
      append("[" + service + "] " + line + "\n");
    };
    options.events = [this](const std::string& e) { append("[launch] " + e + "\n"); };
    services::CommonFlags flags;
    flags.domain = domain;
    flags.log_level = "info";
    if (!profiles.empty()) flags.profiles = profiles;
    launcher_ = std::make_unique<services::Launcher>(binary, flags, options);
  }
  ~CapturedLaunch() { stop(); }

  // Adds `afeis <run...>` as service `name`; start() starts them all.
  void add(const std::string& name, std::vector<std::string> run) {
    services::ServiceSpec s;
    s.name = name;
    s.run = std::move(run);
    file_.services.push_back(std::move(s));
  }
  Status start() { return launcher_->start(file_); }
  // Starts the services of `file` instead.
  Status start(const services::LaunchFile& file) { return launcher_->start(file); }
  services::Launcher& launcher() { return *launcher_; }
  void stop() { launcher_->stop(std::chrono::seconds(3)); }

  // Everything the services and the launcher said so far.
  std::string log() const {
    std::lock_guard<std::mutex> lock(m_);
    return log_;
  }

 private:
  void append(const std::string& s) {
    std::lock_guard<std::mutex> lock(m_);
    log_ += s;
  }
  mutable std::mutex m_;
  std::string log_;
  services::LaunchFile file_;
  std::unique_ptr<services::Launcher> launcher_;
};

}  // namespace afeis::testing
