// Darknet cfg + weights for OpenCV's importer.
#include "afeis/cnn/export.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace afeis::cnn {
namespace {

// Checks that every ReLU follows a conv or dense layer (it becomes that
// layer's activation=relu).
Status check_expressible(const Network& net) {
  const auto& layers = net.architecture().layers;
  for (size_t i = 0; i < layers.size(); ++i) {
    if (layers[i].kind != LayerKind::kRelu) continue;
    if (i == 0 || (layers[i - 1].kind != LayerKind::kConv && layers[i - 1].kind != LayerKind::kDense))
      return Error{"layer " + std::to_string(i) +
                   " (relu): Darknet has ReLU only as the activation of a convolution or a "
                   "connected layer, and layer " +
                   std::to_string(i) + " follows " +
                   (i == 0 ? std::string("the input") : layer_name(layers[i - 1].kind))};
  }
  return Status::Ok();
}

void put_f32(std::vector<uint8_t>* out, float v) {
  uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>(u >> (8 * i)));
}

void put_u32(std::vector<uint8_t>* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>(v >> (8 * i)));
}

Status write_file(const std::string& path, const void* data, size_t n) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return Error{path + ": cannot write (" + std::strerror(errno) + ")"};
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
  if (!f) return Error{path + ": write failed"};
  return Status::Ok();
}

}  // namespace

Result<std::string> darknet_cfg(const Network& net) {
  Status ok = check_expressible(net);
  if (!ok.ok()) return Error{ok.message()};
  const auto& layers = net.architecture().layers;
  const Shape in = net.input_shape();
  std::ostringstream os;
  os << "# Exported by afeis_cnn for OpenCV's readNetFromDarknet.\n";
  os << "[net]\nwidth=" << in.w << "\nheight=" << in.h << "\nchannels=" << in.c << "\n";
  for (size_t i = 0; i < layers.size(); ++i) {
    const LayerSpec& l = layers[i];
    const bool relu = i + 1 < layers.size() && layers[i + 1].kind == LayerKind::kRelu;
    const char* activation = relu ? "relu" : "linear";
    switch (l.kind) {
      case LayerKind::kConv:
        // pad=1 would mean kernel/2; padding=P is the padding on each side.
        os << "\n[convolutional]\nbatch_normalize=0\nfilters=" << l.outputs << "\nsize=" << l.kernel
           << "\nstride=" << l.stride << "\npad=0\npadding=" << l.pad << "\nactivation=" << activation
           << "\n";
        break;
      case LayerKind::kMaxPool:
        // Darknet's default padding is size - 1; ours is none.
        os << "\n[maxpool]\nsize=" << l.kernel << "\nstride=" << l.stride << "\npadding=0\n";
        break;
      case LayerKind::kDense:
        os << "\n[connected]\noutput=" << l.outputs << "\nactivation=" << activation << "\n";
        break;
      case LayerKind::kSoftmax: os << "\n[softmax]\ngroups=1\n"; break;
      case LayerKind::kRelu: break;  // folded into the layer before
    }
  }
  return os.str();
}

Result<std::vector<uint8_t>> darknet_weights(const Network& net) {
  Status ok = check_expressible(net);
  if (!ok.ok()) return Error{ok.message()};
  std::vector<uint8_t> out;
  put_u32(&out, 0);  // major
  put_u32(&out, 2);  // minor: (major * 10 + minor) >= 2 → "seen" is 64-bit
  put_u32(&out, 0);  // revision
  put_u32(&out, 0);  // seen, low word
  put_u32(&out, 0);  // seen, high word
  const std::vector<float>& p = net.params();
  for (int i = 0; i < net.layer_count(); ++i) {
    const ParamRange& r = net.ranges()[i];
    if (r.weight_count == 0) continue;
    // Conv weights (K, C, k, k) and connected weights (O, I) are Darknet's
    // layouts already.
    for (size_t j = 0; j < r.bias_count; ++j) put_f32(&out, p[r.bias_offset + j]);
    for (size_t j = 0; j < r.weight_count; ++j) put_f32(&out, p[r.weight_offset + j]);
  }
  return out;
}

Status export_darknet(const Network& net, const std::string& cfg_path,
                      const std::string& weights_path) {
  auto cfg = darknet_cfg(net);
  if (!cfg.ok()) return Error{cfg_path + ": " + cfg.error().message};
  auto weights = darknet_weights(net);
  if (!weights.ok()) return Error{weights_path + ": " + weights.error().message};
  Status s = write_file(cfg_path, cfg->data(), cfg->size());
  if (!s.ok()) return s;
  return write_file(weights_path, weights->data(), weights->size());
}

}  // namespace afeis::cnn
