// The network: an architecture (a list of layers over an input shape), its
// parameters in one flat array, and the forward and backward passes of a
// batch through the layer functions of layers.hpp. BasicNetwork<float> is the
// one trained and shipped; BasicNetwork<double> exists for gradient checks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "afeis/cnn/layers.hpp"
#include "afeis/cnn/tensor.hpp"
#include "afeis/common/result.hpp"

namespace afeis::cnn {

// The kinds of layer. The numbers are those of the model file: never reuse one.
enum class LayerKind : uint8_t {
  kConv = 1,     // convolution (filters, kernel, stride, pad)
  kRelu = 2,     // max(x, 0)
  kMaxPool = 3,  // max over kernel × kernel windows (kernel, stride)
  kDense = 4,    // fully connected (outputs)
  kSoftmax = 5,  // the last layer: class probabilities
};

// "conv", "relu", "maxpool", "dense", "softmax".
const char* layer_name(LayerKind kind);

// One layer of an architecture. Sizes in pixels; unused fields stay 0.
struct LayerSpec {
  LayerKind kind = LayerKind::kRelu;
  int outputs = 0;  // conv: filters; dense: output values
  int kernel = 0;   // conv, maxpool: window side [px]
  int stride = 0;   // conv, maxpool [px]
  int pad = 0;      // conv: zero padding on each side [px]

  static LayerSpec conv(int filters, int kernel, int stride, int pad) {
    return {LayerKind::kConv, filters, kernel, stride, pad};
  }
  static LayerSpec relu() { return {LayerKind::kRelu, 0, 0, 0, 0}; }
  static LayerSpec maxpool(int kernel, int stride) { return {LayerKind::kMaxPool, 0, kernel, stride, 0}; }
  static LayerSpec dense(int outputs) { return {LayerKind::kDense, outputs, 0, 0, 0}; }
  static LayerSpec softmax() { return {LayerKind::kSoftmax, 0, 0, 0, 0}; }
  bool operator==(const LayerSpec& o) const {
    return kind == o.kind && outputs == o.outputs && kernel == o.kernel && stride == o.stride &&
           pad == o.pad;
  }
};

// An input shape and a list of layers ending with softmax; the number of
// classes is the output size of the last dense layer.
struct Architecture {
  Shape input;
  std::vector<LayerSpec> layers;
};

// The network of this project (docs/recognition.md says why), for a (1, 64, 64)
// binary input and `classes` classes:
//   conv 8 5×5 /2 pad 2 → relu → maxpool 2/2 → conv 24 3×3 → relu → maxpool 2/2
//   → dense 128 → relu → dense classes → softmax.
Architecture default_architecture(int classes);

// The output shape of each layer (a dense output of O values is (O, 1, 1)),
// or an error naming the first layer that does not fit: "layer 4 (conv):
// kernel 5 larger than the padded input (3, 3)". Checks also that the list
// ends with dense → softmax and has no other softmax.
Result<std::vector<Shape>> layer_shapes(const Architecture& arch);

// A multi-line table of the layers with output shapes, parameter counts and
// multiply-adds, for docs and `afeis train`.
std::string describe(const Architecture& arch);

// Where one layer's parameters live in the flat parameter array. Layers
// without parameters have zero counts. Conv weights are (K, C, k, k), dense
// weights (O, I); each layer's weights come first, then its biases.
struct ParamRange {
  size_t weight_offset = 0;
  size_t weight_count = 0;
  size_t bias_offset = 0;
  size_t bias_count = 0;
};

template <typename T>
class BasicNetwork;

// Workspace of the forward and backward passes for up to `capacity` samples:
// every layer's output, the max-pool winners, the im2col buffers and the
// activation gradients. Sized once by reserve(); the passes never allocate.
template <typename T>
struct Activations {
  int capacity = 0;
  std::vector<std::vector<T>> out;           // per layer: (N, shape)
  std::vector<std::vector<int32_t>> argmax;  // per layer: max-pool winners (empty for others)
  std::vector<T> col, dcol;                  // largest C k k × Ho Wo of the conv layers
  std::vector<T> grad_a, grad_b;             // ping-pong activation gradients (N, largest)

