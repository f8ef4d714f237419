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
  cv::Rect drawn;     // bounding box of part != 0: what the next call clears
};

// Rasterizes `pose` of a hand of `geometry` into `out` (reallocated only when
// the camera size changes, so a loop over frames does not allocate). The
// hand is a set of capsules (phalanges, forearm) and rounded slabs (palm,
// thenar, wrist), depth-tested per pixel.
// Each pixel is the ray through its centre (u = fx X / Z + cx, as OpenCV
// projects), intersected exactly with each primitive whose projection can
// cover it. A second call clears only `drawn` of the first: callers must not
// write into the buffers (clone them to keep or edit a frame). Parts of the
// hand behind the camera (z <= 1 mm) are not drawn.
void render_hand(const HandGeometry& geometry, const HandPose& pose, const Camera& camera,
                 HandBuffers* out);

// The canonical silhouette of gesture `index` (no nuisance): the glove mask at
// `camera`, hand at 0.5 m, centred. For the sheet and for distinctness tests.
// 255 on the glove, 0 elsewhere; all 0 for an index out of range.
cv::Mat1b canonical_mask(int index, const Camera& camera);
// The pose canonical_mask draws: gesture `index`'s shape and wrist, the
// glove's box centred in `camera`'s image at a depth of 0.5 m (the adult_hand()
// geometry). An index out of range gives the default HandPose.
HandPose canonical_pose(int index, const Camera& camera);

// One thumbnail of the sheet below, without its label: gesture `index`'s
// canonical hand, shaded, cropped to a square about the glove, `thumb_px`
// square (clamped to [16, 512]). An index out of range gives the default pose.
cv::Mat3b gesture_thumbnail(int index, int thumb_px);

// The 50 gestures as a labelled thumbnail sheet (the paper's figure of
// thumbnails): each canonical hand, its glove orange and shaded by its
// normals under a light from above, the sleeve dark, on a plain blue-green
// ground, the gesture's name under it; `columns` thumbnails of
// `thumb_px` x `thumb_px` [px] per row. Out-of-range arguments are clamped
// (thumb_px to [32, 512], columns to [1, 50]).
cv::Mat3b gesture_sheet(int thumb_px = 128, int columns = 10);

}  // namespace afeis::synth
