// read_mcap: one pass from the start of the file, record by record, so that
// a file cut by a crash is read as far as it goes (docs/recording.md, "What
// survives a crash"). The summary is checked, not needed.
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "bytes.hpp"

namespace afeis::recording {

using namespace detail;

namespace {

// No record of ours comes near this; a larger length is a corrupt file, not
// a reason to allocate it [B].
constexpr std::uint64_t kMaxRecord = 1ull << 31;

std::string op_name(std::uint8_t op) {
  static const char* const names[] = {"",           "Header",         "Footer",     "Schema",
                                      "Channel",    "Message",        "Chunk",      "Message Index",
                                      "Chunk Index", "Attachment",    "Attachment Index", "Statistics",
                                      "Metadata",   "Metadata Index", "Summary Offset", "Data End"};
  if (op >= 1 && op <= 0x0F) return names[op];
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%02X", op);
  return std::string("record ") + buf;
}

class Reader {
 public:
  Reader(std::string path, const Visitor& v) : path_(std::move(path)), v_(v) {}

  Result<ReadReport> run() {
    struct stat st {};
    if (::stat(path_.c_str(), &st) != 0) return Error{"cannot open " + path_ + ": " + std::strerror(errno)};
    if (!S_ISREG(st.st_mode)) return Error{path_ + ": not a regular file"};
    size_ = static_cast<std::uint64_t>(st.st_size);
    in_.open(path_, std::ios::binary);
    if (!in_) return Error{"cannot open " + path_ + ": " + std::strerror(errno)};
    std::string magic(kMagicSize, '\0');
    if (size_ < kMagicSize || !read(magic.data(), kMagicSize) || magic != std::string(kMagic, kMagicSize)) {
      return Error{path_ + ": not an MCAP file (it does not start with the MCAP magic)"};
    }
    data_crc_ = crc32(magic);
    offset_ = kMagicSize;
    bool first = true;
    for (;;) {
      const std::uint64_t at = offset_;
      if (size_ - at == 0) {
        report_.problem = "the file ends at byte " + std::to_string(at) + " without its Data End" + kCut;
        return done();
      }
      if (size_ - at < kRecordPrefix) return cut(at);
      std::string prefix(kRecordPrefix, '\0');
      if (!read(prefix.data(), kRecordPrefix)) return read_error(at);
      In p(prefix);
      const std::uint8_t op = p.u8();
      const std::uint64_t length = p.u64();
      if (length > size_ - at - kRecordPrefix) return cut(at);
      if (length > kMaxRecord) return bad(at, op_name(op) + " of " + std::to_string(length) + " bytes");
      std::string content(static_cast<std::size_t>(length), '\0');
      if (!read(content.data(), content.size())) return read_error(at);
      offset_ = at + kRecordPrefix + length;
      if (first && op != kHeader) return bad(at, "the first record is a " + op_name(op) + ", not the Header");
      first = false;
      if (op == kDataEnd) {
        In r(content);
        const std::uint32_t want = r.u32();
        if (!r.ok()) return bad(at, "Data End is shorter than its fields");
        if (want != 0 && want != data_crc_) {
          return bad(at, "the data section's CRC does not match (" + std::to_string(data_crc_) + ", Data End says " +
                             std::to_string(want) + ")");
        }
        return summary(offset_);
      }
      data_crc_ = crc32(prefix, data_crc_);
      data_crc_ = crc32(content, data_crc_);
      if (op == kFooter) return bad(at, "a Footer before the Data End");
      AFEIS_TRY(more, handle(op, content, at, false));
      if (!*more) return done();
    }
  }

 private:
  static constexpr const char* kCut =
      " (not closed: the recorder was stopped or the disk was full); read up to the last complete chunk";

  bool read(char* out, std::size_t n) { return static_cast<bool>(in_.read(out, static_cast<std::streamsize>(n))); }
  Result<ReadReport> done() { return report_; }
  Result<ReadReport> cut(std::uint64_t at) {
    report_.problem = "the file ends inside a record at byte " + std::to_string(at) + kCut;
    return report_;
  }
  Error bad(std::uint64_t at, const std::string& what) const {
    return Error{path_ + ": byte " + std::to_string(at) + ": " + what};
  }
  Error read_error(std::uint64_t at) const { return bad(at, std::string("cannot read: ") + std::strerror(errno)); }

