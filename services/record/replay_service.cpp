// afeis replay FILE: publishes a recorded dive's samples again, at their
// recorded pace scaled by --speed; --from TOPIC replays the stage that
// writes TOPIC and the stages before it, so that live services take over
// after it (docs/recording.md, "Replay").
#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <thread>

#include "recording_file.hpp"
#include "service.hpp"
#include "services.hpp"
#include "topic_io.hpp"

namespace afeis::services {
namespace {

struct ReplaySettings {
  std::string file;
  std::vector<std::string> topics;  // empty: all in the file
  double speed = 1.0;               // 0: as fast as it goes
  double wait_readers_s = 5.0;
  int readers = 1;
};

Flags replay_flags() {
  Flags flags("afeis replay", "FILE [--speed X] [--topics LIST | --from TOPIC] [FLAGS]",
              "Publishes the samples of a recorded dive (afeis record) again, each at its recorded time scaled by "
              "--speed, with the recorded stamps and ids, on each topic's QoS profile. --from gesture/frames "
              "replays only the recognizer's topics, so that a fresh interpreter (another keymap, another "
              "confirmation filter) and vehicle run on a real dive; --from vehicle/programs replays the "
              "interpreter's too, for a fresh vehicle. Exits 0 when every sample was published.");
  flags.positionals("FILE", 1)
      .value("speed", "X", "2: twice as fast; 0: as fast as it goes", "1")
      .value("topics", "LIST", "comma-separated topics to replay (default: every topic in the file)")
      .value("from", "TOPIC", "replay the stage that writes TOPIC and the stages before it")
      .value("wait-readers", "S",
             "before starting, wait up to S seconds for --readers readers of the first replayed topic in pipeline "
             "order (gesture/frames with --from gesture/frames)", "5")
      .value("readers", "N", "readers to wait for", "1");
  return flags;
}

Result<ReplaySettings> read_replay_settings(const Flags& flags) {
  ReplaySettings s;
  if (flags.args().size() != 1) return Error{"give one FILE"};
  s.file = flags.args()[0];
  AFEIS_TRY(speed, flags.get_double("speed", 0, 1000));
  s.speed = *speed;
  AFEIS_TRY(wait, flags.get_double("wait-readers", 0, 3600));
  s.wait_readers_s = *wait;
  AFEIS_TRY(readers, flags.get_int("readers", 0, 1000));
  s.readers = static_cast<int>(*readers);
  if (flags.has("topics") && flags.has("from")) return Error{"give --topics or --from, not both"};
  if (flags.has("topics")) {
    AFEIS_TRY(topics, parse_topic_list(*flags.get("topics"), "--topics"));
    s.topics = *topics;
  }
  if (flags.has("from")) {
    AFEIS_TRY(from, parse_topic_list(*flags.get("from"), "--from"));
    if (from->size() != 1) return Error{"--from: one topic"};
    const auto ios = all_topic_ios();
    Stage last = Stage::kRecognizer;
    for (const auto& io : ios) {
      if (io->topic() == from->front()) last = io->stage();
    }
    for (const auto& io : ios) {
      if (io->stage() <= last) s.topics.push_back(io->topic());
    }
  }
  // Read it through once now: a file that is no recording is a usage error,
  // before anything joins the domain.
  AFEIS_TRY(rec, read_recording(s.file, nullptr));
  if (!rec->report.complete) log_warn(s.file + ": " + rec->report.problem);
  return s;
}

class ReplayService : public Service {
 public:
  explicit ReplayService(ReplaySettings s) : s_(std::move(s)) {}

  Status open(Node& node) override {
    AFEIS_TRY(rec, read_recording(s_.file, nullptr));
    for (auto& io : all_topic_ios()) {
      const bool wanted = s_.topics.empty() || std::find(s_.topics.begin(), s_.topics.end(), io->topic()) != s_.topics.end();
      bool opened = false;
      for (const auto& [id, c] : rec->channels) {
        if (!wanted || c.topic != io->topic()) continue;
        if (!opened) AFEIS_CHECK(io->open_writer(node));
        if (!first_io_) first_io_ = io.get();
        opened = true;
        by_channel_[id] = io.get();
      }
      if (wanted) ios_.push_back(std::move(io));
    }
    for (const auto& [id, c] : rec->channels) {
      if (!by_channel_.count(id) && s_.topics.empty()) log_warn(s_.file + ": topic " + c.topic + " is not ours; not replayed");
    }
    std::cout << "replaying " << by_channel_.size() << " topics of " << s_.file << " at speed " << s_.speed
              << std::endl;
    return Status::Ok();
  }

  std::chrono::milliseconds period() const override { return std::chrono::milliseconds(0); }

  // The whole replay in one turn: the file is read chunk by chunk and each
  // message published when its time comes.
  Result<bool> turn() override {
    wait_for_readers();
    using clock = std::chrono::steady_clock;
    const clock::time_point start = clock::now();
    std::optional<std::uint64_t> first;
    Status failed;
    std::uint64_t published = 0;
    auto on_message = [&](const recording::Channel&, const recording::Message& m) {
      const auto io = by_channel_.find(m.channel_id);
      if (io == by_channel_.end()) return true;
      if (!first) first = m.log_time;
      if (s_.speed > 0 && m.log_time > *first) {
        const auto due = start + std::chrono::duration_cast<clock::duration>(
                                     std::chrono::duration<double>(static_cast<double>(m.log_time - *first) / 1e9 / s_.speed));
        while (clock::now() < due) {
          if (stop_requested()) return false;
          std::this_thread::sleep_until(std::min(due, clock::now() + std::chrono::milliseconds(50)));
        }
      }
      if (stop_requested()) return false;
      failed = io->second->publish(m.data);
      if (!failed.ok()) return false;
      ++published;
      return true;
    };
    AFEIS_TRY(rec, read_recording(s_.file, on_message));
    if (!failed.ok()) return failed.error();
    std::cout << "replayed " << published << " messages of " << s_.file << std::endl;
    // Reliable samples still on their way to late readers get a moment.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    return false;
  }

 private:
  void wait_for_readers() {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                              std::chrono::duration<double>(s_.wait_readers_s));
    for (;;) {
      if (!first_io_ || first_io_->matched() >= s_.readers) return;
      if (stop_requested()) return;
      if (std::chrono::steady_clock::now() >= until) {
        log_warn("no " + std::to_string(s_.readers) + " readers of " + first_io_->topic() + " after " +
                 std::to_string(s_.wait_readers_s) + " s; replaying anyway");
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  ReplaySettings s_;
  std::vector<std::unique_ptr<TopicIo>> ios_;
  std::map<std::uint16_t, TopicIo*> by_channel_;
  TopicIo* first_io_ = nullptr;  // the first replayed topic in pipeline order
};

}  // namespace

int run_replay(const std::vector<std::string>& args) {
  ServiceDef<ReplaySettings> def{
      replay_flags(), read_replay_settings, [](const ReplaySettings&) { return std::string("replay"); },
      [](ReplaySettings&& s, const CommonOptions&) -> Result<std::unique_ptr<Service>> {
        return std::unique_ptr<Service>(std::make_unique<ReplayService>(std::move(s)));
      },
      // No role is made for it (docs/security.md): --security names the missing identity.
      [](const ReplaySettings&) { return std::string("replay"); }};
  return run_service(std::move(def), args);
}

}  // namespace afeis::services
