// Segmentation: plain and fast paths agree, "no hand" is empty, calibration
// finds the glove's colour (red gloves wrap through hue 0).
#include "afeis/segment/segmentation.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "temp_dir.hpp"

namespace afeis::segment {
namespace {

// A blue-green water frame with an orange "hand" (palm and three fingers,
// one ring with a hole) and a dull orange-hued distractor of low saturation.
cv::Mat3b scene(int w, int h, cv::Scalar glove = cv::Scalar(20, 110, 240)) {
  cv::Mat3b f(h, w, cv::Vec3b(120, 90, 30));
  const double s = w / 640.0;
  auto P = [s](int x, int y) { return cv::Point(static_cast<int>(x * s), static_cast<int>(y * s)); };
  cv::rectangle(f, P(40, 40), P(120, 400), cv::Scalar(80, 90, 110), cv::FILLED);  // dull, low S
  cv::ellipse(f, P(320, 300), cv::Size(static_cast<int>(60 * s), static_cast<int>(75 * s)), 0, 0, 360,
              glove, cv::FILLED);
  for (int i = 0; i < 3; ++i) {
    cv::rectangle(f, P(275 + i * 35, 160), P(295 + i * 35, 250), glove, cv::FILLED);
  }
  cv::circle(f, P(420, 260), static_cast<int>(28 * s), glove, static_cast<int>(12 * s));  // a ring
  cv::line(f, P(380, 270), P(400, 262), glove, static_cast<int>(12 * s));
  return f;
}

double iou(const cv::Mat1b& a, const cv::Mat1b& b) {
  const int inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni == 0 ? 1.0 : static_cast<double>(inter) / uni;
}

TEST(SegmentationTest, ReferenceFindsTheGloveAndKeepsItsHoles) {
  SegmentConfig c;
  auto s = segment_reference(scene(640, 480), c);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->input.size(), cv::Size(64, 64));
  EXPECT_NEAR(s->box.x, 260, 6);
  EXPECT_NEAR(s->box.y, 160, 6);
  EXPECT_GT(s->box.width, 180);
  // The ring's hole stays open: its centre (420, 260) maps into the input.
  const double k = 64.0 / std::max(s->box.width, s->box.height);
  const int ox = static_cast<int>((64 - s->box.width * k) / 2), oy = static_cast<int>((64 - s->box.height * k) / 2);
  const int hx = ox + static_cast<int>((420 - s->box.x) * k), hy = oy + static_cast<int>((260 - s->box.y) * k);
  EXPECT_EQ(s->input(hy, hx), 0);
  EXPECT_EQ(s->input(oy + static_cast<int>((300 - s->box.y) * k), ox + static_cast<int>((320 - s->box.x) * k)), 255);
}

TEST(SegmentationTest, FastPathAgreesWithReferenceAtEveryResolution) {
  SegmentConfig c;
  for (cv::Size size : {cv::Size(320, 240), cv::Size(640, 480), cv::Size(1280, 720)}) {
    const cv::Mat3b f = scene(size.width, size.height);
    auto ref = segment_reference(f, c);
    Segmenter fast(c);
    auto got = fast.run(f);
    ASSERT_TRUE(ref && got) << size;
    EXPECT_GT(iou(ref->input, got->input), 0.9) << size;
    EXPECT_LE(std::abs(ref->box.x - got->box.x), 2) << size;
    EXPECT_LE(std::abs(ref->box.width - got->box.width), 3) << size;
  }
}

TEST(SegmentationTest, TheMaskCoversTheBoxOnBothPathsAndOutlivesTheNextFrame) {
  SegmentConfig c;
  const cv::Mat3b f = scene(1280, 720);
  Segmenter fast(c);
  auto got = fast.run(f);
  auto ref = segment_reference(f, c);
  ASSERT_TRUE(ref && got);
  for (const Segmentation* s : {&*ref, &*got}) {
    ASSERT_FALSE(s->mask.empty());
    // The box's size, or smaller by one whole step for both sides.
    const int step = s->box.width / s->mask.cols;
    ASSERT_GE(step, 1);
    EXPECT_EQ(s->mask.cols * step, s->box.width);
    EXPECT_EQ(s->mask.rows * step, s->box.height);
    // Point (x, y) of the 640-wide scene in the mask (the frame is twice
    // that): the palm's centre is set, the ring's hole is not.
    auto at = [&](int x, int y) { return s->mask((y * 2 - s->box.y) / step, (x * 2 - s->box.x) / step); };
    EXPECT_EQ(at(320, 300), 255);
    EXPECT_EQ(at(420, 260), 0);
  }
  const cv::Mat1b kept = got->mask;
  const int set = cv::countNonZero(kept);
  cv::Mat3b water(720, 1280, cv::Vec3b(120, 90, 30));
  cv::Mat3b other = scene(1280, 720);
  cv::rectangle(other, cv::Point(500, 350), cv::Point(900, 650), cv::Scalar(20, 110, 240), cv::FILLED);
  ASSERT_TRUE(fast.run(other).has_value());
  EXPECT_FALSE(fast.run(water).has_value());
  EXPECT_EQ(cv::countNonZero(kept), set) << "the next frames overwrote the kept mask";
}

TEST(SegmentationTest, NoHandIsEmptyNotAnError) {
  SegmentConfig c;
  cv::Mat3b water(480, 640, cv::Vec3b(120, 90, 30));
  EXPECT_FALSE(segment_reference(water, c).has_value());
  EXPECT_FALSE(Segmenter(c).run(water).has_value());
  cv::Mat3b speck = water.clone();
  cv::circle(speck, {100, 100}, 6, cv::Scalar(20, 110, 240), cv::FILLED);  // too small a hand
  EXPECT_FALSE(segment_reference(speck, c).has_value());
  EXPECT_FALSE(Segmenter(c).run(speck).has_value());
  cv::Mat3b all(480, 640, cv::Vec3b(20, 110, 240));  // too large
  EXPECT_FALSE(segment_reference(all, c).has_value());
}

TEST(SegmentationTest, NetworkInputKeepsTheAspectRatio) {
  cv::Mat1b mask(100, 100, std::uint8_t{0});
  mask(cv::Rect(10, 20, 50, 25)).setTo(255);
  cv::Mat1b in = to_network_input(mask, cv::Rect(10, 20, 50, 25), 64);
  EXPECT_EQ(cv::boundingRect(in), cv::Rect(0, 16, 64, 32));
}

// Water with orange gloves, each an ellipse: centre and half-axes [px].
struct Glove {
  cv::Point centre;
  cv::Size axes;
};
cv::Mat3b gloves(std::initializer_list<Glove> list) {
  cv::Mat3b f(480, 640, cv::Vec3b(120, 90, 30));
  for (const Glove& g : list) cv::ellipse(f, g.centre, g.axes, 0, 0, 360, cv::Scalar(20, 110, 240), cv::FILLED);
  return f;
}
cv::Point centre_of(const std::optional<Segmentation>& s) {
  return s ? cv::Point(s->box.x + s->box.width / 2, s->box.y + s->box.height / 2) : cv::Point(-1, -1);
}
bool near(cv::Point a, cv::Point b) { return std::abs(a.x - b.x) <= 8 && std::abs(a.y - b.y) <= 8; }

// The diver's hand, and a larger glove crossing above it, apart.
const Glove kDiver{{200, 340}, {40, 55}};
Glove passing(int x) { return Glove{{x, 120}, {55, 70}}; }

TEST(HandTrackTest, TheFollowedHandIsKeptWhileALargerGloveCrosses) {
  SegmentConfig c;
  Segmenter follows(c), alone(c);
  ASSERT_TRUE(near(centre_of(follows.run(gloves({kDiver}), 0)), kDiver.centre));
  for (int k = 0; k < 10; ++k) {
    const cv::Mat3b f = gloves({kDiver, passing(600 - 60 * k)});
    EXPECT_TRUE(near(centre_of(follows.run(f, 66 * (k + 1))), kDiver.centre)) << "frame " << k;
    // Each frame alone, the larger glove wins: the paper's rule.
    EXPECT_TRUE(near(centre_of(alone.run(f)), passing(600 - 60 * k).centre)) << "frame " << k;
  }
}

TEST(HandTrackTest, WithoutATrackTheLargestRegionIsTheHand) {
  SegmentConfig c;
  Segmenter s(c);
  EXPECT_TRUE(near(centre_of(s.run(gloves({kDiver, passing(400)}), 1000)), passing(400).centre));
  // A time that goes backwards is no track either.
  ASSERT_TRUE(near(centre_of(s.run(gloves({kDiver}), 2000)), kDiver.centre));
  EXPECT_TRUE(near(centre_of(s.run(gloves({kDiver, passing(400)}), 1900)), passing(400).centre));
  s.forget();
  ASSERT_TRUE(near(centre_of(s.run(gloves({kDiver}), 3000)), kDiver.centre));
  EXPECT_TRUE(near(centre_of(s.run(gloves({kDiver, passing(400)}), 3066)), kDiver.centre));
}

TEST(HandTrackTest, TheTrackOutlivesAShortGapAndIsReacquiredAfterALongOne) {
  SegmentConfig c;
  const cv::Mat3b water = gloves({});
  const cv::Mat3b both = gloves({kDiver, passing(400)});
  Segmenter s(c);
  ASSERT_TRUE(s.run(gloves({kDiver}), 0).has_value());
  for (int t = 100; t <= 300; t += 100) EXPECT_FALSE(s.run(water, t).has_value());
  EXPECT_TRUE(near(centre_of(s.run(both, 450)), kDiver.centre)) << "within memory_ms";
  ASSERT_TRUE(s.run(gloves({kDiver}), 1000).has_value());
  EXPECT_FALSE(s.run(water, 1300).has_value());
  // Lost after 500 ms without a hand: the largest again, and followed from then on.
  EXPECT_TRUE(near(centre_of(s.run(both, 1600)), passing(400).centre)) << "past memory_ms";
  EXPECT_TRUE(near(centre_of(s.run(both, 1666)), passing(400).centre));
}

TEST(HandTrackTest, TwoGlovesTouchingDoNotMoveTheTrack) {
  SegmentConfig c;
  const Glove diver{{200, 340}, {30, 40}};
  Segmenter s(c);
  ASSERT_TRUE(near(centre_of(s.run(gloves({diver}), 0)), diver.centre));
  // The larger glove touches the diver's: one region, reported as it is.
  const auto merged = s.run(gloves({diver, Glove{{290, 300}, {70, 90}}}), 66);
  ASSERT_TRUE(merged.has_value());
  EXPECT_GT(merged->box.width, 170);
  // Apart again, its centre nearer the merged box's than the diver's is: the
  // track kept the diver's box.
  EXPECT_TRUE(near(centre_of(s.run(gloves({diver, Glove{{330, 300}, {70, 90}}}), 133)), diver.centre));
}

TEST(CalibrateTest, FindsAnOrangeGlove) {
  const cv::Mat3b f = scene(640, 480);
  auto r = calibrate(f, cv::Rect(250, 150, 200, 250));
  ASSERT_TRUE(r.ok()) << r.error().message;
  cv::Mat hsv;
  cv::cvtColor(cv::Mat3b(1, 1, cv::Vec3b(20, 110, 240)), hsv, cv::COLOR_BGR2HSV);
  const cv::Vec3b g = hsv.at<cv::Vec3b>(0, 0);
  EXPECT_TRUE(r->contains(g[0], g[1], g[2]));
  EXPECT_FALSE(r->contains((g[0] + 40) % 180, g[1], g[2]));
  SegmentConfig c;
  c.color = r.value();
  EXPECT_TRUE(segment_reference(f, c).has_value());
}

TEST(CalibrateTest, HandlesARedGloveAcrossHueZero) {
  // Two reds, one just below hue 180 and one just above 0.
  cv::Mat3b f(300, 300, cv::Vec3b(120, 90, 30));
  f(cv::Rect(20, 20, 80, 160)).setTo(cv::Vec3b(40, 20, 230));   // hue ~ 175
  f(cv::Rect(100, 20, 80, 160)).setTo(cv::Vec3b(10, 40, 230));  // hue ~ 4
  auto r = calibrate(f, cv::Rect(10, 10, 180, 180));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_GT(r->h_low, r->h_high) << "a red range wraps";
  cv::Mat hsv;
  cv::cvtColor(f, hsv, cv::COLOR_BGR2HSV);
  for (cv::Point p : {cv::Point(50, 50), cv::Point(150, 50)}) {
    const cv::Vec3b v = hsv.at<cv::Vec3b>(p);
    EXPECT_TRUE(r->contains(v[0], v[1], v[2])) << p;
  }
  SegmentConfig c;
  c.color = r.value();
  auto s = segment_reference(f, c);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->box, cv::Rect(20, 20, 160, 160));
}

