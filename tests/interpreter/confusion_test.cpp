// Tests for the confusion analysis: per-gesture accuracy, symmetric pairs,
// and the pairs a keymap set gives different meanings (meanings differ, are
// the same, one is empty or unnamed, the pair lives in different slots), on
// hand-made matrices and keymap sets read from a temporary directory.
#include "afeis/interpreter/confusion.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "temp_dir.hpp"

namespace afeis::interpreter {
namespace {

using afeis::testing::TempDir;

const std::string kSystem = "[system]\nBEGIN=A\nEND=B\nCALL=C\nCMD_SEP=D\nPARAM_SEP=E\n";

// names.size() classes, `per_class` samples each, all correct but `wrong`:
// {truth, answer, count} moved from the diagonal.
struct Wrong {
  int truth, answer;
  std::int64_t count;
};
ConfusionMatrix matrix(const std::vector<std::string>& names, std::int64_t per_class, const std::vector<Wrong>& wrong,
                       int reject = -1) {
  ConfusionMatrix m;
  m.names = names;
  m.reject = reject;
  const std::size_t k = names.size();
  m.counts.assign(k * k, 0);
  for (std::size_t i = 0; i < k; ++i) m.counts[i * k + i] = static_cast<int>(i) == reject ? 0 : per_class;
  for (const Wrong& w : wrong) {
    m.counts[static_cast<std::size_t>(w.truth) * k + static_cast<std::size_t>(w.truth)] -= w.count;
    m.counts[static_cast<std::size_t>(w.truth) * k + static_cast<std::size_t>(w.answer)] += w.count;
  }
  return m;
}

KeymapSet read_set(const TempDir& dir) {
  std::vector<Diagnostic> problems;
  KeymapSet set = read_keymap_set(dir.path(), nullptr, &problems);
  for (const Diagnostic& d : problems) ADD_FAILURE() << d.str();
  return set;
}

std::vector<std::string> lines(const std::vector<KeymapConflict>& c) {
  std::vector<std::string> out;
  for (const KeymapConflict& x : c) out.push_back(x.str());
  return out;
}

TEST(ConfusionTest, PerClassCountsAndTheMostCommonWrongAnswer) {
  const ConfusionMatrix m = matrix({"A", "B", "C", "unknown"}, 100, {{0, 1, 3}, {0, 2, 5}, {1, 3, 2}}, 3);
  const std::vector<ClassAccuracy> c = per_class(m);
  ASSERT_EQ(c.size(), 3u);  // the reject class has no samples
  EXPECT_EQ(c[0].gesture, "A");
  EXPECT_EQ(c[0].samples, 100);
  EXPECT_EQ(c[0].correct, 92);
  EXPECT_DOUBLE_EQ(c[0].correct_share(), 0.92);
  EXPECT_EQ(c[0].wrong, "C");
  EXPECT_EQ(c[0].wrong_count, 5);
  EXPECT_EQ(c[1].wrong, "unknown");  // answering unknown is an error of B
  EXPECT_EQ(c[2].wrong, "");
  EXPECT_EQ(c[2].wrong_count, 0);
}

TEST(ConfusionTest, PairsAreSymmetricAndLeaveTheRejectClassOut) {
  // A->B 3 and B->A 1: one pair, 4 of A's and B's 200 samples; B->unknown is no pair.
  const ConfusionMatrix m = matrix({"A", "B", "C", "unknown"}, 100, {{0, 1, 3}, {1, 0, 1}, {2, 0, 1}, {1, 3, 9}}, 3);
  const std::vector<ConfusedPair> p = confused_pairs(m);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].a, "A");
  EXPECT_EQ(p[0].b, "B");
  EXPECT_EQ(p[0].a_as_b, 3);
  EXPECT_EQ(p[0].b_as_a, 1);
  EXPECT_EQ(p[0].samples, 200);
  EXPECT_DOUBLE_EQ(p[0].rate(), 0.02);
  // C->A once: C is the one mistaken, so it comes first.
  EXPECT_EQ(p[1].a, "C");
  EXPECT_EQ(p[1].b, "A");
  EXPECT_DOUBLE_EQ(p[1].rate(), 0.005);
}

TEST(ConfusionTest, PercentKeepsSmallSharesReadable) {
  EXPECT_EQ(percent(0.021), "2.1 %");
  EXPECT_EQ(percent(0.0025), "0.25 %");
  EXPECT_EQ(percent(1.0), "100.0 %");
}

