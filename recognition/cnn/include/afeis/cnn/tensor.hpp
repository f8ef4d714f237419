// Tensor shapes of the CNN. One sample is (C, H, W), stored row-major
// (channel planes, each plane row by row); a batch of N samples is
// (N, C, H, W), samples one after another. Plain float (or double) arrays
// carry the data; these types only describe them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace afeis::cnn {

// The shape of one sample: channels, height, width.
struct Shape {
  int c = 0;
  int h = 0;
  int w = 0;

  // Number of values of one sample.
  int size() const { return c * h * w; }
  bool operator==(const Shape& o) const { return c == o.c && h == o.h && w == o.w; }
  bool operator!=(const Shape& o) const { return !(*this == o); }
};

// "(8, 32, 32)".
std::string to_string(const Shape& s);

}  // namespace afeis::cnn
