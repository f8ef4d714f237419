// camera/preview without DDS: what the recognizer shows a person topside
// (its frame reduced, the glove's mask tinted over it, the hand's box drawn,
// as a JPEG) and how often and how large: a few per second at most, never
// larger than a byte limit, so that the tether is not flooded.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "afeis/common/result.hpp"

namespace afeis::services {

// The recognizer's preview_fps, preview_width and preview_max_bytes.
struct PreviewSettings {
  double fps = 4.0;              // previews per second at most; 0: none
  int width = 320;               // [px] the frame is reduced to (never enlarged)
  std::size_t max_bytes = 24000;  // the largest JPEG [bytes]; the IDL's bound is 65536
};

// One preview picture.
struct Preview {
  int width = 0, height = 0;       // [px]
  int quality = 0;                 // the JPEG quality it fitted at
  std::vector<std::uint8_t> jpeg;  // baseline, 8 bit
};

// The JPEG qualities tried, in order, until a picture fits max_bytes.
inline constexpr std::array<int, 5> kPreviewQualities = {75, 60, 45, 30, 20};

// `frame` reduced to `width` px wide (the aspect kept; a narrower frame
// keeps its size), the pixels set in `mask` tinted and `box` outlined.
// `mask` covers `box` as segment::Segmentation::mask does (box's size or
// smaller); an empty `box` draws neither.
cv::Mat3b draw_preview(const cv::Mat3b& frame, const cv::Mat1b& mask, const cv::Rect& box, int width);

// draw_preview as a JPEG, at the first quality of kPreviewQualities whose
// picture has at most `max_bytes`. nullopt: not even the lowest fits. An
// error: OpenCV could not encode.
Result<std::optional<Preview>> make_preview(const cv::Mat3b& frame, const cv::Mat1b& mask, const cv::Rect& box,
                                            int width, std::size_t max_bytes);

// When a frame gets a preview: the first one, then each at least 1/fps
// after the last that was made or tried, so that at most fps come in any
// second; the frames between are skipped. Time comes in as an argument (a
// steady clock [ms]): tests drive it without sleeping.
class PreviewLimiter {
 public:
  explicit PreviewLimiter(PreviewSettings settings);

  // Whether there are previews at all (fps > 0).
  bool enabled() const { return s_.fps > 0; }
  // Whether a frame at `now_ms` gets one.
  bool due(std::int64_t now_ms) const;
  // When due: the frame's preview (make_preview), and the next waits 1/fps.
  // nullopt when not due, or when it does not fit max_bytes even at the
  // lowest quality: that preview is skipped, with one warning for each run
  // of previews that do not fit.
  Result<std::optional<Preview>> offer(const cv::Mat3b& frame, const cv::Mat1b& mask, const cv::Rect& box,
                                       std::int64_t now_ms);
  const PreviewSettings& settings() const { return s_; }

 private:
  PreviewSettings s_;
  std::optional<std::int64_t> last_ms_;  // the last preview made or tried
  bool too_large_ = false;               // the last one tried did not fit
};

}  // namespace afeis::services
