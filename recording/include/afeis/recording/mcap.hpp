// MCAP files (https://mcap.dev/spec, major version 0), written and read
// here from the specification: records, chunks (none, zstd or LZ4 frames),
// message indexes, the summary with its offsets, the footer, and every CRC.
// No DDS: a message is bytes on a channel at a time. docs/recording.md says
// what afeis record puts in them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "afeis/common/result.hpp"

namespace afeis::recording {

// CRC-32 as zlib and MCAP compute it (polynomial 0xEDB88320, reflected, all
// ones in and out). Running: crc32(b, crc32(a)) == crc32(a + b).
std::uint32_t crc32(std::string_view data, std::uint32_t crc = 0);

enum class Compression { kNone, kZstd, kLz4 };
// "none", "zstd", "lz4" (the flag's words); the error names the word.
Result<Compression> compression_from_flag(const std::string& word);
// The name MCAP gives it in a chunk: "", "zstd", "lz4".
const char* mcap_name(Compression c);

using StringMap = std::map<std::string, std::string>;

struct Schema {
  std::uint16_t id = 0;  // from 1
  std::string name;      // "afeis::msg::GestureFrame"
  std::string encoding;  // "omgidl"
  std::string data;      // the schema's text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // "cdr"
  StringMap metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;      // [ns] when it was recorded
  std::uint64_t publish_time = 0;  // [ns] when it was published
  std::string data;
};

// Where a writer's bytes go: a file, or (in tests) a fault behind it.
class Sink {
 public:
  virtual ~Sink() = default;
  // Writes all of `data`. Error: the system's reason ("No space left on
  // device"); part of `data` may be written.
  virtual Status write(std::string_view data) = 0;
  // Flushes and closes. Error: data may be lost.
  virtual Status close() = 0;
};
// Creates (or truncates) `path`. Errors name the path and the reason.
Result<std::unique_ptr<Sink>> open_file_sink(const std::string& path);

struct WriterOptions {
  Compression compression = Compression::kZstd;
  std::size_t chunk_bytes = 1 << 20;        // a chunk closes when its records reach this [B]
  std::uint64_t chunk_span_ns = 1000000000;  // ... or its oldest message is this old [ns] (tick())
  std::string library = "afeis";             // the Header's library
  std::string profile;                       // the Header's profile ("": none of the well-known ones)
};

// Writes one MCAP file. Records go into the open chunk; a chunk is closed,
// compressed and written (with its message indexes) when it is full or old
// enough, so memory holds one chunk and, per chunk, one index entry. A
// failed write leaves the file readable up to the last chunk written
// before it, and every later call fails with the same error. Not thread-safe.
class McapWriter {
 public:
  // Writes the magic and the Header. Error: the sink's.
  static Result<std::unique_ptr<McapWriter>> open(std::unique_ptr<Sink> sink, WriterOptions options);
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // A schema (ids from 1) and a channel on it (ids from 0); their records go
  // into the open chunk, before any message on them. Error: more than 65535,
  // or an unknown schema id.
  Result<std::uint16_t> add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  Result<std::uint16_t> add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& encoding,
                                    const StringMap& metadata);
  // A Metadata record, written at once (in the data section, outside the
  // open chunk).
  Status add_metadata(const std::string& name, const StringMap& metadata);
  // Appends `message` to the open chunk (closing it first when full). Error:
  // an unknown channel, or a failed write.
  Status write(const Message& message);
  // Closes the open chunk if its first message is chunk_span_ns older than
  // `now_ns`: a quiet topic's last messages reach the file within a span.
  Status tick(std::uint64_t now_ns);
  // Writes the open chunk now.
  Status flush();
  // Writes the open chunk, Data End, the summary, its offsets, the Footer
  // and the magic, and closes the sink. Further calls fail.
  Status close();

  // Bytes held in memory for the open chunk (records and index) [B].
  std::size_t buffered_bytes() const;
  std::uint64_t message_count() const { return message_count_; }
  std::uint32_t chunk_count() const;  // chunks written
  std::uint64_t bytes_written() const { return offset_; }
  // A write to the sink failed: the file ends with the last chunk written.
  bool failed() const { return failed_.has_value(); }

 private:
  struct ChunkIndex;
  McapWriter(std::unique_ptr<Sink> sink, WriterOptions options);
  Status emit(const std::string& bytes);  // to the sink, counting offset and the data CRC
  Status write_chunk();

  std::unique_ptr<Sink> sink_;
  WriterOptions options_;
  std::optional<Error> failed_;
  bool closed_ = false;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> metadata_index_;  // offset, length
  std::vector<std::string> metadata_names_;
  // The open chunk.
  std::string chunk_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // time, offset
  std::vector<ChunkIndex> chunk_indexes_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
};

// What read_mcap found besides the records.
struct ReadReport {
  // The file ends with Data End, a summary whose CRC matches and the Footer
  // and magic; the data section's CRC matched.
  bool complete = false;
  // Why it is not complete ("" when it is): the file is cut inside a record.
  std::string problem;
  std::uint64_t chunks = 0;    // complete chunks read
  std::uint64_t messages = 0;  // messages passed on
};

// What read_mcap passes on, in file order. Any callback may be empty.
struct Visitor {
  std::function<void(const Schema&)> schema;
  std::function<void(const Channel&)> channel;
  std::function<void(const std::string& name, const StringMap&)> metadata;
  // Return false to stop reading (the report then says stopped early).
  std::function<bool(const Message&)> message;
};

// Reads `path` from its start, record by record, into `visitor`: every
// schema, channel, metadata and message of the data section (chunks
// decompressed and CRC-checked). A file cut inside a record (a crash, a full
// disk) is read up to its last complete record and the report says where it
// ends. Errors name the file and the byte offset: not an MCAP file, a chunk
// whose CRC does not match, a record that contradicts itself, an unknown
// compression, a summary or data section CRC that does not match.
Result<ReadReport> read_mcap(const std::string& path, const Visitor& visitor);

}  // namespace afeis::recording
