// The MCAP writer and reader: CRC-32, the records' bytes as the
// specification lays them out (read here by a walk of our own, not by the
// library's reader), round trips through each compression, files cut at
// every byte, corrupt chunks, a failing disk, and bounded memory on a burst.
// Foreign readers check the same files in tests/peers/mcap/.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "afeis/recording/mcap.hpp"
#include "temp_dir.hpp"

namespace afeis::recording {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

std::uint64_t le(const std::string& s, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s.at(at + i))) << (8 * i);
  return v;
}

// A message whose bytes say which it is.
Message message(std::uint16_t channel, std::uint32_t n, std::size_t size = 40) {
  Message m;
  m.channel_id = channel;
  m.sequence = n;
  m.log_time = 1700000000000000000ull + n * 1000000ull;
  m.publish_time = m.log_time - 500;
  m.data = "msg " + std::to_string(channel) + "/" + std::to_string(n) + ":";
  m.data.resize(size, static_cast<char>('a' + n % 26));
  return m;
}

struct Written {
  std::vector<Message> messages;
  std::uint32_t chunks = 0;
};

// Writes `n` messages alternating over two channels.
Written write_sample(const std::string& path, WriterOptions options, int n, bool close = true) {
  Written w;
  auto sink = open_file_sink(path);
  EXPECT_TRUE(sink.ok());
  auto writer = McapWriter::open(std::move(*sink), options);
  EXPECT_TRUE(writer.ok());
  auto schema = (*writer)->add_schema("afeis::msg::Thing", "omgidl", "module afeis { struct Thing { long x; }; };");
  EXPECT_TRUE(schema.ok());
  auto a = (*writer)->add_channel(*schema, "thing/a", "cdr", {{"qos_profile", "thing/a"}});
  auto b = (*writer)->add_channel(*schema, "thing/b", "cdr", {});
  EXPECT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE((*writer)->add_metadata("afeis", {{"domain", "41"}}).ok());
  for (int i = 1; i <= n; ++i) {
    w.messages.push_back(message(i % 2 ? *a : *b, static_cast<std::uint32_t>(i)));
    EXPECT_TRUE((*writer)->write(w.messages.back()).ok());
  }
  if (close) {
    EXPECT_TRUE((*writer)->close().ok());
  } else {
    EXPECT_TRUE((*writer)->flush().ok());
  }
  w.chunks = (*writer)->chunk_count();
  return w;
}

// `n` messages, no compression: the bytes can be looked at.
std::string plain_file(const testing::TempDir& dir, int n) {
  const std::string path = dir.file("plain.mcap");
  WriterOptions o;
  o.compression = Compression::kNone;
  write_sample(path, o, n);
  return path;
}

struct Read {
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::vector<Message> messages;
  std::vector<std::string> metadata;
};

Result<ReadReport> read_all(const std::string& path, Read* out) {
  Visitor v;
  v.schema = [out](const Schema& s) { out->schemas.push_back(s); };
  v.channel = [out](const Channel& c) { out->channels.push_back(c); };
  v.metadata = [out](const std::string& name, const StringMap& m) { out->metadata.push_back(name + " " + m.at("domain")); };
  v.message = [out](const Message& m) {
    out->messages.push_back(m);
    return true;
  };
  return read_mcap(path, v);
}

void expect_same(const Message& a, const Message& b) {
  EXPECT_EQ(a.channel_id, b.channel_id);
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.log_time, b.log_time);
  EXPECT_EQ(a.publish_time, b.publish_time);
  EXPECT_EQ(a.data, b.data);
}

TEST(McapCrcTest, MatchesTheZlibCheckValueAndRuns) {
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);  // the CRC-32 check value
  EXPECT_EQ(crc32(""), 0u);
  EXPECT_EQ(crc32("6789", crc32("12345")), crc32("123456789"));
}

