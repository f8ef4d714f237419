// The network: shapes and costs of the architecture, the whole backward pass
// against finite differences (double), and the batch-1 Classifier against
// the plain forward pass.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "afeis/cnn/classifier.hpp"
#include "afeis/cnn/network.hpp"
#include "afeis/cnn/random.hpp"
#include "afeis/cnn/shapes.hpp"

namespace afeis::cnn {
namespace {

std::vector<uint8_t> random_binary(int n, uint64_t seed, float density = 0.4f) {
  Rng rng(seed);
  std::vector<uint8_t> v(n);
  for (auto& b : v) b = rng.uniform() < density;
  return v;
}

// Small nonzero biases: with zero biases a blank patch sits exactly on the
// ReLU's kink, where finite differences and the gradient legitimately differ.
template <typename T>
void randomise_biases(BasicNetwork<T>* net, uint64_t seed) {
  Rng rng(seed);
  for (const ParamRange& r : net->ranges())
    for (size_t j = 0; j < r.bias_count; ++j)
      net->params()[r.bias_offset + j] = static_cast<T>(rng.uniform(0.05f, 0.2f) * (rng.uniform() < 0.5f ? -1 : 1));
}

TEST(ArchitectureTest, DefaultShapesParamsAndCost) {
  auto net = Network::create(default_architecture(50));
  ASSERT_TRUE(net.ok()) << net.error().message;
  const std::vector<Shape> expected = {{8, 32, 32}, {8, 32, 32}, {8, 16, 16}, {24, 14, 14},
                                       {24, 14, 14}, {24, 7, 7},  {128, 1, 1}, {128, 1, 1},
                                       {50, 1, 1},  {50, 1, 1}};
  EXPECT_EQ(net->shapes(), expected);
  EXPECT_EQ(net->classes(), 50);
  // conv1 8·25+8, conv2 24·8·9+24, dense 1176·128+128, dense 128·50+50.
  EXPECT_EQ(net->param_count(), 208u + 1752u + 150656u + 6450u);
  // 8·32·32·25 + 24·14·14·72 + 1176·128 + 128·50.
  EXPECT_EQ(net->multiply_adds(), 204800 + 338688 + 150528 + 6400);
  EXPECT_NE(describe(net->architecture()).find("total"), std::string::npos);
}

TEST(ArchitectureTest, RejectsLayersThatDoNotFit) {
  Architecture a{{1, 8, 8}, {LayerSpec::conv(4, 3, 1, 0), LayerSpec::maxpool(2, 2),
                             LayerSpec::conv(4, 5, 1, 0), LayerSpec::dense(3), LayerSpec::softmax()}};
  auto shapes = layer_shapes(a);
  ASSERT_FALSE(shapes.ok());
  EXPECT_EQ(shapes.error().message,
            "layer 2 (conv): kernel 5 larger than the padded input (4, 3, 3)");

  Architecture no_softmax{{1, 8, 8}, {LayerSpec::conv(4, 3, 1, 0), LayerSpec::dense(3)}};
  EXPECT_FALSE(layer_shapes(no_softmax).ok());
  Architecture one_class{{1, 8, 8}, {LayerSpec::dense(1), LayerSpec::softmax()}};
  EXPECT_FALSE(layer_shapes(one_class).ok());
  Architecture bad_stride{{1, 8, 8}, {LayerSpec::conv(4, 3, 0, 0), LayerSpec::dense(3), LayerSpec::softmax()}};
  EXPECT_FALSE(layer_shapes(bad_stride).ok());
}

TEST(NetworkTest, InitIsDeterministicAndHeScaled) {
  auto a = Network::create(default_architecture(10)), b = Network::create(default_architecture(10));
  a->init(7);
  b->init(7);
  EXPECT_EQ(a->params(), b->params());
  b->init(8);
  EXPECT_NE(a->params(), b->params());
  // Dense 1176 → 128: std sqrt(2/1176) ≈ 0.0412.
  const ParamRange& r = a->ranges()[6];
  double ss = 0;
  for (size_t j = 0; j < r.weight_count; ++j) ss += std::pow(a->params()[r.weight_offset + j], 2);
  EXPECT_NEAR(std::sqrt(ss / static_cast<double>(r.weight_count)), std::sqrt(2.0 / 1176), 0.002);
  for (size_t j = 0; j < r.bias_count; ++j) EXPECT_EQ(a->params()[r.bias_offset + j], 0.0f);
}

// d(sum of losses)/dparams of the whole network against central differences.
void check_network_gradient(const Architecture& arch, const std::vector<double>& input, int n,
                            const std::vector<int>& labels, size_t max_checks) {
  auto made = BasicNetwork<double>::create(arch);
  ASSERT_TRUE(made.ok()) << made.error().message;
  BasicNetwork<double> net = made.value();
  net.init(3);
  randomise_biases(&net, 4);
  Activations<double> a;
  a.reserve(net, n);
  auto loss = [&] {
    net.forward(n, input.data(), &a);
    return net.loss(n, labels.data(), a);
  };
  loss();
  std::vector<double> grad(net.param_count(), 0.0);
  net.backward(n, input.data(), labels.data(), &a, grad.data());
  // Every parameter of small networks; an even spread over all of them otherwise.
  const size_t stride = std::max<size_t>(1, net.param_count() / max_checks);
  const double h = 1e-6;
  size_t checked = 0, nonzero = 0;
  for (size_t j = 0; j < net.param_count(); j += stride) {
    const double keep = net.params()[j];
    net.params()[j] = keep + h;
    const double up = loss();
    net.params()[j] = keep - h;
    const double down = loss();
    net.params()[j] = keep;
    const double numeric = (up - down) / (2 * h);
    ASSERT_NEAR(grad[j], numeric, 1e-6 * std::max(1.0, std::abs(numeric))) << "param " << j;
    ++checked;
    nonzero += std::abs(numeric) > 1e-8;
  }
  EXPECT_GT(nonzero, checked / 4) << "the check must exercise real gradients";
}

TEST(NetworkTest, BackwardMatchesFiniteDifferencesOnASmallNetwork) {
  const Architecture arch{{2, 12, 11},
                          {LayerSpec::conv(3, 3, 2, 1), LayerSpec::relu(), LayerSpec::maxpool(2, 2),
                           LayerSpec::conv(4, 2, 1, 0), LayerSpec::relu(), LayerSpec::dense(6),
                           LayerSpec::relu(), LayerSpec::dense(3), LayerSpec::softmax()}};
  Rng rng(5);
  std::vector<double> input(3 * 2 * 12 * 11);
  for (double& x : input) x = rng.uniform(-1, 1);
  check_network_gradient(arch, input, 3, {0, 2, 1}, 100000);
}

TEST(NetworkTest, BackwardMatchesFiniteDifferencesOnTheDefaultNetwork) {
  const int n = 2;
  std::vector<double> input;
  std::vector<uint8_t> img(64 * 64);
  for (int i = 0; i < n; ++i) {
    draw_toy_shape(i == 0 ? ToyShape::kCross : ToyShape::kTriangle, 10 + i, 64, 64, img.data());
    input.insert(input.end(), img.begin(), img.end());
  }
  check_network_gradient(default_architecture(5), input, n, {1, 3}, 400);
}

class ClassifierKernelsTest : public ::testing::TestWithParam<bool> {};

// Both kernel sets: the portable one and the fastest: AVX2 + FMA where the
// CPU has it, NEON on AArch64 (always: the arm64 build under qemu tests it).
TEST_P(ClassifierKernelsTest, BinaryShortcutMatchesTheForwardPass) {
  auto net = Network::create(default_architecture(50));
  net->init(11);
  randomise_biases(&net.value(), 12);
  Classifier c(net.value(), GetParam());
  if (GetParam()) {
    EXPECT_STREQ(c.kernels(), "portable");
  } else {
#if defined(__aarch64__)
    EXPECT_STREQ(c.kernels(), "neon");
#endif
  }
  Activations<float> a;
  a.reserve(*net, 1);
  for (uint64_t seed = 0; seed < 10; ++seed) {
    std::vector<uint8_t> img = random_binary(64 * 64, seed);
    if (seed >= 5) draw_toy_shape(static_cast<ToyShape>(seed % 4), seed, 64, 64, img.data());
    for (auto& b : img) b = b ? 255 : 0;  // segmentation masks are 0/255
    std::vector<float> x(img.begin(), img.end());
    for (float& v : x) v = v > 0 ? 1.0f : 0.0f;
    net->forward(1, x.data(), &a);
    const float* fast = c.classify(img.data(), 64);
    float sum = 0;
    for (int k = 0; k < 50; ++k) {
      EXPECT_NEAR(fast[k], a.probs()[k], 1e-6f) << "seed " << seed << " class " << k;
      sum += fast[k];
    }
    EXPECT_NEAR(sum, 1.0f, 1e-5f);
    const float* general = c.classify(x.data());
    for (int k = 0; k < 50; ++k) EXPECT_NEAR(general[k], a.probs()[k], 1e-6f);
  }
}

TEST(ClassifierTest, ReadsImagesWithARowStride) {
  auto net = Network::create(default_architecture(4));
  net->init(13);
  Classifier c(net.value());
  std::vector<uint8_t> img(64 * 64), wide(64 * 80, 7);
  draw_toy_shape(ToyShape::kCross, 3, 64, 64, img.data());
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) wide[y * 80 + x] = img[y * 64 + x];
  std::vector<float> p(c.classify(img.data(), 64), c.classify(img.data(), 64) + 4);
  const float* q = c.classify(wide.data(), 80);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(p[k], q[k]);
}

TEST_P(ClassifierKernelsTest, GeneralPathWithoutTheShortcut) {
  // A 9 × 9 first kernel is beyond the table shortcut; a ReLU after a pool is
  // not fused. Both must still match the forward pass.
  const Architecture arch{{1, 32, 32},
                          {LayerSpec::conv(6, 9, 1, 0), LayerSpec::maxpool(2, 2), LayerSpec::relu(),
                           LayerSpec::conv(5, 3, 1, 1), LayerSpec::relu(), LayerSpec::dense(7),
                           LayerSpec::softmax()}};
  auto net = Network::create(arch);
  ASSERT_TRUE(net.ok()) << net.error().message;
  net->init(14);
  randomise_biases(&net.value(), 15);
  Classifier c(net.value(), GetParam());
  Activations<float> a;
  a.reserve(*net, 1);
  std::vector<uint8_t> img = random_binary(32 * 32, 16);
  std::vector<float> x(img.begin(), img.end());
  net->forward(1, x.data(), &a);
  const float* p = c.classify(img.data(), 32);
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(p[k], a.probs()[k], 1e-6f);
}

TEST_P(ClassifierKernelsTest, BinaryShortcutOnOtherShapes) {
  // 12 filters fused with ReLU and pool; 6 filters (no fixed-size kernel) and
  // an overlapping pool: the unfused table path; a 3-channel conv after it.
  const std::vector<Architecture> archs = {
      {{1, 40, 36}, {LayerSpec::conv(12, 5, 2, 2), LayerSpec::relu(), LayerSpec::maxpool(2, 2),
                     LayerSpec::conv(3, 3, 1, 0), LayerSpec::relu(), LayerSpec::dense(5), LayerSpec::softmax()}},
      {{1, 33, 30}, {LayerSpec::conv(6, 3, 1, 1), LayerSpec::relu(), LayerSpec::maxpool(3, 2),
                     LayerSpec::conv(5, 4, 2, 1), LayerSpec::dense(4), LayerSpec::softmax()}},
  };
  for (const Architecture& arch : archs) {
    auto net = Network::create(arch);
    ASSERT_TRUE(net.ok()) << net.error().message;
    net->init(21);
    randomise_biases(&net.value(), 22);
    Classifier c(net.value(), GetParam());
    Activations<float> a;
    a.reserve(*net, 1);
    const Shape in = arch.input;
    for (uint64_t seed = 0; seed < 4; ++seed) {
      std::vector<uint8_t> img = random_binary(in.h * in.w, 30 + seed);
      std::vector<float> x(img.begin(), img.end());
      net->forward(1, x.data(), &a);
      const float* p = c.classify(img.data(), in.w);
      for (int k = 0; k < net->classes(); ++k) EXPECT_NEAR(p[k], a.probs()[k], 1e-6f);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, ClassifierKernelsTest, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return std::string(p.param ? "Portable" : "Fastest");
                         });

}  // namespace
}  // namespace afeis::cnn
