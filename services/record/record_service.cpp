// afeis record: joins the domain like the console and writes every sample
// of every AFEIS topic (or --topics) to an MCAP file as it arrives
// (docs/recording.md). `afeis record info FILE` is in record_info.cpp.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>

#include "afeis/recording/idl_schema.hpp"
#include "recording_file.hpp"
#include "service.hpp"
#include "services.hpp"
#include "topic_io.hpp"

namespace afeis::services {
namespace {

namespace rec = afeis::recording;
namespace fs = std::filesystem;

struct RecordSettings {
  std::string out;
  std::vector<std::string> topics;
  double duration_s = 0;
  rec::Compression compression = rec::Compression::kZstd;
};

Flags record_flags() {
  Flags flags("afeis record", "--out FILE [--topics LIST] [--duration S] [FLAGS]  |  afeis record info FILE",
              "Records every sample of every AFEIS topic (or those of --topics) to an MCAP file as it arrives, "
              "with its reception time and the writer's source time stamp; the file describes its own types "
              "(omgidl schemas, CDR messages: Foxglove opens it). Ctrl-C (or --duration) closes the file; a file "
              "cut by a crash is readable up to its last complete chunk, about a second before the end. "
              "'afeis record info FILE' tells what a file holds (docs/recording.md).");
  flags.value("out", "FILE", "the MCAP file to write (replaced if it exists)")
      .value("topics", "LIST", "comma-separated topics to record (default: all)")
      .value("duration", "S", "stop after S seconds; 0: until stopped", "0")
      .value("compression", "C", "chunk compression: zstd, lz4 or none", "zstd");
  return flags;
}

Result<RecordSettings> read_record_settings(const Flags& flags) {
  RecordSettings s;
  if (!flags.has("out")) return Error{"missing --out FILE"};
  s.out = *flags.get("out");
  const fs::path parent = fs::absolute(s.out).parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) return Error{"--out " + s.out + ": the folder " + parent.string() + " does not exist"};
  if (fs::is_directory(s.out, ec)) return Error{"--out " + s.out + ": is a directory"};
  s.topics = recordable_topics();
  if (flags.has("topics")) {
    AFEIS_TRY(topics, parse_topic_list(*flags.get("topics"), "--topics"));
    s.topics = *topics;
  }
  AFEIS_TRY(duration, flags.get_double("duration", 0, 1e9));
  s.duration_s = *duration;
  AFEIS_TRY(compression, rec::compression_from_flag(*flags.get("compression")));
  s.compression = *compression;
  return s;
}

class RecordService : public Service {
 public:
  RecordService(RecordSettings s, CommonOptions common, std::unique_ptr<rec::McapWriter> writer)
      : s_(std::move(s)), common_(std::move(common)), writer_(std::move(writer)) {}

  Status open(Node& node) override {
    std::map<std::string, std::uint16_t> schema_ids;
    for (auto& io : all_topic_ios()) {
      if (std::find(s_.topics.begin(), s_.topics.end(), io->topic()) == s_.topics.end()) continue;
      if (!schema_ids.count(io->type())) {
        AFEIS_TRY(text, rec::idl_schema(kAfeisIdl, io->type()));
        AFEIS_TRY(id, writer_->add_schema(io->type(), "omgidl", *text));
        schema_ids[io->type()] = *id;
      }
      AFEIS_TRY(channel, writer_->add_channel(schema_ids[io->type()], io->topic(), "cdr",
                                              {{"qos_profile", io->topic()}, {"profiles", common_.profiles},
                                               {"key", io->key()}}));
      AFEIS_CHECK(io->open_reader(node));
      topics_.push_back({std::move(io), *channel, 0, 0});
    }
    std::string list;
    for (const auto& t : s_.topics) list += (list.empty() ? "" : ",") + t;
    AFEIS_CHECK(writer_->add_metadata("afeis", {{"domain", std::to_string(common_.domain)},
                                                {"profiles", common_.profiles},
                                                {"topics", list},
                                                {"started_ns", std::to_string(now_ns())}}));
    start_ = std::chrono::steady_clock::now();
    std::cout << "recording " << topics_.size() << " topics on domain " << common_.domain << " to " << s_.out
              << std::endl;
    return Status::Ok();
  }

