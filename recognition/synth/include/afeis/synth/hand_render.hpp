// The hand rasterizer: the posed hand as seen through a pinhole camera, with
// correct occlusion, as per-pixel buffers that the underwater scene shades
// and composites (scene.hpp). Geometry only: no colour, no water.
#pragma once

#include <opencv2/core.hpp>

#include "afeis/synth/hand.hpp"

namespace afeis::synth {

// A pinhole camera: image size [px] and intrinsics [px].
struct Camera {
  int width = 640;
  int height = 480;
  double fx = 560.0, fy = 560.0;  // a ~60 deg horizontal field of view at 640 px
  double cx = 320.0, cy = 240.0;

  // The same camera at another resolution (intrinsics scaled).
  Camera scaled(int w, int h) const;
};

// What the rasterizer writes, all of the camera's size.
struct HandBuffers {
  cv::Mat1f depth;    // camera z of the nearest surface [m]; +inf where none
  cv::Mat3f normal;   // unit surface normal in the camera frame; 0 where none
  cv::Mat1b part;     // 0 nothing, 1 glove (hand), 2 sleeve (forearm)
  cv::Rect box;       // bounding box of part == 1 (the glove); empty if unseen
};

// Rasterizes `pose` of a hand of `geometry` into `out` (reallocated only when
// the camera size changes, so a loop over frames does not allocate). The
// hand is a set of capsules and a rounded palm slab, depth-tested per pixel.
void render_hand(const HandGeometry& geometry, const HandPose& pose, const Camera& camera,
                 HandBuffers* out);

// The canonical silhouette of gesture `index` (no nuisance): the glove mask at
// `camera`, hand at 0.5 m, centred. For the sheet and for distinctness tests.
cv::Mat1b canonical_mask(int index, const Camera& camera);

}  // namespace afeis::synth
