#include "preview.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "log.hpp"

namespace afeis::services {
namespace {

// Magenta over the glove, yellow around the hand: neither is the water's
// blue-green nor the glove's orange. BGR.
const cv::Vec3b kTint(255, 0, 255);
constexpr double kTintAlpha = 0.5;
const cv::Scalar kBoxColour(0, 255, 255);

}  // namespace

cv::Mat3b draw_preview(const cv::Mat3b& frame, const cv::Mat1b& mask, const cv::Rect& box, int width) {
  const int w = std::clamp(width, 1, frame.cols);
  const int h = std::max(1, static_cast<int>(std::lround(static_cast<double>(frame.rows) * w / frame.cols)));
  cv::Mat3b out;
  if (w == frame.cols && h == frame.rows) {
    out = frame.clone();  // drawn on: never on the camera's frame
  } else {
    cv::resize(frame, out, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  }
  if (box.empty()) return out;
  // The box in the preview, its edges rounded outwards so that it still holds the hand.
  const double sx = static_cast<double>(w) / frame.cols, sy = static_cast<double>(h) / frame.rows;
  const int x0 = static_cast<int>(std::floor(box.x * sx)), y0 = static_cast<int>(std::floor(box.y * sy));
  const int x1 = static_cast<int>(std::ceil(box.br().x * sx)), y1 = static_cast<int>(std::ceil(box.br().y * sy));
  const cv::Rect b = cv::Rect(x0, y0, std::max(1, x1 - x0), std::max(1, y1 - y0)) & cv::Rect(0, 0, w, h);
  if (b.empty()) return out;
  if (!mask.empty()) {
    cv::Mat1b m;
    cv::resize(mask, m, b.size(), 0, 0, cv::INTER_NEAREST);
    cv::Mat3b roi = out(b), tinted;
    cv::addWeighted(roi, 1.0 - kTintAlpha, cv::Mat3b(roi.size(), kTint), kTintAlpha, 0.0, tinted);
    tinted.copyTo(roi, m);
  }
  cv::rectangle(out, b, kBoxColour, std::max(1, w / 160));
  return out;
}

Result<std::optional<Preview>> make_preview(const cv::Mat3b& frame, const cv::Mat1b& mask, const cv::Rect& box,
                                            int width, std::size_t max_bytes) {
  try {
    const cv::Mat3b picture = draw_preview(frame, mask, box, width);
    Preview p;
    p.width = picture.cols;
    p.height = picture.rows;
    for (int quality : kPreviewQualities) {
      if (!cv::imencode(".jpg", picture, p.jpeg, {cv::IMWRITE_JPEG_QUALITY, quality})) {
        return Error{"the preview (" + std::to_string(p.width) + "x" + std::to_string(p.height) +
                     ") could not be encoded as JPEG"};
      }
      if (p.jpeg.size() <= max_bytes) {
        p.quality = quality;
        return std::optional<Preview>(std::move(p));
      }
    }
    return std::optional<Preview>();
  } catch (const cv::Exception& e) {
    return Error{"the preview: " + std::string(e.what())};
  }
}

PreviewLimiter::PreviewLimiter(PreviewSettings settings) : s_(settings) {}

bool PreviewLimiter::due(std::int64_t now_ms) const {
  if (!enabled()) return false;
  return !last_ms_ || static_cast<double>(now_ms - *last_ms_) >= 1000.0 / s_.fps;
}

Result<std::optional<Preview>> PreviewLimiter::offer(const cv::Mat3b& frame, const cv::Mat1b& mask,
                                                     const cv::Rect& box, std::int64_t now_ms) {
  if (!due(now_ms)) return std::optional<Preview>();
  // Tried counts as made: a scene too busy to fit is not encoded again at every frame.
  last_ms_ = now_ms;
  AFEIS_TRY(p, make_preview(frame, mask, box, s_.width, s_.max_bytes));
  if (!*p && !too_large_) {
    log_warn("a camera/preview does not fit preview_max_bytes " + std::to_string(s_.max_bytes) +
             " even at JPEG quality " + std::to_string(kPreviewQualities.back()) +
             "; skipped (so are the next ones until one fits): lower preview_width or raise preview_max_bytes");
  }
  too_large_ = !*p;
  return std::move(*p);
}

}  // namespace afeis::services
