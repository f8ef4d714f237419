// The "unknown" answer: the decision with a threshold, the false-reject /
// false-accept sweep that chooses the threshold, and the non-gesture
// silhouettes it is measured with.
#include <gtest/gtest.h>

#include <numeric>

#include "afeis/cnn/classifier.hpp"
#include "afeis/cnn/shapes.hpp"
#include "afeis/cnn/train.hpp"

namespace afeis::cnn {
namespace {

TEST(DecideTest, BelowTheThresholdIsUnknown) {
  const float p[4] = {0.1f, 0.6f, 0.2f, 0.1f};
  Prediction a = decide(p, 4, 0.5f);
  EXPECT_EQ(a.label, 1);
  EXPECT_EQ(a.best, 1);
  EXPECT_FLOAT_EQ(a.confidence, 0.6f);
  Prediction b = decide(p, 4, 0.7f);
  EXPECT_EQ(b.label, Prediction::kUnknown);
  EXPECT_EQ(b.best, 1);
  EXPECT_EQ(decide(p, 4, 0.0f).label, 1);  // 0: never unknown
  EXPECT_EQ(decide(p, 4, 0.0f, 1).label, Prediction::kUnknown);  // the reject class won
  EXPECT_EQ(decide(p, 4, 0.0f, 2).label, 1);
  EXPECT_EQ(acceptance_confidence({0.9f, 0.8f}, {2, 1}, 2), (std::vector<float>{-1.0f, 0.8f}));
}

TEST(RejectSweepTest, CountsFalseRejectsFalseAcceptsAndErrors) {
  // Five gestures (the fourth misclassified) and four non-gestures.
  const std::vector<float> gesture = {0.99f, 0.95f, 0.80f, 0.60f, 0.40f};
  const std::vector<bool> correct = {true, true, true, false, true};
  const std::vector<float> other = {0.90f, 0.70f, 0.50f, 0.30f};
  const auto sweep = reject_sweep(gesture, correct, other, {0.0f, 0.5f, 0.85f, 1.01f});
  ASSERT_EQ(sweep.size(), 4u);
  // t = 0: nothing rejected; the one wrong gesture is an error; every other accepted.
  EXPECT_DOUBLE_EQ(sweep[0].false_reject, 0.0);
  EXPECT_DOUBLE_EQ(sweep[0].error, 0.2);
  EXPECT_DOUBLE_EQ(sweep[0].false_accept, 1.0);
  // t = 0.5: the 0.40 gesture rejected; non-gestures 0.90, 0.70, 0.50 accepted.
  EXPECT_DOUBLE_EQ(sweep[1].false_reject, 0.2);
  EXPECT_DOUBLE_EQ(sweep[1].error, 0.2);
  EXPECT_DOUBLE_EQ(sweep[1].false_accept, 0.75);
  // t = 0.85: 0.80, 0.60 (the wrong one) and 0.40 rejected; one non-gesture accepted.
  EXPECT_DOUBLE_EQ(sweep[2].false_reject, 0.6);
  EXPECT_DOUBLE_EQ(sweep[2].error, 0.0);
  EXPECT_DOUBLE_EQ(sweep[2].false_accept, 0.25);
  // t > 1: everything rejected.
  EXPECT_DOUBLE_EQ(sweep[3].false_reject, 1.0);
  EXPECT_DOUBLE_EQ(sweep[3].false_accept, 0.0);

  EXPECT_FLOAT_EQ(choose_threshold(sweep, 0.25), 0.85f);
  EXPECT_FLOAT_EQ(choose_threshold(sweep, 0.8), 0.5f);
  EXPECT_FLOAT_EQ(choose_threshold(sweep, -1.0), 1.01f);  // none qualifies: the largest
  EXPECT_TRUE(reject_sweep({}, {}, {}, {0.5f})[0].false_reject == 0.0);
}

TEST(NonGestureTest, DeterministicVariedAndFittedLikeACrop) {
  NonGestureDataset d({1, 64, 64}, 60, 5, {"a", "b"}, 1);
  EXPECT_EQ(d.size(), 60u);
  std::vector<uint8_t> a(64 * 64), b(64 * 64);
  int label = -1;
  int distinct = 0;
  std::vector<uint8_t> previous(64 * 64, 0);
  for (size_t i = 0; i < d.size(); ++i) {
    ASSERT_TRUE(d.get(i, a.data(), &label).ok());
    ASSERT_TRUE(d.get(i, b.data(), &label).ok());
    EXPECT_EQ(a, b) << "sample " << i;
    EXPECT_EQ(label, 1);
    const int on = std::accumulate(a.begin(), a.end(), 0);
    EXPECT_GT(on, 40) << "sample " << i;
    // Fitted: the shape reaches both sides along its longer extent.
    int x0 = 64, x1 = -1, y0 = 64, y1 = -1;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        if (a[y * 64 + x]) x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    EXPECT_TRUE((x0 <= 1 && x1 >= 62) || (y0 <= 1 && y1 >= 62)) << "sample " << i;
    distinct += a != previous;
    previous = a;
  }
  EXPECT_EQ(distinct, 60);
  EXPECT_FALSE(d.get(60, a.data(), &label).ok());
}

// Held-out shapes and fresh non-gestures through a toy network trained on
// 450 shapes (and, with a reject class, 300 non-gestures labelled "unknown").
struct ToyReject {
  Evaluation known, others;
};

ToyReject toy_reject(bool reject_class) {
  std::vector<std::string> names = {"square", "cross", "circle"};
  if (reject_class) names.push_back("unknown");
  InMemoryDataset shapes({1, 64, 64}, names), test_set({1, 64, 64}, names);
  std::vector<uint8_t> img(64 * 64);
  for (int i = 0; i < 600; ++i) {
    draw_toy_shape(static_cast<ToyShape>(i % 3), 50000 + i, 64, 64, img.data());
    EXPECT_TRUE((i < 450 ? shapes : test_set).add(img.data(), i % 3).ok());
  }
  NonGestureDataset train_others({1, 64, 64}, 300, 8, names, 3);
  auto joined = ConcatDataset::create({&shapes, &train_others});
  EXPECT_TRUE(joined.ok());
  auto net = Network::create(default_architecture(static_cast<int>(names.size())));
  net->init(1);
  TrainOptions o;
  o.epochs = 5;
  o.batch_size = 32;
  o.validation_fraction = 0.0f;
  const Dataset& train_set = reject_class ? static_cast<const Dataset&>(joined.value()) : shapes;
  EXPECT_TRUE(train(&net.value(), train_set, o).ok());
  auto known = evaluate(*net, test_set);
  auto others = evaluate(*net, NonGestureDataset({1, 64, 64}, 300, 9, names, 0));  // fresh seeds
  EXPECT_TRUE(known.ok() && others.ok());
  return {known.value(), others.value()};
}

TEST(RejectTest, ARejectClassTurnsNonGesturesIntoUnknown) {
  const ToyReject r = toy_reject(true);
  EXPECT_GT(r.known.accuracy, 0.95);
  std::vector<bool> correct;
  for (size_t i = 0; i < r.known.samples; ++i) correct.push_back(r.known.predicted[i] == r.known.labels[i]);
  const auto sweep = reject_sweep(acceptance_confidence(r.known.confidence, r.known.predicted, 3), correct,
                                  acceptance_confidence(r.others.confidence, r.others.predicted, 3),
                                  {0.0f, 0.9f});
  EXPECT_LT(sweep[0].false_accept, 0.1);
  EXPECT_LT(sweep[0].false_reject, 0.05);
  std::printf("toy with a reject class: false reject %.3f, false accept %.3f (t=0); %.3f, %.3f (t=0.9)\n",
              sweep[0].false_reject, sweep[0].false_accept, sweep[1].false_reject, sweep[1].false_accept);
}

TEST(RejectTest, TrainedToyNetworkIsLessSureOfNonGestures) {
  // The threshold alone, end to end on the toy problem: confidences of held-out
  // shapes and of non-gestures from evaluate(), a sweep.
  const ToyReject r = toy_reject(false);
  const Evaluation* known = &r.known;
  const Evaluation* others = &r.others;
  std::vector<bool> correct;
  for (size_t i = 0; i < known->samples; ++i) correct.push_back(known->predicted[i] == known->labels[i]);
  const auto sweep = reject_sweep(known->confidence, correct, others->confidence,
                                  {0.0f, 0.5f, 0.9f, 0.99f, 0.999f});
  // The trade-off is monotone: a higher threshold rejects more of both.
  for (size_t i = 1; i < sweep.size(); ++i) {
    EXPECT_GE(sweep[i].false_reject, sweep[i - 1].false_reject);
    EXPECT_LE(sweep[i].false_accept, sweep[i - 1].false_accept);
  }
  EXPECT_DOUBLE_EQ(sweep[0].false_accept, 1.0);
  const double mean_known = std::accumulate(known->confidence.begin(), known->confidence.end(), 0.0) /
                            static_cast<double>(known->samples);
  const double mean_other = std::accumulate(others->confidence.begin(), others->confidence.end(), 0.0) /
                            static_cast<double>(others->samples);
  EXPECT_GT(mean_known, mean_other);
  std::printf("toy: mean confidence %.3f on shapes, %.3f on non-gestures\n", mean_known, mean_other);
  for (const RejectPoint& p : sweep)
    std::printf("  t=%.3f false reject %.3f false accept %.3f error %.3f\n", p.threshold, p.false_reject,
                p.false_accept, p.error);
}

}  // namespace
}  // namespace afeis::cnn