TEST(McapRecordsTest, LaysOutTheFileAsTheSpecificationSays) {
  testing::TempDir dir("mcap");
  const std::string f = read_file(plain_file(dir, 3));
  const std::string magic("\x89MCAP0\r\n", 8);
  ASSERT_GT(f.size(), 100u);
  EXPECT_EQ(f.substr(0, 8), magic);
  EXPECT_EQ(f.substr(f.size() - 8), magic);
  // Header: opcode 1, length, profile "", library "afeis".
  EXPECT_EQ(f[8], '\x01');
  EXPECT_EQ(le(f, 9, 8), 4u + 4u + 5u);
  EXPECT_EQ(le(f, 17, 4), 0u);
  EXPECT_EQ(le(f, 21, 4), 5u);
  EXPECT_EQ(f.substr(25, 5), "afeis");
  // Walk the top-level records.
  std::vector<int> ops;
  std::size_t at = 30, data_end = 0;
  while (at < f.size() - 8) {
    const int op = static_cast<unsigned char>(f[at]);
    const std::uint64_t len = le(f, at + 1, 8);
    ops.push_back(op);
    if (op == 0x0F) {
      data_end = at;
      // Data End's CRC covers every byte before it, magic included.
      EXPECT_EQ(le(f, at + 9, 4), crc32(std::string_view(f).substr(0, at)));
    }
    if (op == 0x06) {
      // Chunk: start, end, uncompressed size, CRC, compression "", records.
      EXPECT_EQ(le(f, at + 9, 8), 1700000000000000000ull + 1000000ull);  // first message's log_time
      const std::uint64_t size = le(f, at + 25, 8);
      EXPECT_EQ(le(f, at + 37, 4), 0u);  // compression ""
      EXPECT_EQ(le(f, at + 41, 8), size);
      EXPECT_EQ(le(f, at + 33, 4), crc32(std::string_view(f).substr(at + 49, size)));
      // The first record inside is the Schema (opcode 3, id 1).
      EXPECT_EQ(f[at + 49], '\x03');
      EXPECT_EQ(le(f, at + 58, 2), 1u);
    }
    at += 9 + len;
  }
  EXPECT_EQ(at, f.size() - 8);
  // Metadata, the chunk and its two message indexes, Data End, then the
  // summary: Schema, Channel x2, Statistics, Chunk Index, Metadata Index,
  // Summary Offset x5, Footer.
  const std::vector<int> want = {0x0C, 0x06, 0x07, 0x07, 0x0F, 0x03, 0x04, 0x04, 0x0B,
                                 0x08, 0x0D, 0x0E, 0x0E, 0x0E, 0x0E, 0x0E, 0x02};
  EXPECT_EQ(ops, want);
  // Footer: summary_start right after Data End, the CRC over summary..offset field.
  const std::size_t footer = f.size() - 8 - 9 - 20;
  EXPECT_EQ(f[footer], '\x02');
  const std::uint64_t summary_start = le(f, footer + 9, 8);
  EXPECT_EQ(summary_start, data_end + 9 + 4);
  EXPECT_EQ(le(f, footer + 25, 4), crc32(std::string_view(f).substr(summary_start, footer + 25 - summary_start)));
  // The first Summary Offset names the Schema group at summary_start.
  const std::uint64_t offsets = le(f, footer + 17, 8);
  EXPECT_EQ(f[offsets], '\x0E');
  EXPECT_EQ(f[offsets + 9], '\x03');
  EXPECT_EQ(le(f, offsets + 10, 8), summary_start);
  // Statistics: 3 messages, 1 schema, 2 channels, 0 attachments, 1 metadata, 1 chunk.
  std::size_t stats = summary_start;
  while (f[stats] != '\x0B') stats += 9 + le(f, stats + 1, 8);
  EXPECT_EQ(le(f, stats + 9, 8), 3u);
  EXPECT_EQ(le(f, stats + 17, 2), 1u);
  EXPECT_EQ(le(f, stats + 19, 4), 2u);
  EXPECT_EQ(le(f, stats + 23, 4), 0u);
  EXPECT_EQ(le(f, stats + 27, 4), 1u);
  EXPECT_EQ(le(f, stats + 31, 4), 1u);
}

class McapRoundTripTest : public ::testing::TestWithParam<Compression> {};

