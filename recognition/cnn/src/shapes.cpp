// Binary shapes without OpenCV: scanline polygons and ellipses, the toy
// classes of the tests and the non-gesture silhouettes.
#include "afeis/cnn/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "afeis/cnn/random.hpp"

namespace afeis::cnn {

void fill_polygon(int w, int h, const std::vector<float>& xy, uint8_t* image) {
  const size_t n = xy.size() / 2;
  if (n < 3) return;
  std::vector<float> xs;
  for (int y = 0; y < h; ++y) {
    const float py = static_cast<float>(y) + 0.5f;
    xs.clear();
    for (size_t i = 0; i < n; ++i) {
      const float x0 = xy[2 * i], y0 = xy[2 * i + 1];
      const float x1 = xy[2 * ((i + 1) % n)], y1 = xy[2 * ((i + 1) % n) + 1];
      if ((y0 <= py) != (y1 <= py)) xs.push_back(x0 + (py - y0) / (y1 - y0) * (x1 - x0));
    }
    std::sort(xs.begin(), xs.end());
    for (size_t i = 0; i + 1 < xs.size(); i += 2) {
      // Pixels whose centre lies inside [xs[i], xs[i+1]).
      const int a = std::max(0, static_cast<int>(std::ceil(xs[i] - 0.5f)));
      const int b = std::min(w - 1, static_cast<int>(std::ceil(xs[i + 1] - 0.5f)) - 1);
      for (int x = a; x <= b; ++x) image[y * w + x] = 1;
    }
  }
}

void fill_ellipse(int w, int h, float cx, float cy, float rx, float ry, float angle,
                  uint8_t* image) {
  if (rx <= 0 || ry <= 0) return;
  const float c = std::cos(angle), s = std::sin(angle);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float dx = static_cast<float>(x) + 0.5f - cx, dy = static_cast<float>(y) + 0.5f - cy;
      const float u = (c * dx + s * dy) / rx, v = (-s * dx + c * dy) / ry;
      if (u * u + v * v <= 1.0f) image[y * w + x] = 1;
    }
  }
}

namespace {

// The polygon `pts` (unit coordinates about 0) rotated by `angle`, scaled by
// `size` and moved to (cx, cy).
std::vector<float> place(const std::vector<float>& pts, float cx, float cy, float size, float angle) {
  const float c = std::cos(angle), s = std::sin(angle);
  std::vector<float> out(pts.size());
  for (size_t i = 0; i + 1 < pts.size(); i += 2) {
    out[i] = cx + size * (c * pts[i] - s * pts[i + 1]);
    out[i + 1] = cy + size * (s * pts[i] + c * pts[i + 1]);
  }
  return out;
}

}  // namespace

void draw_toy_shape(ToyShape shape, uint64_t seed, int w, int h, uint8_t* image) {
  std::memset(image, 0, static_cast<size_t>(w) * h);
  Rng rng(seed);
  const float side = static_cast<float>(std::min(w, h));
  const float size = rng.uniform(0.30f, 0.45f) * side;  // half extent [px]
  const float cx = 0.5f * static_cast<float>(w) + rng.uniform(-0.08f, 0.08f) * side;
  const float cy = 0.5f * static_cast<float>(h) + rng.uniform(-0.08f, 0.08f) * side;
  const float angle = rng.uniform(-0.35f, 0.35f);
  switch (shape) {
    case ToyShape::kSquare:
      fill_polygon(w, h, place({-1, -1, 1, -1, 1, 1, -1, 1}, cx, cy, size * 0.8f, angle), image);
      break;
    case ToyShape::kCross: {
      const float t = rng.uniform(0.22f, 0.35f);
      fill_polygon(w, h, place({-1, -t, 1, -t, 1, t, -1, t}, cx, cy, size, angle), image);
      fill_polygon(w, h, place({-t, -1, t, -1, t, 1, -t, 1}, cx, cy, size, angle), image);
      break;
    }
    case ToyShape::kCircle: fill_ellipse(w, h, cx, cy, size * 0.9f, size * 0.9f, 0, image); break;
    case ToyShape::kTriangle:
      fill_polygon(w, h, place({0, -1, 0.866f, 0.5f, -0.866f, 0.5f}, cx, cy, size, angle), image);
      break;
  }
}

