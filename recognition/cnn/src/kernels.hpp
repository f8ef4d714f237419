// The two products of batch-1 inference, with a portable version (Eigen) and,
// on x86-64 with GCC or Clang, an AVX2 + FMA version chosen at run time when
// the CPU has it: the build stays generic (no -march), an old x86 takes the
// portable path. On AArch64 NEON (with FMA) is part of the base ISA: the
// field computer (a Raspberry Pi 4) always takes the NEON version.
#pragma once

namespace afeis::cnn::detail {

// out (K, P) = weight (K, R) × col (R, P) + bias (K), then max(·, 0) if relu,
// where row q of col is the P floats at base + offsets[q]: offsets q P for an
// im2col buffer, or offsets into the input itself (direct convolution).
using ConvGemmFn = void (*)(const float* weight, const float* base, const int* offsets,
                            const float* bias, int k, int r, int p, bool relu, float* out);
// out (O) = weight (O, I) × in (I) + bias (O), then max(·, 0) if relu.
using GemvFn = void (*)(const float* weight, const float* in, const float* bias, int o, int i,
                        bool relu, float* out);

struct Kernels {
  ConvGemmFn conv_gemm;
  GemvFn gemv;
  const char* name;  // "avx2+fma", "neon" or "portable"
  bool direct;       // conv_gemm takes any offsets (else only q P, contiguous)
};

// The fastest kernels this CPU runs; `portable_only` forces the Eigen ones.
Kernels select_kernels(bool portable_only = false);

}  // namespace afeis::cnn::detail