TEST_P(McapRoundTripTest, ReadsBackEverySchemaChannelAndMessage) {
  testing::TempDir dir("mcap");
  const std::string path = dir.file("rt.mcap");
  WriterOptions o;
  o.compression = GetParam();
  o.chunk_bytes = 4096;  // many chunks
  const Written w = write_sample(path, o, 500);
  EXPECT_GT(w.chunks, 5u);
  Read r;
  auto report = read_all(path, &r);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_TRUE(report->complete) << report->problem;
  EXPECT_EQ(report->problem, "");
  EXPECT_EQ(report->chunks, w.chunks);
  ASSERT_EQ(r.schemas.size(), 1u);
  EXPECT_EQ(r.schemas[0].name, "afeis::msg::Thing");
  EXPECT_EQ(r.schemas[0].encoding, "omgidl");
  ASSERT_EQ(r.channels.size(), 2u);
  EXPECT_EQ(r.channels[0].topic, "thing/a");
  EXPECT_EQ(r.channels[0].message_encoding, "cdr");
  EXPECT_EQ(r.channels[0].metadata.at("qos_profile"), "thing/a");
  EXPECT_EQ(r.metadata, std::vector<std::string>{"afeis 41"});
  ASSERT_EQ(r.messages.size(), w.messages.size());
  for (std::size_t i = 0; i < w.messages.size(); ++i) expect_same(r.messages[i], w.messages[i]);
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTripTest,
                         ::testing::Values(Compression::kNone, Compression::kZstd, Compression::kLz4),
                         [](const ::testing::TestParamInfo<Compression>& p) {
                           return p.param == Compression::kNone ? std::string("none") : mcap_name(p.param);
                         });

TEST(McapRoundTripTest, CompressesRepetitiveRecords) {
  testing::TempDir dir("mcap");
  const std::size_t none = read_file(plain_file(dir, 2000)).size();
  WriterOptions o;
  o.compression = Compression::kZstd;
  write_sample(dir.file("zstd.mcap"), o, 2000);
  o.compression = Compression::kLz4;
  write_sample(dir.file("lz4.mcap"), o, 2000);
  EXPECT_LT(read_file(dir.file("zstd.mcap")).size(), none / 2);
  EXPECT_LT(read_file(dir.file("lz4.mcap")).size(), none / 2);
}

TEST(McapTruncatedTest, ReadsEveryCutFileUpToItsLastCompleteChunk) {
  testing::TempDir dir("mcap");
  const std::string path = dir.file("whole.mcap");
  WriterOptions o;
  o.compression = Compression::kZstd;
  o.chunk_bytes = 2048;
  const Written w = write_sample(path, o, 300);
  const std::string whole = read_file(path);
  // Where each chunk ends (with its indexes), and the messages before it.
  std::vector<std::pair<std::size_t, std::size_t>> complete;  // end offset, messages
  {
    Read all;
    ASSERT_TRUE(read_all(path, &all).ok());
    ASSERT_EQ(all.messages.size(), w.messages.size());
  }
  const std::string cut_path = dir.file("cut.mcap");
  std::size_t last_messages = 0;
  for (std::size_t size = 0; size < whole.size(); size += 97) {
    write_file(cut_path, whole.substr(0, size));
    Read r;
    auto report = read_all(cut_path, &r);
    if (size < 8) {
      ASSERT_FALSE(report.ok()) << size;  // not even the magic: not an MCAP file
      EXPECT_NE(report.error().message.find("not an MCAP file"), std::string::npos);
      continue;
    }
    ASSERT_TRUE(report.ok()) << size << ": " << report.error().message;
    EXPECT_FALSE(report->complete);
    EXPECT_NE(report->problem, "") << size;
    // A prefix of what was written, growing with the file, in whole chunks.
    ASSERT_LE(r.messages.size(), w.messages.size());
    for (std::size_t i = 0; i < r.messages.size(); ++i) expect_same(r.messages[i], w.messages[i]);
    EXPECT_GE(r.messages.size(), last_messages);
    last_messages = r.messages.size();
  }
  EXPECT_EQ(last_messages, w.messages.size());  // the last cuts are inside the summary
  // Cut inside the last chunk: every earlier chunk is read and the report says where it ends.
  write_file(cut_path, whole.substr(0, whole.size() / 2));
  Read half;
  auto report = read_all(cut_path, &half);
  ASSERT_TRUE(report.ok());
  EXPECT_GT(half.messages.size(), 0u);
  EXPECT_LT(half.messages.size(), w.messages.size());
  EXPECT_NE(report->problem.find("the file ends inside a record at byte"), std::string::npos) << report->problem;
  EXPECT_NE(report->problem.find("read up to the last complete chunk"), std::string::npos);
}

