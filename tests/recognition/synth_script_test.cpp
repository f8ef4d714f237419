// Gesture scripts: the reader's messages, the timeline's holds and transient
// frames, hidden moments, and the shipped scripts programming what their
// comments say through the interpreter.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/core.hpp>

#include "afeis/interpreter/interpreter.hpp"
#include "afeis/synth/script.hpp"

namespace afeis::synth {
namespace {

const std::string kRoot = AFEIS_SOURCE_DIR;

Script parse_ok(const std::string& text) {
  auto s = parse_script(text, "t.script");
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return s.ok() ? s.value() : Script{};
}

std::string parse_error(const std::string& text) {
  auto s = parse_script(text, "t.script");
  EXPECT_FALSE(s.ok());
  return s.ok() ? "" : s.error().message;
}

TEST(ScriptTest, ReadsGesturesTimesDirectivesAndComments) {
  const Script s = parse_ok(
      "# a comment\n"
      "\n"
      "A            # default times\n"
      "hold 1.5\n"
      "transition 0.5\n"
      "1\n"
      "D 2 0.1\r\n"
      "- 0.7\n"
      "thumb_up 0.4\n");
  ASSERT_EQ(s.steps.size(), 5u);
  EXPECT_EQ(s.steps[0].gesture, "A");
  EXPECT_DOUBLE_EQ(s.steps[0].hold_s, kDefaultHoldSeconds);
  EXPECT_DOUBLE_EQ(s.steps[0].transition_s, kDefaultTransitionSeconds);
  EXPECT_EQ(s.steps[0].line, 3);
  EXPECT_DOUBLE_EQ(s.steps[1].hold_s, 1.5);
  EXPECT_DOUBLE_EQ(s.steps[1].transition_s, 0.5);
  EXPECT_DOUBLE_EQ(s.steps[2].hold_s, 2.0);
  EXPECT_DOUBLE_EQ(s.steps[2].transition_s, 0.1);
  EXPECT_EQ(s.steps[3].gesture_index, -1);
  EXPECT_DOUBLE_EQ(s.steps[3].hold_s, 0.7);
  EXPECT_EQ(s.steps[4].gesture_index, *gesture_index("thumb_up"));
  EXPECT_EQ(s.signals(), (std::vector<std::string>{"A", "1", "D", "thumb_up"}));
  // Holds, plus the transitions between gestures (none into or out of "-").
  EXPECT_NEAR(s.duration_s(), 0.8 + 0.3 + 1.5 + 0.5 + 2.0 + 0.7 + 0.4, 1e-9);
}

TEST(ScriptTest, ErrorsNameTheFileAndLine) {
  EXPECT_EQ(parse_error("A\n\nQ7 0.5\n"), "t.script:3: unknown gesture 'Q7'");
  EXPECT_EQ(parse_error("a\n"), "t.script:1: unknown gesture 'a'");  // names are case-sensitive
  EXPECT_EQ(parse_error("A x\n"), "t.script:1: bad hold time 'x' (seconds in (0, 60])");
  EXPECT_EQ(parse_error("A 0\n"), "t.script:1: bad hold time '0' (seconds in (0, 60])");
  EXPECT_EQ(parse_error("A 1 11\n"), "t.script:1: bad transition time '11' (seconds in [0, 10])");
  EXPECT_EQ(parse_error("B\nA 1 0.3 extra\n"),
            "t.script:2: expected 'GESTURE [HOLD [TRANSITION]]', got extra 'extra'");
  EXPECT_EQ(parse_error("hold\nA\n"), "t.script:1: expected 'hold SECONDS'");
  EXPECT_EQ(parse_error("transition -1\nA\n"), "t.script:1: bad transition time '-1' (seconds in [0, 10])");
  EXPECT_EQ(parse_error("# nothing\n- 1\n"), "t.script: no gestures");
  auto missing = read_script("/nonexistent/x.script");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "/nonexistent/x.script: cannot open: No such file or directory");
}

// A directory given as the script: named as one, not read as an empty
// script ("no gestures").
TEST(ScriptTest, ADirectoryIsNamedAsOne) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  auto script = read_script(dir);
  ASSERT_FALSE(script.ok());
  EXPECT_EQ(script.error().message, dir + ": is a directory, not a file");
}

