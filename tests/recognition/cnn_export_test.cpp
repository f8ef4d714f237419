// The Darknet export read back by OpenCV's cv::dnn, an independent
// implementation: on the same binary images both give the same class
// probabilities to 1e-4.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "afeis/cnn/classifier.hpp"
#include "afeis/cnn/export.hpp"
#include "afeis/cnn/random.hpp"
#include "afeis/cnn/shapes.hpp"
#include "temp_dir.hpp"

namespace afeis::cnn {
namespace {

// Random weights with nonzero biases; the last layer scaled up so that the
// probabilities are far from uniform (a flat softmax would hide errors).
Network random_network(const Architecture& arch, uint64_t seed) {
  auto net = Network::create(arch);
  EXPECT_TRUE(net.ok()) << net.error().message;
  net->init(seed);
  Rng rng(seed + 1);
  for (const ParamRange& r : net->ranges())
    for (size_t j = 0; j < r.bias_count; ++j) net->params()[r.bias_offset + j] = rng.uniform(-0.2f, 0.2f);
  const ParamRange& last = net->ranges()[net->layer_count() - 2];
  for (size_t j = 0; j < last.weight_count; ++j) net->params()[last.weight_offset + j] *= 4.0f;
  return net.value();
}

cv::dnn::Net to_cv(const Network& net) {
  const std::string cfg = darknet_cfg(net).value();
  const std::vector<uint8_t> weights = darknet_weights(net).value();
  cv::dnn::Net cv_net = cv::dnn::readNetFromDarknet(
      cfg.data(), cfg.size(), reinterpret_cast<const char*>(weights.data()), weights.size());
  cv_net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  cv_net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return cv_net;
}

// Compares ours and cv::dnn on `count` binary images (random pixels, toy
// shapes, non-gestures); returns the largest probability seen, to show the
// outputs are not flat.
float expect_agreement(const Network& net, cv::dnn::Net& cv_net, int count) {
  Classifier ours(net);
  const Shape in = net.input_shape();
  std::vector<uint8_t> img(static_cast<size_t>(in.h) * in.w);
  float peak = 0.0f;
  for (int i = 0; i < count; ++i) {
    if (i % 3 == 0) {
      Rng rng(1000 + i);
      for (auto& p : img) p = rng.uniform() < 0.4f;
    } else if (i % 3 == 1) {
      draw_toy_shape(static_cast<ToyShape>(i % kToyShapeCount), 2000 + i, in.w, in.h, img.data());
    } else {
      draw_non_gesture(3000 + i, in.w, in.h, img.data());
    }
    const int sizes[] = {1, 1, in.h, in.w};
    cv::Mat blob(4, sizes, CV_32F);
    for (size_t j = 0; j < img.size(); ++j) blob.ptr<float>()[j] = img[j] ? 1.0f : 0.0f;
    cv_net.setInput(blob);
    cv::Mat out = cv_net.forward();
    EXPECT_EQ(static_cast<int>(out.total()), net.classes());
    const float* p = ours.classify(img.data(), in.w);
    for (int k = 0; k < net.classes(); ++k) {
      EXPECT_NEAR(p[k], out.ptr<float>()[k], 1e-4f) << "image " << i << " class " << k;
      peak = std::max(peak, p[k]);
    }
  }
  return peak;
}

TEST(ExportTest, CvDnnAgreesWithOursOnTheDefaultNetwork) {
  const Network net = random_network(default_architecture(50), 7);
  cv::dnn::Net cv_net = to_cv(net);
  const float peak = expect_agreement(net, cv_net, 30);
  EXPECT_GT(peak, 0.3f) << "probabilities too flat for a meaningful comparison";
}

TEST(ExportTest, CvDnnAgreesOnPaddingStridesAndOverlappingPools) {
  // Odd sizes, padding 1 at stride 1, a 3×3 pool at stride 2, a conv right
  // before a dense layer, a linear (no ReLU) convolution.
  const Architecture arch{{1, 45, 37},
                          {LayerSpec::conv(6, 3, 1, 1), LayerSpec::relu(), LayerSpec::maxpool(3, 2),
                           LayerSpec::conv(5, 4, 2, 1), LayerSpec::maxpool(2, 2),
                           LayerSpec::conv(7, 3, 1, 0), LayerSpec::relu(), LayerSpec::dense(20),
                           LayerSpec::relu(), LayerSpec::dense(9), LayerSpec::softmax()}};
  const Network net = random_network(arch, 11);
  cv::dnn::Net cv_net = to_cv(net);
  expect_agreement(net, cv_net, 12);
}

TEST(ExportTest, FilesOnDiskLoadToo) {
  const Network net = random_network(default_architecture(5), 13);
  const afeis::testing::TempDir dir("cnn_export");
  const std::string cfg = dir.file("net.cfg"), weights = dir.file("net.weights");
  ASSERT_TRUE(export_darknet(net, cfg, weights).ok());
  cv::dnn::Net cv_net = cv::dnn::readNetFromDarknet(cfg, weights);
  ASSERT_FALSE(cv_net.empty());
  expect_agreement(net, cv_net, 3);
}

TEST(ExportTest, LayersDarknetCannotExpressAreRefused) {
  const Architecture arch{{1, 16, 16},
                          {LayerSpec::conv(4, 3, 1, 0), LayerSpec::maxpool(2, 2), LayerSpec::relu(),
                           LayerSpec::dense(3), LayerSpec::softmax()}};
  const Network net = random_network(arch, 17);
  auto cfg = darknet_cfg(net);
  ASSERT_FALSE(cfg.ok());
  EXPECT_EQ(cfg.error().message.rfind("layer 2 (relu): Darknet has ReLU only", 0), 0u);
  EXPECT_FALSE(darknet_weights(net).ok());
  const afeis::testing::TempDir dir("cnn_export");
  EXPECT_FALSE(export_darknet(net, dir.file("x.cfg"), dir.file("x.w")).ok());
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.cfg")));
}

}  // namespace
}  // namespace afeis::cnn