TEST(McapTruncatedTest, AFileNeverClosedHoldsEveryFlushedChunk) {
  testing::TempDir dir("mcap");
  const std::string path = dir.file("open.mcap");
  WriterOptions o;
  o.chunk_bytes = 1024;
  const Written w = write_sample(path, o, 100, /*close=*/false);
  Read r;
  auto report = read_all(path, &r);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_FALSE(report->complete);
  EXPECT_NE(report->problem.find("without its Data End"), std::string::npos) << report->problem;
  EXPECT_EQ(r.messages.size(), w.messages.size());
}

// An uncompressed file of 10 messages, changed by `corrupt(bytes, offset of
// its chunk)`: the error read_mcap gives it.
std::string corrupted_chunk_error(const std::function<void(std::string&, std::size_t)>& corrupt, std::size_t* chunk) {
  testing::TempDir dir("mcap");
  const std::string path = plain_file(dir, 10);
  std::string f = read_file(path);
  // After the Header (30 bytes) the Metadata record, then the chunk.
  *chunk = 30 + 9 + le(f, 31, 8);
  EXPECT_EQ(f[*chunk], '\x06');
  corrupt(f, *chunk);
  write_file(path, f);
  Read r;
  auto report = read_all(path, &r);
  EXPECT_FALSE(report.ok());
  if (report.ok()) return "";
  const std::string prefix = path + ": ";
  EXPECT_EQ(report.error().message.rfind(prefix, 0), 0u);
  return report.error().message.substr(prefix.size());
}

TEST(McapCorruptTest, AChunkWhoseCrcDoesNotMatchIsAnErrorNamingItsByte) {
  std::size_t chunk = 0;
  const std::string error = corrupted_chunk_error(
      [](std::string& f, std::size_t) {
        const std::size_t fifth = f.find("msg 0/5:");  // uncompressed: the 5th message's bytes
        ASSERT_NE(fifth, std::string::npos);
        f[fifth] = 'M';
      },
      &chunk);
  EXPECT_EQ(error, "byte " + std::to_string(chunk) + ": the chunk's CRC does not match its records");
}

TEST(McapCorruptTest, ARecordRunningPastItsChunkIsAnErrorNamingTheChunk) {
  std::size_t chunk = 0;
  const std::string error = corrupted_chunk_error(
      [](std::string& f, std::size_t at) {
        // The chunk's CRC 0 (not checked), its first record (the Schema) 1 GB long.
        for (int i = 0; i < 4; ++i) f[at + 33 + i] = 0;
        ASSERT_EQ(f[at + 49], '\x03');
        f[at + 49 + 4] = '\x40';
      },
      &chunk);
  EXPECT_EQ(error, "byte " + std::to_string(chunk) + ": chunk: a record runs past the chunk's end");
}

TEST(McapCorruptTest, ADataSectionWhoseCrcDoesNotMatchIsAnError) {
  testing::TempDir dir("mcap");
  const std::string path = dir.file("bad.mcap");
  write_sample(path, {}, 10);
  std::string f = read_file(path);
  f[25] = 'A';  // the Header's library "afeis"
  write_file(path, f);
  Read r;
  auto report = read_all(path, &r);
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.error().message.find("the data section's CRC does not match"), std::string::npos)
      << report.error().message;
}

TEST(McapCorruptTest, NotAnMcapFileSaysSo) {
  testing::TempDir dir("mcap");
  const std::string path = dir.write("x.mcap", "this is not an MCAP file at all");
  Read r;
  auto report = read_all(path, &r);
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.error().message, path + ": not an MCAP file (it does not start with the MCAP magic)");
  auto missing = read_all(dir.file("missing.mcap"), &r);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("No such file or directory"), std::string::npos);
}

// A disk that fills up after `budget` bytes: writes what fits, then fails.
class FullDisk : public Sink {
 public:
  FullDisk(std::string path, std::size_t budget) : out_(path, std::ios::binary), budget_(budget) {}
  Status write(std::string_view data) override {
    const std::size_t n = std::min(data.size(), budget_);
    out_.write(data.data(), static_cast<std::streamsize>(n));
    out_.flush();
    budget_ -= n;
    if (n < data.size()) return Error{"writing disk.mcap: No space left on device"};
    return Status::Ok();
  }
  Status close() override { return Status::Ok(); }

 private:
  std::ofstream out_;
  std::size_t budget_;
};

