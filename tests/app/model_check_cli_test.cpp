// Checking a model before the dive, as a user runs it: afeis eval's
// per-gesture table, confused pairs and confusion picture; the keymap
// warnings of afeis eval --keymaps and afeis keymap check --model (the same
// lines from both), on the shipped model and on a weak model trained here in
// seconds, which confuses many pairs.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "run_afeis.hpp"
#include "temp_dir.hpp"

namespace {

using afeis::testing::Outcome;
using afeis::testing::run_afeis;
using afeis::testing::TempDir;

const std::string kSystem = "[system]\nBEGIN=A\nEND=B\nCALL=C\nCMD_SEP=D\nPARAM_SEP=E\n";

std::vector<std::string> lines_of(const std::string& out) {
  std::vector<std::string> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string last_line(const std::string& out) {
  const std::vector<std::string> l = lines_of(out);
  return l.empty() ? "" : l.back();
}

// The lines that start with "warning: ".
std::vector<std::string> warnings(const std::string& out) {
  std::vector<std::string> w;
  for (const std::string& l : lines_of(out)) {
    if (l.rfind("warning: ", 0) == 0) w.push_back(l);
  }
  return w;
}

// The "confused" pairs of eval's JSON line, most confused first.
struct Pair {
  std::string a, b;
  double rate = 0;
};
std::vector<Pair> confused_of(const std::string& json) {
  std::vector<Pair> out;
  const auto at = json.find("\"confused\":[");
  if (at == std::string::npos) return out;
  const std::string list = json.substr(at, json.find(']', at) - at);
  const std::regex pair(
      R"re(\{"a":"([^"]+)","b":"([^"]+)","a_as_b":\d+,"b_as_a":\d+,"samples":\d+,"rate":([0-9.e+-]+)\})re");
  for (auto it = std::sregex_iterator(list.begin(), list.end(), pair); it != std::sregex_iterator(); ++it) {
    out.push_back({(*it)[1].str(), (*it)[2].str(), std::stod((*it)[3].str())});
  }
  return out;
}

// One warning line as the docs give it.
const std::regex kWarning(
    R"(warning: (\S+) and (\S+) are confused [0-9.]+ % of the time and mean different things in slot \d+ )"
    R"(\((\S+\.ini): "\1" = [^,]+, "\2" = .+\))");

TEST(ModelCheckCliTest, EvalPrintsEveryGestureAndWritesTheConfusionPicture) {
  const TempDir dir("eval_table");
  const std::string png = dir.file("confusion.png");
  Outcome e = run_afeis("eval --data synthetic --per-class 5 --confusion " + png);
  ASSERT_EQ(e.code, 0) << e.out;
  EXPECT_NE(e.out.find("per gesture (worst first):\n  gesture      samples   correct  most common wrong answer\n"),
            std::string::npos)
      << e.out;
  // One row per gesture, 5 samples each.
  for (const char* g : {"A", "0", "fist", "thumb_left", "spread_down"}) {
    EXPECT_TRUE(std::regex_search(e.out, std::regex("\n  " + std::string(g) + " +5 +[0-9.]+ %  ")))
        << g << "\n" << e.out;
  }
  EXPECT_NE(e.out.find("most confused pairs (both ways, share of the pair's samples):\n"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("confusion matrix written to " + png), std::string::npos) << e.out;
  const cv::Mat picture = cv::imread(png);
  ASSERT_FALSE(picture.empty()) << png;
  EXPECT_GT(picture.cols, 51 * 14);  // a cell per class
  // The JSON line keeps its fields and ends as before.
  const std::string json = last_line(e.out);
  EXPECT_EQ(json.rfind("{\"per_class\":[{\"gesture\":", 0), 0u) << json;
  EXPECT_NE(json.find("\"classes\":50,\"samples\":250}"), std::string::npos) << json;
  EXPECT_NE(json.find("{\"gesture\":\"tulip\",\"samples\":5,"), std::string::npos) << json;
}

TEST(ModelCheckCliTest, BadCheckFlagsAreUsageErrors) {
  const TempDir dir("eval_flags");
  Outcome no_keymaps = run_afeis("eval --data synthetic --per-class 1 --keymaps " + dir.file("none"));
  EXPECT_EQ(no_keymaps.code, 2) << no_keymaps.out;
  EXPECT_NE(no_keymaps.out.find("--keymaps"), std::string::npos) << no_keymaps.out;
  Outcome threshold = run_afeis("eval --data synthetic --per-class 1 --confusion-threshold 101");
  EXPECT_EQ(threshold.code, 2) << threshold.out;
  EXPECT_NE(threshold.out.find("--confusion-threshold must be a number from 0 to 100"), std::string::npos)
      << threshold.out;
  Outcome png = run_afeis("eval --data synthetic --per-class 1 --confusion " + dir.file("m.xyz"));
  EXPECT_EQ(png.code, 2) << png.out;
  Outcome no_model = run_afeis("keymap check keymaps/paper --model " + dir.file("none.afm") + " --per-class 1");
  EXPECT_EQ(no_model.code, 2) << no_model.out;
  EXPECT_NE(no_model.out.find(dir.file("none.afm")), std::string::npos) << no_model.out;
}

TEST(ModelCheckCliTest, ShippedModelOnThePaperKeymaps) {
  // Few frames: any warning is a real confusion of these frames, and eval
  // (the same frames, the same code path) prints the same lines.
  const std::string frames = " --per-class 5 --seed 77";
  Outcome k = run_afeis("keymap check keymaps/paper --model models/gestures.afm" + frames);
  ASSERT_EQ(k.code, 0) << k.out;
  EXPECT_TRUE(
      std::regex_search(k.out, std::regex("model models/gestures.afm: accuracy [0-9.]+ % on 250 synthetic frames\n")))
      << k.out;
  const std::vector<std::string> w = warnings(k.out);
  EXPECT_NE(k.out.find("keymaps/paper: ok, 2 keymaps (slots 0 1); " + std::to_string(w.size()) +
                       (w.size() == 1 ? " warning" : " warnings") +
                       ": gesture pairs confused more than 1.0 % of the time with different meanings in one slot\n"),
            std::string::npos)
      << k.out;
  for (const std::string& line : w) EXPECT_TRUE(std::regex_match(line, kWarning)) << line;
  Outcome e = run_afeis("eval --data synthetic --keymaps keymaps/paper" + frames);
  ASSERT_EQ(e.code, 0) << e.out;
  EXPECT_EQ(warnings(e.out), w) << e.out;
  EXPECT_NE(last_line(e.out).find("\"conflicts\":" + std::to_string(w.size()) + ","), std::string::npos) << e.out;
}

// A model trained for one epoch on 10 frames a gesture: it confuses many
// pairs, and a keymap that gives one of them two meanings must warn.
class WeakModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("weak_model");
    model_ = dir_->file("weak.afm");
    train_ = run_afeis("train --data synthetic --per-class 10 --epochs 1 --channels 4,8,32 --seed 3 --out " + model_);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static TempDir* dir_;
  static std::string model_;
  static Outcome train_;
};
TempDir* WeakModel::dir_ = nullptr;
std::string WeakModel::model_;
Outcome WeakModel::train_;

TEST_F(WeakModel, ConfusedPairsWithDifferentMeaningsWarn) {
  ASSERT_EQ(train_.code, 0) << train_.out;
  const std::string frames = " --per-class 5 --seed 11";
  Outcome e = run_afeis("eval --model " + model_ + " --data synthetic" + frames);
  ASSERT_EQ(e.code, 0) << e.out;
  // The most confused pair of two gestures without a system meaning here.
  Pair pair;
  for (const Pair& p : confused_of(last_line(e.out))) {
    if (p.a.size() > 1 && p.b.size() > 1 && p.rate > 0.01) {  // not A-E (nor a digit)
      pair = p;
      break;
    }
  }
  ASSERT_FALSE(pair.a.empty()) << e.out;

  const TempDir keymaps("weak_keymaps");
  keymaps.write("0.ini", kSystem + "[fn]\n" + pair.a + "=FORWARD\n" + pair.b + "=BACK\n");
  const std::string check = "keymap check " + keymaps.path() + " --model " + model_ + frames;
  Outcome k = run_afeis(check);
  ASSERT_EQ(k.code, 0) << k.out;  // warnings only
  const std::string expected_start = "warning: " + pair.a + " and " + pair.b + " are confused ";
  const std::string expected_end = " of the time and mean different things in slot 0 (0.ini: \"" + pair.a +
                                   "\" = FORWARD, \"" + pair.b + "\" = BACK)";
  bool found = false;
  for (const std::string& line : warnings(k.out)) {
    EXPECT_TRUE(std::regex_match(line, kWarning)) << line;
    if (line.rfind(expected_start, 0) == 0 && line.size() > expected_end.size() &&
        line.compare(line.size() - expected_end.size(), expected_end.size(), expected_end) == 0) {
      found = true;
    }
  }
  EXPECT_TRUE(found) << expected_start << "..." << expected_end << "\n" << k.out;
  // eval --keymaps prints the same warnings.
  Outcome ek = run_afeis("eval --model " + model_ + " --data synthetic --keymaps " + keymaps.path() + frames);
  ASSERT_EQ(ek.code, 0) << ek.out;
  EXPECT_EQ(warnings(ek.out), warnings(k.out)) << ek.out;

  // --strict: a warning fails the check; above every pair's rate, none.
  EXPECT_EQ(run_afeis(check + " --strict").code, 1);
  Outcome high = run_afeis(check + " --confusion-threshold 100 --strict");
  EXPECT_EQ(high.code, 0) << high.out;
  EXPECT_TRUE(warnings(high.out).empty()) << high.out;

  // One meaning for both: this pair does not warn.
  keymaps.write("0.ini", kSystem + "[fn]\n" + pair.a + "=FORWARD\n" + pair.b + "=FORWARD\n");
  Outcome same = run_afeis(check);
  ASSERT_EQ(same.code, 0) << same.out;
  EXPECT_EQ(same.out.find("warning: " + pair.a + " and " + pair.b + " "), std::string::npos) << same.out;
}

TEST_F(WeakModel, TheModelsClassesAreTheVocabulary) {
  ASSERT_EQ(train_.code, 0) << train_.out;
  const TempDir keymaps("weak_vocabulary");
  keymaps.write("0.ini", kSystem + "[fn]\nQ7=FORWARD\n");
  Outcome k = run_afeis("keymap check " + keymaps.path() + " --model " + model_ + " --per-class 1");
  EXPECT_EQ(k.code, 1) << k.out;
  EXPECT_NE(k.out.find("unknown gesture 'Q7' in [fn]"), std::string::npos) << k.out;
}

}  // namespace
