// Augmentation of binary silhouettes for training: a random similarity
// transform (shift, rotation, scale) and a random one-pixel dilation or
// erosion. Never a mirror image: a mirrored hand is another gesture.
#pragma once

#include <cstdint>

namespace afeis::cnn {

struct AugmentOptions {
  bool enabled = true;
  float max_shift = 0.06f;         // largest shift, fraction of the image side
  float max_rotation = 10.0f;      // largest in-plane rotation [deg]
  float min_scale = 0.90f;         // scale range about the image centre
  float max_scale = 1.05f;
  float morph_probability = 0.3f;  // chance of a 3 × 3 dilation, the same of an erosion
};

// Writes a random transform of the binary image `in` (h × w bytes, nonzero =
// hand) as floats 0 or 1 to `out` (h × w). The transform is drawn from
// `seed` only, so a (seed, image) pair always gives the same result.
// `scratch` holds 2 h w bytes. With options.enabled false, out = in.
void augment(const AugmentOptions& options, uint64_t seed, int w, int h, const uint8_t* in,
             float* out, uint8_t* scratch);

// One 3 × 3 dilation (grow = true) or erosion of a binary image; outside the
// image counts as background. in and out are h × w bytes and must differ.
void morph3x3(int w, int h, const uint8_t* in, uint8_t* out, bool grow);

}  // namespace afeis::cnn