TEST(CalibrateTest, FailsWithoutAGlove) {
  cv::Mat3b grey(100, 100, cv::Vec3b(128, 128, 128));
  auto r = calibrate(grey, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("saturated pixels"), std::string::npos);
}

TEST(SegmentConfigTest, RoundTripsAndNamesBadKeys) {
  const afeis::testing::TempDir dir("segment");
  const std::string path = dir.file("round_trip.yaml");
  SegmentConfig c;
  c.color.h_low = 170;
  c.color.h_high = 8;
  c.close_kernel = 7;
  c.min_area = 0.01;
  ASSERT_TRUE(write_segment_config(c, path).ok());
  auto back = read_segment_config(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->color.h_low, 170);
  EXPECT_EQ(back->color.h_high, 8);
  EXPECT_EQ(back->close_kernel, 7);
  EXPECT_DOUBLE_EQ(back->min_area, 0.01);

  const std::string bad = dir.file("bad.yaml");
  cv::FileStorage fs(bad, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  fs << "blur_kernel" << "five";
  fs.release();
  auto err = read_segment_config(bad);
  ASSERT_FALSE(err.ok());
  EXPECT_NE(err.error().message.find("blur_kernel"), std::string::npos) << err.error().message;
  EXPECT_FALSE(read_segment_config(dir.file("no_such.yaml")).ok());
}

// A directory given as the configuration: an error, not an empty file read
// as the default configuration.
TEST(SegmentConfig, ADirectoryIsAnErrorNotTheDefaults) {
  const afeis::testing::TempDir dir("segment");
  auto c = read_segment_config(dir.path());
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().message, dir.path() + ": is a directory, not a file");
}