  // Sizes the buffers for `n` samples of `net` (grows only; one Activations
  // may serve several networks).
  void reserve(const BasicNetwork<T>& net, int n);
  // The class probabilities (N, classes) of the last forward().
  const T* probs() const { return out.back().data(); }
};

template <typename T>
class BasicNetwork {
 public:
  // A network of `arch` with all parameters 0 (call init()), or the error of
  // layer_shapes().
  static Result<BasicNetwork> create(const Architecture& arch);

  const Architecture& architecture() const { return arch_; }
  Shape input_shape() const { return arch_.input; }
  // Output shape of layer i.
  const std::vector<Shape>& shapes() const { return shapes_; }
  int classes() const { return shapes_.back().c; }
  int layer_count() const { return static_cast<int>(arch_.layers.size()); }

  // All parameters, layer by layer (see ParamRange).
  const std::vector<T>& params() const { return params_; }
  std::vector<T>& params() { return params_; }
  size_t param_count() const { return params_.size(); }
  const std::vector<ParamRange>& ranges() const { return ranges_; }
  // True for the entries of params() that are weights (decayed), false for biases.
  std::vector<bool> weight_mask() const;
  // Multiply-adds of one forward pass of one sample.
  int64_t multiply_adds() const;

  // He-normal weights (std = sqrt(2 / fan-in)), zero biases, from `seed`.
  void init(uint64_t seed);

  // The same network in another scalar type (values converted).
  template <typename U>
  BasicNetwork<U> cast() const;

  // in (N, input) → a->out[i] for every layer; a->probs() (N, classes).
  // Allocates only if `a` was not reserved for n samples of this network.
  void forward(int n, const T* in, Activations<T>* a) const;
  // The sum over the n samples of the cross-entropy of the last forward().
  T loss(int n, const int* labels, const Activations<T>& a) const;
  // After forward(n, in, a): grad (param_count) += d(sum of the n losses)/dparams.
  void backward(int n, const T* in, const int* labels, Activations<T>* a, T* grad) const;

  // Geometry of conv layer i / max-pool layer i (valid for those kinds only).
  ConvGeometry conv_geometry(int i) const;
  PoolGeometry pool_geometry(int i) const;
  // Input shape of layer i.
  Shape layer_input(int i) const { return i == 0 ? arch_.input : shapes_[i - 1]; }

 private:
  template <typename U>
  friend class BasicNetwork;
  BasicNetwork() = default;

  Architecture arch_;
  std::vector<Shape> shapes_;
  std::vector<ParamRange> ranges_;
  std::vector<T> params_;
};

using Network = BasicNetwork<float>;

template <typename T>
template <typename U>
BasicNetwork<U> BasicNetwork<T>::cast() const {
  BasicNetwork<U> n;
  n.arch_ = arch_;
  n.shapes_ = shapes_;
  n.ranges_ = ranges_;
  n.params_.resize(params_.size());
  for (size_t i = 0; i < params_.size(); ++i) n.params_[i] = static_cast<U>(params_[i]);
  return n;
}

// Fine-tuning to another set of classes: `net` with its last dense layer
// replaced by one of `classes` outputs, He-normal from `seed` with zero
// biases; every other parameter is copied. Fails when classes < 1.
Result<Network> replace_last_layer(const Network& net, int classes, uint64_t seed);

// The number of leading layers up to and including the last convolution
// (TrainOptions::frozen_layers for "freeze the convolutions"); 0 without one.
int conv_prefix_layers(const Architecture& arch);

extern template class BasicNetwork<float>;
extern template class BasicNetwork<double>;
extern template struct Activations<float>;
extern template struct Activations<double>;

}  // namespace afeis::cnn