SynthConfig small() {
  SynthConfig c;
  c.width = 160;
  c.height = 120;
  c.background_variants = 1;
  return c;
}

ScriptOptions calm(std::uint64_t seed = 1) {
  ScriptOptions o;
  o.seed = seed;
  o.hidden_probability = 0.0;
  return o;
}

// Runs of equal labels: ("A", 24), ("transition", 9), ...
std::vector<std::pair<std::string, int>> runs(const ScriptTimeline& t) {
  std::vector<std::pair<std::string, int>> out;
  for (int i = 0; i < t.frame_count(); ++i) {
    const std::string l = t.truth(i).label();
    if (out.empty() || out.back().first != l) out.emplace_back(l, 0);
    ++out.back().second;
  }
  return out;
}

TEST(ScriptTest, HoldsEachGestureForItsTimeAndMovesBetween) {
  const Script s = parse_ok("A 0.8\nB 1.0\nC 0.5 0.4\nD\n");
  const ScriptTimeline t(s, calm(), small());
  using R = std::vector<std::pair<std::string, int>>;
  // At 30 fps: 0.8 s = 24 frames, 0.3 s = 9, 1.0 s = 30, 0.5 s = 15, 0.4 s = 12.
  EXPECT_EQ(runs(t), (R{{"A", 24}, {"transition", 9}, {"B", 30}, {"transition", 9}, {"C", 15},
                        {"transition", 12}, {"D", 24}}));
  EXPECT_EQ(t.frame_count(), 24 + 9 + 30 + 9 + 15 + 12 + 24);
  EXPECT_EQ(t.truth(0).gesture_index, *gesture_index("A"));
  EXPECT_EQ(t.truth(30).step, 0);  // a transition belongs to the step it leaves
  EXPECT_EQ(t.truth(40).step, 1);
}

TEST(ScriptTest, FrameRateScalesTheFrameCounts) {
  const Script s = parse_ok("A 1.0 0.5\nB 1.0\n");
  ScriptOptions o = calm();
  o.fps = 10.0;
  const ScriptTimeline t(s, o, small());
  using R = std::vector<std::pair<std::string, int>>;
  EXPECT_EQ(runs(t), (R{{"A", 10}, {"transition", 5}, {"B", 10}}));
}

double iou(const cv::Mat1b& a, const cv::Mat1b& b) {
  const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 1.0;
}

cv::Mat1b glove_mask(const SceneRenderer& r, const FrameParams& p, FrameScratch* s) {
  cv::Mat3b img;
  EXPECT_TRUE(r.render(p, s, &img).ok());
  cv::Mat1b m;
  cv::compare(s->hand.part, 1, m, cv::CMP_EQ);
  return m;
}

// The silhouettes of the last frame of the first hold, the middle of the
// transition and the first frame of the second hold.
struct Transient {
  cv::Mat1b from, middle, to;
};

Transient transient(const std::string& text) {
  const Script s = parse_ok(text);
  ScriptOptions o = calm();
  o.sway_position = o.sway_rotation_deg = o.sway_distance = 0.0;  // only the hand changes
  const SceneRenderer r(small());
  const ScriptTimeline t(s, o, r.config());
  int last_hold = -1, first_next = -1, mid = -1;
  std::vector<int> moving;
  for (int i = 0; i < t.frame_count(); ++i) {
    const FrameTruth f = t.truth(i);
    if (f.kind == FrameTruth::Kind::kTransition) moving.push_back(i);
    if (f.kind == FrameTruth::Kind::kGesture && f.step == 0) last_hold = i;
    if (f.kind == FrameTruth::Kind::kGesture && f.step == 1 && first_next < 0) first_next = i;
  }
  EXPECT_FALSE(moving.empty());
  if (!moving.empty()) mid = moving[moving.size() / 2];
  FrameScratch scratch;
  Transient out;
  out.from = glove_mask(r, t.frame(last_hold), &scratch).clone();
  out.middle = glove_mask(r, t.frame(mid), &scratch).clone();
  out.to = glove_mask(r, t.frame(first_next), &scratch).clone();
  return out;
}

