// McapWriter: the open chunk in memory, everything else on its way to the
// sink as soon as it is complete (docs/recording.md, "The file").
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <tuple>

#include "bytes.hpp"

namespace afeis::recording {

using namespace detail;

namespace {

class FileSink : public Sink {
 public:
  FileSink(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  ~FileSink() override {
    if (fd_ >= 0) ::close(fd_);
  }
  Status write(std::string_view data) override {
    while (!data.empty()) {
      const ssize_t n = ::write(fd_, data.data(), data.size());
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) return Error{"writing " + path_ + ": " + std::strerror(errno)};
      data.remove_prefix(static_cast<std::size_t>(n));
    }
    return Status::Ok();
  }
  Status close() override {
    const int fd = fd_;
    fd_ = -1;
    if (fd < 0) return Status::Ok();
    if (::fsync(fd) != 0 && errno != EINVAL) {
      const int e = errno;
      ::close(fd);
      return Error{"writing " + path_ + ": " + std::strerror(e)};
    }
    if (::close(fd) != 0) return Error{"closing " + path_ + ": " + std::strerror(errno)};
    return Status::Ok();
  }

 private:
  int fd_;
  std::string path_;
};

std::string schema_record(const Schema& s) {
  Out r;
  r.u16(s.id).str(s.name).str(s.encoding).str(s.data);
  return record(kSchema, r.bytes());
}

std::string channel_record(const Channel& c) {
  Out r;
  r.u16(c.id).u16(c.schema_id).str(c.topic).str(c.message_encoding).map(c.metadata);
  return record(kChannel, r.bytes());
}

}  // namespace

Result<std::unique_ptr<Sink>> open_file_sink(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Error{"cannot create " + path + ": " + std::strerror(errno)};
  return std::unique_ptr<Sink>(std::make_unique<FileSink>(fd, path));
}

struct McapWriter::ChunkIndex {
  std::uint64_t start_time = 0, end_time = 0, offset = 0, length = 0;
  std::map<std::uint16_t, std::uint64_t> index_offsets;
  std::uint64_t index_length = 0, compressed_size = 0, uncompressed_size = 0;
};

McapWriter::McapWriter(std::unique_ptr<Sink> sink, WriterOptions options)
    : sink_(std::move(sink)), options_(std::move(options)) {}

McapWriter::~McapWriter() = default;

std::uint32_t McapWriter::chunk_count() const { return static_cast<std::uint32_t>(chunk_indexes_.size()); }

Result<std::unique_ptr<McapWriter>> McapWriter::open(std::unique_ptr<Sink> sink, WriterOptions options) {
  std::unique_ptr<McapWriter> w(new McapWriter(std::move(sink), std::move(options)));
  Out header;
  header.str(w->options_.profile).str(w->options_.library);
  AFEIS_CHECK(w->emit(std::string(kMagic, kMagicSize) + record(kHeader, header.bytes())));
  return w;
}

Status McapWriter::emit(const std::string& bytes) {
  if (failed_) return *failed_;
  if (closed_) return Error{"the MCAP file is closed"};
  Status st = sink_->write(bytes);
  if (!st.ok()) {
    failed_ = st.error();
    return st;
  }
  data_crc_ = crc32(bytes, data_crc_);
  offset_ += bytes.size();
  return Status::Ok();
}

Result<std::uint16_t> McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                             const std::string& data) {
  if (schemas_.size() >= 65535) return Error{"more than 65535 schemas in one MCAP file"};
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  chunk_ += schema_record(s);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

Result<std::uint16_t> McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                              const std::string& encoding, const StringMap& metadata) {
  if (channels_.size() >= 65535) return Error{"more than 65535 channels in one MCAP file"};
  if (schema_id == 0 || schema_id > schemas_.size()) {
    return Error{"channel " + topic + ": no schema " + std::to_string(schema_id)};
  }
  Channel c{static_cast<std::uint16_t>(channels_.size()), schema_id, topic, encoding, metadata};
  chunk_ += channel_record(c);
  channel_counts_[c.id] = 0;
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

Status McapWriter::add_metadata(const std::string& name, const StringMap& metadata) {
  Out r;
  r.str(name).map(metadata);
  const std::string bytes = record(kMetadata, r.bytes());
  const std::uint64_t at = offset_;
  AFEIS_CHECK(emit(bytes));
  metadata_index_.emplace_back(at, bytes.size());
  metadata_names_.push_back(name);
  return Status::Ok();
}

Status McapWriter::write(const Message& m) {
  if (failed_) return *failed_;
  if (m.channel_id >= channels_.size()) return Error{"no channel " + std::to_string(m.channel_id)};
  const std::uint64_t at = chunk_.size();
  Out r;
  r.u16(m.channel_id).u32(m.sequence).u64(m.log_time).u64(m.publish_time).raw(m.data);
  chunk_ += record(kMessage, r.bytes());
  if (!chunk_has_messages_) {
    chunk_start_ = chunk_end_ = m.log_time;
    chunk_has_messages_ = true;
  }
  chunk_start_ = std::min(chunk_start_, m.log_time);
  chunk_end_ = std::max(chunk_end_, m.log_time);
  chunk_index_[m.channel_id].emplace_back(m.log_time, at);
  first_time_ = message_count_ == 0 ? m.log_time : std::min(first_time_, m.log_time);
  last_time_ = std::max(last_time_, m.log_time);
  ++message_count_;
  ++channel_counts_[m.channel_id];
  if (chunk_.size() >= options_.chunk_bytes) return write_chunk();
  return Status::Ok();
}

Status McapWriter::tick(std::uint64_t now_ns) {
  if (chunk_has_messages_ && now_ns >= chunk_start_ && now_ns - chunk_start_ >= options_.chunk_span_ns) {
    return write_chunk();
  }
  return Status::Ok();
}

Status McapWriter::flush() { return write_chunk(); }

std::size_t McapWriter::buffered_bytes() const {
  std::size_t n = chunk_.size();
  for (const auto& [channel, entries] : chunk_index_) n += entries.size() * 16;
  return n;
}

Status McapWriter::write_chunk() {
  if (failed_) return *failed_;
  if (chunk_.empty()) return Status::Ok();
  AFEIS_TRY(packed, compress(options_.compression, chunk_));
  ChunkIndex ci;
  ci.start_time = chunk_has_messages_ ? chunk_start_ : 0;
  ci.end_time = chunk_has_messages_ ? chunk_end_ : 0;
  ci.offset = offset_;
  ci.compressed_size = packed->size();
  ci.uncompressed_size = chunk_.size();
  Out c;
  c.u64(ci.start_time).u64(ci.end_time).u64(chunk_.size()).u32(crc32(chunk_)).str(mcap_name(options_.compression));
  c.u64(packed->size()).raw(*packed);
  std::string bytes = record(kChunk, c.bytes());
  ci.length = bytes.size();
  for (const auto& [channel, entries] : chunk_index_) {
    Out array;
    for (const auto& [time, at] : entries) array.u64(time).u64(at);
    Out r;
    r.u16(channel).str(array.bytes());
    ci.index_offsets[channel] = offset_ + bytes.size();
    bytes += record(kMessageIndex, r.bytes());
  }
  ci.index_length = bytes.size() - ci.length;
  AFEIS_CHECK(emit(bytes));
  chunk_indexes_.push_back(std::move(ci));
  chunk_.clear();
  chunk_.shrink_to_fit();  // a burst's chunk is not kept for the quiet time after it
  chunk_index_.clear();
  chunk_has_messages_ = false;
  return Status::Ok();
}

Status McapWriter::close() {
  if (closed_) return Error{"the MCAP file is closed already"};
  AFEIS_CHECK(write_chunk());
  {
    Out r;
    r.u32(data_crc_);
    AFEIS_CHECK(emit(record(kDataEnd, r.bytes())));
  }
  // The summary, grouped by opcode, each group's place noted for its Summary Offset.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  std::vector<std::tuple<Op, std::uint64_t, std::uint64_t>> groups;
  auto group = [&](Op op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t start = summary_start + summary.size();
    for (const auto& r : records) summary += r;
    groups.emplace_back(op, start, summary_start + summary.size() - start);
  };
  std::vector<std::string> records;
  for (const Schema& s : schemas_) records.push_back(schema_record(s));
  group(kSchema, records);
  records.clear();
  for (const Channel& c : channels_) records.push_back(channel_record(c));
  group(kChannel, records);
  records.clear();
  {
    Out counts;
    for (const auto& [channel, n] : channel_counts_) counts.u16(channel).u64(n);
    Out r;
    r.u64(message_count_).u16(static_cast<std::uint16_t>(schemas_.size())).u32(static_cast<std::uint32_t>(channels_.size()));
    r.u32(0).u32(static_cast<std::uint32_t>(metadata_index_.size())).u32(chunk_count());
    r.u64(message_count_ ? first_time_ : 0).u64(message_count_ ? last_time_ : 0).str(counts.bytes());
    group(kStatistics, {record(kStatistics, r.bytes())});
  }
  for (const ChunkIndex& ci : chunk_indexes_) {
    Out offsets;
    for (const auto& [channel, at] : ci.index_offsets) offsets.u16(channel).u64(at);
    Out r;
    r.u64(ci.start_time).u64(ci.end_time).u64(ci.offset).u64(ci.length).str(offsets.bytes()).u64(ci.index_length);
    r.str(mcap_name(options_.compression)).u64(ci.compressed_size).u64(ci.uncompressed_size);
    records.push_back(record(kChunkIndex, r.bytes()));
  }
  group(kChunkIndex, records);
  records.clear();
  for (std::size_t i = 0; i < metadata_index_.size(); ++i) {
    Out r;
    r.u64(metadata_index_[i].first).u64(metadata_index_[i].second).str(metadata_names_[i]);
    records.push_back(record(kMetadataIndex, r.bytes()));
  }
  group(kMetadataIndex, records);
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& [op, start, length] : groups) {
    Out r;
    r.u8(op).u64(start).u64(length);
    summary += record(kSummaryOffset, r.bytes());
  }
  // The footer's CRC covers the summary, its offsets and the footer up to the CRC.
  Out footer;
  footer.u8(kFooter).u64(20).u64(summary_start).u64(summary_offset_start);
  summary += footer.bytes();
  Out tail;
  tail.u32(crc32(summary)).raw(std::string_view(kMagic, kMagicSize));
  AFEIS_CHECK(emit(summary + tail.bytes()));
  closed_ = true;
  Status st = sink_->close();
  if (!st.ok()) failed_ = st.error();
  return st;
}

}  // namespace afeis::recording