  // One record of the data section (or of a chunk). False: the visitor stopped.
  Result<bool> handle(std::uint8_t op, std::string_view content, std::uint64_t at, bool in_chunk) {
    In r(content);
    switch (op) {
      case kHeader:
        if (in_chunk) return bad(at, "a Header inside a chunk");
        return true;
      case kSchema: {
        Schema s;
        s.id = r.u16();
        s.name = r.str();
        s.encoding = r.str();
        s.data = r.str();
        if (!r.ok()) return bad(at, "Schema is shorter than its fields");
        if (s.id != 0 && v_.schema) v_.schema(s);
        return true;
      }
      case kChannel: {
        Channel c;
        c.id = r.u16();
        c.schema_id = r.u16();
        c.topic = r.str();
        c.message_encoding = r.str();
        c.metadata = r.map();
        if (!r.ok()) return bad(at, "Channel is shorter than its fields");
        if (v_.channel) v_.channel(c);
        return true;
      }
      case kMessage: {
        Message m;
        m.channel_id = r.u16();
        m.sequence = r.u32();
        m.log_time = r.u64();
        m.publish_time = r.u64();
        m.data = std::string(r.rest());
        if (!r.ok()) return bad(at, "Message is shorter than its fields");
        ++report_.messages;
        if (v_.message && !v_.message(m)) return false;
        return true;
      }
      case kChunk: {
        if (in_chunk) return bad(at, "a Chunk inside a chunk");
        r.u64();
        r.u64();
        const std::uint64_t size = r.u64();
        const std::uint32_t crc = r.u32();
        const std::string compression = r.str();
        const std::string_view packed = r.bytes(r.u64());
        if (!r.ok()) return bad(at, "Chunk is shorter than its fields");
        if (size > kMaxRecord) return bad(at, "a chunk of " + std::to_string(size) + " bytes");
        auto records = decompress(compression, packed, size);
        if (!records.ok()) return bad(at, "chunk: " + records.error().message);
        if (crc != 0 && crc32(*records) != crc) return bad(at, "the chunk's CRC does not match its records");
        In inner(*records);
        while (!inner.at_end()) {
          const std::uint8_t iop = inner.u8();
          const std::string_view ic = inner.bytes(inner.u64());
          if (!inner.ok()) return bad(at, "chunk: a record runs past the chunk's end");
          if (iop != kSchema && iop != kChannel && iop != kMessage) {
            return bad(at, "chunk: a " + op_name(iop) + " record inside a chunk");
          }
          AFEIS_TRY(more, handle(iop, ic, at, true));
          if (!*more) return false;
        }
        ++report_.chunks;
        return true;
      }
      case kMetadata: {
        const std::string name = r.str();
        const StringMap m = r.map();
        if (!r.ok()) return bad(at, "Metadata is shorter than its fields");
        if (v_.metadata) v_.metadata(name, m);
        return true;
      }
      default:  // indexes, attachments, what a later version adds: not ours to read
        return true;
    }
  }

  // After Data End: the summary up to the Footer, its CRC, the magic.
  Result<ReadReport> summary(std::uint64_t summary_start) {
    std::uint32_t crc = 0;
    for (;;) {
      const std::uint64_t at = offset_;
      if (size_ - at < kRecordPrefix) {
        report_.problem = "the file ends inside its summary at byte " + std::to_string(at) +
                          " (every message was read)";
        return report_;
      }
      std::string prefix(kRecordPrefix, '\0');
      if (!read(prefix.data(), kRecordPrefix)) return read_error(at);
      In p(prefix);
      const std::uint8_t op = p.u8();
      const std::uint64_t length = p.u64();
      if (length > size_ - at - kRecordPrefix || length > kMaxRecord) {
        report_.problem = "the file ends inside its summary at byte " + std::to_string(at) +
                          " (every message was read)";
        return report_;
      }
      std::string content(static_cast<std::size_t>(length), '\0');
      if (!read(content.data(), content.size())) return read_error(at);
      offset_ = at + kRecordPrefix + length;
      if (op != kFooter) {
        crc = crc32(prefix, crc);
        crc = crc32(content, crc);
        continue;
      }
      In f(content);
      const std::uint64_t start = f.u64();
      const std::uint64_t offsets = f.u64();
      const std::uint32_t want = f.u32();
      if (!f.ok()) return bad(at, "Footer is shorter than its fields");
      if (start != 0 && start != summary_start) {
        return bad(at, "the Footer puts the summary at byte " + std::to_string(start) + ", it starts at " +
                           std::to_string(summary_start));
      }
      if (offsets != 0 && (offsets < summary_start || offsets > at)) {
        return bad(at, "the Footer puts the summary offsets at byte " + std::to_string(offsets) + ", outside the summary");
      }
      crc = crc32(prefix, crc);
      crc = crc32(std::string_view(content).substr(0, 16), crc);
      if (want != 0 && want != crc) return bad(at, "the summary's CRC does not match");
      std::string magic(kMagicSize, '\0');
      if (size_ - offset_ != kMagicSize || !read(magic.data(), kMagicSize) ||
          magic != std::string(kMagic, kMagicSize)) {
        return bad(offset_, "the file does not end with the MCAP magic after its Footer");
      }
      report_.complete = true;
      return report_;
    }
  }

  std::string path_;
  const Visitor& v_;
  std::ifstream in_;
  std::uint64_t size_ = 0, offset_ = 0;
  std::uint32_t data_crc_ = 0;
  ReadReport report_;
};

}  // namespace

Result<ReadReport> read_mcap(const std::string& path, const Visitor& visitor) { return Reader(path, visitor).run(); }

}  // namespace afeis::recording