TEST(ScriptTest, TransientHandsDifferFromBothEnds) {
  // The paper's example: palm to fist.
  const Transient t = transient("palm 0.5\nfist 0.5\n");
  ASSERT_GT(cv::countNonZero(t.middle), 50);
  EXPECT_LT(iou(t.from, t.to), 0.7);  // the two ends differ, so the test can tell
  EXPECT_LT(iou(t.middle, t.from), 0.85);
  EXPECT_LT(iou(t.middle, t.to), 0.85);
  EXPECT_GT(iou(t.middle, t.from), 0.2);  // in between, not somewhere else
  EXPECT_GT(iou(t.middle, t.to), 0.2);
}

TEST(ScriptTest, ARepeatedGestureLoosensAndReforms) {
  const Transient t = transient("palm 0.5\npalm 0.5\n");
  EXPECT_GT(iou(t.from, t.to), 0.95);  // the same sign at both ends
  EXPECT_LT(iou(t.middle, t.from), 0.85);
}

TEST(ScriptTest, HiddenMomentsComeBetweenGesturesOnly) {
  const Script s = parse_ok("A\nB\nC\nD\nE\n");
  ScriptOptions o = calm();
  o.hidden_probability = 1.0;
  o.hidden_s = {0.5, 0.5};
  const SceneRenderer r(small());
  const ScriptTimeline t(s, o, r.config());
  using R = std::vector<std::pair<std::string, int>>;
  EXPECT_EQ(runs(t), (R{{"A", 24}, {"hidden", 15}, {"B", 24}, {"hidden", 15}, {"C", 24}, {"hidden", 15},
                        {"D", 24}, {"hidden", 15}, {"E", 24}}));
  // Most frames of a hidden moment show no glove (out of the frame) or a
  // glove behind dense froth; either way the hand cannot be read.
  FrameScratch scratch;
  int hidden = 0, unseen = 0;
  for (int i = 0; i < t.frame_count(); ++i) {
    if (t.truth(i).kind != FrameTruth::Kind::kHidden) continue;
    ++hidden;
    const FrameParams p = t.frame(i);
    if (p.curtain >= 0.9 || cv::countNonZero(glove_mask(r, p, &scratch)) == 0) ++unseen;
  }
  EXPECT_EQ(hidden, 60);
  EXPECT_GE(unseen, hidden / 2);
  // The same seed places them the same way; none without the probability.
  const ScriptTimeline again(s, o, r.config());
  for (int i = 0; i < t.frame_count(); ++i) EXPECT_EQ(t.frame(i).curtain, again.frame(i).curtain);
  const ScriptTimeline none(s, calm(), r.config());
  for (int i = 0; i < none.frame_count(); ++i) EXPECT_NE(none.truth(i).kind, FrameTruth::Kind::kHidden);
}

TEST(ScriptTest, ADashLowersTheHandOutOfView) {
  const Script s = parse_ok("A 0.5\n- 1.0\nB 0.5\n");
  const SceneRenderer r(small());
  const ScriptTimeline t(s, calm(), r.config());
  using R = std::vector<std::pair<std::string, int>>;
  EXPECT_EQ(runs(t), (R{{"A", 15}, {"hidden", 30}, {"B", 15}}));
  FrameScratch scratch;
  EXPECT_GT(cv::countNonZero(glove_mask(r, t.frame(5), &scratch)), 0);
  EXPECT_EQ(cv::countNonZero(glove_mask(r, t.frame(30), &scratch)), 0);  // the middle
  EXPECT_GT(cv::countNonZero(glove_mask(r, t.frame(50), &scratch)), 0);
}

