// The mirror map and mirrored datasets (mirror.hpp).
#include "afeis/cnn/mirror.hpp"

#include <algorithm>

namespace afeis::cnn {

std::string mirror_gesture(const std::string& gesture) {
  for (const auto& [a, b] : kMirrorPairs) {
    if (gesture == a) return b;
    if (gesture == b) return a;
  }
  return gesture;
}

std::vector<int> mirror_labels(const std::vector<std::string>& names) {
  std::vector<int> map(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto it = std::find(names.begin(), names.end(), mirror_gesture(names[i]));
    map[i] = it == names.end() ? static_cast<int>(i) : static_cast<int>(it - names.begin());
  }
  // Only a pair with both names present swaps: one without its partner keeps
  // its own index, so that the map stays a permutation.
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (map[static_cast<std::size_t>(map[i])] != static_cast<int>(i)) map[i] = static_cast<int>(i);
  }
  return map;
}

void mirror_image(uint8_t* pixels, int h, int w) {
  for (int y = 0; y < h; ++y) std::reverse(pixels + static_cast<std::ptrdiff_t>(y) * w, pixels + static_cast<std::ptrdiff_t>(y + 1) * w);
}

Status MirroredDataset::get(size_t index, uint8_t* pixels, int* label) const {
  AFEIS_CHECK(base_.get(index, pixels, label));
  const Shape s = base_.shape();
  mirror_image(pixels, s.h, s.w);
  if (*label >= 0 && static_cast<std::size_t>(*label) < map_.size()) *label = map_[static_cast<std::size_t>(*label)];
  return Status::Ok();
}

}  // namespace afeis::cnn
