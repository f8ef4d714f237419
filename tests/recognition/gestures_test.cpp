// The 50 gestures: the table matches the vocabulary, stays within the
// hand's anatomy, and every gesture's silhouette is distinct from every
// other's the way the recognizer sees them.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "afeis/synth/hand.hpp"
#include "afeis/synth/hand_render.hpp"

namespace afeis::synth {
namespace {

std::vector<std::string> vocabulary() {
  std::ifstream in(std::string(AFEIS_SOURCE_DIR) + "/keymaps/vocabulary.txt");
  std::vector<std::string> names;
  std::string line;
  while (std::getline(in, line)) {
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#') continue;
    const auto e = line.find_last_not_of(" \t\r");
    names.push_back(line.substr(b, e - b + 1));
  }
  return names;
}

TEST(GesturesTest, FiftyNamesInVocabularyOrder) {
  const std::vector<std::string> names = vocabulary();
  ASSERT_EQ(names.size(), 50u) << "keymaps/vocabulary.txt not found or changed";
  const auto& table = gesture_table();
  ASSERT_EQ(table.size(), 50u);
  for (size_t i = 0; i < names.size(); ++i) EXPECT_EQ(table[i].name, names[i]) << "index " << i;
}

TEST(GesturesTest, IndexRoundTrips) {
  const auto& table = gesture_table();
  for (int i = 0; i < static_cast<int>(table.size()); ++i) {
    const auto idx = gesture_index(table[i].name);
    ASSERT_TRUE(idx.has_value()) << table[i].name;
    EXPECT_EQ(*idx, i);
  }
  EXPECT_FALSE(gesture_index("Q7").has_value());
  EXPECT_FALSE(gesture_index("").has_value());
  EXPECT_FALSE(gesture_index("fist ").has_value());
}

TEST(GesturesTest, EveryGestureHasADescriptionOnOneLine) {
  for (const GestureDef& g : gesture_table()) {
    EXPECT_GT(g.description.size(), 10u) << g.name;
    EXPECT_EQ(g.description.find('\n'), std::string::npos) << g.name;
  }
}

// The ranges are kFingerFlexRange etc. in hand.hpp: MCP -20..95, PIP
// -5..110, DIP -10..90, spread -25..30; thumb CMC -15..60, MCP -10..80, IP
// -20..90, spread -30..60, opposition 0..90 [deg].
TEST(GesturesTest, EveryJointWithinAnatomicalLimits) {
  for (const GestureDef& g : gesture_table()) {
    EXPECT_TRUE(within_anatomical_limits(g.shape)) << g.name;
    for (int f = kIndex; f < kFingerCount; ++f)
      for (int j = 0; j < 3; ++j) {
        EXPECT_GE(g.shape.flex[f][j], kFingerFlexRange[j].lo) << g.name << " finger " << f;
        EXPECT_LE(g.shape.flex[f][j], kFingerFlexRange[j].hi) << g.name << " finger " << f;
      }
  }
}

// --- Distinctness -----------------------------------------------------------
//
// The recognizer crops the glove's mask to its bounding box and resizes it to
// 64 x 64 keeping the aspect ratio (the paper's preprocessing); silhouettes
// are compared that way, by IoU.
//
// The threshold. The scene turns the hand in the image plane by up to ±25°,
// so the recognizer cannot tell two gestures apart by an angle inside that
// range: each pair is compared at its best in-plane alignment (one of them
// turned by -25..25°). Out of the image plane (±20°) and at the joints (±5°)
// the scene changes a silhouette in ways no alignment undoes; the IoU between
// a gesture's canonical silhouette and such variants of itself is what the
// recognizer must accept as "the same gesture" — it averages about 0.83
// (measured below). Two different gestures must overlap clearly less than
// that even at their best alignment: every pair below kDistinctIoU = 0.80.
// (Without alignment, a gesture and itself turned by 25° overlap by only
// about 0.47: raw IoU under rotation is no measure of sameness, which is why
// the pairs are aligned rather than compared as drawn.)
constexpr double kDistinctIoU = 0.80;
constexpr double kAlignments[] = {-25.0, -12.5, 0.0, 12.5, 25.0};

cv::Mat1b normalized(const cv::Mat1b& mask) {
  cv::Mat1b out(64, 64, std::uint8_t{0});
  const cv::Rect box = cv::boundingRect(mask);
  if (box.empty()) return out;
  const double s = 64.0 / std::max(box.width, box.height);
  const int w = std::max(1, static_cast<int>(std::lround(box.width * s)));
  const int h = std::max(1, static_cast<int>(std::lround(box.height * s)));
  cv::Mat1b small;
  cv::resize(mask(box), small, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  small.copyTo(out(cv::Rect((64 - w) / 2, (64 - h) / 2, w, h)));
  cv::threshold(out, out, 127, 255, cv::THRESH_BINARY);
  return out;
}

cv::Mat1b rotated(const cv::Mat1b& mask, double deg) {
  cv::Mat1b padded, out;
  cv::copyMakeBorder(mask, padded, 200, 200, 200, 200, cv::BORDER_CONSTANT, 0);
  const cv::Mat r = cv::getRotationMatrix2D(cv::Point2f(0.5f * static_cast<float>(padded.cols), 0.5f * static_cast<float>(padded.rows)), deg, 1.0);
  cv::warpAffine(padded, out, r, padded.size(), cv::INTER_LINEAR);
  cv::threshold(out, out, 127, 255, cv::THRESH_BINARY);
  return out;
}

double iou(const cv::Mat1b& a, const cv::Mat1b& b) {
  const int u = cv::countNonZero(a | b);
  return u == 0 ? 1.0 : static_cast<double>(cv::countNonZero(a & b)) / u;
}

struct Pair {
  double iou;
  int a, b;
};

// Everything the distinctness checks need, computed once.
struct Silhouettes {
  std::vector<cv::Mat1b> full;                  // canonical masks, 640 x 480
  std::vector<std::vector<cv::Mat1b>> aligned;  // [gesture][alignment] normalized
  std::vector<double> nuisance;                 // mean IoU with nuisance variants of itself
  std::vector<Pair> pairs;                      // best-aligned IoU, highest first
  std::vector<Pair> closest;                    // per gesture: its closest other gesture

  Silhouettes() {
    const Camera camera;
    const int n = static_cast<int>(gesture_table().size());
    full.resize(n);
    aligned.resize(n);
    for (int i = 0; i < n; ++i) {
      full[i] = canonical_mask(i, camera);
      for (double a : kAlignments) aligned[i].push_back(normalized(rotated(full[i], a)));
    }
    const int straight = 2;  // kAlignments[2] == 0
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    HandBuffers buf;
    for (int i = 0; i < n; ++i) {
      double sum = 0.0;
      constexpr int kSamples = 8;
      for (int k = 0; k < kSamples; ++k) {
        HandPose p = canonical_pose(i, camera);
        p.wrist.roll += 20.0 * unit(rng);
        p.wrist.pitch += 20.0 * unit(rng);
        for (auto& f : p.shape.flex)
          for (double& j : f) j += 5.0 * unit(rng);
        for (double& s : p.shape.spread) s += 5.0 * unit(rng);
        p.shape.thumb_opposition += 5.0 * unit(rng);
        render_hand(adult_hand(), p, camera, &buf);
        cv::Mat1b m;
        cv::compare(buf.part, 1, m, cv::CMP_EQ);
        sum += iou(normalized(m), aligned[i][straight]);
      }
      nuisance.push_back(sum / kSamples);
    }
    closest.assign(n, Pair{-1.0, -1, -1});
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        double best = 0.0;
        for (size_t a = 0; a < std::size(kAlignments); ++a) {
          best = std::max(best, iou(aligned[i][straight], aligned[j][a]));
          best = std::max(best, iou(aligned[j][straight], aligned[i][a]));
        }
        pairs.push_back({best, i, j});
        if (best > closest[i].iou) closest[i] = {best, i, j};
        if (best > closest[j].iou) closest[j] = {best, j, i};
      }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) { return x.iou > y.iou; });
  }
};

