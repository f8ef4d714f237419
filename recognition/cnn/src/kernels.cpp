// Batch-1 products: portable (Eigen), AVX2 + FMA (x86-64, chosen at run time)
// and NEON (AArch64, where it is always there).
#include "kernels.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <Eigen/Core>

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#include <immintrin.h>
#endif
#if defined(__aarch64__) && defined(__ARM_NEON)
#include <arm_neon.h>
#endif

namespace afeis::cnn::detail {
namespace {

using MatCM = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;
using MatRM = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VecF = Eigen::Matrix<float, Eigen::Dynamic, 1>;

void bias_relu(const float* bias, int k, int p, bool relu, float* out) {
  for (int f = 0; f < k; ++f) {
    float* row = out + static_cast<size_t>(f) * p;
    if (relu)
      for (int j = 0; j < p; ++j) row[j] = std::max(row[j] + bias[f], 0.0f);
    else
      for (int j = 0; j < p; ++j) row[j] += bias[f];
  }
}

void conv_gemm_portable(const float* weight, const float* col, const int* /*offsets: q p*/,
                        const float* bias, int k, int r, int p, bool relu, float* out) {
  // outᵀ (P, K) = colᵀ (P, R) × weightᵀ (R, K): the same memory as
  // out = weight × col, with the long side as rows, as Eigen's kernel likes.
  Eigen::Map<const MatCM> colt(col, p, r);
  Eigen::Map<const MatCM> wt(weight, r, k);
  Eigen::Map<MatCM> outt(out, p, k);
  outt.noalias() = colt * wt;
  bias_relu(bias, k, p, relu, out);
}

void gemv_portable(const float* weight, const float* in, const float* bias, int o, int i, bool relu,
                   float* out) {
  Eigen::Map<const MatRM> w(weight, o, i);
  Eigen::Map<const VecF> x(in, i);
  Eigen::Map<VecF> y(out, o);
  y.noalias() = w * x;
  for (int j = 0; j < o; ++j) out[j] = relu ? std::max(out[j] + bias[j], 0.0f) : out[j] + bias[j];
}

// For P < 16, too short for a register block: one output at a time, the
// same sum in the same order as the blocks (fused multiply-adds over q).
inline void conv_gemm_short(const float* weight, const float* base, const int* offsets,
                            const float* bias, int k, int r, int p, bool relu, float* out) {
  for (int g = 0; g < k; ++g) {
    const float* w = weight + static_cast<size_t>(g) * r;
    for (int j = 0; j < p; ++j) {
      float acc = bias[g];
      for (int q = 0; q < r; ++q) acc = std::fma(w[q], base[offsets[q] + j], acc);
      out[static_cast<size_t>(g) * p + j] = relu && acc < 0.0f ? 0.0f : acc;
    }
  }
}

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#define AFEIS_CNN_AVX2 1

// Register blocks of 4 output channels × 16 positions (8 accumulators of 8
// lanes); every output sums over q in order 0, 1, 2, ... with fused
// multiply-adds. A last, overlapping block covers P % 16 (its outputs are
// computed the same way, so the overlap rewrites identical values).
__attribute__((target("avx2,fma"))) inline void block4x16(const float* weight, const float* base,
                                                          const int* offsets, const float* bias,
                                                          int f, int r, int p, int j, bool relu,
                                                          float* out) {
  const float* w0 = weight + static_cast<size_t>(f) * r;
  const float* w1 = w0 + r;
  const float* w2 = w1 + r;
  const float* w3 = w2 + r;
  __m256 a0 = _mm256_set1_ps(bias[f]), b0 = a0;
  __m256 a1 = _mm256_set1_ps(bias[f + 1]), b1 = a1;
  __m256 a2 = _mm256_set1_ps(bias[f + 2]), b2 = a2;
  __m256 a3 = _mm256_set1_ps(bias[f + 3]), b3 = a3;
  const float* c = base + j;
  for (int q = 0; q < r; ++q) {
    const __m256 x = _mm256_loadu_ps(c + offsets[q]), y = _mm256_loadu_ps(c + offsets[q] + 8);
    const __m256 s0 = _mm256_broadcast_ss(w0 + q), s1 = _mm256_broadcast_ss(w1 + q);
    const __m256 s2 = _mm256_broadcast_ss(w2 + q), s3 = _mm256_broadcast_ss(w3 + q);
    a0 = _mm256_fmadd_ps(s0, x, a0), b0 = _mm256_fmadd_ps(s0, y, b0);
    a1 = _mm256_fmadd_ps(s1, x, a1), b1 = _mm256_fmadd_ps(s1, y, b1);
    a2 = _mm256_fmadd_ps(s2, x, a2), b2 = _mm256_fmadd_ps(s2, y, b2);
    a3 = _mm256_fmadd_ps(s3, x, a3), b3 = _mm256_fmadd_ps(s3, y, b3);
  }
  if (relu) {
    const __m256 zero = _mm256_setzero_ps();
    a0 = _mm256_max_ps(a0, zero), b0 = _mm256_max_ps(b0, zero);
    a1 = _mm256_max_ps(a1, zero), b1 = _mm256_max_ps(b1, zero);
    a2 = _mm256_max_ps(a2, zero), b2 = _mm256_max_ps(b2, zero);
    a3 = _mm256_max_ps(a3, zero), b3 = _mm256_max_ps(b3, zero);
  }
  float* o = out + static_cast<size_t>(f) * p + j;
  _mm256_storeu_ps(o, a0), _mm256_storeu_ps(o + 8, b0);
  _mm256_storeu_ps(o + p, a1), _mm256_storeu_ps(o + p + 8, b1);
  _mm256_storeu_ps(o + 2 * p, a2), _mm256_storeu_ps(o + 2 * p + 8, b2);
  _mm256_storeu_ps(o + 3 * p, a3), _mm256_storeu_ps(o + 3 * p + 8, b3);
}

// One output channel × 16 positions, for channels beyond a multiple of 4.
__attribute__((target("avx2,fma"))) inline void block1x16(const float* weight, const float* base,
                                                          const int* offsets, const float* bias,
                                                          int f, int r, int p, int j, bool relu,
                                                          float* out) {
  const float* w = weight + static_cast<size_t>(f) * r;
  __m256 a = _mm256_set1_ps(bias[f]), b = a;
  const float* c = base + j;
  for (int q = 0; q < r; ++q) {
    const __m256 s = _mm256_broadcast_ss(w + q);
    a = _mm256_fmadd_ps(s, _mm256_loadu_ps(c + offsets[q]), a);
    b = _mm256_fmadd_ps(s, _mm256_loadu_ps(c + offsets[q] + 8), b);
  }
  if (relu) a = _mm256_max_ps(a, _mm256_setzero_ps()), b = _mm256_max_ps(b, _mm256_setzero_ps());
  float* o = out + static_cast<size_t>(f) * p + j;
  _mm256_storeu_ps(o, a), _mm256_storeu_ps(o + 8, b);
}

__attribute__((target("avx2,fma"))) void conv_gemm_avx2(const float* weight, const float* base,
                                                        const int* offsets, const float* bias,
                                                        int k, int r, int p, bool relu, float* out) {
  if (p < 16) return conv_gemm_short(weight, base, offsets, bias, k, r, p, relu, out);
  const int k4 = k / 4 * 4;
  for (int j = 0;; j += 16) {
    if (j + 16 > p) j = p - 16;  // the last block overlaps the one before
    for (int f = 0; f < k4; f += 4) block4x16(weight, base, offsets, bias, f, r, p, j, relu, out);
    for (int f = k4; f < k; ++f) block1x16(weight, base, offsets, bias, f, r, p, j, relu, out);
    if (j + 16 >= p) break;
  }
}

__attribute__((target("avx2,fma"))) void gemv_avx2(const float* weight, const float* in,
                                                   const float* bias, int o, int i, bool relu,
                                                   float* out) {
  const int i32 = i / 32 * 32;
  for (int j = 0; j < o; ++j) {
    const float* w = weight + static_cast<size_t>(j) * i;
    __m256 a = _mm256_setzero_ps(), b = a, c = a, d = a;
    for (int q = 0; q < i32; q += 32) {
      a = _mm256_fmadd_ps(_mm256_loadu_ps(w + q), _mm256_loadu_ps(in + q), a);
      b = _mm256_fmadd_ps(_mm256_loadu_ps(w + q + 8), _mm256_loadu_ps(in + q + 8), b);
      c = _mm256_fmadd_ps(_mm256_loadu_ps(w + q + 16), _mm256_loadu_ps(in + q + 16), c);
      d = _mm256_fmadd_ps(_mm256_loadu_ps(w + q + 24), _mm256_loadu_ps(in + q + 24), d);
    }
    const __m256 s = _mm256_add_ps(_mm256_add_ps(a, b), _mm256_add_ps(c, d));
    const __m128 h = _mm_add_ps(_mm256_castps256_ps128(s), _mm256_extractf128_ps(s, 1));
    const __m128 h2 = _mm_add_ps(h, _mm_movehl_ps(h, h));
    float acc = _mm_cvtss_f32(_mm_add_ss(h2, _mm_shuffle_ps(h2, h2, 1)));
    for (int q = i32; q < i; ++q) acc += w[q] * in[q];
    acc += bias[j];
    out[j] = relu && acc < 0.0f ? 0.0f : acc;
  }
}
#endif


#if defined(__aarch64__) && defined(__ARM_NEON)
#define AFEIS_CNN_NEON 1

// The AVX2 blocks' layout with 4-lane vectors: C output channels (4 or 1) ×
// 16 positions, 4 C accumulators (16 of AArch64's 32 registers for C = 4);
// every output sums over q in order 0, 1, 2, ... with fused multiply-adds.
template <int C>
inline void neon_block(const float* weight, const float* base, const int* offsets,
                       const float* bias, int f, int r, int p, int j, bool relu, float* out) {
  const float* w[C];
  float32x4_t acc[C][4];
  for (int c = 0; c < C; ++c) {
    w[c] = weight + static_cast<size_t>(f + c) * r;
    for (int l = 0; l < 4; ++l) acc[c][l] = vdupq_n_f32(bias[f + c]);
  }
  const float* src = base + j;
  for (int q = 0; q < r; ++q) {
    const float* x = src + offsets[q];
    const float32x4_t x0 = vld1q_f32(x), x1 = vld1q_f32(x + 4);
    const float32x4_t x2 = vld1q_f32(x + 8), x3 = vld1q_f32(x + 12);
    for (int c = 0; c < C; ++c) {
      const float32x4_t s = vdupq_n_f32(w[c][q]);
      acc[c][0] = vfmaq_f32(acc[c][0], s, x0), acc[c][1] = vfmaq_f32(acc[c][1], s, x1);
      acc[c][2] = vfmaq_f32(acc[c][2], s, x2), acc[c][3] = vfmaq_f32(acc[c][3], s, x3);
    }
  }
  const float32x4_t zero = vdupq_n_f32(0.0f);
  for (int c = 0; c < C; ++c) {
    float* o = out + static_cast<size_t>(f + c) * p + j;
    for (int l = 0; l < 4; ++l) vst1q_f32(o + 4 * l, relu ? vmaxq_f32(acc[c][l], zero) : acc[c][l]);
  }
}

void conv_gemm_neon(const float* weight, const float* base, const int* offsets, const float* bias,
                    int k, int r, int p, bool relu, float* out) {
  if (p < 16) return conv_gemm_short(weight, base, offsets, bias, k, r, p, relu, out);
  const int k4 = k / 4 * 4;
  for (int j = 0;; j += 16) {
    if (j + 16 > p) j = p - 16;  // the last block overlaps the one before
    for (int f = 0; f < k4; f += 4) neon_block<4>(weight, base, offsets, bias, f, r, p, j, relu, out);
    for (int f = k4; f < k; ++f) neon_block<1>(weight, base, offsets, bias, f, r, p, j, relu, out);
    if (j + 16 >= p) break;
  }
}

void gemv_neon(const float* weight, const float* in, const float* bias, int o, int i, bool relu,
               float* out) {
  const int i16 = i / 16 * 16;
  for (int j = 0; j < o; ++j) {
    const float* w = weight + static_cast<size_t>(j) * i;
    float32x4_t a = vdupq_n_f32(0.0f), b = a, c = a, d = a;
    for (int q = 0; q < i16; q += 16) {
      a = vfmaq_f32(a, vld1q_f32(w + q), vld1q_f32(in + q));
      b = vfmaq_f32(b, vld1q_f32(w + q + 4), vld1q_f32(in + q + 4));
      c = vfmaq_f32(c, vld1q_f32(w + q + 8), vld1q_f32(in + q + 8));
      d = vfmaq_f32(d, vld1q_f32(w + q + 12), vld1q_f32(in + q + 12));
    }
    float acc = vaddvq_f32(vaddq_f32(vaddq_f32(a, b), vaddq_f32(c, d)));
    for (int q = i16; q < i; ++q) acc += w[q] * in[q];
    acc += bias[j];
    out[j] = relu && acc < 0.0f ? 0.0f : acc;
  }
}
#endif
}  // namespace

Kernels select_kernels(bool portable_only) {
#ifdef AFEIS_CNN_AVX2
  if (!portable_only && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
    return {conv_gemm_avx2, gemv_avx2, "avx2+fma", true};
#endif
#ifdef AFEIS_CNN_NEON
  if (!portable_only) return {conv_gemm_neon, gemv_neon, "neon", true};
#endif
  (void)portable_only;
  return {conv_gemm_portable, gemv_portable, "portable", false};
}

}  // namespace afeis::cnn::detail
