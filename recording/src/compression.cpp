// CRC-32 and the chunk compressions MCAP names: zstd (libzstd) and LZ4
// frames (liblz4's frame API), both from Debian.
#include <lz4frame.h>
#include <zstd.h>

#include <array>
#include <memory>

#include "bytes.hpp"

namespace afeis::recording {

namespace {

std::array<std::uint32_t, 256> crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

// zstd's level 3 (its default): fast enough for a recorder on a 2-core
// companion computer, a third of the size of CDR for our topics.
constexpr int kZstdLevel = 3;

}  // namespace

std::uint32_t crc32(std::string_view data, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = crc_table();
  crc = ~crc;
  for (unsigned char b : data) crc = table[(crc ^ b) & 0xff] ^ (crc >> 8);
  return ~crc;
}

Result<Compression> compression_from_flag(const std::string& word) {
  if (word == "none") return Compression::kNone;
  if (word == "zstd") return Compression::kZstd;
  if (word == "lz4") return Compression::kLz4;
  return Error{"--compression must be zstd, lz4 or none, got '" + word + "'"};
}

const char* mcap_name(Compression c) {
  switch (c) {
    case Compression::kNone: return "";
    case Compression::kZstd: return "zstd";
    case Compression::kLz4: return "lz4";
  }
  return "";
}

namespace detail {

Result<std::string> compress(Compression c, std::string_view data) {
  std::string out;
  switch (c) {
    case Compression::kNone: return std::string(data);
    case Compression::kZstd: {
      out.resize(ZSTD_compressBound(data.size()));
      const std::size_t n = ZSTD_compress(out.data(), out.size(), data.data(), data.size(), kZstdLevel);
      if (ZSTD_isError(n)) return Error{std::string("zstd: ") + ZSTD_getErrorName(n)};
      out.resize(n);
      return out;
    }
    case Compression::kLz4: {
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = data.size();
      out.resize(LZ4F_compressFrameBound(data.size(), &prefs));
      const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), data.data(), data.size(), &prefs);
      if (LZ4F_isError(n)) return Error{std::string("lz4: ") + LZ4F_getErrorName(n)};
      out.resize(n);
      return out;
    }
  }
  return Error{"unknown compression"};
}

Result<std::string> decompress(const std::string& compression, std::string_view data, std::uint64_t size) {
  if (compression.empty()) {
    if (data.size() != size) {
      return Error{"uncompressed records of " + std::to_string(data.size()) + " bytes, the chunk says " +
                   std::to_string(size)};
    }
    return std::string(data);
  }
  std::string out(static_cast<std::size_t>(size), '\0');
  if (compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), data.data(), data.size());
    if (ZSTD_isError(n)) return Error{std::string("zstd: ") + ZSTD_getErrorName(n)};
    if (n != size) return Error{"zstd: " + std::to_string(n) + " bytes, the chunk says " + std::to_string(size)};
    return out;
  }
  if (compression == "lz4") {
    LZ4F_dctx* raw = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) return Error{"lz4: out of memory"};
    std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(raw, LZ4F_freeDecompressionContext);
    std::size_t in_pos = 0, out_pos = 0;
    for (;;) {
      std::size_t in_n = data.size() - in_pos, out_n = out.size() - out_pos;
      const std::size_t hint = LZ4F_decompress(ctx.get(), out.data() + out_pos, &out_n, data.data() + in_pos, &in_n, nullptr);
      if (LZ4F_isError(hint)) return Error{std::string("lz4: ") + LZ4F_getErrorName(hint)};
      in_pos += in_n;
      out_pos += out_n;
      if (hint == 0) break;  // the frame is complete
      if (in_n == 0 && out_n == 0) return Error{"lz4: the frame is cut short"};
    }
    if (out_pos != size) return Error{"lz4: " + std::to_string(out_pos) + " bytes, the chunk says " + std::to_string(size)};
    return out;
  }
  return Error{"unknown compression '" + compression + "'"};
}

}  // namespace detail
}  // namespace afeis::recording