TEST(ScriptTest, BodySwayMovesTheHandSlowly) {
  const Script s = parse_ok("palm 4.0\n");
  const SceneRenderer r(small());
  const ScriptTimeline t(s, calm(3), r.config());
  FrameScratch scratch;
  cv::Mat3b img;
  std::vector<cv::Point2d> centres;
  for (int i = 0; i < t.frame_count(); i += 10) {
    ASSERT_TRUE(r.render(t.frame(i), &scratch, &img).ok());
    const cv::Rect b = scratch.hand.box;
    centres.emplace_back(b.x + b.width / 2.0, b.y + b.height / 2.0);
  }
  double span = 0.0, step = 0.0;
  for (std::size_t i = 1; i < centres.size(); ++i) {
    span = std::max(span, cv::norm(centres[i] - centres[0]));
    step = std::max(step, cv::norm(centres[i] - centres[i - 1]));
  }
  EXPECT_GT(span, 2.0);          // it moves...
  EXPECT_LT(step, 0.1 * 160.0);  // ...but never jumps within a third of a second
}

// `# keymaps: DIR` and `# expect: JSON` lines of a shipped script.
struct Expectation {
  std::string keymaps;
  std::vector<std::string> expect;
  std::string signals_comment;
};

Expectation expectation(const std::string& path) {
  std::ifstream in(path);
  Expectation e;
  for (std::string line; std::getline(in, line);) {
    auto take = [&](const std::string& key, std::string* out) {
      if (line.rfind(key, 0) == 0) *out = line.substr(key.size());
    };
    std::string v;
    take("# keymaps: ", &e.keymaps);
    take("# Signals: ", &e.signals_comment);
    take("# expect: ", &v);
    if (!v.empty()) e.expect.push_back(v);
  }
  return e;
}

TEST(ScriptTest, ShippedScriptsProgramWhatTheirCommentsSay) {
  namespace ki = afeis::interpreter;
  const std::filesystem::path dir = kRoot + "/recognition/synth/scripts";
  int checked = 0;
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".script") continue;
    const std::string path = entry.path().string();
    names.push_back(entry.path().stem().string());
    SCOPED_TRACE(path);
    auto script = read_script(path);
    ASSERT_TRUE(script.ok()) << script.error().message;
    const Expectation e = expectation(path);
    ASSERT_FALSE(e.keymaps.empty()) << "no '# keymaps: DIR' line";
    ASSERT_FALSE(e.expect.empty()) << "no '# expect: JSON' line";
    auto keymaps = ki::load_keymap_set(kRoot + "/" + e.keymaps);
    ASSERT_TRUE(keymaps.ok()) << keymaps.error().message;
    ki::Interpreter interpreter(std::move(keymaps.value()));
    std::vector<std::string> got;
    for (const std::string& g : script->signals()) {
      for (const ki::Event& ev : interpreter.feed(g).events) got.push_back(ki::to_json(ev));
    }
    EXPECT_EQ(got, e.expect);
    EXPECT_FALSE(interpreter.in_statement()) << "the script ends mid-statement";
    std::string joined;
    for (const std::string& g : script->signals()) joined += (joined.empty() ? "" : " ") + g;
    EXPECT_EQ(joined, e.signals_comment) << "the '# Signals:' comment is out of date";
    ++checked;
  }
  // The worked example and the eight tasks of the paper's table.
  EXPECT_EQ(checked, 9);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names.front(), "paper_worked_example");
}

TEST(ScriptTest, TheWorkedExampleIsThePapersSignalSequence) {
  auto s = read_script(kRoot + "/recognition/synth/scripts/paper_worked_example.script");
  ASSERT_TRUE(s.ok());
  std::string joined;
  for (const std::string& g : s->signals()) joined += (joined.empty() ? "" : " ") + g;
  EXPECT_EQ(joined, "A 1 D A 1 D 1 1 D 2 D A 0 B A 3 A C 1 B");
}

}  // namespace
}  // namespace afeis::synth
