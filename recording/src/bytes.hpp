// The MCAP serialization (spec, "Serialization"): little-endian integers,
// strings and byte blocks with a uint32 length, maps and arrays with a uint32
// byte length; a record is <opcode uint8><content length uint64><content>.
// Shared by the writer and the reader of this library only.
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>

#include "afeis/recording/mcap.hpp"

namespace afeis::recording::detail {

inline constexpr char kMagic[] = "\x89MCAP0\r\n";
inline constexpr std::size_t kMagicSize = 8;
inline constexpr std::size_t kRecordPrefix = 9;  // opcode + content length

enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Appends fields to a record's content.
class Out {
 public:
  template <typename T>
  Out& num(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i) s_.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xff));
    return *this;
  }
  Out& u8(std::uint8_t v) { return num(v); }
  Out& u16(std::uint16_t v) { return num(v); }
  Out& u32(std::uint32_t v) { return num(v); }
  Out& u64(std::uint64_t v) { return num(v); }
  Out& str(std::string_view v) {  // String and uint32-prefixed Bytes
    u32(static_cast<std::uint32_t>(v.size()));
    s_.append(v);
    return *this;
  }
  Out& raw(std::string_view v) {
    s_.append(v);
    return *this;
  }
  Out& map(const StringMap& m) {
    Out entries;
    for (const auto& [k, v] : m) entries.str(k).str(v);
    return str(entries.bytes());
  }
  const std::string& bytes() const { return s_; }
  std::string& bytes() { return s_; }

 private:
  std::string s_;
};

// <opcode><length><content>.
inline std::string record(Op op, const std::string& content) {
  Out r;
  r.u8(op).u64(content.size()).raw(content);
  return std::move(r.bytes());
}

// Reads fields from a record's content; a field past the end sets ok() false
// and reads as zero or empty.
class In {
 public:
  explicit In(std::string_view s) : s_(s) {}
  template <typename T>
  T num() {
    if (!take(sizeof(T))) return 0;
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s_[pos_ - sizeof(T) + i])) << (8 * i);
    return static_cast<T>(v);
  }
  std::uint8_t u8() { return num<std::uint8_t>(); }
  std::uint16_t u16() { return num<std::uint16_t>(); }
  std::uint32_t u32() { return num<std::uint32_t>(); }
  std::uint64_t u64() { return num<std::uint64_t>(); }
  std::string_view bytes(std::uint64_t n) {
    if (!take(n)) return {};
    return s_.substr(pos_ - n, n);
  }
  std::string str() { return std::string(bytes(u32())); }
  StringMap map() {
    In entries(bytes(u32()));
    StringMap m;
    while (entries.ok() && !entries.at_end()) {
      std::string k = entries.str();
      std::string v = entries.str();
      if (entries.ok()) m[k] = v;
    }
    if (!entries.ok()) ok_ = false;
    return m;
  }
  std::string_view rest() { return bytes(s_.size() - pos_); }
  bool ok() const { return ok_; }
  bool at_end() const { return pos_ == s_.size(); }

 private:
  bool take(std::uint64_t n) {
    if (!ok_ || n > s_.size() - pos_) {
      ok_ = false;
      return false;
    }
    pos_ += static_cast<std::size_t>(n);
    return true;
  }
  std::string_view s_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// Compresses `data` (Compression::kNone: a copy).
Result<std::string> compress(Compression c, std::string_view data);
// Decompresses a chunk's records of `compression` (its MCAP name) into
// exactly `size` bytes; the error says what failed (no offset: the caller's).
Result<std::string> decompress(const std::string& compression, std::string_view data, std::uint64_t size);

}  // namespace afeis::recording::detail
