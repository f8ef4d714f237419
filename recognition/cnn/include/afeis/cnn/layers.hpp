// The layers of the CNN as plain functions, each forward beside its backward
// (llm.c style). T is float (training, inference) or double (gradient checks
// against finite differences). Data are row-major arrays; shapes in the
// comments: (N, C, H, W) for images, (N, I) for vectors. Backward functions
// ADD into the parameter gradients (dweight, dbias) so that a caller can sum
// over samples, and WRITE the input gradient (din). Nothing allocates; the
// caller passes the workspaces (col, dcol). None of them fails: shapes are
// validated once, by layer_shapes() in network.hpp.
#pragma once

#include <cstdint>

#include "afeis/cnn/tensor.hpp"

namespace afeis::cnn {

// ---------------------------------------------------------------------------
// Convolution: K filters of (C, k, k), zero padding `pad` on each side,
// stride `stride`. weight (K, C, k, k), bias (K).
// Ho = (H + 2 pad - k) / stride + 1 (floor), the same for Wo.
struct ConvGeometry {
  Shape in;
  int filters = 0;  // K
  int kernel = 0;   // k [px]
  int stride = 1;   // [px]
  int pad = 0;      // [px] on each side

  Shape out() const {
    return {filters, (in.h + 2 * pad - kernel) / stride + 1, (in.w + 2 * pad - kernel) / stride + 1};
  }
  int col_rows() const { return in.c * kernel * kernel; }     // C k k
  int col_cols() const { return out().h * out().w; }          // Ho Wo
  int weight_count() const { return filters * col_rows(); }   // K C k k
};

// One sample: in (C, H, W) → col (C k k, Ho Wo); col[(c, i, j), (y, x)] =
// in[c, y stride + i - pad, x stride + j - pad], 0 outside.
template <typename T>
void im2col(const ConvGeometry& g, const T* in, T* col);
// The adjoint of im2col: din (C, H, W) = sum of col entries per pixel.
template <typename T>
void col2im(const ConvGeometry& g, const T* col, T* din);

// in (N, C, H, W) → out (N, K, Ho, Wo); col: workspace of C k k × Ho Wo.
template <typename T>
void conv_forward(const ConvGeometry& g, int n, const T* in, const T* weight, const T* bias, T* out,
                  T* col);
// dout (N, K, Ho, Wo) → dweight (K, C, k, k) +=, dbias (K) +=, din (N, C, H, W)
// = (skipped when din is null: the first layer needs no input gradient).
// col, dcol: workspaces of C k k × Ho Wo each.
template <typename T>
void conv_backward(const ConvGeometry& g, int n, const T* in, const T* weight, const T* dout,
                   T* dweight, T* dbias, T* din, T* col, T* dcol);

// ---------------------------------------------------------------------------
// ReLU, elementwise over `count` values: out = max(in, 0). In place allowed.
template <typename T>
void relu_forward(int count, const T* in, T* out);
// din = dout where out > 0, else 0 (uses the forward output). In place allowed.
template <typename T>
void relu_backward(int count, const T* out, const T* dout, T* din);

// ---------------------------------------------------------------------------
// Max-pool: window k × k, stride s, no padding; Ho = (H - k) / s + 1.
struct PoolGeometry {
  Shape in;
  int kernel = 2;  // [px]
  int stride = 2;  // [px]

  Shape out() const { return {in.c, (in.h - kernel) / stride + 1, (in.w - kernel) / stride + 1}; }
};

// in (N, C, H, W) → out (N, C, Ho, Wo); argmax (N, C, Ho, Wo) records, for
// each output, the index within its sample's (C, H, W) of the winning input
// (the first one on ties), for the backward pass.
template <typename T>
void maxpool_forward(const PoolGeometry& g, int n, const T* in, T* out, int32_t* argmax);
// dout (N, C, Ho, Wo) → din (N, C, H, W): each output's gradient goes to its winner.
template <typename T>
void maxpool_backward(const PoolGeometry& g, int n, const T* dout, const int32_t* argmax, T* din);

// ---------------------------------------------------------------------------
// Fully connected: in (N, I) → out (N, O) = in weightᵀ + bias; weight (O, I),
// bias (O). A (C, H, W) input is read flat, in (C, H, W) order.
template <typename T>
void dense_forward(int n, int inputs, int outputs, const T* in, const T* weight, const T* bias,
                   T* out);
// dout (N, O) → dweight (O, I) +=, dbias (O) +=, din (N, I) = (skipped if null).
template <typename T>
void dense_backward(int n, int inputs, int outputs, const T* in, const T* weight, const T* dout,
                    T* dweight, T* dbias, T* din);

// ---------------------------------------------------------------------------
// Softmax over K classes: logits (N, K) → probs (N, K), each row sums to 1
// (computed with the row maximum subtracted, so no overflow).
template <typename T>
void softmax_forward(int n, int k, const T* logits, T* probs);
// Cross-entropy of the softmax: the SUM over the N samples of
// -log softmax(logits)[label] = logsumexp(logits) - logits[label].
template <typename T>
T cross_entropy_forward(int n, int k, const T* logits, const int* labels);
// Backward of softmax + cross-entropy together (the sum above):
// dlogits (N, K) = probs - onehot(label).
template <typename T>
void softmax_cross_entropy_backward(int n, int k, const T* probs, const int* labels, T* dlogits);

}  // namespace afeis::cnn
