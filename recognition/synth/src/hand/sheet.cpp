// The gesture sheet: the 50 canonical hands as labelled thumbnails.
#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "afeis/synth/hand_render.hpp"

namespace afeis::synth {

namespace {

// Colours (BGR) and the light, in the camera frame: above and in front.
const cv::Vec3f kGlove(20.0f, 120.0f, 255.0f);
const cv::Vec3f kSleeve(48.0f, 40.0f, 36.0f);
const cv::Vec3b kGround(118, 104, 28);
const cv::Vec3f kLight = cv::normalize(cv::Vec3f(-0.25f, -1.0f, -0.7f));

}  // namespace

cv::Mat3b gesture_thumbnail(int index, int thumb_px) {
  const int px = std::clamp(thumb_px, 16, 512);
  const Camera camera;  // 640 x 480: the hand at 0.5 m is about 200 px tall
  HandBuffers buf;
  render_hand(adult_hand(), canonical_pose(index, camera), camera, &buf);
  cv::Mat3b image(camera.height, camera.width, kGround);
  for (int v = 0; v < camera.height; ++v) {
    const std::uint8_t* part = buf.part.ptr<std::uint8_t>(v);
    const cv::Vec3f* normal = buf.normal.ptr<cv::Vec3f>(v);
    cv::Vec3b* pixel = image.ptr<cv::Vec3b>(v);
    for (int u = 0; u < camera.width; ++u) {
      if (part[u] == 0) continue;
      const float lambert = std::max(0.0f, normal[u].dot(kLight));
      const float shade = 0.30f + 0.70f * lambert;
      const cv::Vec3f c = (part[u] == 1 ? kGlove : kSleeve) * shade;
      pixel[u] = cv::Vec3b(cv::saturate_cast<std::uint8_t>(c[0]), cv::saturate_cast<std::uint8_t>(c[1]),
                           cv::saturate_cast<std::uint8_t>(c[2]));
    }
  }
  cv::Rect box = buf.box.empty() ? cv::Rect(0, 0, camera.width, camera.height) : buf.box;
  const int side = static_cast<int>(std::lround(1.15 * std::max(box.width, box.height))) + 4;
  const cv::Point centre(box.x + box.width / 2, box.y + box.height / 2);
  cv::Mat3b square(side, side, kGround);
  const cv::Rect want(centre.x - side / 2, centre.y - side / 2, side, side);
  const cv::Rect have = want & cv::Rect(0, 0, camera.width, camera.height);
  image(have).copyTo(square(have - want.tl()));
  cv::Mat3b out;
  cv::resize(square, out, cv::Size(px, px), 0, 0, cv::INTER_AREA);
  return out;
}

cv::Mat3b gesture_sheet(int thumb_px, int columns) {
  const int px = std::clamp(thumb_px, 32, 512);
  const int n = static_cast<int>(gesture_table().size());
  const int cols = std::clamp(columns, 1, std::max(n, 1));
  const int rows_count = (n + cols - 1) / cols;
  const int label = std::max(12, px / 6);
  const int gap = std::max(2, px / 32);
  const int cell_w = px + gap, cell_h = px + label + gap;
  cv::Mat3b sheet(rows_count * cell_h + gap, cols * cell_w + gap, cv::Vec3b(235, 235, 235));
  const double font_scale = 0.38 * px / 128.0;
  const int thickness = px >= 192 ? 2 : 1;
  for (int i = 0; i < n; ++i) {
    const int x = gap + (i % cols) * cell_w, y = gap + (i / cols) * cell_h;
    gesture_thumbnail(i, px).copyTo(sheet(cv::Rect(x, y, px, px)));
    const std::string& name = gesture_table()[i].name;
    int baseline = 0;
    const cv::Size text = cv::getTextSize(name, cv::FONT_HERSHEY_SIMPLEX, font_scale, thickness, &baseline);
    const cv::Point at(x + (px - text.width) / 2, y + px + (label + text.height) / 2);
    cv::putText(sheet, name, at, cv::FONT_HERSHEY_SIMPLEX, font_scale, cv::Scalar(30, 30, 30), thickness,
                cv::LINE_AA);
  }
  return sheet;
}

}  // namespace afeis::synth
