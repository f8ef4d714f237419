// afeis train and afeis eval run as a user runs them: a small model trained
// on a small set (to test the trainer, not to reach the accuracy), evaluated,
// its errors written out; the shipped model on fresh frames.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "run_afeis.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using afeis::testing::Outcome;
using afeis::testing::run_afeis;
using afeis::testing::TempDir;

// The last line of `out`, eval's JSON summary.
std::string last_line(const std::string& out) {
  std::string s = out;
  while (!s.empty() && s.back() == '\n') s.pop_back();
  const auto nl = s.rfind('\n');
  return nl == std::string::npos ? s : s.substr(nl + 1);
}

double accuracy_of(const std::string& json) {
  const auto at = json.find("\"accuracy\":");
  if (at == std::string::npos) return -1.0;
  return std::stod(json.substr(at + 11));
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The columns of one CSV line (no quoting: the names have no commas).
std::vector<std::string> columns(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',') out.emplace_back();
    else out.back() += c;
  }
  return out;
}

// eval --errors writes one row per wrongly classified sample, as many as the
// accuracy says, each with its network input (and `source` when expected).
void expect_errors_written(const std::string& dir, double accuracy, int samples, bool with_source) {
  const std::vector<std::string> rows = lines_of(dir + "/errors.csv");
  ASSERT_FALSE(rows.empty()) << dir << "/errors.csv";
  EXPECT_EQ(rows[0], "index,true,predicted,confidence,image,source");
  const int wrong = static_cast<int>(rows.size()) - 1;
  EXPECT_NEAR(wrong, (1.0 - accuracy) * samples, 0.5);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> c = columns(rows[i]);
    ASSERT_EQ(c.size(), 6u) << rows[i];
    EXPECT_NE(c[1], c[2]) << rows[i];
    EXPECT_EQ(cv::imread(c[4], cv::IMREAD_GRAYSCALE).size(), cv::Size(256, 256)) << c[4];
    if (with_source) {
      EXPECT_TRUE(fs::exists(c[5])) << rows[i];
    }
  }
}

TEST(TrainCliTest, TrainsAndEvaluatesOnSyntheticFrames) {
  const TempDir dir("train_synth");
  const std::string model = dir.file("small.afm");
  Outcome t = run_afeis("train --data synthetic --per-class 40 --epochs 3 --reject 40 --seed 5 --out " + model);
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_TRUE(fs::exists(model));
  EXPECT_FALSE(cv::imread(model + ".curves.png").empty()) << t.out;
  EXPECT_FALSE(cv::imread(model + ".confusion.png").empty()) << t.out;

  Outcome e = run_afeis("eval --model " + model + " --data synthetic --per-class 10 --errors " + dir.file("errors"));
  ASSERT_EQ(e.code, 0) << e.out;
  const std::string json = last_line(e.out);
  EXPECT_NE(json.find("\"classes\":50,\"samples\":500}"), std::string::npos) << json;
  const double acc = accuracy_of(json);
  // Three epochs on 40 frames a gesture learn something (chance is 2 %).
  EXPECT_GT(acc, 0.1) << e.out;
  EXPECT_LT(acc, 1.0) << e.out;
  expect_errors_written(dir.file("errors"), acc, 500, /*with_source=*/true);
}

TEST(TrainCliTest, TrainsAndEvaluatesOnAnImageFolder) {
  const TempDir dir("train_folder");
  const std::string frames = dir.file("frames");
  Outcome d = run_afeis("synth dataset --out " + frames + " --per-class 6 --seed 9");
  ASSERT_EQ(d.code, 0) << d.out;
  const std::string model = dir.file("folder.afm");
  Outcome t = run_afeis("train --data " + frames + " --epochs 2 --validation 0.2 --out " + model);
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_NE(t.out.find("reading 300 images of " + frames), std::string::npos) << t.out;
  Outcome e = run_afeis("eval --model " + model + " --data " + frames + " --errors " + dir.file("errors"));
  ASSERT_EQ(e.code, 0) << e.out;
  const std::string json = last_line(e.out);
  EXPECT_NE(json.find("\"classes\":50,\"samples\":300}"), std::string::npos) << json;
  // The rows name the image files the errors came from.
  expect_errors_written(dir.file("errors"), accuracy_of(json), 300, /*with_source=*/true);
}

