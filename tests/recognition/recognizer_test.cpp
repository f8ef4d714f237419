// The per-frame path and its datasets, end to end on the synthetic diver.
#include "afeis/pipeline/recognizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "afeis/cnn/mirror.hpp"
#include "afeis/synth/hand.hpp"
#include "afeis/synth/hand_render.hpp"
#include "afeis/synth/scene.hpp"
#include "temp_dir.hpp"

namespace afeis::pipeline {
namespace {

TEST(SyntheticDatasetTest, EveryGestureSegmentsIntoAHandSilhouette) {
  synth::SynthConfig config;
  SyntheticDataset data(config, segment::SegmentConfig{}, 4, 11);
  ASSERT_EQ(data.size(), 200u);
  ASSERT_EQ(data.class_names().size(), 50u);
  std::vector<std::uint8_t> px(64 * 64);
  for (std::size_t i = 0; i < data.size(); ++i) {
    int label = -1;
    Status s = data.get(i, px.data(), &label);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(label, static_cast<int>(i / 4));
    const auto on = std::count(px.begin(), px.end(), 255);
    EXPECT_GT(on, 64 * 64 / 20) << "sample " << i << " is nearly empty";
    EXPECT_LT(on, 64 * 64 * 19 / 20) << "sample " << i << " is nearly full";
  }
}

TEST(SyntheticDatasetTest, SameIndexSamePixels) {
  synth::SynthConfig config;
  SyntheticDataset a(config, segment::SegmentConfig{}, 2, 5), b(config, segment::SegmentConfig{}, 2, 5);
  std::vector<std::uint8_t> pa(64 * 64), pb(64 * 64), pc(64 * 64);
  int la, lb, lc;
  ASSERT_TRUE(a.get(33, pa.data(), &la).ok());
  ASSERT_TRUE(b.get(33, pb.data(), &lb).ok());
  ASSERT_TRUE(b.get(32, pc.data(), &lc).ok());
  EXPECT_EQ(pa, pb);
  EXPECT_NE(pa, pc);
}

TEST(FolderDatasetTest, ReadsSilhouettesOfAnySizeAndCameraFrames) {
  namespace fs = std::filesystem;
  const afeis::testing::TempDir dir("folder_dataset");
  const fs::path d = dir.path();
  fs::create_directories(d / "palm");
  fs::create_directories(d / "fist");
  cv::Mat1b sil(50, 50, std::uint8_t{0});
  cv::rectangle(sil, cv::Rect(10, 5, 20, 40), cv::Scalar(255), cv::FILLED);
  cv::imwrite((d / "palm" / "a.png").string(), sil);
  cv::Mat3b frame(240, 320, cv::Vec3b(120, 90, 30));
  cv::circle(frame, {160, 120}, 40, cv::Scalar(20, 110, 240), cv::FILLED);
  cv::imwrite((d / "fist" / "b.png").string(), frame);
  const std::vector<std::string> names = {"A", "fist", "palm"};
  auto ds = FolderDataset::open(d.string(), segment::SegmentConfig{}, &names);
  ASSERT_TRUE(ds.ok()) << ds.error().message;
  ASSERT_EQ((*ds)->size(), 2u);
  std::vector<std::uint8_t> px(64 * 64);
  int label = -1;
  ASSERT_TRUE((*ds)->get(0, px.data(), &label).ok());
  EXPECT_EQ(label, 1);  // fist
  ASSERT_TRUE((*ds)->get(1, px.data(), &label).ok());
  EXPECT_EQ(label, 2);  // palm
  // A 20x40 bar fills the input's height and half its width, centred.
  EXPECT_EQ(px[32 * 64 + 32], 255);
  EXPECT_EQ(px[32 * 64 + 5], 0);
  // raw/ (afeis collect's camera frames beside its silhouettes) is not a class.
  fs::create_directories(d / "raw" / "palm");
  cv::imwrite((d / "raw" / "palm" / "a.png").string(), frame);
  auto with_raw = FolderDataset::open(d.string(), segment::SegmentConfig{}, &names);
  ASSERT_TRUE(with_raw.ok()) << with_raw.error().message;
  EXPECT_EQ((*with_raw)->size(), 2u);
  fs::create_directories(d / "wave");
  auto bad = FolderDataset::open(d.string(), segment::SegmentConfig{}, &names);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("wave: no class of the model"), std::string::npos);
}

// A network whose answer is fixed by the biases of its last layer: the
// weights into it are zero, so class `winner` is the most probable for any
// input.
cnn::Model fixed_answer_model(std::vector<std::string> names, int winner) {
  const int k = static_cast<int>(names.size());
  auto net = cnn::Network::create(cnn::default_architecture(k));
  EXPECT_TRUE(net.ok());
  net->init(3);
  std::vector<float>& p = net->params();
  const std::size_t hidden = 128;  // the default architecture's dense layer
  std::fill(p.end() - k - static_cast<std::ptrdiff_t>(hidden) * k, p.end(), 0.0f);
  p[p.size() - static_cast<std::size_t>(k - winner)] = 5.0f;
  return cnn::Model{net.value(), std::move(names), 0.0f};
}

// One synthetic camera frame in which segmentation finds the hand.
cv::Mat3b frame_with_a_hand(Recognizer& recognizer) {
  synth::SynthConfig config;
  synth::SceneRenderer renderer(config);
  synth::FrameScratch scratch;
  cv::Mat3b frame;
  for (std::uint64_t i = 0; i < 16; ++i) {
    synth::FrameParams params = synth::draw_frame_params(config, 16, 9, i);
    params.visible = true;
    EXPECT_TRUE(renderer.render(params, &scratch, &frame).ok());
    if (recognizer.recognize(frame).hand) break;
  }
  return frame;
}

// Both hands: the shipped (right-hand) model in both slots, the left one
// run on the mirror image. A synthetic right hand's frame is reported as the
// right hand's gesture; the same frame flipped left-right (a left hand) as
// the left hand's, named through the mirror map: a left hand pointing right
// is point_right. Gestures whose mirror image the right model does not
// confidently take for another gesture (cnn_mirror_test).
TEST(RecognizerTest, WithTwoModelsTheMoreConfidentNamesTheGestureAndTheHand) {
  auto model = cnn::load_model(default_model_path());
  ASSERT_TRUE(model.ok()) << model.error().message;
  Recognizer both(model.value(), segment::SegmentConfig{}, 5, &model.value());
  Recognizer right_only(model.value(), segment::SegmentConfig{});
  EXPECT_EQ(both.models(), 2);
  EXPECT_EQ(right_only.models(), 1);
  const int per_class = 3;
  SyntheticDataset data(synth::SynthConfig{}, segment::SegmentConfig{}, per_class, 21);
  const std::vector<std::string>& names = both.class_names();
  int frames = 0;
  for (const std::string gesture : {"point_left", "point_right", "two_side", "ok"}) {
    const int g = *synth::gesture_index(gesture);
    for (int k = 0; k < per_class; ++k) {
      auto frame = data.frame(static_cast<std::size_t>(g * per_class + k));
      ASSERT_TRUE(frame.ok()) << frame.error().message;
      // A frame the right model alone misreads (0.4 % of them) says nothing here.
      const FrameResult alone = right_only.recognize(frame.value());
      EXPECT_EQ(alone.side, cnn::Hand::kRight);
      if (alone.class_index < 0 || names[static_cast<std::size_t>(alone.class_index)] != gesture) continue;
      ++frames;
      const FrameResult r = both.recognize(frame.value());
      ASSERT_TRUE(r.hand);
      ASSERT_GE(r.class_index, 0) << gesture << " " << k;
      EXPECT_EQ(names[static_cast<std::size_t>(r.class_index)], gesture) << k;
      EXPECT_EQ(r.side, cnn::Hand::kRight) << gesture << " " << k;
      cv::Mat3b flipped;
      cv::flip(frame.value(), flipped, 1);
      const FrameResult l = both.recognize(flipped);
      ASSERT_TRUE(l.hand);
      ASSERT_GE(l.class_index, 0) << gesture << " " << k;
      EXPECT_EQ(names[static_cast<std::size_t>(l.class_index)], cnn::mirror_gesture(gesture)) << k;
      EXPECT_EQ(l.side, cnn::Hand::kLeft) << gesture << " " << k;
      EXPECT_EQ(l.top.front().first, l.class_index);
    }
  }
  EXPECT_GE(frames, 10);
}

TEST(RecognizerTest, TwoModelsNameTheSameGesturesOrAreNotRunTogether) {
  auto model = cnn::load_model(default_model_path());
  ASSERT_TRUE(model.ok()) << model.error().message;
  cnn::Model other = model.value();
  EXPECT_TRUE(same_gestures(model.value(), other));
  other.class_names.pop_back();  // the reject class: not a gesture
  other.class_names.push_back("unknown2");
  EXPECT_FALSE(same_gestures(model.value(), other));
}

TEST(RecognizerTest, RejectClassAnswersUnknownAndIsNoGestureName) {
  Recognizer recognizer(fixed_answer_model({"a", "b", cnn::kRejectClassName}, 2), segment::SegmentConfig{});
  EXPECT_EQ(recognizer.class_names(), (std::vector<std::string>{"a", "b"}));
  const FrameResult r = recognizer.recognize(frame_with_a_hand(recognizer));
  ASSERT_TRUE(r.hand);
  EXPECT_EQ(r.class_index, -1);
  // What is reported is a gesture: an index into class_names().
  EXPECT_GE(r.best, 0);
  EXPECT_LT(r.best, 2);
  ASSERT_EQ(r.top.size(), 2u);
  for (const auto& [cls, prob] : r.top) EXPECT_LT(cls, 2);
}

TEST(RecognizerTest, GestureAnswerOfAModelWithARejectClass) {
  Recognizer recognizer(fixed_answer_model({"a", "b", cnn::kRejectClassName}, 1), segment::SegmentConfig{});
  const FrameResult r = recognizer.recognize(frame_with_a_hand(recognizer));
  ASSERT_TRUE(r.hand);
  EXPECT_EQ(r.class_index, 1);
  EXPECT_EQ(r.best, 1);
  EXPECT_EQ(r.top.front().first, 1);
}

TEST(RecognizerTest, ClassNamedUnknownOnlyRejectsWhenLast) {
  EXPECT_EQ(cnn::reject_class_of({"a", "b", "unknown"}), 2);
  EXPECT_EQ(cnn::reject_class_of({"unknown", "a"}), -1);
  EXPECT_EQ(cnn::reject_class_of({"a", "b"}), -1);
  EXPECT_EQ(cnn::reject_class_of({}), -1);
  Recognizer recognizer(fixed_answer_model({"a", "b", "c"}, 2), segment::SegmentConfig{});
  EXPECT_EQ(recognizer.class_names().size(), 3u);
}

}  // namespace
}  // namespace afeis::pipeline
