// Segmentation, the paper's pipeline: glove colour range → mask → blur →
// opening and closing → largest contour → crop → resize to the network's
// input keeping the aspect ratio → binary image. Two implementations with
// the same result contract: `segment_reference` writes the paper's steps the
// obvious way at full resolution (the benchmark's baseline), `Segmenter` is
// the fast one used on the per-frame path.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "afeis/common/result.hpp"

namespace afeis::segment {

// The glove's colour as an HSV box in OpenCV's units: H in [0, 180), S and V
// in [0, 255]. When h_low > h_high the hue range wraps through 0 (a red
// glove: h in [h_low, 180) or [0, h_high]). The defaults are the synthetic
// diver's orange glove (synth::glove_hsv_range); afeis calibrate measures yours.
struct ColorRange {
  int h_low = 4, h_high = 30;
  int s_low = 100, s_high = 255;
  int v_low = 51, v_high = 255;

  bool contains(int h, int s, int v) const;
};

struct SegmentConfig {
  ColorRange color;
  int blur_kernel = 5;     // Gaussian blur of the mask, odd [px at 640 wide]; 0 or 1: none
  int open_kernel = 3;     // morphological opening, [px at 640 wide]; 0: none
  int close_kernel = 5;    // morphological closing, [px at 640 wide]; 0: none
  double min_area = 0.002;  // smallest hand, share of the frame's area
  double max_area = 0.6;    // largest hand, share of the frame's area
  int output_size = 64;     // the network's input [px], square
  // Fast path only: the hand is searched at 1/detect_scale of the frame's
  // width (at least 160 px wide), then cropped from full resolution.
  int detect_scale = 4;
};

// Reads a SegmentConfig from YAML (keys as in the struct,
// `color: {h_low: .., h_high: .., ...}`); missing keys keep their defaults.
// Fails naming the file, the line and the key: an unknown key, a value of
// the wrong kind or out of range.
Result<SegmentConfig> read_segment_config(const std::string& path);
// Writes it back, every key with a comment, as calibrate does.
Status write_segment_config(const SegmentConfig& config, const std::string& path);

// A found hand.
struct Segmentation {
  cv::Rect box;        // the hand's bounding box in the frame [px]
  cv::Mat1b input;     // output_size × output_size, 0 or 255: the network's input
  double area = 0.0;   // the contour's share of the frame's area
  // The hand's pixels over `box`, 0 or 255: box's size, or smaller by the
  // fast path's sampling step. A view into a buffer made for this call (no
  // copy; the next call does not overwrite it), for drawing the hand.
  cv::Mat1b mask;
};

// Where segment_reference's time goes: each stage's milliseconds, added to
// by every call it is passed to (the per-frame path benchmark's breakdown).
struct ReferenceStages {
  double hsv_ms = 0;     // BGR → HSV of the whole frame
  double range_ms = 0;   // inRange (twice for a hue range through 0)
  double clean_ms = 0;   // blur, opening, closing
  double region_ms = 0;  // the largest external contour, filled
  double input_ms = 0;   // crop and resize to the network's input
};

// The paper's steps, plainly, at full resolution. nullopt: no hand, or a
// contour too small or too large to be a hand. `frame` is BGR.
std::optional<Segmentation> segment_reference(const cv::Mat3b& frame, const SegmentConfig& config,
                                              ReferenceStages* stages = nullptr);

// Crops `mask` (0/255) to `box` and resizes it into an n×n binary image,
// keeping the aspect ratio, centred: what the network sees. Also for
// silhouettes read from an image folder.
cv::Mat1b to_network_input(const cv::Mat1b& mask, const cv::Rect& box, int n);

// Following the diver's hand from frame to frame (docs/segmentation.md,
// "Following the diver's hand"): among several regions that pass the tests,
// the one that continues the last hand, not the largest.
struct TrackConfig {
  int memory_ms = 500;        // a track whose last hand is older is lost
  double gate = 1.0;          // a region continues the track when its centre lies within
                              // gate × the track box's longer side of the track's centre
  double merge_growth = 1.6;  // a region over the track's box larger than this × the tracked
                              // area is two gloves touching: reported, the track kept as it was
};

// The fast segmenter: a colour lookup table instead of an HSV conversion,
// the hand found at reduced resolution and cropped from full resolution.
// Keeps scratch buffers and the track: one per camera thread.
class Segmenter {
 public:
  explicit Segmenter(const SegmentConfig& config, const TrackConfig& track = TrackConfig());
  // As segment_reference (same rules for "no hand"): each frame alone, the
  // largest region; the track is neither used nor changed.
  std::optional<Segmentation> run(const cv::Mat3b& frame);
  // A camera's frame at `t_ms` [ms, any origin, not decreasing]: the hand
  // the track follows when several regions pass the tests, else as run(frame).
  std::optional<Segmentation> run(const cv::Mat3b& frame, std::int64_t t_ms);
  // Drops the track (a new camera, the next trial).
  void forget() { track_.reset(); }
  const SegmentConfig& config() const { return config_; }

 private:
  struct Track {
    cv::Rect box;       // the last hand followed [px]
    double area = 0.0;  // its share of the frame's area
    std::int64_t t_ms = 0;
  };
  // The hand, preferring the region that continues `follow` (none: the largest).
  std::optional<Segmentation> find(const cv::Mat3b& frame, const Track* follow);

  SegmentConfig config_;
  TrackConfig track_config_;
  std::optional<Track> track_;
  std::vector<std::uint8_t> lut_;  // 32×32×32 BGR cells → in range
  cv::Mat1b small_, crop_mask_, scratch_;
  std::vector<std::vector<cv::Point>> contours_;
};

// Calibration: the colour range of the glove from a sample image, robust
// percentiles of the pixels inside `roi` (the whole image when empty) that
// are saturated enough to be a dyed glove. Hue wrap-around is handled (a red
// glove straddling 0). Fails when the region holds too few coloured pixels.
Result<ColorRange> calibrate(const cv::Mat3b& image, const cv::Rect& roi);

}  // namespace afeis::segment
