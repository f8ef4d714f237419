// Each layer's backward against central finite differences, in double (step
// 1e-6: truncation and rounding errors ~1e-10, so a relative tolerance of
// 1e-6 catches any real mistake), plus each forward against a direct
// reference.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "afeis/cnn/layers.hpp"
#include "afeis/cnn/random.hpp"

namespace afeis::cnn {
namespace {

using Vec = std::vector<double>;

Vec random_vec(size_t n, uint64_t seed, double lo = -1.0, double hi = 1.0) {
  Rng rng(seed);
  Vec v(n);
  for (double& x : v) x = lo + (hi - lo) * rng.uniform();
  return v;
}

double dot(const Vec& a, const Vec& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// Checks analytic[i] against (f(x + h e_i) - f(x - h e_i)) / 2h for every i.
void expect_gradient(Vec* x, const Vec& analytic, const std::function<double()>& f,
                     const char* what) {
  ASSERT_EQ(x->size(), analytic.size()) << what;
  const double h = 1e-6;
  for (size_t i = 0; i < x->size(); ++i) {
    const double keep = (*x)[i];
    (*x)[i] = keep + h;
    const double up = f();
    (*x)[i] = keep - h;
    const double down = f();
    (*x)[i] = keep;
    const double numeric = (up - down) / (2 * h);
    const double scale = std::max(1.0, std::abs(numeric));
    ASSERT_NEAR(analytic[i], numeric, 1e-6 * scale) << what << " [" << i << "]";
  }
}

TEST(ConvTest, ForwardMatchesDirectConvolution) {
  const ConvGeometry g{{2, 7, 6}, 3, 3, 2, 1};
  const Shape o = g.out();
  ASSERT_EQ(o, (Shape{3, 4, 3}));
  const int n = 2;
  Vec in = random_vec(n * g.in.size(), 1), w = random_vec(g.weight_count(), 2),
      b = random_vec(g.filters, 3);
  Vec out(n * o.size()), col(g.col_rows() * g.col_cols());
  conv_forward(g, n, in.data(), w.data(), b.data(), out.data(), col.data());
  for (int s = 0; s < n; ++s)
    for (int f = 0; f < g.filters; ++f)
      for (int y = 0; y < o.h; ++y)
        for (int x = 0; x < o.w; ++x) {
          double ref = b[f];
          for (int c = 0; c < g.in.c; ++c)
            for (int i = 0; i < 3; ++i)
              for (int j = 0; j < 3; ++j) {
                const int sy = y * 2 + i - 1, sx = x * 2 + j - 1;
                if (sy < 0 || sy >= g.in.h || sx < 0 || sx >= g.in.w) continue;
                ref += w[((f * 2 + c) * 3 + i) * 3 + j] *
                       in[((s * 2 + c) * g.in.h + sy) * g.in.w + sx];
              }
          EXPECT_NEAR(out[((s * 3 + f) * o.h + y) * o.w + x], ref, 1e-12);
        }
}

TEST(ConvTest, Col2imIsTheAdjointOfIm2col) {
  const ConvGeometry g{{2, 9, 8}, 4, 5, 2, 2};
  Vec x = random_vec(g.in.size(), 4), c = random_vec(g.col_rows() * g.col_cols(), 5);
  Vec col(c.size()), back(x.size());
  im2col(g, x.data(), col.data());
  col2im(g, c.data(), back.data());
  EXPECT_NEAR(dot(col, c), dot(x, back), 1e-10);
}

TEST(ConvTest, BackwardMatchesFiniteDifferences) {
  for (const ConvGeometry& g : {ConvGeometry{{2, 7, 6}, 3, 3, 2, 1}, ConvGeometry{{1, 9, 9}, 2, 5, 2, 2},
                                ConvGeometry{{3, 5, 5}, 2, 3, 1, 0}}) {
    const int n = 2;
    const Shape o = g.out();
    Vec in = random_vec(n * g.in.size(), 6), w = random_vec(g.weight_count(), 7),
        b = random_vec(g.filters, 8), r = random_vec(n * o.size(), 9);
    Vec out(n * o.size()), col(g.col_rows() * g.col_cols()), dcol(col.size());
    // Loss = sum r ⊙ out, so dout = r.
    auto loss = [&] {
      conv_forward(g, n, in.data(), w.data(), b.data(), out.data(), col.data());
      return dot(out, r);
    };
    Vec dw(w.size(), 0.0), db(b.size(), 0.0), din(in.size(), 0.0);
    conv_backward(g, n, in.data(), w.data(), r.data(), dw.data(), db.data(), din.data(), col.data(),
                  dcol.data());
    expect_gradient(&w, dw, loss, "conv dweight");
    expect_gradient(&b, db, loss, "conv dbias");
    expect_gradient(&in, din, loss, "conv din");
  }
}

TEST(ConvTest, BackwardAccumulatesParameterGradients) {
  const ConvGeometry g{{1, 6, 6}, 2, 3, 1, 1};
  Vec in = random_vec(g.in.size(), 10), w = random_vec(g.weight_count(), 11), b(2, 0.0),
      r = random_vec(g.out().size(), 12);
  Vec col(g.col_rows() * g.col_cols()), dcol(col.size());
  Vec dw1(w.size(), 0.0), db1(2, 0.0), dw2(w.size(), 0.0), db2(2, 0.0);
  conv_backward(g, 1, in.data(), w.data(), r.data(), dw1.data(), db1.data(), static_cast<double*>(nullptr), col.data(), dcol.data());
  conv_backward(g, 1, in.data(), w.data(), r.data(), dw2.data(), db2.data(), static_cast<double*>(nullptr), col.data(), dcol.data());
  conv_backward(g, 1, in.data(), w.data(), r.data(), dw2.data(), db2.data(), static_cast<double*>(nullptr), col.data(), dcol.data());
  for (size_t i = 0; i < w.size(); ++i) EXPECT_NEAR(dw2[i], 2 * dw1[i], 1e-12);
  for (size_t i = 0; i < b.size(); ++i) EXPECT_NEAR(db2[i], 2 * db1[i], 1e-12);
}

TEST(ReluTest, ForwardAndBackward) {
  // Inputs kept away from the kink at 0, where the derivative is undefined.
  Vec in = random_vec(50, 13);
  for (double& x : in) x += x > 0 ? 0.1 : -0.1;
  Vec out(in.size()), r = random_vec(in.size(), 14);
  relu_forward(50, in.data(), out.data());
  for (size_t i = 0; i < in.size(); ++i) EXPECT_EQ(out[i], in[i] > 0 ? in[i] : 0.0);
  Vec din(in.size());
  relu_backward(50, out.data(), r.data(), din.data());
  expect_gradient(&in, din, [&] {
    relu_forward(50, in.data(), out.data());
    return dot(out, r);
  }, "relu din");
}

TEST(MaxPoolTest, ForwardPicksTheMaximumOfEachWindow) {
  const PoolGeometry g{{1, 4, 4}, 2, 2};
  const Vec in = {1, 5, 2, 0,  //
                  3, 4, 8, 1,  //
                  0, 0, 7, 7,  //
                  9, 0, 7, 6};
  Vec out(4);
  std::vector<int32_t> arg(4);
  maxpool_forward(g, 1, in.data(), out.data(), arg.data());
  EXPECT_EQ(out, (Vec{5, 8, 9, 7}));
  EXPECT_EQ(arg, (std::vector<int32_t>{1, 6, 12, 10}));  // first winner on the tie of 7s
}

TEST(MaxPoolTest, BackwardMatchesFiniteDifferences) {
  for (const PoolGeometry& g : {PoolGeometry{{3, 6, 8}, 2, 2}, PoolGeometry{{2, 7, 7}, 3, 2}}) {
    const int n = 2;
    // Distinct values, far apart compared with the step: no winner changes.
    Vec in(n * g.in.size());
    Rng rng(15);
    for (size_t i = 0; i < in.size(); ++i) in[i] = static_cast<double>(i) * 0.01;
    for (size_t i = in.size(); i > 1; --i) std::swap(in[i - 1], in[rng.below(i)]);
    const Shape o = g.out();
    Vec out(n * o.size()), r = random_vec(out.size(), 16), din(in.size());
    std::vector<int32_t> arg(out.size());
    maxpool_forward(g, n, in.data(), out.data(), arg.data());
    maxpool_backward(g, n, r.data(), arg.data(), din.data());
    expect_gradient(&in, din, [&] {
      maxpool_forward(g, n, in.data(), out.data(), arg.data());
      return dot(out, r);
    }, "maxpool din");
  }
}

TEST(DenseTest, BackwardMatchesFiniteDifferences) {
  const int n = 3, inputs = 7, outputs = 4;
  Vec in = random_vec(n * inputs, 17), w = random_vec(outputs * inputs, 18),
      b = random_vec(outputs, 19), r = random_vec(n * outputs, 20), out(n * outputs);
  dense_forward(n, inputs, outputs, in.data(), w.data(), b.data(), out.data());
  for (int s = 0; s < n; ++s)
    for (int o = 0; o < outputs; ++o) {
      double ref = b[o];
      for (int i = 0; i < inputs; ++i) ref += w[o * inputs + i] * in[s * inputs + i];
      EXPECT_NEAR(out[s * outputs + o], ref, 1e-12);
    }
  auto loss = [&] {
    dense_forward(n, inputs, outputs, in.data(), w.data(), b.data(), out.data());
    return dot(out, r);
  };
  Vec dw(w.size(), 0.0), db(b.size(), 0.0), din(in.size());
  dense_backward(n, inputs, outputs, in.data(), w.data(), r.data(), dw.data(), db.data(), din.data());
  expect_gradient(&w, dw, loss, "dense dweight");
  expect_gradient(&b, db, loss, "dense dbias");
  expect_gradient(&in, din, loss, "dense din");
}

TEST(SoftmaxTest, ForwardIsANormalisedExponential) {
  const Vec logits = {1000.0, 1001.0, 999.0, -5.0, 0.0, 5.0};  // large values: no overflow
  Vec p(6);
  softmax_forward(2, 3, logits.data(), p.data());
  for (int s = 0; s < 2; ++s) EXPECT_NEAR(p[s * 3] + p[s * 3 + 1] + p[s * 3 + 2], 1.0, 1e-12);
  EXPECT_NEAR(p[1] / p[0], std::exp(1.0), 1e-9);
  EXPECT_NEAR(p[5] / p[4], std::exp(5.0), 1e-6);
}

TEST(SoftmaxTest, CrossEntropyOfUniformLogitsIsLogK) {
  const Vec logits(10, 3.0);
  const int labels[2] = {0, 4};
  EXPECT_NEAR(cross_entropy_forward(2, 5, logits.data(), labels), 2 * std::log(5.0), 1e-12);
}

TEST(SoftmaxTest, CrossEntropyBackwardMatchesFiniteDifferences) {
  const int n = 3, k = 5;
  Vec logits = random_vec(n * k, 21, -3, 3), p(n * k), d(n * k);
  const int labels[n] = {2, 0, 4};
  softmax_forward(n, k, logits.data(), p.data());
  softmax_cross_entropy_backward(n, k, p.data(), labels, d.data());
  expect_gradient(&logits, d, [&] { return cross_entropy_forward(n, k, logits.data(), labels); },
                  "softmax+CE dlogits");
}

TEST(LayersTest, FloatAgreesWithDouble) {
  // The float instantiation is the one trained; it must compute the same thing.
  const ConvGeometry g{{2, 8, 8}, 4, 3, 1, 1};
  Vec in = random_vec(g.in.size(), 22), w = random_vec(g.weight_count(), 23), b = random_vec(4, 24);
  std::vector<float> inf(in.begin(), in.end()), wf(w.begin(), w.end()), bf(b.begin(), b.end());
  Vec out(g.out().size()), col(g.col_rows() * g.col_cols());
  std::vector<float> outf(out.size()), colf(col.size());
  conv_forward(g, 1, in.data(), w.data(), b.data(), out.data(), col.data());
  conv_forward(g, 1, inf.data(), wf.data(), bf.data(), outf.data(), colf.data());
  for (size_t i = 0; i < out.size(); ++i) EXPECT_NEAR(outf[i], out[i], 1e-5);
}

}  // namespace
}  // namespace afeis::cnn