const Silhouettes& silhouettes() {
  static const Silhouettes s;
  return s;
}

TEST(GesturesTest, CanonicalSilhouettesAreWholeAndInFrame) {
  const auto& s = silhouettes();
  for (size_t i = 0; i < s.full.size(); ++i) {
    const cv::Rect box = cv::boundingRect(s.full[i]);
    const std::string& name = gesture_table()[i].name;
    EXPECT_GT(box.width, 40) << name;
    EXPECT_GT(box.height, 40) << name;
    EXPECT_TRUE(box.x > 0 && box.y > 0 && box.br().x < s.full[i].cols && box.br().y < s.full[i].rows)
        << name << " touches the frame's edge";
  }
}

TEST(GesturesTest, NuisanceVariantsOverlapMoreThanTheThreshold) {
  // The justification of kDistinctIoU, measured: a gesture under the scene's
  // out-of-plane and joint nuisances stays above the threshold on average.
  const auto& s = silhouettes();
  double mean = 0.0;
  for (double v : s.nuisance) mean += v;
  mean /= static_cast<double>(s.nuisance.size());
  std::printf("mean IoU of a gesture with its nuisance variants: %.3f (threshold %.2f)\n", mean,
              kDistinctIoU);
  EXPECT_GT(mean, kDistinctIoU);
}

