// Training: a toy problem learnt in a counted number of steps, bit-identical weights for
// a seed whatever the thread count, the verbs and their schedule, the
// augmentation (never a mirror), and evaluation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <numeric>

#include "afeis/cnn/augment.hpp"
#include "afeis/cnn/dataset.hpp"
#include "afeis/cnn/network.hpp"
#include "afeis/cnn/shapes.hpp"
#include "afeis/cnn/train.hpp"

namespace afeis::cnn {
namespace {

// `per_class` samples of each of the first `classes` toy shapes, seeds from `seed`.
InMemoryDataset toy_dataset(int classes, int per_class, uint64_t seed) {
  std::vector<std::string> names = {"square", "cross", "circle", "triangle"};
  names.resize(classes);
  InMemoryDataset data({1, 64, 64}, names);
  std::vector<uint8_t> img(64 * 64);
  for (int i = 0; i < per_class; ++i)
    for (int c = 0; c < classes; ++c) {
      draw_toy_shape(static_cast<ToyShape>(c), seed + static_cast<uint64_t>(i * classes + c), 64, 64, img.data());
      EXPECT_TRUE(data.add(img.data(), c).ok());
    }
  return data;
}

TrainOptions quick_options() {
  TrainOptions o;
  o.epochs = 6;
  o.batch_size = 32;
  o.learning_rate = 3e-3f;
  o.seed = 5;
  return o;
}

// Counted in steps, not seconds (speed is bench/'s business): 6 epochs of 17 batches.
TEST(TrainTest, LearnsToyShapesInSixEpochsOf17Steps) {
  const InMemoryDataset train_set = toy_dataset(3, 200, 1000);
  const InMemoryDataset test_set = toy_dataset(3, 100, 900000);  // seeds never used in training
  auto net = Network::create(default_architecture(3));
  ASSERT_TRUE(net.ok());
  net->init(1);
  auto history = train(&net.value(), train_set, quick_options());
  ASSERT_TRUE(history.ok()) << history.error().message;
  auto eval = evaluate(*net, test_set);
  ASSERT_TRUE(eval.ok()) << eval.error().message;
  EXPECT_GT(eval->accuracy, 0.95) << "loss " << eval->loss;
  // The curves: loss falls, the validation split was used.
  ASSERT_EQ(history->epochs.size(), 6u);
  EXPECT_LT(history->epochs.back().train_loss, history->epochs.front().train_loss);
  EXPECT_EQ(history->validation_samples, 60u);
  EXPECT_EQ(history->train_samples, 540u);
  EXPECT_EQ(history->batch_loss.size(), 6u * 17u);  // ceil(540 / 32) batches per epoch
  EXPECT_EQ(history->validation.samples, 60u);
  std::printf("toy: test accuracy %.4f, final validation %.4f\n", eval->accuracy,
              history->epochs.back().val_accuracy);
}

std::vector<float> train_weights(const InMemoryDataset& data, int threads, uint64_t seed) {
  auto net = Network::create(default_architecture(3));
  net->init(2);
  TrainOptions o = quick_options();
  o.epochs = 2;
  o.batch_size = 24;  // three chunks of 8
  o.threads = threads;
  o.seed = seed;
  auto h = train(&net.value(), data, o);
  EXPECT_TRUE(h.ok());
  return net->params();
}

bool bit_identical(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(TrainTest, SameSeedGivesBitIdenticalWeightsWhateverTheThreadCount) {
  const InMemoryDataset data = toy_dataset(3, 40, 77);
  const std::vector<float> one = train_weights(data, 1, 9);
  const std::vector<float> two = train_weights(data, 2, 9);
  const std::vector<float> three = train_weights(data, 3, 9);
  const std::vector<float> again = train_weights(data, 2, 9);
  EXPECT_TRUE(bit_identical(one, two));
  EXPECT_TRUE(bit_identical(one, three));
  EXPECT_TRUE(bit_identical(two, again));
  const std::vector<float> other = train_weights(data, 2, 10);
  EXPECT_FALSE(bit_identical(one, other));
}

TEST(TrainTest, GradientIsTheBatchMeanOfPerSampleGradients) {
  const InMemoryDataset data = toy_dataset(3, 10, 5);
  auto net = Network::create(default_architecture(3));
  net->init(3);
  TrainOptions o = quick_options();
  o.validation_fraction = 0.0f;
  o.augment.enabled = false;
  o.threads = 2;
  o.batch_size = 30;  // the whole set in one batch: four chunks of 8, 8, 8, 6
  auto all = Trainer::create(&net.value(), data, o);
  ASSERT_TRUE(all.ok()) << all.error().message;
  ASSERT_TRUE(all->load_batch(0, 0).ok());
  all->forward_backward();
  std::vector<double> mean(net->param_count(), 0.0);
  Activations<float> a;
  a.reserve(*net, 1);
  std::vector<uint8_t> px(64 * 64);
  std::vector<float> x(64 * 64), g(net->param_count());
  double loss = 0;
  for (size_t i = 0; i < data.size(); ++i) {
    int label = 0;
    ASSERT_TRUE(data.get(i, px.data(), &label).ok());
    for (size_t j = 0; j < px.size(); ++j) x[j] = px[j];
    std::fill(g.begin(), g.end(), 0.0f);
    net->forward(1, x.data(), &a);
    loss += net->loss(1, &label, a);
    net->backward(1, x.data(), &label, &a, g.data());
    for (size_t j = 0; j < g.size(); ++j) mean[j] += g[j] / 30.0;
  }
  EXPECT_NEAR(all->batch_loss(), loss / 30.0, 1e-4);
  double max_abs = 0;
  for (size_t j = 0; j < mean.size(); ++j) {
    EXPECT_NEAR(all->gradient()[j], mean[j], 1e-5 + 1e-4 * std::abs(mean[j])) << "param " << j;
    max_abs = std::max(max_abs, std::abs(mean[j]));
  }
  EXPECT_GT(max_abs, 1e-3);
}

TEST(TrainTest, VerbsUpdateTheWeightsAndFollowTheSchedule) {
  const InMemoryDataset data = toy_dataset(3, 20, 11);
  auto net = Network::create(default_architecture(3));
  net->init(4);
  TrainOptions o = quick_options();
  o.epochs = 10;
  o.batch_size = 6;  // 54 training samples → 9 batches per epoch
  o.warmup_epochs = 1.0f;
  o.final_lr_fraction = 0.1f;
  auto t = Trainer::create(&net.value(), data, o);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->batches_per_epoch(), 9);
  // Warm-up rises to the peak, then a cosine decay to 10 % of it.
  EXPECT_LT(t->learning_rate_at(0), t->learning_rate_at(5));
  EXPECT_NEAR(t->learning_rate_at(9), o.learning_rate, 1e-7);
  EXPECT_LT(t->learning_rate_at(50), t->learning_rate_at(20));
  EXPECT_NEAR(t->learning_rate_at(89), 0.1f * o.learning_rate, 1e-5);
  const std::vector<float> before = net->params();
  ASSERT_TRUE(t->load_batch(0, 0).ok());
  t->forward_backward();
  EXPECT_GT(t->batch_loss(), 0.0f);
  t->update();
  EXPECT_EQ(t->step(), 1);
  EXPECT_NE(before, net->params());
  EXPECT_FALSE(t->load_batch(0, 9).ok());  // past the epoch's batches
}

TEST(TrainTest, FrozenLayersKeepTheirParameters) {
  const InMemoryDataset data = toy_dataset(3, 20, 12);
  auto net = Network::create(default_architecture(3));
  net->init(4);
  TrainOptions o = quick_options();
  o.epochs = 1;
  o.frozen_layers = conv_prefix_layers(net->architecture());
  ASSERT_GT(o.frozen_layers, 0);
  const ParamRange& last_conv = net->ranges()[static_cast<size_t>(o.frozen_layers - 1)];
  const auto conv_end = static_cast<std::ptrdiff_t>(last_conv.bias_offset + last_conv.bias_count);
  const std::vector<float> before = net->params();
  ASSERT_TRUE(train(&net.value(), data, o).ok());
  EXPECT_TRUE(std::equal(before.begin(), before.begin() + conv_end, net->params().begin()));
  EXPECT_FALSE(std::equal(before.begin() + conv_end, before.end(), net->params().begin() + conv_end));
  o.frozen_layers = net->layer_count();  // nothing left to learn
  EXPECT_FALSE(Trainer::create(&net.value(), data, o).ok());
}

TEST(NetworkTest, ReplaceLastLayerKeepsTheRest) {
  auto net = Network::create(default_architecture(50));
  net->init(3);
  auto five = replace_last_layer(net.value(), 5, 9);
  ASSERT_TRUE(five.ok()) << five.error().message;
  EXPECT_EQ(five->classes(), 5);
  const int last = five->layer_count() - 2;  // dense → softmax
  const ParamRange& r = five->ranges()[static_cast<size_t>(last)];
  EXPECT_EQ(r.weight_count, 5u * static_cast<size_t>(five->layer_input(last).size()));
  EXPECT_TRUE(std::equal(net->params().begin(), net->params().begin() + static_cast<std::ptrdiff_t>(r.weight_offset),
                         five->params().begin()));
  EXPECT_FALSE(replace_last_layer(net.value(), 0, 9).ok());
}

TEST(TrainTest, ReportsProgressAndEpochs) {
  const InMemoryDataset data = toy_dataset(3, 20, 13);
  auto net = Network::create(default_architecture(3));
  net->init(5);
  TrainOptions o = quick_options();
  o.epochs = 2;
  o.batch_size = 16;
  std::vector<TrainProgress> seen;
  int epochs = 0;
  o.on_progress = [&](const TrainProgress& p) { seen.push_back(p); };
  o.on_epoch = [&](const EpochStats& e) { EXPECT_EQ(e.epoch, epochs++); };
  auto h = train(&net.value(), data, o);
  ASSERT_TRUE(h.ok());
  ASSERT_EQ(seen.size(), 2u * 4u);  // 54 samples in batches of 16
  EXPECT_EQ(seen.back().epoch, 1);
  EXPECT_EQ(seen.back().batch, 3);
  EXPECT_EQ(seen.back().batches, 4);
  EXPECT_EQ(seen.back().remaining_s, 0.0);
  EXPECT_GT(seen.front().remaining_s, 0.0);
  EXPECT_EQ(epochs, 2);
}

TEST(TrainTest, RejectsDataThatDoesNotFitTheNetwork) {
  const InMemoryDataset data = toy_dataset(3, 5, 1);
  auto net = Network::create(default_architecture(50));
  auto h = train(&net.value(), data, quick_options());
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.error().message, "training data has 3 classes, the network 50 outputs");
  auto small = Network::create(Architecture{{1, 32, 32}, {LayerSpec::dense(3), LayerSpec::softmax()}});
  auto h2 = train(&small.value(), data, quick_options());
  ASSERT_FALSE(h2.ok());
  EXPECT_EQ(h2.error().message, "training data images are (1, 64, 64), the network reads (1, 32, 32)");
  TrainOptions bad = quick_options();
  bad.epochs = 0;
  auto net3 = Network::create(default_architecture(3));
  EXPECT_FALSE(train(&net3.value(), data, bad).ok());
}

// A dataset whose sample 3 cannot be read: the error reaches the caller.
class BrokenDataset : public InMemoryDataset {
 public:
  using InMemoryDataset::InMemoryDataset;
  Status get(size_t index, uint8_t* pixels, int* label) const override {
    if (index == 3) return Error{"frames/x/3.png: cannot decode"};
    return InMemoryDataset::get(index, pixels, label);
  }
};

TEST(TrainTest, StopsOnASampleThatCannotBeRead) {
  BrokenDataset data({1, 64, 64}, {"a", "b"});
  std::vector<uint8_t> img(64 * 64, 0);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(data.add(img.data(), i % 2).ok());
  auto net = Network::create(default_architecture(2));
  net->init(1);
  TrainOptions o = quick_options();
  o.validation_fraction = 0.0f;
  auto h = train(&net.value(), data, o);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.error().message, "frames/x/3.png: cannot decode");
}

