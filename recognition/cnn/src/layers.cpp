// The layers: forward and backward side by side, on Eigen for the products.
#include "afeis/cnn/layers.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <Eigen/Core>

namespace afeis::cnn {
namespace {

template <typename T>
using MatRM = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename T>
using Map = Eigen::Map<MatRM<T>>;
template <typename T>
using CMap = Eigen::Map<const MatRM<T>>;
template <typename T>
using CVec = Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>>;
template <typename T>
using Vec = Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, 1>>;

}  // namespace

// ---------------------------------------------------------------------------
// Convolution

// The output columns x whose input column x stride + j - pad lies inside
// [0, w): [*lo, *hi).
inline void valid_columns(int w, int wo, int stride, int j, int pad, int* lo, int* hi) {
  const int a = pad - j;               // x stride >= a
  const int b = w - 1 + pad - j;       // x stride <= b
  *lo = a <= 0 ? 0 : (a + stride - 1) / stride;
  *hi = b < 0 ? 0 : std::min(wo, b / stride + 1);
  if (*hi < *lo) *hi = *lo;
}

template <typename T>
void im2col(const ConvGeometry& g, const T* in, T* col) {
  const Shape o = g.out();
  const int k = g.kernel, s = g.stride, p = g.pad;
  for (int c = 0; c < g.in.c; ++c) {
    const T* plane = in + static_cast<size_t>(c) * g.in.h * g.in.w;
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j) {
        T* row = col + (static_cast<size_t>(c * k + i) * k + j) * o.h * o.w;
        int lo, hi;
        valid_columns(g.in.w, o.w, s, j, p, &lo, &hi);
        for (int y = 0; y < o.h; ++y) {
          const int sy = y * s + i - p;
          T* dst = row + y * o.w;
          if (sy < 0 || sy >= g.in.h) {
            std::fill(dst, dst + o.w, T(0));
            continue;
          }
          const T* src = plane + sy * g.in.w;
          const int off = j - p;  // input column of x is x s + off
          for (int x = 0; x < lo; ++x) dst[x] = T(0);
          if (s == 1)
            for (int x = lo; x < hi; ++x) dst[x] = src[x + off];
          else
            for (int x = lo; x < hi; ++x) dst[x] = src[x * s + off];
          for (int x = hi; x < o.w; ++x) dst[x] = T(0);
        }
      }
    }
  }
}

template <typename T>
void col2im(const ConvGeometry& g, const T* col, T* din) {
  const Shape o = g.out();
  const int k = g.kernel, s = g.stride, p = g.pad;
  std::fill(din, din + g.in.size(), T(0));
  for (int c = 0; c < g.in.c; ++c) {
    T* plane = din + static_cast<size_t>(c) * g.in.h * g.in.w;
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j) {
        const T* row = col + (static_cast<size_t>(c * k + i) * k + j) * o.h * o.w;
        int lo, hi;
        valid_columns(g.in.w, o.w, s, j, p, &lo, &hi);
        for (int y = 0; y < o.h; ++y) {
          const int sy = y * s + i - p;
          if (sy < 0 || sy >= g.in.h) continue;
          T* dst = plane + sy * g.in.w;
          const int off = j - p;
          const T* src = row + y * o.w;
          for (int x = lo; x < hi; ++x) dst[x * s + off] += src[x];
        }
      }
    }
  }
}

// in (N, C, H, W) → out (N, K, Ho, Wo): per sample, out (K, Ho Wo) =
// weight (K, C k k) × col (C k k, Ho Wo) + bias.
template <typename T>
void conv_forward(const ConvGeometry& g, int n, const T* in, const T* weight, const T* bias, T* out,
                  T* col) {
  const int rows = g.col_rows(), cols = g.col_cols();
  CMap<T> w(weight, g.filters, rows);
  CVec<T> b(bias, g.filters);
  Map<T> colm(col, rows, cols);
  for (int i = 0; i < n; ++i) {
    im2col(g, in + static_cast<size_t>(i) * g.in.size(), col);
    Map<T> o(out + static_cast<size_t>(i) * g.filters * cols, g.filters, cols);
    o.noalias() = w * colm;
    o.colwise() += b;
  }
}

// dweight += dout (K, Ho Wo) × colᵀ; dbias += row sums of dout;
// dcol = weightᵀ × dout, folded back into din by col2im.
template <typename T>
void conv_backward(const ConvGeometry& g, int n, const T* in, const T* weight, const T* dout,
                   T* dweight, T* dbias, T* din, T* col, T* dcol) {
  const int rows = g.col_rows(), cols = g.col_cols();
  CMap<T> w(weight, g.filters, rows);
  Map<T> dw(dweight, g.filters, rows);
  Vec<T> db(dbias, g.filters);
  Map<T> colm(col, rows, cols);
  Map<T> dcolm(dcol, rows, cols);
  for (int i = 0; i < n; ++i) {
    CMap<T> d(dout + static_cast<size_t>(i) * g.filters * cols, g.filters, cols);
    im2col(g, in + static_cast<size_t>(i) * g.in.size(), col);
    dw.noalias() += d * colm.transpose();
    db += d.rowwise().sum();
    if (din != nullptr) {
      dcolm.noalias() = w.transpose() * d;
      col2im(g, dcol, din + static_cast<size_t>(i) * g.in.size());
    }
  }
}

// ---------------------------------------------------------------------------
// ReLU

template <typename T>
void relu_forward(int count, const T* in, T* out) {
  for (int i = 0; i < count; ++i) out[i] = in[i] > T(0) ? in[i] : T(0);
}

template <typename T>
void relu_backward(int count, const T* out, const T* dout, T* din) {
  for (int i = 0; i < count; ++i) din[i] = out[i] > T(0) ? dout[i] : T(0);
}

