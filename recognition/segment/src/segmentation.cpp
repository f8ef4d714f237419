// The paper's segmentation pipeline, plain and fast, and glove calibration.
#include "afeis/segment/segmentation.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <tuple>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "afeis/common/config.hpp"
#include "afeis/common/files.hpp"

namespace afeis::segment {
namespace {

// A kernel given at 640 px width, for a frame `width` px wide; odd, >= 1.
int scaled_kernel(int k640, int width) {
  if (k640 <= 1) return k640;
  int k = static_cast<int>(std::lround(k640 * width / 640.0));
  k = std::max(k, 1);
  return k % 2 == 0 ? k + 1 : k;
}

// Blur, opening and closing of a 0/255 mask, in place, kernels at `width`.
void clean_mask(cv::Mat1b& mask, const SegmentConfig& c, int width, cv::Mat1b& scratch) {
  const int blur = scaled_kernel(c.blur_kernel, width);
  if (blur > 1) {
    cv::GaussianBlur(mask, scratch, cv::Size(blur, blur), 0);
    cv::threshold(scratch, mask, 127, 255, cv::THRESH_BINARY);
  }
  for (auto [k640, op] : {std::pair{c.open_kernel, cv::MORPH_OPEN}, std::pair{c.close_kernel, cv::MORPH_CLOSE}}) {
    const int k = scaled_kernel(k640, width);
    if (k <= 1) continue;
    const cv::Mat se = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k));
    cv::morphologyEx(mask, mask, op, se);
  }
}

// The largest region of `mask`, the paper's "largest contour": the outer
// contour of greatest area (cv::findContours, external contours only: no
// label image), its box, and its set pixels within the box (holes kept).
// With `prefer`, when two or more regions pass its area tests, the one whose
// box centre lies nearest the preferred box's, within its gate
// (docs/segmentation.md, "Following the diver's hand").
struct Component {
  cv::Rect box;
  int area = 0;      // set pixels inside the contour
  cv::Mat1b pixels;  // box-sized, 0/255: the mask inside the contour
};
struct Prefer {
  cv::Rect2d box;  // in the mask's pixels
  double gate = 1.0;
  double min_cells = 0.0, max_cells = 0.0;  // the area tests, in the mask's pixels
};
cv::Point2d centre(const cv::Rect2d& r) { return {r.x + r.width / 2, r.y + r.height / 2}; }
std::optional<Component> pick_component(const cv::Mat1b& mask, std::vector<std::vector<cv::Point>>& contours,
                                        const Prefer* prefer = nullptr) {
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  int best = -1, nearest = -1, passing = 0;
  double best_area = -1, nearest_d = 0.0;
  for (std::size_t i = 0; i < contours.size(); ++i) {
    const double a = cv::contourArea(contours[i]);
    if (a > best_area) {
      best_area = a;
      best = static_cast<int>(i);
    }
    if (prefer == nullptr || a < prefer->min_cells || a > prefer->max_cells) continue;
    ++passing;
    const cv::Point2d d = centre(cv::boundingRect(contours[i])) - centre(prefer->box);
    const double dist = std::hypot(d.x, d.y) / std::max({prefer->box.width, prefer->box.height, 1.0});
    if (dist <= prefer->gate && (nearest < 0 || dist < nearest_d)) {
      nearest = static_cast<int>(i);
      nearest_d = dist;
    }
  }
  if (passing >= 2 && nearest >= 0) best = nearest;
  if (best < 0) return std::nullopt;
  Component c;
  c.box = cv::boundingRect(contours[static_cast<std::size_t>(best)]);
  c.pixels = cv::Mat1b(c.box.size(), std::uint8_t{0});
  cv::drawContours(c.pixels, contours, best, cv::Scalar(255), cv::FILLED, cv::LINE_8, cv::noArray(), 0,
                   -c.box.tl());
  c.pixels &= mask(c.box);
  c.area = cv::countNonZero(c.pixels);
  return c;
}

bool area_is_hand(double share, const SegmentConfig& c) {
  return share >= c.min_area && share <= c.max_area;
}

}  // namespace