TEST(ConfusionTest, DifferentMeaningsInOneSlotWarn) {
  const TempDir dir("confusion_differ");
  dir.write("0.ini", kSystem + "[fn]\n0=FORWARD\n[param]\n0=0\n1=1\nok=\n");
  // ok -> D (CMD_SEP) 2.1 % of the time... as in the issue; D <-> 0 too.
  const ConfusionMatrix m = matrix({"ok", "D", "0", "1"}, 1000, {{0, 1, 42}, {1, 2, 30}, {2, 3, 24}});
  const std::vector<std::string> w = lines(keymap_conflicts(m, read_set(dir), 0.01));
  // ok is named with an empty value: no conflict. D is CMD_SEP, 0 FORWARD and
  // digit 0: 1.5 %. 0 and 1 are both digits, but different ones: 1.2 %.
  ASSERT_EQ(w.size(), 2u) << ::testing::PrintToString(w);
  EXPECT_EQ(w[0],
            "warning: D and 0 are confused 1.5 % of the time and mean different things in slot 0 "
            "(0.ini: \"D\" = CMD_SEP, \"0\" = FORWARD / digit 0)");
  EXPECT_EQ(w[1],
            "warning: 0 and 1 are confused 1.2 % of the time and mean different things in slot 0 "
            "(0.ini: \"0\" = FORWARD / digit 0, \"1\" = digit 1)");
}

TEST(ConfusionTest, TheIssuesExample) {
  const TempDir dir("confusion_issue");
  dir.write("0-main.ini", "[system]\nBEGIN=A\nEND=B\nCALL=C\nCMD_SEP=ok\nPARAM_SEP=E\n[param]\n0=0\n");
  const ConfusionMatrix m = matrix({"ok", "0"}, 1000, {{0, 1, 30}, {1, 0, 12}});
  const std::vector<std::string> w = lines(keymap_conflicts(m, read_set(dir), 0.01));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0],
            "warning: ok and 0 are confused 2.1 % of the time and mean different things in slot 0 "
            "(0-main.ini: \"ok\" = CMD_SEP, \"0\" = digit 0)");
}

TEST(ConfusionTest, TheSameMeaningDoesNotWarn) {
  const TempDir dir("confusion_same");
  // Two gestures for one digit, and a pair with the same command and digit.
  dir.write("0.ini", kSystem + "[fn]\n0=FORWARD\no=FORWARD\n[param]\nzero=0\nnil=0\n0=0\no=0\n");
  const ConfusionMatrix m = matrix({"zero", "nil", "0", "o"}, 100, {{0, 1, 50}, {2, 3, 50}});
  EXPECT_TRUE(keymap_conflicts(m, read_set(dir), 0.01).empty());
}

TEST(ConfusionTest, AnEmptyOrUnnamedGestureDoesNotWarn) {
  const TempDir dir("confusion_empty");
  // fist is named empty, spread not named at all.
  dir.write("0.ini", kSystem + "[fn]\nfist=\n[param]\n0=0\n");
  const ConfusionMatrix m = matrix({"0", "fist", "spread"}, 100, {{0, 1, 40}, {0, 2, 40}});
  EXPECT_TRUE(keymap_conflicts(m, read_set(dir), 0.01).empty());
}

TEST(ConfusionTest, EachSlotIsReadOnItsOwn) {
  const TempDir dir("confusion_slots");
  // Slot 0: up means UP, down nothing; slot 1: down means DOWN, up nothing;
  // slot 2 gives them different commands: only slot 2 warns.
  dir.write("0.ini", kSystem + "[fn]\nup=UP\n");
  dir.write("1.ini", kSystem + "[fn]\ndown=DOWN\n");
  dir.write("2-both.ini", kSystem + "[fn]\nup=UP\ndown=DOWN\n");
  const ConfusionMatrix m = matrix({"up", "down"}, 100, {{0, 1, 10}});
  const std::vector<KeymapConflict> c = keymap_conflicts(m, read_set(dir), 0.01);
  ASSERT_EQ(c.size(), 1u) << ::testing::PrintToString(lines(c));
  EXPECT_EQ(c[0].slot, 2);
  EXPECT_EQ(c[0].file, "2-both.ini");
  EXPECT_EQ(c[0].meaning_a, "UP");
  EXPECT_EQ(c[0].meaning_b, "DOWN");
}

TEST(ConfusionTest, OnlyPairsAboveTheThresholdWarn) {
  const TempDir dir("confusion_threshold");
  dir.write("0.ini", kSystem + "[param]\n0=0\n1=1\n");
  // 2 of 200: exactly 1 %, not more than it.
  const ConfusionMatrix m = matrix({"0", "1"}, 100, {{0, 1, 2}});
  EXPECT_TRUE(keymap_conflicts(m, read_set(dir), 0.01).empty());
  EXPECT_EQ(keymap_conflicts(m, read_set(dir), 0.005).size(), 1u);
  EXPECT_EQ(keymap_conflicts(m, read_set(dir), 0.0).size(), 1u);
}

}  // namespace
}  // namespace afeis::interpreter
