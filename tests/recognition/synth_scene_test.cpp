// The underwater camera: reproducible frames, nuisances inside their ranges,
// the hand where it was drawn, and a glove that an HSV range isolates in
// every background.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "afeis/synth/scene.hpp"

namespace afeis::synth {
namespace {

SynthConfig small_config() {
  SynthConfig c;
  c.width = 320;
  c.height = 240;
  c.background_variants = 2;
  return c;
}

const SceneRenderer& renderer() {
  static const SceneRenderer r(small_config());
  return r;
}

cv::Mat3b render(const FrameParams& p, FrameScratch* s) {
  cv::Mat3b out;
  const Status st = renderer().render(p, s, &out);
  EXPECT_TRUE(st.ok()) << st.message();
  return out.clone();
}

bool same(const cv::Mat3b& a, const cv::Mat3b& b) {
  return a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(SceneTest, SameSeedAndIndexGiveTheSamePixels) {
  const SynthConfig& c = renderer().config();
  FrameScratch s1, s2;
  const cv::Mat3b a = render(draw_frame_params(c, 7, 11, 3), &s1);
  (void)render(draw_frame_params(c, 20, 11, 4), &s1);  // a frame between: the scratch is reused
  const cv::Mat3b b = render(draw_frame_params(c, 7, 11, 3), &s1);
  const cv::Mat3b d = render(draw_frame_params(c, 7, 11, 3), &s2);
  EXPECT_TRUE(same(a, b));
  EXPECT_TRUE(same(a, d));
  EXPECT_FALSE(same(a, render(draw_frame_params(c, 7, 11, 5), &s1)));  // another index
  EXPECT_FALSE(same(a, render(draw_frame_params(c, 7, 12, 3), &s1)));  // another seed
}

TEST(SceneTest, AnOwnRendererForTheSameConfigGivesTheSamePixels) {
  // Textures are built from the config alone: a second process (or thread
  // with its own renderer) renders the same image.
  const SceneRenderer other(small_config());
  FrameScratch s1, s2;
  const FrameParams p = draw_frame_params(renderer().config(), 3, 5, 9);
  cv::Mat3b a, b;
  ASSERT_TRUE(renderer().render(p, &s1, &a).ok());
  ASSERT_TRUE(other.render(p, &s2, &b).ok());
  EXPECT_TRUE(same(a, b));
}

TEST(SceneTest, DrawsStayInsideTheConfiguredRanges) {
  const SynthConfig& c = renderer().config();
  int jpeg = 0, blur = 0, bubbles = 0;
  std::vector<int> kinds(kBackgroundKinds, 0);
  for (std::uint64_t i = 0; i < 400; ++i) {
    const FrameParams p = draw_frame_params(c, static_cast<int>(i % 50), 1, i);
    EXPECT_EQ(p.gesture, static_cast<int>(i % 50));
    EXPECT_GE(p.in_plane_deg, c.in_plane_deg.lo);
    EXPECT_LE(p.in_plane_deg, c.in_plane_deg.hi);
    EXPECT_GE(p.roll_deg, c.out_of_plane_deg.lo);
    EXPECT_LE(p.pitch_deg, c.out_of_plane_deg.hi);
    EXPECT_GE(p.share, c.hand_share.lo - 1e-9);
    EXPECT_LE(p.share, c.hand_share.hi + 1e-9);
    EXPECT_GE(p.pos_x, c.position.lo);
    EXPECT_LE(p.pos_y, c.position.hi);
    EXPECT_GE(p.hand_scale, c.hand_scale.lo);
    EXPECT_LE(p.hand_scale, c.hand_scale.hi);
    EXPECT_LE(std::abs(p.glove_h - c.glove.h), c.glove_hue_jitter_deg);
    EXPECT_GE(p.turbidity, c.turbidity.lo);
    EXPECT_LE(p.turbidity, c.turbidity.hi);
    EXPECT_GE(p.noise_sigma, c.noise_sigma.lo);
    EXPECT_LE(p.noise_sigma, c.noise_sigma.hi);
    if (p.jpeg_quality > 0) {
      ++jpeg;
      EXPECT_GE(p.jpeg_quality, c.jpeg_quality.lo);
      EXPECT_LE(p.jpeg_quality, c.jpeg_quality.hi);
    }
    blur += p.blur_px > 0.0;
    bubbles += p.bubbles > 0;
    ++kinds[static_cast<std::size_t>(p.background)];
    EXPECT_LT(p.background_variant, c.background_variants);
  }
  // The probabilities show in the counts (400 draws; several deviations wide).
  EXPECT_NEAR(jpeg, 400 * c.jpeg_probability, 40);
  EXPECT_NEAR(blur, 400 * c.motion_blur_probability, 40);
  EXPECT_NEAR(bubbles, 400 * c.bubbles_probability, 45);
  for (int k : kinds) EXPECT_NEAR(k, 100, 35);
}

TEST(SceneTest, LabelsRowHasAColumnPerHeaderName) {
  const FrameParams p = draw_frame_params(renderer().config(), 12, 3, 4);
  auto columns = [](const std::string& s) { return std::count(s.begin(), s.end(), ',') + 1; };
  EXPECT_EQ(columns(p.csv_row()), columns(FrameParams::csv_header()));
  EXPECT_EQ(p.csv_row().find('\n'), std::string::npos);
  EXPECT_EQ(p.csv_row().rfind("4,", 0), 0u);  // the index first
}

TEST(SceneTest, RejectsAnOutOfRangeGestureOrVariant) {
  FrameScratch s;
  cv::Mat3b out;
  FrameParams p = draw_frame_params(renderer().config(), 0, 1, 1);
  p.gesture = 50;
  Status st = renderer().render(p, &s, &out);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("gesture index 50"), std::string::npos) << st.message();
  p.gesture = 0;
  p.background_variant = 9;
  st = renderer().render(p, &s, &out);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("background_variant 9"), std::string::npos) << st.message();
}

// A plain frame: no nuisance that moves or hides the glove.
FrameParams plain(int gesture) {
  FrameParams p = draw_frame_params(renderer().config(), gesture, 2, 0);
  p.in_plane_deg = p.roll_deg = p.pitch_deg = 0.0;
  p.pos_x = p.pos_y = 0.0;
  p.share = 0.5;
  p.jitter_deg = 0.0;
  p.blur_px = 0.0;
  p.jpeg_quality = 0;
  p.bubbles = 0;
  p.curtain = 0.0;
  return p;
}

TEST(SceneTest, PlacesTheHandWhereItWasDrawn) {
  FrameScratch s;
  const int W = renderer().config().width, H = renderer().config().height;
  const int palm = *gesture_index("palm");
  FrameParams p = plain(palm);
  (void)render(p, &s);
  const cv::Rect centred = s.hand.box;
  ASSERT_FALSE(centred.empty());
  EXPECT_NEAR(centred.x + centred.width / 2.0, W / 2.0, 0.06 * W);
  EXPECT_NEAR(centred.y + centred.height / 2.0, H / 2.0, 0.06 * H);
  // The canonical palm covers about `share` of the height.
  EXPECT_NEAR(centred.height, 0.5 * H, 0.12 * H);

  p.pos_x = -1.0;  // at the left edge
  (void)render(p, &s);
  EXPECT_LE(s.hand.box.x, 0.04 * W);
  EXPECT_GT(s.hand.box.width, 0.5 * centred.width);
  p.pos_x = 2.2;  // past +2: out of the frame
  (void)render(p, &s);
  EXPECT_TRUE(s.hand.box.empty());

  p = plain(palm);
  p.share = 0.25;  // further away: smaller
  (void)render(p, &s);
  EXPECT_NEAR(s.hand.box.height, 0.5 * centred.height, 0.15 * centred.height);
}

TEST(SceneTest, RedFadesFirstWithDistance) {
  // The same glove near and far: its red falls against its green and blue.
  FrameScratch s;
  auto mean_glove = [&](double share) {
    FrameParams p = plain(*gesture_index("palm"));
    p.share = share;
    p.noise_sigma = 0.0;
    p.caustics = 0.0;
    p.absorption_scale = 1.2;
    const cv::Mat3b img = render(p, &s);
    cv::Mat1b mask;
    cv::compare(s.hand.part, 1, mask, cv::CMP_EQ);
    cv::erode(mask, mask, cv::Mat(), cv::Point(-1, -1), 2);  // away from the edges
    return cv::mean(img, mask);
  };
  const cv::Scalar near = mean_glove(0.7), far = mean_glove(0.2);
  const double near_rg = near[2] / near[1], far_rg = far[2] / far[1];
  EXPECT_LT(far_rg, near_rg - 0.1) << "near R/G " << near_rg << ", far R/G " << far_rg;
  EXPECT_LT(far[2], near[2]);
}

TEST(SceneTest, EachCameraFaultChangesTheImage) {
  FrameScratch s;
  FrameParams p = plain(*gesture_index("spread"));
  p.noise_sigma = 0.0;
  const cv::Mat3b clean = render(p, &s);
  for (int fault = 0; fault < 5; ++fault) {
    FrameParams q = p;
    switch (fault) {
      case 0: q.noise_sigma = 4.0; break;
      case 1: q.jpeg_quality = 30; break;
      case 2: q.blur_px = 8.0, q.blur_angle_deg = 30.0; break;
      case 3: q.bubbles = 10; break;
      case 4: q.curtain = 1.0; break;
    }
    EXPECT_FALSE(same(clean, render(q, &s))) << "fault " << fault;
  }
}

// Precision and recall of the glove's HSV range against the rasterizer's
// glove mask. A pixel in range counts as the glove's if it lies within
// `margin` px of the glove: edge pixels mix glove and background (blur,
// softening, chroma subsampling) and are not the background's fault.
struct Isolation {
  double in_range_on_glove = 0, in_range = 0, glove = 0, glove_in_range = 0;
  double precision() const { return in_range > 0 ? in_range_on_glove / in_range : 1.0; }
  double recall() const { return glove > 0 ? glove_in_range / glove : 0.0; }
};

void measure(const cv::Mat3b& img, const cv::Mat1b& part, const HsvRange& range, int margin, Isolation* out) {
  cv::Mat hsv, in;
  cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, range.lo, range.hi, in);
  cv::Mat1b glove;
  cv::compare(part, 1, glove, cv::CMP_EQ);
  cv::Mat1b near;
  cv::dilate(glove, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * margin + 1, 2 * margin + 1)));
  out->in_range += cv::countNonZero(in);
  out->in_range_on_glove += cv::countNonZero(in & near);
  out->glove += cv::countNonZero(glove);
  out->glove_in_range += cv::countNonZero(in & glove);
}