TEST(GesturesTest, EveryPairIsDistinctAtItsBestInPlaneAlignment) {
  const auto& s = silhouettes();
  const auto& table = gesture_table();
  std::printf("closest silhouette pairs (IoU at the best alignment within ±25°):\n");
  for (size_t k = 0; k < 12 && k < s.pairs.size(); ++k)
    std::printf("  %.3f  %s - %s\n", s.pairs[k].iou, table[s.pairs[k].a].name.c_str(),
                table[s.pairs[k].b].name.c_str());
  ASSERT_EQ(s.pairs.size(), 50u * 49u / 2u);
  for (const Pair& p : s.pairs)
    EXPECT_LT(p.iou, kDistinctIoU) << table[p.a].name << " vs " << table[p.b].name;
}

TEST(GesturesTest, ClosestOtherGestureOverlapsLessThanItsOwnVariants) {
  // Per gesture: the closest other gesture resembles it less than its own
  // nuisance variants do on average.
  const auto& s = silhouettes();
  const auto& table = gesture_table();
  for (size_t i = 0; i < s.closest.size(); ++i) {
    const Pair& c = s.closest[i];
    EXPECT_LT(c.iou, s.nuisance[i])
        << table[i].name << " vs its closest, " << table[c.b].name;
  }
}

// Writes docs/gestures.png and the table of docs/gestures.md when asked:
//   AFEIS_GESTURE_SHEET=docs/gestures.png AFEIS_GESTURE_TABLE=/tmp/table.md
TEST(GesturesTest, WritesTheSheetAndTableWhenAsked) {
  if (const char* path = std::getenv("AFEIS_GESTURE_SHEET")) {
    const cv::Mat3b sheet = gesture_sheet(128, 10);
    ASSERT_TRUE(cv::imwrite(path, sheet, {cv::IMWRITE_PNG_COMPRESSION, 9})) << path;
  }
  if (const char* path = std::getenv("AFEIS_GESTURE_TABLE")) {
    const auto& s = silhouettes();
    const auto& table = gesture_table();
    std::ofstream out(path);
    out << "| # | name | handshape | wrist (roll, pitch, yaw) | closest silhouette | IoU |\n"
        << "|---|---|---|---|---|---|\n";
    for (size_t i = 0; i < table.size(); ++i) {
      const GestureDef& g = table[i];
      char wrist[64];
      std::snprintf(wrist, sizeof wrist, "%.0f°, %.0f°, %.0f°", g.wrist.roll, g.wrist.pitch, g.wrist.yaw);
      char v[16];
      std::snprintf(v, sizeof v, "%.2f", s.closest[i].iou);
      out << "| " << i << " | `" << g.name << "` | " << g.description << " | " << wrist << " | `"
          << table[s.closest[i].b].name << "` | " << v << " |\n";
    }
    ASSERT_TRUE(out.good()) << path;
  }
}

}  // namespace
}  // namespace afeis::synth
