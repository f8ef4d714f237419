// The left hand from right-hand data: a silhouette mirrored left-right is the
// left hand making the mirrored gesture, and a gesture whose name says a
// direction in the image changes its name with it (point_left becomes
// point_right). kMirrorPairs is that table, the one place it is kept
// (docs/recognition.md, "The left hand"); every other name maps to itself.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "afeis/cnn/dataset.hpp"

namespace afeis::cnn {

// The gestures a mirror turns into each other. Only names that say "left" or
// "right" in the image: a handshape whose direction is only how the synthetic
// diver happens to hold it (two_side points right, l_shape's index left) keeps
// its name, because its meaning is the handshape, and a left hand makes it
// pointing the other way.
inline constexpr std::pair<const char*, const char*> kMirrorPairs[] = {
    {"point_left", "point_right"},
    {"thumb_left", "thumb_right"},
};

// The name of `gesture` in the mirror image: its pair's other name, or itself.
std::string mirror_gesture(const std::string& gesture);

// For each class of `names`, the index of its mirror name in `names` (itself
// when the mirror name is not among them). A permutation of order 2.
std::vector<int> mirror_labels(const std::vector<std::string>& names);

// Mirrors an h × w row-major image left-right in place.
void mirror_image(uint8_t* pixels, int h, int w);

// `base` with every image mirrored left-right and every label mapped by
// mirror_labels: right-hand data as left-hand data. base must outlive it.
class MirroredDataset : public Dataset {
 public:
  explicit MirroredDataset(const Dataset& base) : base_(base), map_(mirror_labels(base.class_names())) {}
  Shape shape() const override { return base_.shape(); }
  size_t size() const override { return base_.size(); }
  const std::vector<std::string>& class_names() const override { return base_.class_names(); }
  Status get(size_t index, uint8_t* pixels, int* label) const override;

 private:
  const Dataset& base_;
  std::vector<int> map_;
};

}  // namespace afeis::cnn
