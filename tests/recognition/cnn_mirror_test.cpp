// The left hand from right-hand data (cnn/mirror.hpp): the mirror map, the
// mirrored dataset, and whether the map matches the synthetic diver's
// geometry, asked of the shipped (right-hand) model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "afeis/cnn/classifier.hpp"
#include "afeis/cnn/mirror.hpp"
#include "afeis/cnn/model_file.hpp"
#include "afeis/pipeline/recognizer.hpp"
#include "afeis/segment/segmentation.hpp"
#include "afeis/synth/hand.hpp"
#include "afeis/synth/hand_render.hpp"

namespace afeis::cnn {
namespace {

// The 50 names of keymaps/vocabulary.txt, in its order.
std::vector<std::string> vocabulary() {
  std::vector<std::string> names;
  std::ifstream in(std::string(AFEIS_SOURCE_DIR) + "/keymaps/vocabulary.txt");
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') names.push_back(line);
  }
  return names;
}

TEST(MirrorMapTest, IsAnInvolutionThatSwapsTheNamedPairsAndKeepsEveryOtherName) {
  const std::vector<std::string> names = vocabulary();
  ASSERT_EQ(names.size(), 50u);
  std::set<std::string> paired;
  for (const auto& [a, b] : kMirrorPairs) {
    EXPECT_EQ(mirror_gesture(a), b);
    EXPECT_EQ(mirror_gesture(b), a);
    // Both names are gestures of the vocabulary: a typo in the table would
    // silently map nothing.
    EXPECT_NE(std::find(names.begin(), names.end(), a), names.end()) << a;
    EXPECT_NE(std::find(names.begin(), names.end(), b), names.end()) << b;
    paired.insert(a);
    paired.insert(b);
  }
  EXPECT_EQ(paired, (std::set<std::string>{"point_left", "point_right", "thumb_left", "thumb_right"}));
  for (const std::string& n : names) {
    EXPECT_EQ(mirror_gesture(mirror_gesture(n)), n) << n;
    if (!paired.count(n)) {
      EXPECT_EQ(mirror_gesture(n), n) << n;
    }
  }
  EXPECT_EQ(mirror_gesture("unknown"), "unknown");
  EXPECT_EQ(mirror_gesture("two_side"), "two_side");  // a handshape, not a direction
}

TEST(MirrorMapTest, LabelsArePermutedByThePairsPresentOnly) {
  const std::vector<int> m = mirror_labels({"fist", "point_right", "thumb_left", "point_left", "unknown"});
  EXPECT_EQ(m, (std::vector<int>{0, 3, 2, 1, 4}));  // thumb_right is not there: thumb_left keeps its index
  const std::vector<std::string> names = vocabulary();
  const std::vector<int> all = mirror_labels(names);
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[static_cast<std::size_t>(all[i])], static_cast<int>(i));
}

TEST(MirroredDatasetTest, MirrorsEveryImageLeftRightAndMapsItsLabel) {
  InMemoryDataset base(Shape{1, 4, 3}, {"point_left", "point_right", "fist"});
  const uint8_t img[12] = {1, 0, 0,  //
                           1, 1, 0,  //
                           0, 0, 0,  //
                           1, 0, 1};
  ASSERT_TRUE(base.add(img, 0).ok());
  ASSERT_TRUE(base.add(img, 2).ok());
  const MirroredDataset mirrored(base);
  EXPECT_EQ(mirrored.size(), 2u);
  EXPECT_EQ(mirrored.class_names(), base.class_names());
  uint8_t out[12];
  int label = -1;
  ASSERT_TRUE(mirrored.get(0, out, &label).ok());
  EXPECT_EQ(label, 1);  // point_left -> point_right
  const uint8_t want[12] = {0, 0, 1, 0, 1, 1, 0, 0, 0, 1, 0, 1};
  for (int i = 0; i < 12; ++i) EXPECT_EQ(out[i] != 0, want[i] != 0) << i;
  ASSERT_TRUE(mirrored.get(1, out, &label).ok());
  EXPECT_EQ(label, 2);  // fist stays fist
}

// The map against the geometry, asked of the shipped right-hand model on the
// synthetic diver's canonical silhouettes: a right hand's silhouette mirrored
// is a left hand's, and a left hand making point_right would ideally look
// like a right hand making it. That holds only for thumb_right (mirrored, the
// model names it thumb_left). The pointing hands show the back of the hand,
// so the mirror moves the curled thumb from one edge of the index to the
// other, and the model names a mirrored point_left hook, point_right
// three_side, thumb_left 6 (docs/recognition.md, "The left hand"): a left
// hand needs a model of its own, the mirror map names its classes. Every
// unmirrored silhouette is named right (the path is sound).
TEST(MirrorGeometryTest, ThumbRightMirroredIsThumbLeftToTheShippedModel) {
  auto model = load_model(pipeline::default_model_path());
  ASSERT_TRUE(model.ok()) << model.error().message;
  Classifier classifier(model->network);
  const synth::Camera camera;
  auto answer = [&](int index, bool mirrored) {
    cv::Mat1b mask = synth::canonical_mask(index, camera);
    cv::Mat1b input = segment::to_network_input(mask, cv::boundingRect(mask), 64);
    if (mirrored) cv::flip(input, input, 1);
    const float* p = classifier.classify(input.ptr<uint8_t>(), static_cast<int>(input.step));
    const int best = static_cast<int>(std::max_element(p, p + classifier.classes()) - p);
    return model->class_names[static_cast<std::size_t>(best)];
  };
  const std::vector<std::string> names = vocabulary();
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(answer(static_cast<int>(i), false), names[i]);
  const int thumb_right = *synth::gesture_index("thumb_right");
  EXPECT_EQ(answer(thumb_right, true), mirror_gesture("thumb_right"));
  for (const auto& [a, b] : kMirrorPairs) {
    std::printf("mirrored %s: %s; mirrored %s: %s\n", a, answer(*synth::gesture_index(a), true).c_str(), b,
                answer(*synth::gesture_index(b), true).c_str());
  }
}

}  // namespace
}  // namespace afeis::cnn
