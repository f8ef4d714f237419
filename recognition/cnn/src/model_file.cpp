// The model file: encoding, decoding with a message for every way it can be
// wrong, and the CRC-32 that guards it.
#include "afeis/cnn/model_file.hpp"

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "afeis/common/files.hpp"

namespace afeis::cnn {
namespace {

constexpr char kMagic[8] = {'A', 'F', 'E', 'I', 'S', 'C', 'N', 'N'};
constexpr size_t kHeaderSize = 20;  // magic, version, file size
constexpr size_t kMinSize = kHeaderSize + 4;

std::array<uint32_t, 256> make_crc_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

class Writer {
 public:
  void u8(uint8_t v) { bytes.push_back(v); }
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void i32(int32_t v) { u32(static_cast<uint32_t>(v)); }
  void u64(uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void f32(float v) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    u32(u);
  }
  void raw(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    bytes.insert(bytes.end(), b, b + n);
  }
  std::vector<uint8_t> bytes;
};

// Reads the body [pos, end); any read past `end` marks the reader failed and
// remembers where.
class Reader {
 public:
  Reader(const std::vector<uint8_t>& b, size_t pos, size_t end) : b_(b), pos_(pos), end_(end) {}
  bool ok() const { return ok_; }
  size_t pos() const { return pos_; }
  size_t failed_at() const { return failed_at_; }
  bool take(size_t n) {
    if (!ok_ || end_ - pos_ < n) {
      if (ok_) failed_at_ = pos_;
      ok_ = false;
      return false;
    }
    return true;
  }
  uint8_t u8() { return take(1) ? b_[pos_++] : 0; }
  uint32_t u32() {
    if (!take(4)) return 0;
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(b_[pos_++]) << (8 * i);
    return v;
  }
  int32_t i32() { return static_cast<int32_t>(u32()); }
  uint64_t u64() {
    if (!take(8)) return 0;
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(b_[pos_++]) << (8 * i);
    return v;
  }
  float f32() {
    const uint32_t u = u32();
    float v;
    std::memcpy(&v, &u, 4);
    return v;
  }
  std::string str(size_t n) {
    if (!take(n)) return {};
    std::string s(reinterpret_cast<const char*>(b_.data() + pos_), n);
    pos_ += n;
    return s;
  }

