// The network: shapes of an architecture, the flat parameter array, and the
// batch forward/backward passes that chain the layer functions.
#include "afeis/cnn/network.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "afeis/cnn/random.hpp"

namespace afeis::cnn {

std::string to_string(const Shape& s) {
  return "(" + std::to_string(s.c) + ", " + std::to_string(s.h) + ", " + std::to_string(s.w) + ")";
}

const char* layer_name(LayerKind kind) {
  switch (kind) {
    case LayerKind::kConv: return "conv";
    case LayerKind::kRelu: return "relu";
    case LayerKind::kMaxPool: return "maxpool";
    case LayerKind::kDense: return "dense";
    case LayerKind::kSoftmax: return "softmax";
  }
  return "unknown";
}

Architecture default_architecture(int classes) {
  Architecture a;
  a.input = {1, 64, 64};
  a.layers = {
      LayerSpec::conv(8, 5, 2, 2),   // (1, 64, 64) → (8, 32, 32)
      LayerSpec::relu(),             //
      LayerSpec::maxpool(2, 2),      // → (8, 16, 16)
      LayerSpec::conv(24, 3, 1, 0),  // → (24, 14, 14)
      LayerSpec::relu(),             //
      LayerSpec::maxpool(2, 2),      // → (24, 7, 7) = 1176
      LayerSpec::dense(128),         // → 128
      LayerSpec::relu(),             //
      LayerSpec::dense(classes),     // → classes
      LayerSpec::softmax(),          // → probabilities
  };
  return a;
}

Result<std::vector<Shape>> layer_shapes(const Architecture& arch) {
  auto fail = [](size_t i, const LayerSpec& l, const std::string& what) {
    return Error{"layer " + std::to_string(i) + " (" + layer_name(l.kind) + "): " + what};
  };
  const Shape in0 = arch.input;
  if (in0.c <= 0 || in0.h <= 0 || in0.w <= 0)
    return Error{"input shape " + to_string(in0) + " is not positive"};
  if (arch.layers.size() < 2 || arch.layers.back().kind != LayerKind::kSoftmax ||
      arch.layers[arch.layers.size() - 2].kind != LayerKind::kDense)
    return Error{"the layer list must end with dense → softmax"};
  constexpr int kMaxSize = 1 << 24;
  std::vector<Shape> shapes;
  Shape in = in0;
  for (size_t i = 0; i < arch.layers.size(); ++i) {
    const LayerSpec& l = arch.layers[i];
    Shape out = in;
    switch (l.kind) {
      case LayerKind::kConv: {
        if (l.outputs <= 0 || l.kernel <= 0 || l.stride <= 0 || l.pad < 0)
          return fail(i, l, "filters, kernel and stride must be positive and pad not negative");
        if (l.pad >= l.kernel) return fail(i, l, "pad must be smaller than the kernel");
        if (in.h + 2 * l.pad < l.kernel || in.w + 2 * l.pad < l.kernel)
          return fail(i, l, "kernel " + std::to_string(l.kernel) + " larger than the padded input " +
                                to_string(in));
        out = ConvGeometry{in, l.outputs, l.kernel, l.stride, l.pad}.out();
        break;
      }
      case LayerKind::kRelu: break;
      case LayerKind::kMaxPool: {
        if (l.kernel <= 0 || l.stride <= 0) return fail(i, l, "kernel and stride must be positive");
        if (in.h < l.kernel || in.w < l.kernel)
          return fail(i, l, "window " + std::to_string(l.kernel) + " larger than the input " +
                                to_string(in));
        out = PoolGeometry{in, l.kernel, l.stride}.out();
        break;
      }
      case LayerKind::kDense:
        if (l.outputs <= 0) return fail(i, l, "outputs must be positive");
        out = {l.outputs, 1, 1};
        break;
      case LayerKind::kSoftmax:
        if (i + 1 != arch.layers.size()) return fail(i, l, "softmax must be the last layer");
        break;
      default:
        return fail(i, l, "unknown layer kind " + std::to_string(static_cast<int>(l.kind)));
    }
    if (static_cast<int64_t>(out.c) * out.h * out.w > kMaxSize)
      return fail(i, l, "output " + to_string(out) + " is too large");
    shapes.push_back(out);
    in = out;
  }
  if (shapes.back().c < 2) return Error{"the network must have at least 2 classes"};
  return shapes;
}

namespace {

// Multiply-adds and parameter count of layer i.
void layer_cost(const LayerSpec& l, Shape in, Shape out, int64_t* macs, int64_t* params) {
  *macs = 0;
  *params = 0;
  if (l.kind == LayerKind::kConv) {
    *params = static_cast<int64_t>(l.outputs) * in.c * l.kernel * l.kernel + l.outputs;
    *macs = static_cast<int64_t>(out.size()) * in.c * l.kernel * l.kernel;
  } else if (l.kind == LayerKind::kDense) {
    *params = static_cast<int64_t>(l.outputs) * in.size() + l.outputs;
    *macs = static_cast<int64_t>(l.outputs) * in.size();
  }
}

}  // namespace

std::string describe(const Architecture& arch) {
  auto shapes = layer_shapes(arch);
  if (!shapes.ok()) return "invalid architecture: " + shapes.error().message + "\n";
  std::ostringstream os;
  char line[160];
  std::snprintf(line, sizeof line, "%-3s %-24s %-16s %10s %12s\n", "#", "layer", "output", "params",
                "mult-adds");
  os << line;
  std::snprintf(line, sizeof line, "%-3s %-24s %-16s %10s %12s\n", "", "input",
                to_string(arch.input).c_str(), "", "");
  os << line;
  int64_t total_macs = 0, total_params = 0;
  Shape in = arch.input;
  for (size_t i = 0; i < arch.layers.size(); ++i) {
    const LayerSpec& l = arch.layers[i];
    const Shape out = (*shapes)[i];
    int64_t macs, params;
    layer_cost(l, in, out, &macs, &params);
    total_macs += macs;
    total_params += params;
    std::string name = layer_name(l.kind);
    if (l.kind == LayerKind::kConv)
      name += " " + std::to_string(l.outputs) + " " + std::to_string(l.kernel) + "x" +
              std::to_string(l.kernel) + " /" + std::to_string(l.stride) + " pad " +
              std::to_string(l.pad);
    else if (l.kind == LayerKind::kMaxPool)
      name += " " + std::to_string(l.kernel) + "x" + std::to_string(l.kernel) + " /" +
              std::to_string(l.stride);
    else if (l.kind == LayerKind::kDense)
      name += " " + std::to_string(l.outputs);
    std::snprintf(line, sizeof line, "%-3zu %-24s %-16s %10lld %12lld\n", i, name.c_str(),
                  to_string(out).c_str(), static_cast<long long>(params),
                  static_cast<long long>(macs));
    os << line;
    in = out;
  }
  std::snprintf(line, sizeof line, "    %-24s %-16s %10lld %12lld\n", "total", "",
                static_cast<long long>(total_params), static_cast<long long>(total_macs));
  os << line;
  return os.str();
}

// ---------------------------------------------------------------------------

template <typename T>
void Activations<T>::reserve(const BasicNetwork<T>& net, int n) {
  // Every buffer grows to what `n` samples of `net` need, never shrinks.
  auto grow = [](auto& v, size_t size) {
    if (v.size() < size) v.resize(size);
  };
  capacity = std::max(n, capacity);
  const size_t cap = static_cast<size_t>(capacity);
  if (out.size() < net.shapes().size()) {
    out.resize(net.shapes().size());
    argmax.resize(net.shapes().size());
  }
  size_t col_size = 0, largest = static_cast<size_t>(net.input_shape().size());
  for (int i = 0; i < net.layer_count(); ++i) {
    const size_t sz = static_cast<size_t>(net.shapes()[i].size());
    grow(out[i], cap * sz);
    largest = std::max(largest, sz);
    const LayerKind kind = net.architecture().layers[i].kind;
    if (kind == LayerKind::kMaxPool) grow(argmax[i], cap * sz);
    if (kind == LayerKind::kConv) {
      const ConvGeometry g = net.conv_geometry(i);
      col_size = std::max(col_size, static_cast<size_t>(g.col_rows()) * g.col_cols());
    }
  }
  grow(col, col_size);
  grow(dcol, col_size);
  grow(grad_a, cap * largest);
  grow(grad_b, cap * largest);
}

template <typename T>
Result<BasicNetwork<T>> BasicNetwork<T>::create(const Architecture& arch) {
  auto shapes = layer_shapes(arch);
  if (!shapes.ok()) return shapes.error();
  BasicNetwork n;
  n.arch_ = arch;
  n.shapes_ = std::move(shapes.value());
  size_t offset = 0;
  Shape in = arch.input;
  for (size_t i = 0; i < arch.layers.size(); ++i) {
    const LayerSpec& l = arch.layers[i];
    ParamRange r;
    if (l.kind == LayerKind::kConv) {
      r.weight_count = static_cast<size_t>(l.outputs) * in.c * l.kernel * l.kernel;
      r.bias_count = static_cast<size_t>(l.outputs);
    } else if (l.kind == LayerKind::kDense) {
      r.weight_count = static_cast<size_t>(l.outputs) * in.size();
      r.bias_count = static_cast<size_t>(l.outputs);
    }
    r.weight_offset = offset;
    r.bias_offset = offset + r.weight_count;
    offset += r.weight_count + r.bias_count;
    n.ranges_.push_back(r);
    in = n.shapes_[i];
  }
  n.params_.assign(offset, T(0));
  return n;
}

template <typename T>
std::vector<bool> BasicNetwork<T>::weight_mask() const {
  std::vector<bool> mask(params_.size(), false);
  for (const ParamRange& r : ranges_)
    std::fill(mask.begin() + static_cast<std::ptrdiff_t>(r.weight_offset),
              mask.begin() + static_cast<std::ptrdiff_t>(r.weight_offset + r.weight_count), true);
  return mask;
}

template <typename T>
int64_t BasicNetwork<T>::multiply_adds() const {
  int64_t total = 0;
  for (int i = 0; i < layer_count(); ++i) {
    int64_t macs, params;
    layer_cost(arch_.layers[i], layer_input(i), shapes_[i], &macs, &params);
    total += macs;
  }
  return total;
}

template <typename T>
void BasicNetwork<T>::init(uint64_t seed) {
  Rng rng(mix_seed(seed, 0x1417));
  std::fill(params_.begin(), params_.end(), T(0));
  for (int i = 0; i < layer_count(); ++i) {
    const ParamRange& r = ranges_[i];
    if (r.weight_count == 0) continue;
    const double fan_in = static_cast<double>(r.weight_count) / static_cast<double>(r.bias_count);
    const double sd = std::sqrt(2.0 / fan_in);
    for (size_t j = 0; j < r.weight_count; ++j)
      params_[r.weight_offset + j] = static_cast<T>(sd * rng.normal());
  }
}

template <typename T>
ConvGeometry BasicNetwork<T>::conv_geometry(int i) const {
  const LayerSpec& l = arch_.layers[i];
  return ConvGeometry{layer_input(i), l.outputs, l.kernel, l.stride, l.pad};
}

template <typename T>
PoolGeometry BasicNetwork<T>::pool_geometry(int i) const {
  const LayerSpec& l = arch_.layers[i];
  return PoolGeometry{layer_input(i), l.kernel, l.stride};
}

// in (N, input) → out[0] → out[1] → ... → out[last] = probs (N, classes).
template <typename T>
void BasicNetwork<T>::forward(int n, const T* in, Activations<T>* a) const {
  a->reserve(*this, n);  // a no-op (a few comparisons) when the caller reserved enough
  const T* x = in;
  for (int i = 0; i < layer_count(); ++i) {
    const LayerSpec& l = arch_.layers[i];
    const ParamRange& r = ranges_[i];
    T* y = a->out[i].data();
    const T* w = params_.data() + r.weight_offset;
    const T* b = params_.data() + r.bias_offset;
    switch (l.kind) {
      case LayerKind::kConv: conv_forward(conv_geometry(i), n, x, w, b, y, a->col.data()); break;
      case LayerKind::kRelu: relu_forward(n * shapes_[i].size(), x, y); break;
      case LayerKind::kMaxPool:
        maxpool_forward(pool_geometry(i), n, x, y, a->argmax[i].data());
        break;
      case LayerKind::kDense: dense_forward(n, layer_input(i).size(), l.outputs, x, w, b, y); break;
      case LayerKind::kSoftmax: softmax_forward(n, shapes_[i].c, x, y); break;
    }
    x = y;
  }
}

template <typename T>
T BasicNetwork<T>::loss(int n, const int* labels, const Activations<T>& a) const {
  // From the logits (the input of softmax), not log(probs): no log(0).
  return cross_entropy_forward(n, classes(), a.out[layer_count() - 2].data(), labels);
}

// Walks the layers backwards; the gradient of the current layer's output
// lives in one of grad_a / grad_b, its input gradient goes to the other.
template <typename T>
void BasicNetwork<T>::backward(int n, const T* in, const int* labels, Activations<T>* a,
                               T* grad) const {
  T* dout = a->grad_a.data();
  T* din = a->grad_b.data();
  const int last = layer_count() - 1;
  // softmax + cross-entropy: d(sum loss)/dlogits = probs - onehot.
  softmax_cross_entropy_backward(n, classes(), a->probs(), labels, dout);
  for (int i = last - 1; i >= 0; --i) {
    const LayerSpec& l = arch_.layers[i];
    const ParamRange& r = ranges_[i];
    const T* x = i == 0 ? in : a->out[i - 1].data();
    T* dx = i == 0 ? nullptr : din;  // no gradient for the input image
    const T* w = params_.data() + r.weight_offset;
    T* dw = grad + r.weight_offset;
    T* db = grad + r.bias_offset;
    switch (l.kind) {
      case LayerKind::kConv:
        conv_backward(conv_geometry(i), n, x, w, dout, dw, db, dx, a->col.data(), a->dcol.data());
        break;
      case LayerKind::kRelu:
        if (dx) relu_backward(n * shapes_[i].size(), a->out[i].data(), dout, dx);
        break;
      case LayerKind::kMaxPool:
        if (dx) maxpool_backward(pool_geometry(i), n, dout, a->argmax[i].data(), dx);
        break;
      case LayerKind::kDense:
        dense_backward(n, layer_input(i).size(), l.outputs, x, w, dout, dw, db, dx);
        break;
      case LayerKind::kSoftmax: break;  // handled above, with the loss
    }
    std::swap(dout, din);
  }
}

Result<Network> replace_last_layer(const Network& net, int classes, uint64_t seed) {
  if (classes < 1) return Error{"a network needs at least 1 class, not " + std::to_string(classes)};
  Architecture arch = net.architecture();
  int last = -1;
  for (int i = 0; i < static_cast<int>(arch.layers.size()); ++i)
    if (arch.layers[static_cast<size_t>(i)].kind == LayerKind::kDense) last = i;
  if (last < 0) return Error{"the network has no dense layer to replace"};
  arch.layers[static_cast<size_t>(last)].outputs = classes;
  auto out = Network::create(arch);
  if (!out.ok()) return out.error();
  out->init(seed);  // the new layer's He-normal weights, zero biases
  for (int i = 0; i < last; ++i) {
    const ParamRange& from = net.ranges()[static_cast<size_t>(i)];
    const ParamRange& to = out->ranges()[static_cast<size_t>(i)];
    std::copy_n(net.params().begin() + static_cast<std::ptrdiff_t>(from.weight_offset), from.weight_count,
                out->params().begin() + static_cast<std::ptrdiff_t>(to.weight_offset));
    std::copy_n(net.params().begin() + static_cast<std::ptrdiff_t>(from.bias_offset), from.bias_count,
                out->params().begin() + static_cast<std::ptrdiff_t>(to.bias_offset));
  }
  return out;
}

int conv_prefix_layers(const Architecture& arch) {
  int n = 0;
  for (int i = 0; i < static_cast<int>(arch.layers.size()); ++i)
    if (arch.layers[static_cast<size_t>(i)].kind == LayerKind::kConv) n = i + 1;
  return n;
}

template class BasicNetwork<float>;
template class BasicNetwork<double>;
template struct Activations<float>;
template struct Activations<double>;

}  // namespace afeis::cnn