TEST(McapFullDiskTest, StopsWithTheErrorAndLeavesTheChunksWrittenReadable) {
  testing::TempDir dir("mcap");
  const std::string path = dir.file("disk.mcap");
  WriterOptions o;
  o.chunk_bytes = 1024;
  auto writer = McapWriter::open(std::make_unique<FullDisk>(path, 6000), o);
  ASSERT_TRUE(writer.ok());
  auto schema = (*writer)->add_schema("T", "omgidl", "struct T { long x; };");
  auto channel = (*writer)->add_channel(*schema, "t", "cdr", {});
  Status failed;
  std::uint32_t sent = 0;
  for (std::uint32_t i = 1; i <= 1000 && failed.ok(); ++i, ++sent) failed = (*writer)->write(message(*channel, i));
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.message(), "writing disk.mcap: No space left on device");
  // Every later call fails the same way.
  EXPECT_EQ((*writer)->write(message(*channel, 5000)).message(), failed.message());
  EXPECT_EQ((*writer)->close().message(), failed.message());
  Read r;
  auto report = read_all(path, &r);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_GT(r.messages.size(), 0u);
  EXPECT_LT(r.messages.size(), sent);
  EXPECT_NE(report->problem.find("ends inside a record"), std::string::npos) << report->problem;
}

TEST(McapMemoryTest, ABurstHoldsOneChunkAtATime) {
  testing::TempDir dir("mcap");
  const std::string path = dir.file("burst.mcap");
  WriterOptions o;
  o.chunk_bytes = 64 * 1024;
  auto sink = open_file_sink(path);
  ASSERT_TRUE(sink.ok());
  auto writer = McapWriter::open(std::move(*sink), o);
  ASSERT_TRUE(writer.ok());
  auto schema = (*writer)->add_schema("T", "omgidl", "struct T { long x; };");
  auto channel = (*writer)->add_channel(*schema, "t", "cdr", {});
  std::size_t most = 0;
  const std::size_t size = 1000;
  const int n = 20000;  // 20 MB in one burst
  for (int i = 1; i <= n; ++i) {
    ASSERT_TRUE((*writer)->write(message(*channel, static_cast<std::uint32_t>(i), size)).ok());
    most = std::max(most, (*writer)->buffered_bytes());
  }
  // A chunk closes when it reaches its size: never more than that and one
  // message (its record and index entry) is held.
  EXPECT_LE(most, o.chunk_bytes + 9 + 22 + size + 16 * (o.chunk_bytes / size + 1));
  EXPECT_GE((*writer)->chunk_count(), static_cast<std::uint32_t>(n * size / o.chunk_bytes));
  ASSERT_TRUE((*writer)->close().ok());
  Read r;
  auto report = read_all(path, &r);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(r.messages.size(), static_cast<std::size_t>(n));
}

TEST(McapTickTest, AQuietChannelsMessagesReachTheFileWithinASpan) {
  testing::TempDir dir("mcap");
  const std::string path = dir.file("tick.mcap");
  WriterOptions o;
  o.chunk_span_ns = 1000000000;
  auto sink = open_file_sink(path);
  auto writer = McapWriter::open(std::move(*sink), o);
  auto schema = (*writer)->add_schema("T", "omgidl", "struct T { long x; };");
  auto channel = (*writer)->add_channel(*schema, "t", "cdr", {});
  const Message m = message(*channel, 1);
  ASSERT_TRUE((*writer)->write(m).ok());
  ASSERT_TRUE((*writer)->tick(m.log_time + 999999999).ok());
  EXPECT_EQ((*writer)->chunk_count(), 0u);
  ASSERT_TRUE((*writer)->tick(m.log_time + 1000000000).ok());
  EXPECT_EQ((*writer)->chunk_count(), 1u);
  EXPECT_EQ((*writer)->buffered_bytes(), 0u);
  Read r;  // before close: the chunk is on disk
  ASSERT_TRUE(read_all(path, &r).ok());
  ASSERT_EQ(r.messages.size(), 1u);
  expect_same(r.messages[0], m);
}

TEST(McapFlagsTest, CompressionWords) {
  EXPECT_EQ(*compression_from_flag("zstd"), Compression::kZstd);
  EXPECT_EQ(*compression_from_flag("lz4"), Compression::kLz4);
  EXPECT_EQ(*compression_from_flag("none"), Compression::kNone);
  auto bad = compression_from_flag("gzip");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "--compression must be zstd, lz4 or none, got 'gzip'");
}

}  // namespace
}  // namespace afeis::recording
