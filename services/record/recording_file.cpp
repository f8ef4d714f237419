// The layout of a recording (docs/recording.md) read back: the channels
// and schemas of a file, its topics, the frames dryrun --mcap feeds on.
#include "recording_file.hpp"

#include <optional>
#include <set>

#include "convert.hpp"
#include "topic_io.hpp"

namespace afeis::services {

const std::vector<std::string>& recordable_topics() {
  static const std::vector<std::string> topics = [] {
    std::vector<std::string> out;
    for (const auto& io : all_topic_ios()) out.push_back(io->topic());
    return out;
  }();
  return topics;
}

Result<std::vector<std::string>> parse_topic_list(const std::string& list, const std::string& flag) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  std::size_t from = 0;
  for (;;) {
    const std::size_t comma = list.find(',', from);
    const std::string t = list.substr(from, comma == std::string::npos ? std::string::npos : comma - from);
    bool known = false;
    for (const auto& k : recordable_topics()) known = known || k == t;
    if (!known) {
      std::string all;
      for (const auto& k : recordable_topics()) all += (all.empty() ? "" : ", ") + k;
      return Error{flag + ": unknown topic '" + t + "' (the topics: " + all + ")"};
    }
    if (seen.insert(t).second) out.push_back(t);
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return out;
}

Result<Recording> read_recording(
    const std::string& path,
    const std::function<bool(const recording::Channel&, const recording::Message&)>& on_message) {
  Recording rec;
  std::optional<Error> bad;
  recording::Visitor v;
  v.schema = [&](const recording::Schema& s) { rec.schemas[s.id] = s; };
  v.channel = [&](const recording::Channel& c) { rec.channels[c.id] = c; };
  v.message = [&](const recording::Message& m) {
    const auto c = rec.channels.find(m.channel_id);
    if (c == rec.channels.end()) {
      bad = Error{path + ": a message on channel " + std::to_string(m.channel_id) + ", which the file never defines"};
      return false;
    }
    return !on_message || on_message(c->second, m);
  };
  AFEIS_TRY(report, recording::read_mcap(path, v));
  if (bad) return *bad;
  rec.report = *report;
  return rec;
}

Result<RecordedFrames> read_recorded_frames(const std::string& path, const std::string& source) {
  RecordedFrames out;
  out.source = source;
  std::map<std::string, std::vector<std::string>> vocabularies;
  std::set<std::string> cameras;
  std::optional<Error> bad;
  bool any_frames = false;
  auto on_message = [&](const recording::Channel& c, const recording::Message& m) {
    const std::string where = path + ": " + c.topic + " message " + std::to_string(m.sequence);
    if (c.topic == topic::kVocabulary.name) {
      auto v = decode_cdr<msg::GestureVocabularyPubSubType>(m.data, where);
      if (!v.ok()) {
        bad = v.error();
        return false;
      }
      const std::string id = v->source_id().to_string();
      vocabularies[id] = to_strings(v->classes());
      if (out.source.empty()) out.source = id;
    } else if (c.topic == topic::kFrames.name) {
      any_frames = true;
      auto f = decode_cdr<msg::GestureFramePubSubType>(m.data, where);
      if (!f.ok()) {
        bad = f.error();
        return false;
      }
      const std::string id = f->source_id().to_string();
      cameras.insert(id);
      if (out.source.empty() || id != out.source) return true;
      const auto names = vocabularies.find(id);
      if (names == vocabularies.end()) {
        ++out.skipped;
        return true;
      }
      interpreter::Recognition r;
      r.t_ms = f->stamp_ns() / 1000000;
      if (!out.frames.empty() && r.t_ms < out.frames.back().t_ms) r.t_ms = out.frames.back().t_ms;
      const int k = f->class_index();
      if (k >= 0 && static_cast<std::size_t>(k) < names->second.size()) {
        r.gesture = names->second[static_cast<std::size_t>(k)];
        r.confidence = f->confidence();
      }
      out.frames.push_back(std::move(r));
    }
    return true;
  };
  AFEIS_TRY(rec, read_recording(path, on_message));
  if (bad) return *bad;
  out.problem = rec->report.problem;
  if (!any_frames) return Error{path + ": no gesture/frames in the recording"};
  if (out.frames.empty() && out.skipped == 0) {
    std::string all;
    for (const auto& id : cameras) all += (all.empty() ? "" : ", ") + id;
    return Error{path + ": no frames of camera '" + out.source + "' (the cameras: " + all + ")"};
  }
  return out;
}

}  // namespace afeis::services