 private:
  const std::vector<uint8_t>& b_;
  size_t pos_, end_;
  size_t failed_at_ = 0;
  bool ok_ = true;
};

std::string hex32(uint32_t v) {
  char s[16];
  std::snprintf(s, sizeof s, "0x%08x", v);
  return s;
}

uint32_t read_u32(const std::vector<uint8_t>& b, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(b[at + i]) << (8 * i);
  return v;
}

}  // namespace

const char* hand_name(Hand hand) { return hand == Hand::kLeft ? "left" : "right"; }

uint32_t crc32(const uint8_t* data, size_t n) {
  static const std::array<uint32_t, 256> table = make_crc_table();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

Result<std::vector<uint8_t>> encode_model(const Model& model) {
  const Network& net = model.network;
  if (static_cast<int>(model.class_names.size()) != net.classes())
    return Error{std::to_string(model.class_names.size()) + " class names for a network of " +
                 std::to_string(net.classes()) + " outputs"};
  Writer w;
  w.raw(kMagic, sizeof kMagic);
  const bool right = model.hand == Hand::kRight;
  w.u32(right ? 1u : kModelFormatVersion);
  w.u64(0);  // file size, patched below
  const Shape in = net.input_shape();
  w.u32(static_cast<uint32_t>(in.c));
  w.u32(static_cast<uint32_t>(in.h));
  w.u32(static_cast<uint32_t>(in.w));
  const auto& layers = net.architecture().layers;
  w.u32(static_cast<uint32_t>(layers.size()));
  for (size_t i = 0; i < layers.size(); ++i) {
    const LayerSpec& l = layers[i];
    w.u8(static_cast<uint8_t>(l.kind));
    w.u8(0);
    w.u8(0);
    w.u8(0);
    w.i32(l.outputs);
    w.i32(l.kernel);
    w.i32(l.stride);
    w.i32(l.pad);
    const Shape s = net.shapes()[i];
    w.u32(static_cast<uint32_t>(s.c));
    w.u32(static_cast<uint32_t>(s.h));
    w.u32(static_cast<uint32_t>(s.w));
  }
  w.u32(static_cast<uint32_t>(model.class_names.size()));
  for (const std::string& name : model.class_names) {
    w.u32(static_cast<uint32_t>(name.size()));
    w.raw(name.data(), name.size());
  }
  w.f32(model.reject_threshold);
  if (!right) w.u32(static_cast<uint32_t>(model.hand));
  w.u64(net.param_count());
  for (float p : net.params()) w.f32(p);
  const uint64_t size = w.bytes.size() + 4;
  for (int i = 0; i < 8; ++i) w.bytes[12 + i] = static_cast<uint8_t>(size >> (8 * i));
  w.u32(crc32(w.bytes.data(), w.bytes.size()));
  return std::move(w.bytes);
}

Result<Model> decode_model(const std::vector<uint8_t>& b, const std::string& name) {
  auto fail = [&](const std::string& what) { return Error{name + ": " + what}; };
  const size_t size = b.size();
  if (size < sizeof kMagic || std::memcmp(b.data(), kMagic, sizeof kMagic) != 0) {
    if (size == 0) return fail("empty file (expected an AFEIS model)");
    return fail("not an AFEIS model file (bad magic)");
  }
  if (size < kHeaderSize)
    return fail("truncated at byte " + std::to_string(size) + " (expected at least " +
                std::to_string(kMinSize) + ")");
  const uint32_t version = read_u32(b, 8);
  if (version < 1 || version > kModelFormatVersion)
    return fail("format version " + std::to_string(version) + ", this build reads 1 and " +
                std::to_string(kModelFormatVersion));
  uint64_t declared = 0;
  for (int i = 0; i < 8; ++i) declared |= static_cast<uint64_t>(b[12 + i]) << (8 * i);
  if (declared < kMinSize) return fail("declared size " + std::to_string(declared) + " is too small");
  if (size < declared)
    return fail("truncated at byte " + std::to_string(size) + " (expected " +
                std::to_string(declared) + ")");
  if (size > declared)
    return fail(std::to_string(size - declared) + " extra bytes after the end of the model (expected " +
                std::to_string(declared) + " bytes)");
  const uint32_t stored = read_u32(b, size - 4);
  const uint32_t computed = crc32(b.data(), size - 4);
  if (stored != computed)
    return fail("checksum mismatch (stored " + hex32(stored) + ", computed " + hex32(computed) +
                "): the file is corrupt");

  Reader r(b, kHeaderSize, size - 4);
  auto malformed = [&]() {
    return fail("malformed: the body ends at byte " + std::to_string(r.failed_at()) +
                " in the middle of a field");
  };
  Architecture arch;
  arch.input.c = static_cast<int>(r.u32());
  arch.input.h = static_cast<int>(r.u32());
  arch.input.w = static_cast<int>(r.u32());
  const uint32_t layer_count = r.u32();
  if (!r.ok()) return malformed();
  if (layer_count > 1000) return fail(std::to_string(layer_count) + " layers is not plausible");
  std::vector<Shape> declared_shapes;
  for (uint32_t i = 0; i < layer_count; ++i) {
    LayerSpec l;
    const uint8_t kind = r.u8();
    r.u8();
    r.u8();
    r.u8();
    l.outputs = r.i32();
    l.kernel = r.i32();
    l.stride = r.i32();
    l.pad = r.i32();
    Shape s;
    s.c = static_cast<int>(r.u32());
    s.h = static_cast<int>(r.u32());
    s.w = static_cast<int>(r.u32());
    if (!r.ok()) return malformed();
    if (kind < static_cast<uint8_t>(LayerKind::kConv) || kind > static_cast<uint8_t>(LayerKind::kSoftmax))
      return fail("layer " + std::to_string(i) + ": unknown layer kind " + std::to_string(kind));
    l.kind = static_cast<LayerKind>(kind);
    arch.layers.push_back(l);
    declared_shapes.push_back(s);
  }
  auto net = Network::create(arch);
  if (!net.ok()) return fail("architecture: " + net.error().message);
  for (uint32_t i = 0; i < layer_count; ++i)
    if (declared_shapes[i] != net->shapes()[i])
      return fail("layer " + std::to_string(i) + " (" + layer_name(arch.layers[i].kind) +
                  ") declares output " + to_string(declared_shapes[i]) + ", its shape is " +
                  to_string(net->shapes()[i]));
  Model m{std::move(net.value()), {}, 0.0f};
  const uint32_t classes = r.u32();
  if (!r.ok()) return malformed();
  if (static_cast<int64_t>(classes) != m.network.classes())
    return fail(std::to_string(classes) + " class names for a network of " +
                std::to_string(m.network.classes()) + " outputs");
  for (uint32_t i = 0; i < classes; ++i) {
    const uint32_t len = r.u32();
    if (r.ok() && len > 4096) return fail("class " + std::to_string(i) + ": name of " +
                                          std::to_string(len) + " bytes is not plausible");
    m.class_names.push_back(r.str(len));
    if (!r.ok()) return malformed();
  }
  m.reject_threshold = r.f32();
  if (version >= 2) {
    const uint32_t hand = r.u32();
    if (!r.ok()) return malformed();
    if (hand > static_cast<uint32_t>(Hand::kLeft)) return fail("hand " + std::to_string(hand) + " (0 right, 1 left)");
    m.hand = static_cast<Hand>(hand);
  }
  const uint64_t count = r.u64();
  if (!r.ok()) return malformed();
  if (count != m.network.param_count())
    return fail("weights: " + std::to_string(count) + " values, the architecture needs " +
                std::to_string(m.network.param_count()));
  std::vector<float>& params = m.network.params();
  for (uint64_t i = 0; i < count; ++i) params[i] = r.f32();
  if (!r.ok()) return malformed();
  if (r.pos() != size - 4)
    return fail(std::to_string(size - 4 - r.pos()) + " unread bytes before the checksum");
  if (!(m.reject_threshold >= 0.0f && m.reject_threshold <= 1.0f))
    return fail("reject threshold " + std::to_string(m.reject_threshold) + " outside [0, 1]");
  return m;
}

Status save_model(const Model& model, const std::string& path) {
  auto bytes = encode_model(model);
  if (!bytes.ok()) return Error{path + ": " + bytes.error().message};
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) return Error{path + ": cannot write (" + std::strerror(errno) + ")"};
    f.write(reinterpret_cast<const char*>(bytes->data()), static_cast<std::streamsize>(bytes->size()));
    f.flush();
    if (!f) {
      std::remove(tmp.c_str());
      return Error{path + ": write failed (" + std::strerror(errno) + ")"};
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    return Error{path + ": cannot replace (" + why + ")"};
  }
  return Status::Ok();
}

Result<Model> load_model(const std::string& path) {
  // Not through an ifstream: reading a directory with one throws.
  AFEIS_TRY(text, read_file(path));
  const std::vector<uint8_t> bytes(text->begin(), text->end());
  return decode_model(bytes, path);
}

}  // namespace afeis::cnn