bool ColorRange::contains(int h, int s, int v) const {
  const bool hue = h_low <= h_high ? (h >= h_low && h <= h_high) : (h >= h_low || h <= h_high);
  return hue && s >= s_low && s <= s_high && v >= v_low && v <= v_high;
}

cv::Mat1b to_network_input(const cv::Mat1b& mask, const cv::Rect& box, int n) {
  cv::Mat1b out(n, n, std::uint8_t{0});
  const cv::Rect b = box & cv::Rect(0, 0, mask.cols, mask.rows);
  if (b.empty()) return out;
  const double scale = static_cast<double>(n) / std::max(b.width, b.height);
  const int w = std::clamp(static_cast<int>(std::lround(b.width * scale)), 1, n);
  const int h = std::clamp(static_cast<int>(std::lround(b.height * scale)), 1, n);
  cv::Mat1b resized;
  cv::resize(mask(b), resized, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::threshold(resized, resized, 127, 255, cv::THRESH_BINARY);
  resized.copyTo(out(cv::Rect((n - w) / 2, (n - h) / 2, w, h)));
  return out;
}

std::optional<Segmentation> segment_reference(const cv::Mat3b& frame, const SegmentConfig& c,
                                              ReferenceStages* stages) {
  using Clock = std::chrono::steady_clock;
  auto t = Clock::now();
  // Adds the time since the last mark to *ms (when the caller asked).
  auto mark = [&](double ReferenceStages::*ms) {
    if (stages == nullptr) return;
    const auto now = Clock::now();
    stages->*ms += std::chrono::duration<double, std::milli>(now - t).count();
    t = now;
  };
  cv::Mat hsv;
  cv::cvtColor(frame, hsv, cv::COLOR_BGR2HSV);
  mark(&ReferenceStages::hsv_ms);
  const ColorRange& r = c.color;
  cv::Mat1b mask;
  if (r.h_low <= r.h_high) {
    cv::inRange(hsv, cv::Scalar(r.h_low, r.s_low, r.v_low), cv::Scalar(r.h_high, r.s_high, r.v_high), mask);
  } else {  // the hue wraps through 0
    cv::Mat1b upper;
    cv::inRange(hsv, cv::Scalar(r.h_low, r.s_low, r.v_low), cv::Scalar(179, r.s_high, r.v_high), mask);
    cv::inRange(hsv, cv::Scalar(0, r.s_low, r.v_low), cv::Scalar(r.h_high, r.s_high, r.v_high), upper);
    mask |= upper;
  }
  mark(&ReferenceStages::range_ms);
  cv::Mat1b scratch;
  clean_mask(mask, c, frame.cols, scratch);
  mark(&ReferenceStages::clean_ms);
  std::vector<std::vector<cv::Point>> contours;
  auto comp = pick_component(mask, contours);
  mark(&ReferenceStages::region_ms);
  if (!comp) return std::nullopt;
  const double share = static_cast<double>(comp->area) / (frame.rows * frame.cols);
  if (!area_is_hand(share, c)) return std::nullopt;
  const cv::Rect all(0, 0, comp->box.width, comp->box.height);
  Segmentation out{comp->box, to_network_input(comp->pixels, all, c.output_size), share, comp->pixels};
  mark(&ReferenceStages::input_ms);
  return out;
}

Segmenter::Segmenter(const SegmentConfig& config, const TrackConfig& track)
    : config_(config), track_config_(track), lut_(32 * 32 * 32) {
  // Each 5-bit BGR cell is in range when its centre colour is.
  cv::Mat3b bgr(1, 32 * 32 * 32);
  for (int b = 0; b < 32; ++b) {
    for (int g = 0; g < 32; ++g) {
      for (int r = 0; r < 32; ++r) {
        bgr(0, (b << 10) | (g << 5) | r) =
            cv::Vec3b(static_cast<std::uint8_t>(b * 8 + 4), static_cast<std::uint8_t>(g * 8 + 4),
                      static_cast<std::uint8_t>(r * 8 + 4));
      }
    }
  }
  cv::Mat3b hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  for (int i = 0; i < 32 * 32 * 32; ++i) {
    const cv::Vec3b p = hsv(0, i);
    lut_[i] = config_.color.contains(p[0], p[1], p[2]) ? 255 : 0;
  }
}

namespace {

// Mask of `frame` within `roi`, every `step`-th pixel, into `out` (sized
// roi / step), through the colour lookup table.
void lut_mask(const cv::Mat3b& frame, const cv::Rect& roi, int step,
              const std::vector<std::uint8_t>& lut, cv::Mat1b& out) {
  out.create(roi.height / step, roi.width / step);
  for (int y = 0; y < out.rows; ++y) {
    const cv::Vec3b* in = frame[roi.y + y * step] + roi.x;
    std::uint8_t* o = out[y];
    for (int x = 0; x < out.cols; ++x) {
      const cv::Vec3b p = in[x * step];
      o[x] = lut[((p[0] >> 3) << 10) | ((p[1] >> 3) << 5) | (p[2] >> 3)];
    }
  }
}

}  // namespace

std::optional<Segmentation> Segmenter::run(const cv::Mat3b& frame) { return find(frame, nullptr); }

std::optional<Segmentation> Segmenter::run(const cv::Mat3b& frame, std::int64_t t_ms) {
  const bool live = track_ && t_ms >= track_->t_ms && t_ms - track_->t_ms <= track_config_.memory_ms;
  auto hand = find(frame, live ? &*track_ : nullptr);
  // A region over the track's box that grew at once is the two gloves
  // touching: the track stays where the diver's was (and ages out if they
  // stay merged).
  const bool merged = live && hand && (hand->box & track_->box).area() > 0 &&
                      hand->area > track_config_.merge_growth * track_->area;
  if (hand && !merged) track_ = Track{hand->box, hand->area, t_ms};
  return hand;
}

std::optional<Segmentation> Segmenter::find(const cv::Mat3b& frame, const Track* follow) {
  const int W = frame.cols, H = frame.rows;
  const cv::Rect whole(0, 0, W, H);
  // The area tests and the track in the pixels of a mask sampled every
  // `s`-th pixel, `origin` its top left in the frame.
  auto prefer_in = [&](const cv::Rect2d& box, cv::Point origin, int s) {
    const double cells = static_cast<double>(W) * H / (static_cast<double>(s) * s);
    // A contour's polygon area runs below its pixel count: half the smallest hand passes.
    return Prefer{cv::Rect2d((box.x - origin.x) / s, (box.y - origin.y) / s, box.width / s, box.height / s),
                  track_config_.gate, 0.5 * config_.min_area * cells, config_.max_area * cells};
  };
  // 1. Find the hand at reduced resolution.
  const int step = std::max(1, std::min(config_.detect_scale, W / 160));
  lut_mask(frame, whole, step, lut_, small_);
  clean_mask(small_, config_, small_.cols, scratch_);
  std::optional<Prefer> prefer;
  if (follow != nullptr) prefer = prefer_in(follow->box, {0, 0}, step);
  auto coarse = pick_component(small_, contours_, prefer ? &*prefer : nullptr);
  if (!coarse) return std::nullopt;
  // 2. Crop it from the frame at the resolution the network input needs
  //    (about twice its size over the hand's longer side), with a margin of
  //    one coarse cell and the kernels' reach, and segment there.
  const int margin = 2 * step + scaled_kernel(std::max(config_.close_kernel, config_.blur_kernel), W);
  cv::Rect roi(coarse->box.x * step - margin, coarse->box.y * step - margin,
               coarse->box.width * step + 2 * margin, coarse->box.height * step + 2 * margin);
  roi &= whole;
  const int fine_step =
      std::clamp(std::max(roi.width, roi.height) / (2 * config_.output_size), 1, step);
  lut_mask(frame, roi, fine_step, lut_, crop_mask_);
  clean_mask(crop_mask_, config_, W / fine_step, scratch_);
  // Following, the region found above again: another glove may reach into the margin.
  if (follow != nullptr) {
    const cv::Rect2d found(coarse->box.x * step, coarse->box.y * step, coarse->box.width * step,
                           coarse->box.height * step);
    prefer = prefer_in(found, roi.tl(), fine_step);
  }
  auto fine = pick_component(crop_mask_, contours_, prefer ? &*prefer : nullptr);
  if (!fine) return std::nullopt;
  const double cell = static_cast<double>(fine_step) * fine_step;
  const double share = fine->area * cell / (static_cast<double>(W) * H);
  if (!area_is_hand(share, config_)) return std::nullopt;
  const cv::Rect box(roi.x + fine->box.x * fine_step, roi.y + fine->box.y * fine_step,
                     fine->box.width * fine_step, fine->box.height * fine_step);
  const cv::Rect all(0, 0, fine->box.width, fine->box.height);
  return Segmentation{box, to_network_input(fine->pixels, all, config_.output_size), share, fine->pixels};
}

Result<ColorRange> calibrate(const cv::Mat3b& image, const cv::Rect& roi_in) {
  const cv::Rect roi = roi_in.empty() ? cv::Rect(0, 0, image.cols, image.rows)
                                      : roi_in & cv::Rect(0, 0, image.cols, image.rows);
  if (roi.empty()) return Error{"calibrate: the region lies outside the image"};
  cv::Mat hsv;
  cv::cvtColor(image(roi), hsv, cv::COLOR_BGR2HSV);
  // Coloured pixels only: a dyed glove is saturated and not dark.
  constexpr int kMinS = 80, kMinV = 50;
  std::array<double, 180> hist{};
  std::vector<cv::Vec3b> px;
  for (int y = 0; y < hsv.rows; ++y) {
    for (int x = 0; x < hsv.cols; ++x) {
      const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
      if (p[1] < kMinS || p[2] < kMinV) continue;
      px.push_back(p);
      hist[p[0]] += static_cast<double>(p[1]) * p[1];  // the most saturated hue wins
    }
  }
  if (px.size() < 50) {
    return Error{"calibrate: only " + std::to_string(px.size()) +
                 " saturated pixels in the region; is the glove in it?"};
  }
  // The dominant hue, smoothed over ±3 bins on the circle.
  auto smooth = [&hist](int h) {
    double s = 0;
    for (int d = -3; d <= 3; ++d) s += hist[(h + d + 180) % 180];
    return s;
  };
  int peak = 0;
  for (int h = 1; h < 180; ++h) {
    if (smooth(h) > smooth(peak)) peak = h;
  }
  // The glove's pixels: hue within ±20 of the peak on the circle.
  auto offset = [peak](int h) { return ((h - peak + 270) % 180) - 90; };  // in [-90, 90)
  std::vector<int> hues, sats, vals;
  for (const cv::Vec3b& p : px) {
    const int d = offset(p[0]);
    if (std::abs(d) > 20) continue;
    hues.push_back(d);
    sats.push_back(p[1]);
    vals.push_back(p[2]);
  }
  auto pct = [](std::vector<int>& v, double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<std::size_t>(k)];
  };
  ColorRange r;
  const int lo = pct(hues, 0.01) - 4, hi = pct(hues, 0.99) + 4;
  r.h_low = (peak + lo + 180) % 180;
  r.h_high = (peak + hi + 180) % 180;
  r.s_low = std::max(kMinS / 2, pct(sats, 0.02) - 25);
  r.v_low = std::max(kMinV / 2, pct(vals, 0.02) - 30);
  r.s_high = 255;
  r.v_high = 255;
  return r;
}

