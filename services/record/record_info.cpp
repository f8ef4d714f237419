// afeis record info FILE: what a recorded dive holds: its topics with their
// types and counts, its time range, and the programs sent.
#include <algorithm>
#include <ctime>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "convert.hpp"
#include "recording_file.hpp"
#include "topic_io.hpp"

namespace afeis::services {
namespace {

std::string utc(std::uint64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1000000000ull);
  std::tm tm{};
  gmtime_r(&s, &tm);
  std::ostringstream o;
  o << std::put_time(&tm, "%Y-%m-%d %H:%M:%S") << "." << std::setw(3) << std::setfill('0')
    << (ns / 1000000ull) % 1000 << " UTC";
  return o.str();
}

std::string seconds(double s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1) << s;
  return o.str();
}

}  // namespace

int run_record_info(const std::vector<std::string>& args) {
  Flags flags("afeis record info", "FILE",
              "Tells what a recorded dive holds: every topic with its type and message count, the time range, "
              "and the programs sent on vehicle/programs. A file cut by a crash is read up to its last complete "
              "chunk, and the line 'cut:' says where it ends. Exit 0 for a readable file, 2 for one that is not.");
  flags.positionals("FILE", 1);
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  if (flags.args().size() != 1) return flags.usage_error("give one FILE");
  const std::string path = flags.args()[0];
  std::map<std::uint16_t, std::uint64_t> counts;
  std::uint64_t first = 0, last = 0, messages = 0;
  std::vector<std::pair<std::uint64_t, std::string>> programs;  // log_time, what
  std::optional<Error> bad;
  auto on_message = [&](const recording::Channel& c, const recording::Message& m) {
    ++counts[c.id];
    first = messages == 0 ? m.log_time : std::min(first, m.log_time);
    last = std::max(last, m.log_time);
    ++messages;
    if (c.topic == topic::kPrograms.name) {
      auto p = decode_cdr<msg::ProgramPubSubType>(m.data, path + ": vehicle/programs message " + std::to_string(m.sequence));
      if (!p.ok()) {
        bad = p.error();
        return false;
      }
      programs.emplace_back(m.log_time, p->program_id().to_string() + " → " +
                         (p->vehicle_id().to_string() == kAllVehicles ? std::string("all vehicles")
                                                                      : p->vehicle_id().to_string()) +
                         ": " + (p->kind() == msg::PROGRAM_ABORT ? std::string("ABORT") : describe(from_msg(p->commands()))));
    }
    return true;
  };
  auto rec = read_recording(path, on_message);
  if (!rec.ok()) return flags.usage_error(rec.error().message);
  if (bad) return flags.usage_error(bad->message);
  std::cout << path << ": " << messages << " messages in " << rec->report.chunks << " chunks";
  if (messages > 0) {
    std::cout << ", " << seconds(static_cast<double>(last - first) / 1e9) << " s from " << utc(first) << " to "
              << utc(last);
  }
  std::cout << "\n";
  if (!rec->report.complete) std::cout << "cut: " << rec->report.problem << "\n";
  std::cout << "topics:\n";
  for (const auto& [id, c] : rec->channels) {
    const auto s = rec->schemas.find(c.schema_id);
    std::string name = c.topic;
    name.resize(std::max<std::size_t>(name.size() + 1, 22), ' ');
    std::string type = s == rec->schemas.end() ? "?" : s->second.name;
    type.resize(std::max<std::size_t>(type.size() + 1, 34), ' ');
    std::cout << "  " << name << type << counts[id] << "\n";
  }
  std::cout << "programs sent: " << programs.size() << "\n";
  for (const auto& [t, what] : programs) {
    std::cout << "  [" << seconds(static_cast<double>(t - first) / 1e9) << " s] " << what << "\n";
  }
  return kExitOk;
}

}  // namespace afeis::services