// A configuration written by hand: plain YAML; a misspelt key or a value out
// of range is an error naming the file, the line and the key.
TEST(SegmentConfig, HandWrittenYamlIsReadAndMistakesNameTheLine) {
  const afeis::testing::TempDir dir("segment");
  const std::string path = dir.file("hand.yaml");
  auto write = [&dir](const std::string& text) { dir.write("hand.yaml", text); };
  write("# my glove\ncolor:\n  h_low: 100\n  h_high: 120\nclose_kernel: 9\n");
  auto ok = read_segment_config(path);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(ok->color.h_low, 100);
  EXPECT_EQ(ok->color.h_high, 120);
  EXPECT_EQ(ok->color.s_low, SegmentConfig{}.color.s_low);
  EXPECT_EQ(ok->close_kernel, 9);

  write("color:\n  h_low: 100\nclose_kernal: 9\n");
  auto typo = read_segment_config(path);
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.error().message.find(path + ":3"), std::string::npos) << typo.error().message;
  EXPECT_NE(typo.error().message.find("close_kernal"), std::string::npos) << typo.error().message;

  write("color:\n  h_low: 100\n  h_high: 200\n");
  auto range = read_segment_config(path);
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.error().message.find(path + ":3"), std::string::npos) << range.error().message;
  EXPECT_NE(range.error().message.find("h_high"), std::string::npos) << range.error().message;
}

}  // namespace
}  // namespace afeis::segment