Result<SegmentConfig> read_segment_config(const std::string& path) {
  // read_file: an ifstream reads a directory as an empty file, which would
  // pass for the default configuration.
  AFEIS_TRY(text, read_file(path));
  std::string yaml = std::move(*text);
  // Files written by OpenCV's FileStorage start with "%YAML:1.0", which is
  // no YAML directive: read it as a comment (line numbers stay).
  if (yaml.rfind("%YAML:", 0) == 0) yaml.insert(0, "#");
  AFEIS_TRY(root, Config::parse(yaml, path));
  SegmentConfig c;
  if (auto s = root->only({"color", "blur_kernel", "open_kernel", "close_kernel", "min_area", "max_area",
                           "output_size", "detect_scale"});
      !s.ok()) {
    return Error{s.message()};
  }
  AFEIS_TRY(color, root->section("color"));
  if (auto s = color->only({"h_low", "h_high", "s_low", "s_high", "v_low", "v_high"}); !s.ok()) {
    return Error{s.message()};
  }
  auto integer = [](const Config& from, const char* key, std::int64_t lo, std::int64_t hi, int* field) -> Status {
    auto v = from.integer(key, lo, hi, *field);
    if (!v.ok()) return v.error();
    *field = static_cast<int>(v.value());
    return Status();
  };
  ColorRange& r = c.color;
  for (auto [key, field, hi] : {std::tuple{"h_low", &r.h_low, 179}, std::tuple{"h_high", &r.h_high, 179},
                                std::tuple{"s_low", &r.s_low, 255}, std::tuple{"s_high", &r.s_high, 255},
                                std::tuple{"v_low", &r.v_low, 255}, std::tuple{"v_high", &r.v_high, 255}}) {
    if (auto s = integer(color.value(), key, 0, hi, field); !s.ok()) return Error{s.message()};
  }
  for (auto [key, field, lo] : {std::tuple{"blur_kernel", &c.blur_kernel, 0}, std::tuple{"open_kernel", &c.open_kernel, 0},
                                std::tuple{"close_kernel", &c.close_kernel, 0},
                                std::tuple{"output_size", &c.output_size, 8},
                                std::tuple{"detect_scale", &c.detect_scale, 1}}) {
    if (auto s = integer(root.value(), key, lo, 4096, field); !s.ok()) return Error{s.message()};
  }
  AFEIS_TRY(min_area, root->number("min_area", 0.0, 1.0, c.min_area));
  AFEIS_TRY(max_area, root->number("max_area", 0.0, 1.0, c.max_area));
  c.min_area = min_area.value();
  c.max_area = max_area.value();
  if (r.s_low > r.s_high || r.v_low > r.v_high) {
    return Error{color->where("s_low") + ": the colour range's low end lies above its high end"};
  }
  if (c.max_area <= c.min_area) return Error{root->where("max_area") + ": must be above min_area"};
  return c;
}

