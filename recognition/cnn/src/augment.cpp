// Augmentation of binary silhouettes: similarity transform and 3 × 3 morphology.
#include "afeis/cnn/augment.hpp"

#include <cmath>

#include "afeis/cnn/random.hpp"

namespace afeis::cnn {

void morph3x3(int w, int h, const uint8_t* in, uint8_t* out, bool grow) {
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      // Dilation: any neighbour set. Erosion: all neighbours set (outside = 0).
      bool any = false, all = true;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int yy = y + dy, xx = x + dx;
          const bool v = yy >= 0 && yy < h && xx >= 0 && xx < w && in[yy * w + xx] != 0;
          any = any || v;
          all = all && v;
        }
      }
      out[y * w + x] = static_cast<uint8_t>(grow ? any : all);
    }
  }
}

void augment(const AugmentOptions& o, uint64_t seed, int w, int h, const uint8_t* in, float* out,
             uint8_t* scratch) {
  const int n = w * h;
  if (!o.enabled) {
    for (int i = 0; i < n; ++i) out[i] = in[i] ? 1.0f : 0.0f;
    return;
  }
  Rng rng(seed);
  const float side = static_cast<float>(w < h ? w : h);
  const float tx = rng.uniform(-o.max_shift, o.max_shift) * side;
  const float ty = rng.uniform(-o.max_shift, o.max_shift) * side;
  const float angle = rng.uniform(-o.max_rotation, o.max_rotation) * 0.017453292f;
  const float scale = rng.uniform(o.min_scale, o.max_scale);
  const float morph = rng.uniform();
  // Inverse map: source = R(-angle) (p - centre - t) / scale + centre, sampled
  // at the nearest pixel. A rotation and a positive scale: never a mirror.
  const float ca = std::cos(angle) / scale, sa = std::sin(angle) / scale;
  const float cx = 0.5f * static_cast<float>(w), cy = 0.5f * static_cast<float>(h);
  for (int y = 0; y < h; ++y) {
    const float dy = static_cast<float>(y) + 0.5f - cy - ty;
    for (int x = 0; x < w; ++x) {
      const float dx = static_cast<float>(x) + 0.5f - cx - tx;
      const float sx = ca * dx + sa * dy + cx;
      const float sy = -sa * dx + ca * dy + cy;
      const int ix = static_cast<int>(std::floor(sx)), iy = static_cast<int>(std::floor(sy));
      scratch[y * w + x] =
          (ix >= 0 && ix < w && iy >= 0 && iy < h && in[iy * w + ix] != 0) ? 1 : 0;
    }
  }
  const uint8_t* result = scratch;
  uint8_t* morphed = scratch + n;
  if (morph < o.morph_probability) {
    morph3x3(w, h, scratch, morphed, true);
    result = morphed;
  } else if (morph < 2.0f * o.morph_probability) {
    morph3x3(w, h, scratch, morphed, false);
    result = morphed;
  }
  for (int i = 0; i < n; ++i) out[i] = result[i] ? 1.0f : 0.0f;
}

}  // namespace afeis::cnn
