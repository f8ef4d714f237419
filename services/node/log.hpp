// What every service process has besides DDS: its log, its stop flag, the
// clock of the IDL's time stamps. Cores may use these; none includes Fast DDS.
#pragma once

#include <cstdint>
#include <string>

namespace afeis::services {

enum class LogLevel { kError, kWarn, kInfo, kDebug };

// Logging to stderr: "[service] level: message", filtered by level.
void set_log(const std::string& service, LogLevel level);
void log(LogLevel level, const std::string& message);
inline void log_error(const std::string& m) { log(LogLevel::kError, m); }
inline void log_warn(const std::string& m) { log(LogLevel::kWarn, m); }
inline void log_info(const std::string& m) { log(LogLevel::kInfo, m); }
inline void log_debug(const std::string& m) { log(LogLevel::kDebug, m); }

// SIGINT and SIGTERM set a flag that service loops poll.
void install_stop_handlers();
bool stop_requested();
void request_stop();

// Nanoseconds since the Unix epoch (the IDL's stamp_ns).
std::int64_t now_ns();

}  // namespace afeis::services