// ---------------------------------------------------------------------------
// Max-pool

template <typename T>
void maxpool_forward(const PoolGeometry& g, int n, const T* in, T* out, int32_t* argmax) {
  const Shape o = g.out();
  for (int i = 0; i < n; ++i) {
    const T* src = in + static_cast<size_t>(i) * g.in.size();
    T* dst = out + static_cast<size_t>(i) * o.size();
    int32_t* arg = argmax + static_cast<size_t>(i) * o.size();
    for (int c = 0; c < o.c; ++c) {
      for (int y = 0; y < o.h; ++y) {
        for (int x = 0; x < o.w; ++x) {
          int32_t best = (c * g.in.h + y * g.stride) * g.in.w + x * g.stride;
          for (int dy = 0; dy < g.kernel; ++dy) {
            for (int dx = 0; dx < g.kernel; ++dx) {
              const int32_t at = (c * g.in.h + y * g.stride + dy) * g.in.w + x * g.stride + dx;
              if (src[at] > src[best]) best = at;
            }
          }
          const int o_at = (c * o.h + y) * o.w + x;
          dst[o_at] = src[best];
          arg[o_at] = best;
        }
      }
    }
  }
}

template <typename T>
void maxpool_backward(const PoolGeometry& g, int n, const T* dout, const int32_t* argmax, T* din) {
  const int out_size = g.out().size();
  std::fill(din, din + static_cast<size_t>(n) * g.in.size(), T(0));
  for (int i = 0; i < n; ++i) {
    T* d = din + static_cast<size_t>(i) * g.in.size();
    const T* src = dout + static_cast<size_t>(i) * out_size;
    const int32_t* arg = argmax + static_cast<size_t>(i) * out_size;
    for (int j = 0; j < out_size; ++j) d[arg[j]] += src[j];
  }
}

// ---------------------------------------------------------------------------
// Fully connected

template <typename T>
void dense_forward(int n, int inputs, int outputs, const T* in, const T* weight, const T* bias,
                   T* out) {
  CMap<T> x(in, n, inputs);
  CMap<T> w(weight, outputs, inputs);
  Map<T> y(out, n, outputs);
  y.noalias() = x * w.transpose();
  y.rowwise() += CVec<T>(bias, outputs).transpose();
}

template <typename T>
void dense_backward(int n, int inputs, int outputs, const T* in, const T* weight, const T* dout,
                    T* dweight, T* dbias, T* din) {
  CMap<T> x(in, n, inputs);
  CMap<T> w(weight, outputs, inputs);
  CMap<T> d(dout, n, outputs);
  Map<T>(dweight, outputs, inputs).noalias() += d.transpose() * x;
  Vec<T>(dbias, outputs) += d.colwise().sum().transpose();
  if (din != nullptr) Map<T>(din, n, inputs).noalias() = d * w;
}

// ---------------------------------------------------------------------------
// Softmax and cross-entropy

template <typename T>
void softmax_forward(int n, int k, const T* logits, T* probs) {
  for (int i = 0; i < n; ++i) {
    const T* z = logits + static_cast<size_t>(i) * k;
    T* p = probs + static_cast<size_t>(i) * k;
    const T m = *std::max_element(z, z + k);
    T sum = 0;
    for (int j = 0; j < k; ++j) sum += (p[j] = std::exp(z[j] - m));
    const T inv = T(1) / sum;
    for (int j = 0; j < k; ++j) p[j] *= inv;
  }
}

template <typename T>
T cross_entropy_forward(int n, int k, const T* logits, const int* labels) {
  T total = 0;
  for (int i = 0; i < n; ++i) {
    const T* z = logits + static_cast<size_t>(i) * k;
    const T m = *std::max_element(z, z + k);
    T sum = 0;
    for (int j = 0; j < k; ++j) sum += std::exp(z[j] - m);
    total += m + std::log(sum) - z[labels[i]];
  }
  return total;
}

template <typename T>
void softmax_cross_entropy_backward(int n, int k, const T* probs, const int* labels, T* dlogits) {
  std::memcpy(dlogits, probs, sizeof(T) * static_cast<size_t>(n) * k);
  for (int i = 0; i < n; ++i) dlogits[static_cast<size_t>(i) * k + labels[i]] -= T(1);
}

// ---------------------------------------------------------------------------

#define AFEIS_CNN_INSTANTIATE(T)                                                                 \
  template void im2col<T>(const ConvGeometry&, const T*, T*);                                    \
  template void col2im<T>(const ConvGeometry&, const T*, T*);                                    \
  template void conv_forward<T>(const ConvGeometry&, int, const T*, const T*, const T*, T*, T*); \
  template void conv_backward<T>(const ConvGeometry&, int, const T*, const T*, const T*, T*, T*, \
                                 T*, T*, T*);                                                    \
  template void relu_forward<T>(int, const T*, T*);                                              \
  template void relu_backward<T>(int, const T*, const T*, T*);                                   \
  template void maxpool_forward<T>(const PoolGeometry&, int, const T*, T*, int32_t*);            \
  template void maxpool_backward<T>(const PoolGeometry&, int, const T*, const int32_t*, T*);     \
  template void dense_forward<T>(int, int, int, const T*, const T*, const T*, T*);               \
  template void dense_backward<T>(int, int, int, const T*, const T*, const T*, T*, T*, T*);      \
  template void softmax_forward<T>(int, int, const T*, T*);                                      \
  template T cross_entropy_forward<T>(int, int, const T*, const int*);                           \
  template void softmax_cross_entropy_backward<T>(int, int, const T*, const int*, T*);

AFEIS_CNN_INSTANTIATE(float)
AFEIS_CNN_INSTANTIATE(double)
#undef AFEIS_CNN_INSTANTIATE

}  // namespace afeis::cnn
