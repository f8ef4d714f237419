// Inference at batch 1, the per-frame path: a Classifier holds a network's
// weights in the layout the fast kernels want and a workspace reused on every
// call. And the "unknown" answer: a CNN always names one of its classes, so a
// frame whose highest probability is below a threshold (chosen on held-out
// data with reject_sweep) is reported as no gesture.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "afeis/cnn/network.hpp"

namespace afeis::cnn {

class Classifier {
 public:
  // Prepares `net` (copied: later changes to it are not seen). When layer 0 is
  // a convolution over one channel with a kernel of at most 8, binary input
  // is computed through tables (each kernel row's response to each pattern of
  // k pixels), an exact shortcut for 0/1 images. The products use AVX2 + FMA
  // when the CPU has them (chosen at run time; the build needs no -march),
  // NEON on AArch64, else portable Eigen code; `portable_kernels` forces the
  // latter.
  explicit Classifier(const Network& net, bool portable_kernels = false);

  int classes() const { return net_.classes(); }
  Shape input_shape() const { return net_.input_shape(); }
  const Network& network() const { return net_; }
  // "avx2+fma", "neon" or "portable": the kernels in use.
  const char* kernels() const { return kernel_name_; }

  // Class probabilities of one binary image of input_shape(): `pixels` has h
  // rows of w bytes, `stride` bytes apart, nonzero = hand. Returns
  // classes() values summing to 1, valid until the next call. Never
  // allocates; not thread-safe (one Classifier per thread).
  const float* classify(const uint8_t* pixels, int stride);
  // The same for a float image (C, H, W) of any values, without the binary
  // shortcut.
  const float* classify(const float* input);

 private:
  const float* run_from(int layer, const float* x);
  void binary_conv(const uint8_t* pixels, int stride, float* out);

  using ConvGemmFn = void (*)(const float*, const float*, const int*, const float*, int, int, int,
                              bool, float*);
  using GemvFn = void (*)(const float*, const float*, const float*, int, int, bool, float*);

  Network net_;
  ConvGemmFn conv_gemm_;
  GemvFn gemv_;
  const char* kernel_name_;
  bool direct_kernels_;    // conv_gemm_ reads rows at any offsets
  std::vector<int> next_;  // per layer: the layer to run after it (a fused ReLU is skipped)
  std::vector<bool> fused_relu_;
  bool binary_first_ = false;
  bool pool_fused_ = false;  // layers 0-2 (conv, relu, maxpool) in one pass
  // Binary first layer: padded 0/1 input, window codes, tables (k, 2^k, K).
  std::vector<uint8_t> padded_, codes_;
  std::vector<float> table_;
  // Per conv layer: row offsets into the im2col buffer (q P), and for a
  // stride-1 unpadded convolution into the input itself (c H W + i W + j;
  // computed over the full input width, then compacted).
  std::vector<std::vector<int>> col_offsets_, direct_offsets_;
  // Workspace: two activation buffers and the im2col buffer.
  std::vector<float> buf_a_, buf_b_, col_;
};

// A decision with the unknown answer. Two mechanisms, usable together: a
// confidence threshold, and a reject class (a class trained on non-gesture
// silhouettes, see NonGestureDataset in shapes.hpp) whose answer means unknown.
struct Prediction {
  static constexpr int kUnknown = -1;
  int label = kUnknown;     // class index, or kUnknown
  float confidence = 0.0f;  // the highest probability, whether accepted or not
  int best = 0;             // the most probable class, even when rejected
};

// The name of a reject class: a model whose last class has this name was
// trained with non-gesture silhouettes under it, and that answer means
// unknown (the Recognizer maps it to -1 and leaves it out of its class names).
inline constexpr const char* kRejectClassName = "unknown";
// The index of `names`' reject class (its last entry, named
// kRejectClassName), or -1 when it has none.
int reject_class_of(const std::vector<std::string>& names);

// The most probable of `k` probabilities, or kUnknown when its probability is
// below `threshold` (0: never) or it is `reject_class` (-1: none).
Prediction decide(const float* probs, int k, float threshold, int reject_class = -1);

// One point of the rejection trade-off.
struct RejectPoint {
  float threshold = 0.0f;
  double false_reject = 0.0;  // gestures answered "unknown" / gestures
  double false_accept = 0.0;  // non-gestures given a class / non-gestures
  double error = 0.0;         // gestures accepted with the wrong class / gestures
};

// The trade-off for each threshold: `gesture_confidence` and
// `gesture_correct` describe held-out gesture samples (highest probability,
// and whether that class was right, e.g. from an Evaluation), and
// `other_confidence` the highest probabilities given to non-gesture inputs
// (e.g. evaluate() over a NonGestureDataset). Empty inputs give rates of 0.
// With a reject class, pass as confidence -1 for samples answered with it
// (see acceptance_confidence) so that every threshold rejects them.
std::vector<RejectPoint> reject_sweep(const std::vector<float>& gesture_confidence,
                                      const std::vector<bool>& gesture_correct,
                                      const std::vector<float>& other_confidence,
                                      const std::vector<float>& thresholds);

// Per sample: its confidence, or -1 when its answer is `reject_class`
// (the input of reject_sweep when a reject class is trained).
std::vector<float> acceptance_confidence(const std::vector<float>& confidence,
                                         const std::vector<int>& predicted, int reject_class);

// The smallest threshold of `sweep` whose false-accept rate is at most
// `max_false_accept`; the largest threshold of the sweep when none is.
float choose_threshold(const std::vector<RejectPoint>& sweep, double max_false_accept);

}  // namespace afeis::cnn
