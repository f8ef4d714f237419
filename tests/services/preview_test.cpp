// camera/preview without DDS: the picture (reduced, mask tinted, box drawn),
// its JPEG within the byte limit, and the rate limit on a clock of our own.
#include "preview.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "recognizer_core.hpp"
#include "recognizer_settings.hpp"
#include "temp_dir.hpp"

namespace afeis::services {
namespace {

using testing::TempDir;

const cv::Vec3b kGrey(128, 128, 128);

// Every channel within `tolerance` of `want` (JPEG and resizing blur a little).
bool near(const cv::Vec3b& got, const cv::Vec3b& want, int tolerance) {
  for (int c = 0; c < 3; ++c) {
    if (std::abs(got[c] - want[c]) > tolerance) return false;
  }
  return true;
}

// Pixels that a JPEG at quality 75 cannot squeeze.
cv::Mat3b noise(int width, int height) {
  cv::Mat3b f(height, width);
  cv::randu(f, cv::Scalar(0, 0, 0), cv::Scalar(256, 256, 256));
  return f;
}

std::size_t jpeg_size(const cv::Mat3b& picture, int quality) {
  std::vector<std::uint8_t> out;
  EXPECT_TRUE(cv::imencode(".jpg", picture, out, {cv::IMWRITE_JPEG_QUALITY, quality}));
  return out.size();
}

TEST(PreviewTest, TheFrameIsReducedToTheWidthKeepingItsAspectAndNeverEnlarged) {
  const cv::Mat3b frame(480, 640, kGrey);
  EXPECT_EQ(draw_preview(frame, {}, {}, 320).size(), cv::Size(320, 240));
  EXPECT_EQ(draw_preview(cv::Mat3b(720, 1280, kGrey), {}, {}, 200).size(), cv::Size(200, 113));  // 112.5
  EXPECT_EQ(draw_preview(frame, {}, {}, 1280).size(), cv::Size(640, 480));
  const cv::Mat3b same = draw_preview(frame, {}, {}, 640);
  EXPECT_NE(same.data, frame.data) << "drawn on a copy, never on the camera's frame";
}

TEST(PreviewTest, TheMaskIsTintedAndTheBoxDrawnWhereTheHandIs) {
  cv::Mat3b frame(480, 640, kGrey);
  const cv::Rect box(200, 100, 160, 200);
  // The hand's left half, at half the box's resolution (the fast segmenter's step 2).
  cv::Mat1b mask(100, 80, std::uint8_t{0});
  mask(cv::Rect(0, 0, 40, 100)).setTo(255);
  frame(box).setTo(cv::Vec3b(10, 20, 30));
  const cv::Mat3b original = frame.clone();
  const cv::Mat3b p = draw_preview(frame, mask, box, 320);
  ASSERT_EQ(p.size(), cv::Size(320, 240));
  EXPECT_EQ(cv::norm(frame, original, cv::NORM_INF), 0.0) << "drawn on a copy, not on the camera's frame";
  // In the preview the box is (100, 50) to (180, 150).
  EXPECT_FALSE(near(p(100, 100), cv::Vec3b(10, 20, 30), 20)) << "the box's left edge";
  EXPECT_FALSE(near(p(50, 140), cv::Vec3b(10, 20, 30), 20)) << "the box's top edge";
  EXPECT_FALSE(near(p(100, 120), cv::Vec3b(10, 20, 30), 20)) << "the mask's half is tinted";
  EXPECT_TRUE(near(p(100, 160), cv::Vec3b(10, 20, 30), 2)) << "the other half is the frame";
  EXPECT_TRUE(near(p(10, 10), kGrey, 2)) << "outside the box";
  EXPECT_TRUE(near(p(200, 300), kGrey, 2)) << "outside the box";

  // No hand: the frame alone.
  const cv::Mat3b plain = draw_preview(frame, {}, {}, 320);
  EXPECT_TRUE(near(plain(100, 100), cv::Vec3b(10, 20, 30), 2));
}

TEST(PreviewTest, TheJpegDecodesToThePreviewsSize) {
  cv::Mat3b frame(480, 640, kGrey);
  cv::circle(frame, cv::Point(320, 240), 100, cv::Scalar(20, 110, 240), cv::FILLED);
  auto p = make_preview(frame, cv::Mat1b(200, 200, std::uint8_t{255}), cv::Rect(220, 140, 200, 200), 320, 24000);
  ASSERT_TRUE(p.ok()) << p.error().message;
  ASSERT_TRUE(*p);
  EXPECT_EQ((*p)->width, 320);
  EXPECT_EQ((*p)->height, 240);
  EXPECT_EQ((*p)->quality, 75) << "a plain picture fits at the first quality";
  EXPECT_LE((*p)->jpeg.size(), 24000u);
  const cv::Mat decoded = cv::imdecode((*p)->jpeg, cv::IMREAD_COLOR);
  ASSERT_FALSE(decoded.empty());
  EXPECT_EQ(decoded.cols, 320);
  EXPECT_EQ(decoded.rows, 240);
  EXPECT_TRUE(near(decoded.at<cv::Vec3b>(10, 10), kGrey, 6));
}

TEST(PreviewTest, ANoisyFrameStepsTheQualityDownUntilItFitsOrIsSkipped) {
  const cv::Mat3b frame = noise(640, 480);
  const cv::Mat3b picture = draw_preview(frame, {}, {}, 320);
  const std::size_t at75 = jpeg_size(picture, 75), at45 = jpeg_size(picture, 45), at30 = jpeg_size(picture, 30),
                    at20 = jpeg_size(picture, 20);
  ASSERT_GT(at75, at45);
  ASSERT_GT(at45, at30);
  ASSERT_GT(at30, at20);

  // Between 45's size and 30's: 75 and 60 do not fit, 45 does.
  auto p = make_preview(frame, {}, {}, 320, at45);
  ASSERT_TRUE(p.ok()) << p.error().message;
  ASSERT_TRUE(*p);
  EXPECT_EQ((*p)->quality, 45);
  EXPECT_EQ((*p)->jpeg.size(), at45);
  const cv::Mat decoded = cv::imdecode((*p)->jpeg, cv::IMREAD_COLOR);
  EXPECT_EQ(decoded.size(), cv::Size(320, 240));

  // Smaller than even quality 20 gives: no preview, and no error.
  auto none = make_preview(frame, {}, {}, 320, at20 - 1);
  ASSERT_TRUE(none.ok()) << none.error().message;
  EXPECT_FALSE(*none);
}

TEST(PreviewLimiterTest, AtMostFpsPreviewsInAnySecondTheFramesBetweenSkipped) {
  PreviewLimiter limiter(PreviewSettings{4.0, 160, 24000});
  ASSERT_TRUE(limiter.enabled());
  const cv::Mat3b frame(120, 160, kGrey);
  std::vector<std::int64_t> made;
  for (std::int64_t t = 1000; t < 4000; t += 33) {  // a 30 fps camera for 3 s
    auto p = limiter.offer(frame, {}, {}, t);
    ASSERT_TRUE(p.ok()) << p.error().message;
    if (*p) made.push_back(t);
  }
  ASSERT_FALSE(made.empty());
  EXPECT_EQ(made.front(), 1000) << "the first frame gets one";
  for (std::size_t i = 1; i < made.size(); ++i) EXPECT_GE(made[i] - made[i - 1], 250) << made[i];
  for (std::size_t i = 4; i < made.size(); ++i) EXPECT_GE(made[i] - made[i - 4], 1000) << "5 within a second";
  EXPECT_GE(made.size(), 11u) << "4 a second for 3 s, each at most one frame late";

  // due() only asks.
  PreviewLimiter fresh(PreviewSettings{2.0, 160, 24000});
  EXPECT_TRUE(fresh.due(0));
  EXPECT_TRUE(fresh.due(0));
  ASSERT_TRUE(fresh.offer(frame, {}, {}, 0).ok());
  EXPECT_FALSE(fresh.due(499));
  EXPECT_TRUE(fresh.due(500));
}

TEST(PreviewLimiterTest, ASkippedPreviewCountsAsTriedAndZeroFpsMakesNone) {
  const cv::Mat3b frame = noise(320, 240);
  PreviewLimiter limiter(PreviewSettings{4.0, 320, 2000});  // noise never fits 2000 bytes
  auto p = limiter.offer(frame, {}, {}, 0);
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_FALSE(*p);
  EXPECT_FALSE(limiter.due(100)) << "not encoded again at the next frame";
  EXPECT_TRUE(limiter.due(250));

  PreviewLimiter off(PreviewSettings{0.0, 320, 24000});
  EXPECT_FALSE(off.enabled());
  EXPECT_FALSE(off.due(0));
  auto q = off.offer(frame, {}, {}, 0);
  ASSERT_TRUE(q.ok());
  EXPECT_FALSE(*q);
}

Result<RecognizerSettings> settings(const std::vector<std::string>& args) {
  Flags flags = recognizer_flags();
  EXPECT_EQ(flags.parse(args), Flags::Outcome::kRun);
  return read_recognizer_settings(flags);
}

TEST(RecognizerCoreTest, TheCoreMakesAPreviewOfTheFrameItReturnedAtTheRate) {
  TempDir dir("recognizer_preview");
  const std::string script = dir.write("s.script", "A 2.0\n");
  const std::string config = dir.write("r.yaml", "realtime: false\npreview_width: 160\n");
  auto s = settings({"--config", config, "--camera", "synthetic:" + script});
  ASSERT_TRUE(s.ok()) << s.error().message;
  RecognizerCore core(std::move(*s));
  ASSERT_TRUE(core.makes_previews()) << "on by default";
  int frames = 0, previews = 0, with_hand = 0;
  std::int64_t now = 0;
  for (int i = 0; i < 200 && !core.ended(); ++i) {
    auto r = core.next(std::chrono::milliseconds(100));
    ASSERT_TRUE(r.ok()) << r.error().message;
    if (!*r) continue;
    ++frames;
    now += 50;  // our clock: 20 frames a second
    auto p = core.preview(now);
    ASSERT_TRUE(p.ok()) << p.error().message;
    if (!*p) continue;
    ++previews;
    EXPECT_EQ((*p)->width, 160);
    EXPECT_EQ((*p)->height, 120);
    if ((*r)->box.area() > 0) ++with_hand;
    auto again = core.preview(now + 1000);
    ASSERT_TRUE(again.ok());
    EXPECT_FALSE(*again) << "one preview per frame";
  }
  ASSERT_GE(frames, 40);
  EXPECT_NEAR(previews, frames / 5, 2) << "4 a second of 20 frames a second";
  EXPECT_GT(with_hand, 0);
}

TEST(RecognizerSettingsTest, ThePreviewsLimitsAreCheckedAndTheFlagWins) {
  TempDir dir("recognizer_preview_settings");
  const std::string camera = "synthetic:recognition/synth/scripts/task1_down_photo.script";
  auto d = settings({"--camera", camera});
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(d->preview.fps, 4.0);
  EXPECT_EQ(d->preview.width, 320);
  EXPECT_EQ(d->preview.max_bytes, 24000u);

  const std::string config = dir.write("r.yaml", "camera: " + camera +
                                                     "\npreview_fps: 0.5\npreview_width: 640\n"
                                                     "preview_max_bytes: 65536\n");
  auto a = settings({"--config", config});
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_EQ(a->preview.fps, 0.5);
  EXPECT_EQ(a->preview.width, 640);
  EXPECT_EQ(a->preview.max_bytes, 65536u);
  auto off = settings({"--config", config, "--preview-fps", "0"});
  ASSERT_TRUE(off.ok()) << off.error().message;
  EXPECT_EQ(off->preview.fps, 0.0) << "the flag wins over the file";

  for (const auto& [line, key] : std::vector<std::pair<std::string, std::string>>{
           {"preview_fps: 31", "preview_fps"},
           {"preview_width: 79", "preview_width"},
           {"preview_max_bytes: 65537", "preview_max_bytes"},
           {"preview_max_bytes: 1999", "preview_max_bytes"}}) {
    const std::string bad = dir.write("bad.yaml", "camera: " + camera + "\n" + line + "\n");
    auto b = settings({"--config", bad});
    ASSERT_FALSE(b.ok()) << line;
    EXPECT_EQ(b.error().message.rfind(bad + ":2: " + key, 0), 0u) << b.error().message;
  }
  auto f = settings({"--camera", camera, "--preview-fps", "fast"});
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().message.rfind("--preview-fps", 0), 0u) << f.error().message;
}

}  // namespace
}  // namespace afeis::services