// --mirror: a left-hand model from the synthetic (right-hand) diver. The
// file says so (format version 2, docs/recognition.md); eval names the
// model's hand and warns when the data is the other hand's.
TEST(TrainCliTest, MirrorTrainsALeftHandModelThatEvalMeasuresOnMirroredFrames) {
  const TempDir dir("train_mirror");
  const std::string model = dir.file("left.afm");
  Outcome t = run_afeis("train --data synthetic --per-class 8 --epochs 1 --seed 5 --mirror --out " + model);
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_NE(t.out.find("mirrored left-right as left-hand data"), std::string::npos) << t.out;
  std::ifstream f(model, std::ios::binary);
  char head[12] = {};
  ASSERT_TRUE(f.read(head, sizeof head));
  EXPECT_EQ(std::string(head, 8), "AFEISCNN");
  EXPECT_EQ(head[8], 2) << "a left-hand model is format version 2";

  Outcome e = run_afeis("eval --model " + model + " --data synthetic --per-class 2 --mirror");
  ASSERT_EQ(e.code, 0) << e.out;
  EXPECT_NE(e.out.find("model " + model + " (left hand)"), std::string::npos) << e.out;
  EXPECT_EQ(e.out.find("warning"), std::string::npos) << e.out;
  EXPECT_NE(last_line(e.out).find("\"classes\":50,\"samples\":100}"), std::string::npos) << e.out;
  Outcome unmirrored = run_afeis("eval --model " + model + " --data synthetic --per-class 1");
  ASSERT_EQ(unmirrored.code, 0) << unmirrored.out;
  EXPECT_NE(unmirrored.out.find("warning: a left-hand model on right-hand data"), std::string::npos)
      << unmirrored.out;
}

TEST(TrainCliTest, ShippedModelNamesFreshFrames) {
  // 1 000 frames of a seed training never used; the shipped model scores
  // 99.6 % or more on 10 000 (README), so 98 % leaves room for chance only.
  Outcome e = run_afeis("eval --data synthetic --per-class 20 --seed 4242");
  ASSERT_EQ(e.code, 0) << e.out;
  EXPECT_GE(accuracy_of(last_line(e.out)), 0.98) << e.out;
}

TEST(TrainCliTest, BadModelOrDataIsNamed) {
  const TempDir dir("train_bad");
  Outcome no_model = run_afeis("eval --model " + dir.file("none.afm") + " --data synthetic --per-class 1");
  EXPECT_EQ(no_model.code, 1) << no_model.out;
  EXPECT_NE(no_model.out.find(dir.file("none.afm")), std::string::npos) << no_model.out;
  dir.write("junk.afm", "not a model");
  Outcome junk = run_afeis("eval --model " + dir.file("junk.afm") + " --data synthetic --per-class 1");
  EXPECT_EQ(junk.code, 1) << junk.out;
  EXPECT_NE(junk.out.find(dir.file("junk.afm")), std::string::npos) << junk.out;
  Outcome no_data = run_afeis("train --data " + dir.file("nowhere") + " --out " + dir.file("m.afm"));
  EXPECT_EQ(no_data.code, 1) << no_data.out;
  EXPECT_NE(no_data.out.find(dir.file("nowhere")), std::string::npos) << no_data.out;
  Outcome no_out = run_afeis("train --data synthetic");
  EXPECT_EQ(no_out.code, 2) << no_out.out;
  EXPECT_NE(no_out.out.find("--out"), std::string::npos) << no_out.out;
}

}  // namespace
