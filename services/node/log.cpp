#include "log.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <mutex>

namespace afeis::services {

namespace {

std::mutex log_mutex;
std::string log_service = "afeis";
LogLevel log_level = LogLevel::kInfo;
std::atomic<bool> stop_flag{false};

const char* level_name(LogLevel l) {
  switch (l) {
    case LogLevel::kError: return "error";
    case LogLevel::kWarn: return "warn";
    case LogLevel::kInfo: return "info";
    case LogLevel::kDebug: return "debug";
  }
  return "?";
}

extern "C" void on_stop_signal(int) { stop_flag.store(true); }

}  // namespace

void set_log(const std::string& service, LogLevel level) {
  std::lock_guard<std::mutex> lock(log_mutex);
  log_service = service;
  log_level = level;
}

void log(LogLevel level, const std::string& message) {
  std::lock_guard<std::mutex> lock(log_mutex);
  if (static_cast<int>(level) > static_cast<int>(log_level)) return;
  std::cerr << "[" << log_service << "] " << level_name(level) << ": " << message << std::endl;
}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return stop_flag.load(); }
void request_stop() { stop_flag.store(true); }

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace afeis::services
