// Batch-1 inference with a reused workspace, and the unknown answer.
#include "afeis/cnn/classifier.hpp"

#include <algorithm>
#include <cstring>

#include <Eigen/Core>

#include "kernels.hpp"

namespace afeis::cnn {
namespace {

constexpr int kMaxTableKernel = 8;   // 2^8 patterns per kernel row
constexpr int kMaxTableFilters = 64;

// Output row y of the binary first convolution (not fused with a pool): for
// each position, the bias plus the sum over kernel rows i of table[i][window
// code], written as (K, Ho, Wo) planes.
void lut_row_any(int filters, int k, int s, int wo, int plane, const uint8_t* codes, int wp,
                 const float* table, const float* bias, bool relu, int y, float* out) {
  const int patterns = 1 << k;
  for (int x = 0; x < wo; ++x) {
    float acc[kMaxTableFilters];
    for (int f = 0; f < filters; ++f) acc[f] = bias[f];
    for (int i = 0; i < k; ++i) {
      const float* t =
          table + (static_cast<size_t>(i) * patterns + codes[(y * s + i) * wp + x * s]) * filters;
      for (int f = 0; f < filters; ++f) acc[f] += t[f];
    }
    float* o = out + y * wo + x;
    for (int f = 0; f < filters; ++f) o[f * plane] = relu && acc[f] < 0.0f ? 0.0f : acc[f];
  }
}

// The binary first convolution fused with its ReLU and a max-pool of window
// = stride = q: each pooled output is relu(max over its q × q convolution
// outputs), written as (K, Po, Qo) planes. max and ReLU commute.
template <int K>
void lut_pool(int k, int s, int q, Shape pooled, const uint8_t* codes, int wp, const float* table,
              const float* bias, float* out) {
  using Acc = Eigen::Array<float, K, 1>;  // fixed size: held in SIMD registers
  const int patterns = 1 << k;
  const int plane = pooled.h * pooled.w;
  const Acc b = Eigen::Map<const Acc>(bias);
  for (int py = 0; py < pooled.h; ++py) {
    for (int px = 0; px < pooled.w; ++px) {
      Acc best = Acc::Zero();  // the ReLU's floor
      for (int dy = 0; dy < q; ++dy) {
        for (int dx = 0; dx < q; ++dx) {
          const int y = py * q + dy, x = px * q + dx;
          const uint8_t* c = codes + y * s * wp + x * s;
          Acc acc = b;
          for (int i = 0; i < k; ++i)
            acc += Eigen::Map<const Acc>(table + (static_cast<size_t>(i) * patterns + c[i * wp]) * K);
          best = best.max(acc);
        }
      }
      float* o = out + py * pooled.w + px;
      for (int f = 0; f < K; ++f) o[f * plane] = best[f];
    }
  }
}

}  // namespace

Classifier::Classifier(const Network& net, bool portable_kernels) : net_(net) {
  const detail::Kernels kernels = detail::select_kernels(portable_kernels);
  conv_gemm_ = kernels.conv_gemm;
  gemv_ = kernels.gemv;
  kernel_name_ = kernels.name;
  direct_kernels_ = kernels.direct;
  const int n = net_.layer_count();
  const auto& layers = net_.architecture().layers;
  next_.resize(n);
  fused_relu_.assign(n, false);
  col_offsets_.resize(n);
  direct_offsets_.resize(n);
  size_t largest = static_cast<size_t>(net_.input_shape().size()), col = 0;
  for (int i = 0; i < n; ++i) {
    const LayerKind kind = layers[i].kind;
    const bool has_weights = kind == LayerKind::kConv || kind == LayerKind::kDense;
    fused_relu_[i] = has_weights && i + 1 < n && layers[i + 1].kind == LayerKind::kRelu;
    next_[i] = fused_relu_[i] ? i + 2 : i + 1;
    largest = std::max(largest, static_cast<size_t>(net_.shapes()[i].size()));
    if (kind == LayerKind::kConv) {
      const ConvGeometry g = net_.conv_geometry(i);
      col = std::max(col, static_cast<size_t>(g.col_rows()) * g.col_cols());
      for (int q = 0; q < g.col_rows(); ++q) col_offsets_[i].push_back(q * g.col_cols());
      if (g.stride == 1 && g.pad == 0) {
        for (int c = 0; c < g.in.c; ++c)
          for (int a = 0; a < g.kernel; ++a)
            for (int b = 0; b < g.kernel; ++b)
              direct_offsets_[i].push_back((c * g.in.h + a) * g.in.w + b);
        // The full-width output (K, (Ho - 1) W + Wo) before compaction.
        const Shape o = g.out();
        largest = std::max(largest, static_cast<size_t>(g.filters) * ((o.h - 1) * g.in.w + o.w));
      }
    }
  }
  buf_a_.assign(largest, 0.0f);
  buf_b_.assign(largest, 0.0f);
  col_.assign(col, 0.0f);

  if (layers[0].kind == LayerKind::kConv) {
    const ConvGeometry g = net_.conv_geometry(0);
    binary_first_ = g.in.c == 1 && g.kernel <= kMaxTableKernel && g.filters <= kMaxTableFilters;
    // conv → relu → maxpool with window = stride, and a filter count with a
    // fixed-size kernel: one fused pass.
    const int kf = g.filters;
    pool_fused_ = binary_first_ && n > 3 && layers[1].kind == LayerKind::kRelu &&
                  layers[2].kind == LayerKind::kMaxPool && layers[2].kernel == layers[2].stride &&
                  (kf == 4 || kf == 8 || kf == 12 || kf == 16 || kf == 24 || kf == 32);
    if (binary_first_) {
      const int k = g.kernel, filters = g.filters, patterns = 1 << k;
      padded_.assign(static_cast<size_t>(g.in.h + 2 * g.pad) * (g.in.w + 2 * g.pad), 0);
      codes_.assign(padded_.size(), 0);
      // table (k, 2^k, K): kernel row i's response to the k pixels of `pattern`.
      table_.assign(static_cast<size_t>(k) * patterns * filters, 0.0f);
      const float* w = net_.params().data() + net_.ranges()[0].weight_offset;  // (K, 1, k, k)
      for (int i = 0; i < k; ++i)
        for (int pattern = 0; pattern < patterns; ++pattern)
          for (int f = 0; f < filters; ++f) {
            float sum = 0.0f;
            for (int j = 0; j < k; ++j)
              if (pattern & (1 << j)) sum += w[(f * k + i) * k + j];
            table_[(static_cast<size_t>(i) * patterns + pattern) * filters + f] = sum;
          }
    }
  }
}

// in (1, 1, H, W) bytes → out (K, Ho, Wo): each output is the bias plus, per
// kernel row, one table entry indexed by the k input bits under that row.
void Classifier::binary_conv(const uint8_t* pixels, int stride, float* out) {
  const ConvGeometry g = net_.conv_geometry(0);
  const int k = g.kernel, s = g.stride, p = g.pad;
  const int wp = g.in.w + 2 * p, hp = g.in.h + 2 * p;
  for (int y = 0; y < g.in.h; ++y) {
    const uint8_t* src = pixels + static_cast<size_t>(y) * stride;
    uint8_t* dst = padded_.data() + (y + p) * wp + p;
    for (int x = 0; x < g.in.w; ++x) dst[x] = src[x] != 0;
  }
  // codes[r][sx]: bit j = padded[r][sx + j], for every window start sx; one
  // pass per kernel column, each a plain byte loop the compiler vectorises.
  const int starts = wp - k + 1;
  for (int r = 0; r < hp; ++r) {
    const uint8_t* row = padded_.data() + r * wp;
    uint8_t* code = codes_.data() + r * wp;
    for (int sx = 0; sx < starts; ++sx) code[sx] = row[sx];
    for (int j = 1; j < k; ++j)
      for (int sx = 0; sx < starts; ++sx) code[sx] = static_cast<uint8_t>(code[sx] | (row[sx + j] << j));
  }
  const float* bias = net_.params().data() + net_.ranges()[0].bias_offset;
  if (pool_fused_) {
    const Shape pooled = net_.shapes()[2];
    const int q = net_.architecture().layers[2].kernel;
    const uint8_t* codes = codes_.data();
    const float* table = table_.data();
    switch (g.filters) {
      case 4: lut_pool<4>(k, s, q, pooled, codes, wp, table, bias, out); break;
      case 8: lut_pool<8>(k, s, q, pooled, codes, wp, table, bias, out); break;
      case 12: lut_pool<12>(k, s, q, pooled, codes, wp, table, bias, out); break;
      case 16: lut_pool<16>(k, s, q, pooled, codes, wp, table, bias, out); break;
      case 24: lut_pool<24>(k, s, q, pooled, codes, wp, table, bias, out); break;
      default: lut_pool<32>(k, s, q, pooled, codes, wp, table, bias, out); break;
    }
    return;
  }
  const Shape o = g.out();
  const int plane = o.h * o.w;
  const bool relu = fused_relu_[0];
  for (int y = 0; y < o.h; ++y)
    lut_row_any(g.filters, k, s, o.w, plane, codes_.data(), wp, table_.data(), bias, relu, y, out);
}

const float* Classifier::classify(const uint8_t* pixels, int stride) {
  if (!binary_first_) {
    // No shortcut: widen to floats in buf_b_ and take the general path.
    const Shape in = net_.input_shape();
    for (int y = 0; y < in.h; ++y)
      for (int x = 0; x < in.w; ++x)
        buf_b_[static_cast<size_t>(y) * in.w + x] = pixels[static_cast<size_t>(y) * stride + x] ? 1.0f : 0.0f;
    return run_from(0, buf_b_.data());
  }
  binary_conv(pixels, stride, buf_a_.data());
  return run_from(pool_fused_ ? 3 : next_[0], buf_a_.data());
}

const float* Classifier::classify(const float* input) { return run_from(0, input); }

// Runs layers [layer, end) on x; each layer writes the buffer x is not in.
const float* Classifier::run_from(int layer, const float* x) {
  const auto& layers = net_.architecture().layers;
  const std::vector<float>& params = net_.params();
  for (int i = layer; i < net_.layer_count(); i = next_[i]) {
    float* y = (x == buf_a_.data()) ? buf_b_.data() : buf_a_.data();
    const ParamRange& r = net_.ranges()[i];
    const float* w = params.data() + r.weight_offset;
    const float* b = params.data() + r.bias_offset;
    const bool relu = fused_relu_[i];
    switch (layers[i].kind) {
      case LayerKind::kConv: {
        // out (K, Ho Wo) = weight (K, C k k) × col (C k k, Ho Wo) + bias.
        const ConvGeometry g = net_.conv_geometry(i);
        const bool own_input = x == buf_a_.data() || x == buf_b_.data();
        if (direct_kernels_ && own_input && !direct_offsets_[i].empty()) {
          // Stride 1, no padding: row (c, a, b) of col is the input shifted by
          // c H W + a W + b if outputs are computed at every input column,
          // p' = y W + x; the columns x >= Wo are dropped afterwards. No
          // reads beyond the input: the last p' is (Ho - 1) W + Wo - 1.
          const Shape o = g.out();
          const int wide = (o.h - 1) * g.in.w + o.w;
          conv_gemm_(w, x, direct_offsets_[i].data(), b, g.filters, g.col_rows(), wide, relu, y);
          for (int f = 0; f < g.filters; ++f)
            for (int row = 0; row < o.h; ++row)  // in place, forward: destination never after source
              std::memmove(y + (static_cast<size_t>(f) * o.h + row) * o.w,
                           y + static_cast<size_t>(f) * wide + static_cast<size_t>(row) * g.in.w,
                           sizeof(float) * o.w);
        } else {
          im2col(g, x, col_.data());
          conv_gemm_(w, col_.data(), col_offsets_[i].data(), b, g.filters, g.col_rows(),
                     g.col_cols(), relu, y);
        }
        break;
      }
      case LayerKind::kRelu: relu_forward(net_.shapes()[i].size(), x, y); break;
      case LayerKind::kMaxPool: {
        const PoolGeometry g = net_.pool_geometry(i);
        const Shape o = g.out();
        for (int c = 0; c < o.c; ++c) {
          const float* src = x + static_cast<size_t>(c) * g.in.h * g.in.w;
          float* dst = y + static_cast<size_t>(c) * o.h * o.w;
          for (int oy = 0; oy < o.h; ++oy)
            for (int ox = 0; ox < o.w; ++ox) {
              const float* win = src + oy * g.stride * g.in.w + ox * g.stride;
              float m = win[0];
              for (int dy = 0; dy < g.kernel; ++dy)
                for (int dx = 0; dx < g.kernel; ++dx) m = std::max(m, win[dy * g.in.w + dx]);
              dst[oy * o.w + ox] = m;
            }
        }
        break;
      }
      case LayerKind::kDense:
        gemv_(w, x, b, layers[i].outputs, net_.layer_input(i).size(), relu, y);
        break;
      case LayerKind::kSoftmax: softmax_forward(1, net_.classes(), x, y); break;
    }
    x = y;
  }
  return x;
}

// ---------------------------------------------------------------------------

int reject_class_of(const std::vector<std::string>& names) {
  return !names.empty() && names.back() == kRejectClassName ? static_cast<int>(names.size()) - 1 : -1;
}

Prediction decide(const float* probs, int k, float threshold, int reject_class) {
  Prediction p;
  p.best = static_cast<int>(std::max_element(probs, probs + k) - probs);
  p.confidence = probs[p.best];
  p.label = p.confidence >= threshold && p.best != reject_class ? p.best : Prediction::kUnknown;
  return p;
}

std::vector<float> acceptance_confidence(const std::vector<float>& confidence,
                                         const std::vector<int>& predicted, int reject_class) {
  std::vector<float> out(confidence);
  for (size_t i = 0; i < out.size() && i < predicted.size(); ++i)
    if (predicted[i] == reject_class) out[i] = -1.0f;  // below every threshold
  return out;
}

std::vector<RejectPoint> reject_sweep(const std::vector<float>& gesture_confidence,
                                      const std::vector<bool>& gesture_correct,
                                      const std::vector<float>& other_confidence,
                                      const std::vector<float>& thresholds) {
  std::vector<RejectPoint> out;
  const double ng = static_cast<double>(gesture_confidence.size());
  const double no = static_cast<double>(other_confidence.size());
  for (float t : thresholds) {
    RejectPoint p;
    p.threshold = t;
    size_t rejected = 0, wrong = 0, accepted_other = 0;
    for (size_t i = 0; i < gesture_confidence.size(); ++i) {
      if (gesture_confidence[i] < t)
        ++rejected;
      else if (i < gesture_correct.size() && !gesture_correct[i])
        ++wrong;
    }
    for (float c : other_confidence) accepted_other += c >= t;
    if (ng > 0) {
      p.false_reject = static_cast<double>(rejected) / ng;
      p.error = static_cast<double>(wrong) / ng;
    }
    if (no > 0) p.false_accept = static_cast<double>(accepted_other) / no;
    out.push_back(p);
  }
  return out;
}

float choose_threshold(const std::vector<RejectPoint>& sweep, double max_false_accept) {
  float best = -1.0f, largest = 0.0f;
  for (const RejectPoint& p : sweep) {
    largest = std::max(largest, p.threshold);
    if (p.false_accept <= max_false_accept && (best < 0.0f || p.threshold < best)) best = p.threshold;
  }
  return best < 0.0f ? largest : best;
}

}  // namespace afeis::cnn