Status write_segment_config(const SegmentConfig& c, const std::string& path) {
  std::ofstream out(path);
  const ColorRange& r = c.color;
  out << "# Segmentation configuration (docs/segmentation.md); every key is optional.\n"
      << "color:  # the glove, HSV in OpenCV units: H 0-179 (h_low > h_high wraps through 0), S and V 0-255\n"
      << "  h_low: " << r.h_low << "\n  h_high: " << r.h_high << "\n  s_low: " << r.s_low
      << "\n  s_high: " << r.s_high << "\n  v_low: " << r.v_low << "\n  v_high: " << r.v_high << "\n"
      << "blur_kernel: " << c.blur_kernel << "    # Gaussian blur of the mask [px at 640 wide], odd; 0: none\n"
      << "open_kernel: " << c.open_kernel << "    # morphological opening [px at 640 wide]; 0: none\n"
      << "close_kernel: " << c.close_kernel << "   # morphological closing [px at 640 wide]; 0: none\n"
      << "min_area: " << c.min_area << "   # smallest hand, share of the frame's area\n"
      << "max_area: " << c.max_area << "     # largest hand, share of the frame's area\n"
      << "output_size: " << c.output_size << "   # the network's input [px], square\n"
      << "detect_scale: " << c.detect_scale << "   # the hand is first searched at 1/detect_scale of the width\n";
  out.close();
  if (!out) return Error{path + ": cannot write"};
  return Status();
}

}  // namespace afeis::segment