TEST(DatasetTest, InMemoryRoundTripAndLabels) {
  InMemoryDataset d({1, 5, 3}, {"a", "b"});
  const uint8_t img[15] = {0, 255, 1, 0, 0, 0, 9, 0, 0, 0, 0, 0, 0, 0, 1};
  ASSERT_TRUE(d.add(img, 1).ok());
  EXPECT_FALSE(d.add(img, 2).ok());
  uint8_t out[15];
  int label = -1;
  ASSERT_TRUE(d.get(0, out, &label).ok());
  EXPECT_EQ(label, 1);
  for (int i = 0; i < 15; ++i) EXPECT_EQ(out[i], img[i] ? 1 : 0);
  EXPECT_FALSE(d.get(1, out, &label).ok());
  auto copy = InMemoryDataset::copy_of(d, 2);
  ASSERT_TRUE(copy.ok());
  EXPECT_EQ(copy->size(), 1u);
}

TEST(EvaluationTest, ConfusionMatrixAndClassErrors) {
  const InMemoryDataset data = toy_dataset(3, 10, 21);
  auto net = Network::create(default_architecture(3));
  net->init(6);
  auto e = evaluate(*net, data, 2);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->samples, 30u);
  EXPECT_EQ(std::accumulate(e->confusion.begin(), e->confusion.end(), int64_t{0}), 30);
  int64_t diagonal = 0;
  for (int c = 0; c < 3; ++c) {
    int64_t row = 0;
    for (int p = 0; p < 3; ++p) row += e->confusion[c * 3 + p];
    EXPECT_EQ(row, 10);
    diagonal += e->confusion[c * 3 + c];
    EXPECT_NEAR(e->class_error()[c], 1.0 - static_cast<double>(e->confusion[c * 3 + c]) / 10.0, 1e-12);
  }
  EXPECT_NEAR(e->accuracy, static_cast<double>(diagonal) / 30.0, 1e-12);
  // Thread count does not change the result.
  auto e1 = evaluate(*net, data, 1);
  EXPECT_EQ(e1->predicted, e->predicted);
  EXPECT_EQ(e1->loss, e->loss);
}