  std::chrono::milliseconds period() const override { return std::chrono::milliseconds(100); }

  Result<bool> turn() override {
    if (Status st = drain(); !st.ok()) return lost(st);
    if (Status st = writer_->tick(static_cast<std::uint64_t>(now_ns())); !st.ok()) return lost(st);
    return !(s_.duration_s > 0 &&
             std::chrono::steady_clock::now() - start_ >= std::chrono::duration<double>(s_.duration_s));
  }

  void close() override {
    // What arrived since the last turn is recorded too; a reader that
    // fails now still leaves the file closed.
    if (!failed_) {
      if (Status st = drain(); !st.ok()) log_error(lost(st).message);
    }
    if (failed_) return;  // the write that failed was reported: the file ends with its last chunk
    if (Status st = writer_->close(); !st.ok()) {
      log_error(st.message() + "; " + s_.out + " is readable up to its last complete chunk");
      return;
    }
    std::cout << "recorded " << writer_->message_count() << " messages in " << writer_->chunk_count()
              << " chunks (" << writer_->bytes_written() << " bytes) to " << s_.out << ":";
    for (const auto& t : topics_) std::cout << " " << t.io->topic() << " " << t.count;
    std::cout << std::endl;
  }

 private:
  struct Recorded {
    std::unique_ptr<TopicIo> io;
    std::uint16_t channel;
    std::uint32_t sequence;
    std::uint64_t count;
  };
  // Takes every sample that arrived into the file.
  Status drain() {
    for (auto& t : topics_) {
      Status failed;
      auto n = t.io->take([&](std::string cdr, std::int64_t source_ns, std::int64_t reception_ns) {
        if (!failed.ok()) return;
        rec::Message m;
        m.channel_id = t.channel;
        m.sequence = ++t.sequence;
        m.log_time = static_cast<std::uint64_t>(reception_ns > 0 ? reception_ns : now_ns());
        m.publish_time = source_ns > 0 ? static_cast<std::uint64_t>(source_ns) : m.log_time;
        m.data = std::move(cdr);
        failed = writer_->write(m);
        if (failed.ok()) ++t.count;
      });
      if (!n.ok()) return n.error();
      if (!failed.ok()) return failed;
    }
    return Status::Ok();
  }
  // A failed write leaves the file as it is (the writer refuses more); a
  // failed reader leaves it to close().
  Error lost(const Status& st) {
    failed_ = writer_->failed();
    if (!failed_) return st.error();
    return Error{st.message() + "; " + s_.out + " is readable up to its last complete chunk"};
  }

  RecordSettings s_;
  CommonOptions common_;
  std::unique_ptr<rec::McapWriter> writer_;
  std::vector<Recorded> topics_;
  std::chrono::steady_clock::time_point start_;
  bool failed_ = false;
};

}  // namespace

int run_record_info(const std::vector<std::string>& args);

int run_record(const std::vector<std::string>& args) {
  if (!args.empty() && args[0] == "info") return run_record_info({args.begin() + 1, args.end()});
  ServiceDef<RecordSettings> def{
      record_flags(), read_record_settings, [](const RecordSettings&) { return std::string("record"); },
      [](RecordSettings&& s, const CommonOptions& common) -> Result<std::unique_ptr<Service>> {
        rec::WriterOptions o;
        o.compression = s.compression;
        o.library = "afeis 0.1.0 (afeis record)";
        AFEIS_TRY(sink, rec::open_file_sink(s.out));
        AFEIS_TRY(writer, rec::McapWriter::open(std::move(*sink), o));
        return std::unique_ptr<Service>(std::make_unique<RecordService>(std::move(s), common, std::move(*writer)));
      },
      // Its identity under --security: the recorder role (docs/security.md).
      [](const RecordSettings&) { return std::string("record"); }};
  return run_service(std::move(def), args);
}

}  // namespace afeis::services
