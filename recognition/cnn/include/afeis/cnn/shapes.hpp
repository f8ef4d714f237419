// Binary shapes drawn without OpenCV: the toy problems of the tests (squares,
// crosses, circles, ...) and the "non-gesture" silhouettes with which the
// unknown-input rejection is measured or a reject class is trained.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "afeis/cnn/dataset.hpp"

namespace afeis::cnn {

// Fills the polygon `xy` (x0, y0, x1, y1, ...; pixel centres at integer +
// 0.5) with 1 in a w × h byte image (even-odd rule).
void fill_polygon(int w, int h, const std::vector<float>& xy, uint8_t* image);
// Fills the ellipse of centre (cx, cy), semi-axes (rx, ry) [px], rotated by
// `angle` [rad].
void fill_ellipse(int w, int h, float cx, float cy, float rx, float ry, float angle, uint8_t* image);

// The toy classes of the training tests.
enum class ToyShape { kSquare = 0, kCross = 1, kCircle = 2, kTriangle = 3 };
inline constexpr int kToyShapeCount = 4;
// Draws a toy shape of random size, position and rotation (from `seed`) into
// a cleared w × h image.
void draw_toy_shape(ToyShape shape, uint64_t seed, int w, int h, uint8_t* image);

// A random silhouette that is no hand (ellipses, bars, blobs, polygons,
// several pieces), scaled like a segmented crop (its bounding box touches
// two opposite sides), into a cleared w × h image. From `seed` only.
void draw_non_gesture(uint64_t seed, int w, int h, uint8_t* image);

// `count` non-gesture silhouettes of `shape`, sample i drawn from (seed, i),
// all with label `label` of `class_names`: to measure false accepts (the
// label is then irrelevant) or to train a reject class.
class NonGestureDataset : public Dataset {
 public:
  NonGestureDataset(Shape shape, size_t count, uint64_t seed, std::vector<std::string> class_names,
                    int label)
      : shape_(shape), count_(count), seed_(seed), names_(std::move(class_names)), label_(label) {}
  Shape shape() const override { return shape_; }
  size_t size() const override { return count_; }
  const std::vector<std::string>& class_names() const override { return names_; }
  Status get(size_t index, uint8_t* pixels, int* label) const override;

 private:
  Shape shape_;
  size_t count_;
  uint64_t seed_;
  std::vector<std::string> names_;
  int label_;
};

}  // namespace afeis::cnn