void draw_non_gesture(uint64_t seed, int w, int h, uint8_t* image) {
  // Drawn on a larger canvas, then cropped to its bounding box and fitted
  // into w × h keeping the aspect ratio, centred: as segmentation crops.
  constexpr int kCanvas = 160;
  std::vector<uint8_t> canvas(kCanvas * kCanvas, 0);
  Rng rng(seed);
  const float c = kCanvas * 0.5f;
  const int kind = static_cast<int>(rng.below(6));
  switch (kind) {
    case 0:  // an ellipse of any elongation
      fill_ellipse(kCanvas, kCanvas, c, c, rng.uniform(20, 60), rng.uniform(6, 60),
                   rng.uniform(0, 3.1416f), canvas.data());
      break;
    case 1: {  // a bar, possibly bent (two bars)
      const float len = rng.uniform(30, 70), t = rng.uniform(4, 12), a = rng.uniform(0, 3.1416f);
      fill_polygon(kCanvas, kCanvas, place({-1, -t / len, 1, -t / len, 1, t / len, -1, t / len}, c, c, len, a),
                   canvas.data());
      if (rng.uniform() < 0.5f) {
        const float a2 = a + rng.uniform(0.5f, 2.0f);
        fill_polygon(kCanvas, kCanvas,
                     place({0, -t / len, 1, -t / len, 1, t / len, 0, t / len},
                           c + len * std::cos(a), c + len * std::sin(a), len * 0.8f, a2),
                     canvas.data());
      }
      break;
    }
    case 2: {  // a blob of overlapping discs
      const int discs = 3 + static_cast<int>(rng.below(5));
      for (int i = 0; i < discs; ++i)
        fill_ellipse(kCanvas, kCanvas, c + rng.uniform(-30, 30), c + rng.uniform(-30, 30),
                     rng.uniform(10, 28), rng.uniform(10, 28), rng.uniform(0, 3.1416f), canvas.data());
      break;
    }
    case 3: {  // a random star-shaped polygon
      const int n = 5 + static_cast<int>(rng.below(8));
      std::vector<float> pts;
      for (int i = 0; i < n; ++i) {
        const float a = 6.2832f * (static_cast<float>(i) + rng.uniform(0, 0.6f)) / static_cast<float>(n);
        const float r = rng.uniform(0.3f, 1.0f);
        pts.push_back(r * std::cos(a));
        pts.push_back(r * std::sin(a));
      }
      fill_polygon(kCanvas, kCanvas, place(pts, c, c, 60, 0), canvas.data());
      break;
    }
    case 4: {  // several separate pieces
      const int pieces = 2 + static_cast<int>(rng.below(3));
      for (int i = 0; i < pieces; ++i)
        fill_ellipse(kCanvas, kCanvas, c + rng.uniform(-55, 55), c + rng.uniform(-55, 55),
                     rng.uniform(5, 18), rng.uniform(5, 18), rng.uniform(0, 3.1416f), canvas.data());
      break;
    }
    default: {  // a ring
      const float rx = rng.uniform(30, 60), ry = rng.uniform(30, 60), a = rng.uniform(0, 3.1416f);
      fill_ellipse(kCanvas, kCanvas, c, c, rx, ry, a, canvas.data());
      std::vector<uint8_t> hole(canvas.size(), 0);
      const float k = rng.uniform(0.4f, 0.8f);
      fill_ellipse(kCanvas, kCanvas, c, c, rx * k, ry * k, a, hole.data());
      for (size_t i = 0; i < canvas.size(); ++i) canvas[i] = canvas[i] && !hole[i];
      break;
    }
  }
  int x0 = kCanvas, y0 = kCanvas, x1 = -1, y1 = -1;
  for (int y = 0; y < kCanvas; ++y)
    for (int x = 0; x < kCanvas; ++x)
      if (canvas[y * kCanvas + x]) {
        x0 = std::min(x0, x), x1 = std::max(x1, x);
        y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
  std::memset(image, 0, static_cast<size_t>(w) * h);
  if (x1 < 0) return;
  const float bw = static_cast<float>(x1 - x0 + 1), bh = static_cast<float>(y1 - y0 + 1);
  const float scale = std::min(static_cast<float>(w) / bw, static_cast<float>(h) / bh);
  const float ox = 0.5f * (static_cast<float>(w) - bw * scale), oy = 0.5f * (static_cast<float>(h) - bh * scale);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int sx = x0 + static_cast<int>(std::floor((static_cast<float>(x) + 0.5f - ox) / scale));
      const int sy = y0 + static_cast<int>(std::floor((static_cast<float>(y) + 0.5f - oy) / scale));
      if (sx >= x0 && sx <= x1 && sy >= y0 && sy <= y1) image[y * w + x] = canvas[sy * kCanvas + sx];
    }
  }
}

Status NonGestureDataset::get(size_t index, uint8_t* pixels, int* label) const {
  if (index >= count_)
    return Error{"non-gesture sample " + std::to_string(index) + " outside the " +
                 std::to_string(count_) + " samples"};
  draw_non_gesture(mix_seed(seed_, index), shape_.w, shape_.h, pixels);
  *label = label_;
  return Status::Ok();
}

}  // namespace afeis::cnn
