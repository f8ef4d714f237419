// The model file (.afm): a trained network with what is needed to use it.
//
// Layout, little-endian, version 1 (a right-hand model) or 2 (any other):
//   0   8  magic "AFEISCNN"
//   8   4  u32 format version (kModelFormatVersion)
//   12  8  u64 file size in bytes, this header and the checksum included
//   20     u32 input c, h, w
//          u32 layer count, per layer: u8 kind, u8[3] 0, i32 outputs, kernel,
//              stride, pad, u32 output c, h, w (checked against the shapes
//              the layers give)
//          u32 class count, per class: u32 byte length, UTF-8 name
//          f32 reject threshold (0: never "unknown")
//          version 2 only: u32 hand (0 right, 1 left)
//          u64 parameter count, then the parameters as f32
//   end-4  u32 CRC-32 (IEEE 802.3) of every byte before it
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "afeis/cnn/network.hpp"
#include "afeis/common/result.hpp"

namespace afeis::cnn {

// The newest format this build writes and reads. A right-hand model is
// still written as version 1, byte for byte as before the hand field, so
// that older builds read it; version 1 files read as right-hand models.
inline constexpr uint32_t kModelFormatVersion = 2;

// The hand a model recognises: the synthetic diver's is the right;
// `afeis train --mirror` makes a left-hand model from right-hand data.
enum class Hand : uint32_t { kRight = 0, kLeft = 1 };
// "right", "left".
const char* hand_name(Hand hand);

struct Model {
  Network network;
  std::vector<std::string> class_names;  // one per network output
  float reject_threshold = 0.0f;         // probability below which the answer is "unknown"
  Hand hand = Hand::kRight;
};

// The bytes of the model file of `model`. Fails when the class names do not
// match the network's outputs.
Result<std::vector<uint8_t>> encode_model(const Model& model);
// Parses model file bytes; `name` (the path) starts every error message:
// "models/x.afm: checksum mismatch (stored 0x1234abcd, computed 0x...)",
// "models/x.afm: truncated at byte 1234 (expected 5678)",
// "models/x.afm: format version 3, this build reads 1 and 2",
// "models/x.afm: not an AFEIS model file (bad magic)",
// "models/x.afm: layer 3 (conv) declares output (8, 30, 30), its shape is (8, 32, 32)".
Result<Model> decode_model(const std::vector<uint8_t>& bytes, const std::string& name);

// Writes `model` to `path` (through a temporary file renamed over it, so a
// crash never leaves half a model). Fails naming the path.
Status save_model(const Model& model, const std::string& path);
// Reads and checks the model file at `path`; errors as decode_model's.
Result<Model> load_model(const std::string& path);

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of `n` bytes.
uint32_t crc32(const uint8_t* data, size_t n);

}  // namespace afeis::cnn