// ---------------------------------------------------------------------------

int count(const std::vector<uint8_t>& img) { return std::accumulate(img.begin(), img.end(), 0); }

std::vector<uint8_t> to_bytes(const std::vector<float>& f) {
  std::vector<uint8_t> b(f.size());
  for (size_t i = 0; i < f.size(); ++i) b[i] = f[i] > 0.5f;
  return b;
}

TEST(AugmentTest, IdentityWhenDisabledOrWithNoRange) {
  std::vector<uint8_t> img(64 * 64), scratch(2 * 64 * 64);
  draw_toy_shape(ToyShape::kTriangle, 3, 64, 64, img.data());
  std::vector<float> out(img.size());
  AugmentOptions off;
  off.enabled = false;
  augment(off, 1, 64, 64, img.data(), out.data(), scratch.data());
  EXPECT_EQ(to_bytes(out), img);
  AugmentOptions none;
  none.max_shift = 0;
  none.max_rotation = 0;
  none.min_scale = none.max_scale = 1;
  none.morph_probability = 0;
  augment(none, 1, 64, 64, img.data(), out.data(), scratch.data());
  EXPECT_EQ(to_bytes(out), img);
}

TEST(AugmentTest, DeterministicForASeedAndVariedAcrossSeeds) {
  std::vector<uint8_t> img(64 * 64), scratch(2 * 64 * 64);
  draw_toy_shape(ToyShape::kCross, 4, 64, 64, img.data());
  std::vector<float> a(img.size()), b(img.size()), c(img.size());
  AugmentOptions o;
  augment(o, 42, 64, 64, img.data(), a.data(), scratch.data());
  augment(o, 42, 64, 64, img.data(), b.data(), scratch.data());
  augment(o, 43, 64, 64, img.data(), c.data(), scratch.data());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(AugmentTest, DilationGrowsAndErosionShrinks) {
  std::vector<uint8_t> img(32 * 32), grown(img.size()), shrunk(img.size());
  fill_ellipse(32, 32, 16, 16, 8, 5, 0.3f, img.data());
  morph3x3(32, 32, img.data(), grown.data(), true);
  morph3x3(32, 32, img.data(), shrunk.data(), false);
  EXPECT_GT(count(grown), count(img));
  EXPECT_LT(count(shrunk), count(img));
  for (size_t i = 0; i < img.size(); ++i) {
    EXPECT_LE(shrunk[i], img[i]);
    EXPECT_LE(img[i], grown[i]);
  }
}

TEST(AugmentTest, NeverMirrors) {
  // An "L" with its mass on the left: a horizontal flip would move the mass
  // to the right; shifts of 6 % and rotations of 10 degrees cannot.
  std::vector<uint8_t> img(64 * 64, 0), scratch(2 * 64 * 64);
  fill_polygon(64, 64, {14, 8, 26, 8, 26, 44, 50, 44, 50, 56, 14, 56}, img.data());
  std::vector<float> out(img.size());
  AugmentOptions o;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    augment(o, seed, 64, 64, img.data(), out.data(), scratch.data());
    double mx = 0, my = 0, n = 0;  // centroid of the vertical bar's rows (top half)
    double left = 0, right = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        if (out[y * 64 + x] > 0.5f) {
          mx += x, my += y, n += 1;
          if (y < 36) (x < 32 ? left : right) += 1;
        }
    ASSERT_GT(n, 0);
    EXPECT_GT(left, 3 * right) << "seed " << seed;
  }
}

}  // namespace
}  // namespace afeis::cnn