void expect_glove_isolated(const SynthConfig& base, const char* what) {
  for (int kind = 0; kind < kBackgroundKinds; ++kind) {
    SynthConfig c = base;
    c.background_weights = {0, 0, 0, 0};
    c.background_weights[static_cast<std::size_t>(kind)] = 1.0;
    c.distractor_probability = 1.0;  // always some glove-hued, dull or dark objects
    c.distractors = {2.0, 4.0};
    const SceneRenderer r(c);
    const HsvRange range = glove_hsv_range(c.glove);
    FrameScratch s;
    cv::Mat3b img;
    Isolation all;
    double worst = 1.0;
    for (std::uint64_t i = 0; i < 30; ++i) {
      const FrameParams p = draw_frame_params(c, static_cast<int>((i * 7) % 50), 100 + kind, i);
      ASSERT_TRUE(r.render(p, &s, &img).ok());
      Isolation one;
      measure(img, s.hand.part, range, 3 + static_cast<int>(std::ceil(p.blur_px)), &one);
      measure(img, s.hand.part, range, 3 + static_cast<int>(std::ceil(p.blur_px)), &all);
      if (one.in_range > 200) worst = std::min(worst, one.precision());
    }
    const char* name = background_name(static_cast<BackgroundKind>(kind));
    // The figures of docs/synthetic-diver.md ("The glove's colour range").
    std::cout << what << " on " << name << ": precision " << all.precision() << " recall " << all.recall()
              << "\n";
    EXPECT_GE(all.precision(), 0.95) << what << " on " << name << ": recall " << all.recall();
    EXPECT_GE(worst, 0.8) << what << " on " << name << ": the worst frame";
    EXPECT_GE(all.recall(), 0.6) << what << " on " << name << ": precision " << all.precision();
  }
}

TEST(SceneTest, OrangeGloveIsTheDominantObjectOfItsHueInEveryBackground) {
  expect_glove_isolated(small_config(), "orange glove");
}

TEST(SceneTest, GreenGloveIsTheDominantObjectOfItsHueInEveryBackground) {
  SynthConfig c = small_config();
  c.glove = kGreenGlove;
  expect_glove_isolated(c, "green glove");
}

}  // namespace
}  // namespace afeis::synth
