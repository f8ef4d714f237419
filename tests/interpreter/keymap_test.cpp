// Tests for the keymap reader: the paper's figure, every problem the checker
// reports (with its line), the allowed sharings, and the shipped keymap sets.
#include "afeis/interpreter/keymap.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>
#include <string>
#include <vector>

#include "eventually.hpp"
#include "temp_dir.hpp"

namespace afeis::interpreter {
namespace {

namespace fs = std::filesystem;
using afeis::testing::TempDir;

const std::string kSource = AFEIS_SOURCE_DIR;

// The five required symbols on A to E, as in the paper.
const std::string kSystem =
    "[system]\n"   // 1
    "BEGIN=A\n"    // 2
    "END=B\n"      // 3
    "CALL=C\n"     // 4
    "CMD_SEP=D\n"  // 5
    "PARAM_SEP=E\n";  // 6

std::vector<std::string> messages(const std::vector<Diagnostic>& d) {
  std::vector<std::string> out;
  for (const Diagnostic& x : d) out.push_back(x.str());
  return out;
}

// Parses `text` as k.ini and returns its problems as strings.
std::vector<std::string> problems_of(const std::string& text, Keymap* out = nullptr) {
  std::vector<Diagnostic> d;
  Keymap km = parse_keymap(text, "k.ini", 0, &d);
  if (out) *out = km;
  return messages(d);
}

std::vector<std::string> shipped_vocabulary() {
  auto v = read_vocabulary(kSource + "/keymaps/vocabulary.txt");
  EXPECT_TRUE(v.ok()) << (v.ok() ? "" : v.error().message);
  return v.ok() ? v.value() : std::vector<std::string>{};
}

// ---- names and formatting ----------------------------------------------

TEST(KeymapTest, SystemSymbolNamesRoundTripCaseInsensitively) {
  for (int i = 0; i < kSystemSymbolCount; ++i) {
    const auto s = static_cast<SystemSymbol>(i);
    EXPECT_EQ(system_symbol_from_string(to_string(s)), s);
  }
  EXPECT_EQ(system_symbol_from_string("cmd_sep"), SystemSymbol::kCmdSep);
  EXPECT_EQ(system_symbol_from_string("Param_Sep"), SystemSymbol::kParamSep);
  EXPECT_STREQ(to_string(SystemSymbol::kUndo), "UNDO");
  EXPECT_FALSE(system_symbol_from_string("LOOP").has_value());
  EXPECT_FALSE(system_symbol_from_string("").has_value());
}

TEST(KeymapTest, DiagnosticPrintsFileLineMessageOrFileMessageForLineZero) {
  EXPECT_EQ((Diagnostic{"keymaps/paper/0.ini", 12, "bad"}).str(), "keymaps/paper/0.ini:12: bad");
  EXPECT_EQ((Diagnostic{"keymaps/paper/0.ini", 0, "bad"}).str(), "keymaps/paper/0.ini: bad");
}

TEST(KeymapTest, SlotOfFileName) {
  EXPECT_EQ(slot_of_file_name("0.ini"), 0);
  EXPECT_EQ(slot_of_file_name("1.ini"), 1);
  EXPECT_EQ(slot_of_file_name("03.ini"), 3);
  EXPECT_EQ(slot_of_file_name("12-lights.ini"), 12);
  EXPECT_EQ(slot_of_file_name("2-a-b.ini"), 2);
  EXPECT_FALSE(slot_of_file_name("lights.ini"));
  EXPECT_FALSE(slot_of_file_name("1x.ini"));
  EXPECT_FALSE(slot_of_file_name("-1.ini"));
  EXPECT_FALSE(slot_of_file_name(".ini"));
  EXPECT_FALSE(slot_of_file_name("1.txt"));
  EXPECT_FALSE(slot_of_file_name("1.ini.bak"));
  EXPECT_FALSE(slot_of_file_name("99999999999999999999.ini"));
}

// ---- the paper's figure ------------------------------------------------

void expect_paper_system(const Keymap& km) {
  EXPECT_EQ(km.gesture_for(SystemSymbol::kBegin), "A");
  EXPECT_EQ(km.gesture_for(SystemSymbol::kEnd), "B");
  EXPECT_EQ(km.gesture_for(SystemSymbol::kCall), "C");
  EXPECT_EQ(km.gesture_for(SystemSymbol::kCmdSep), "D");
  EXPECT_EQ(km.gesture_for(SystemSymbol::kParamSep), "E");
  for (int i = static_cast<int>(SystemSymbol::kDo); i < kSystemSymbolCount; ++i) {
    EXPECT_EQ(km.system[i], "") << to_string(static_cast<SystemSymbol>(i));
  }
  const char* letters[] = {"A", "B", "C", "D", "E"};
  for (int i = 0; i < 5; ++i) {
    const GestureMeaning* m = km.find(letters[i]);
    ASSERT_NE(m, nullptr) << letters[i];
    EXPECT_EQ(m->system, 1u << i) << letters[i];
    EXPECT_FALSE(m->fn);
    EXPECT_FALSE(m->param);
  }
  for (int d = 0; d <= 3; ++d) {
    const GestureMeaning* m = km.find(std::to_string(d));
    ASSERT_NE(m, nullptr) << d;
    EXPECT_EQ(m->system, 0u);
    ASSERT_TRUE(m->param) << d;
    EXPECT_TRUE(m->param->is_digit);
    EXPECT_EQ(m->param->digit, d);
  }
  EXPECT_EQ(km.gestures.size(), 9u);  // A-E and 0-3
  EXPECT_EQ(km.find("4"), nullptr);
}

TEST(KeymapTest, PaperFigureParsesToItsMeanings) {
  std::vector<Diagnostic> d;
  const KeymapSet set = read_keymap_set(kSource + "/keymaps/paper", nullptr, &d);
  EXPECT_TRUE(d.empty()) << ::testing::PrintToString(messages(d));
  ASSERT_EQ(set.slots.size(), 2u);

  const Keymap* left = set.slot(0);
  ASSERT_NE(left, nullptr);
  EXPECT_EQ(left->slot, 0);
  EXPECT_EQ(left->path, kSource + "/keymaps/paper/0.ini");
  expect_paper_system(*left);
  EXPECT_EQ(left->find("0")->fn, "FORWARD");
  EXPECT_EQ(left->find("1")->fn, "LEFT");
  EXPECT_EQ(left->find("2")->fn, "RIGHT");
  EXPECT_FALSE(left->find("3")->fn);

  const Keymap* right = set.slot(1);
  ASSERT_NE(right, nullptr);
  EXPECT_EQ(right->slot, 1);
  expect_paper_system(*right);
  EXPECT_EQ(right->find("0")->fn, "UP");
  EXPECT_EQ(right->find("1")->fn, "DOWN");
  EXPECT_EQ(right->find("2")->fn, "SNAPSHOT");
  EXPECT_FALSE(right->find("3")->fn);

  EXPECT_EQ(set.slot(2), nullptr);
  EXPECT_EQ(set.known_gestures,
            (std::set<std::string>{"A", "B", "C", "D", "E", "0", "1", "2", "3"}));
  EXPECT_TRUE(set.knows("E"));
  EXPECT_FALSE(set.knows("4"));
}

// ---- format ------------------------------------------------------------

TEST(KeymapTest, ToleratesCommentsWhitespaceCrlfBomAndSectionCase) {
  const std::string text =
      "\xEF\xBB\xBF; a comment\r\n"
      "# another\r\n"
      "  [ SYSTEM ]  ; trailing comment\r\n"
      "\tbegin = A\t\r\n"
      "End=B#comment without a space\r\n"
      "call=C\r\n"
      "Cmd_Sep = D\r\n"
      "PARAM_SEP=E\r\n"
      "DO=  ; =BEGIN by default\r\n"
      "\r\n"
      "[Fn]\r\n"
      "   0   =   FORWARD   \r\n"
      "[PARAM]\r\n"
      "0=0\r\n"
      "fist = LOC1 ; a named value\r\n";
  Keymap km;
  EXPECT_EQ(problems_of(text, &km), std::vector<std::string>{});
  EXPECT_EQ(km.gesture_for(SystemSymbol::kBegin), "A");
  EXPECT_EQ(km.gesture_for(SystemSymbol::kEnd), "B");
  EXPECT_EQ(km.gesture_for(SystemSymbol::kCmdSep), "D");
  EXPECT_EQ(km.gesture_for(SystemSymbol::kDo), "");
  ASSERT_NE(km.find("0"), nullptr);
  EXPECT_EQ(km.find("0")->fn, "FORWARD");
  ASSERT_NE(km.find("fist"), nullptr);
  ASSERT_TRUE(km.find("fist")->param);
  EXPECT_FALSE(km.find("fist")->param->is_digit);
  EXPECT_EQ(km.find("fist")->param->name, "LOC1");
}

TEST(KeymapTest, EmptyValueMeansKnownButUndefined) {
  Keymap km;
  EXPECT_EQ(problems_of(kSystem + "[fn]\nfist=\n[param]\nok=\n", &km), std::vector<std::string>{});
  ASSERT_NE(km.find("fist"), nullptr);
  EXPECT_TRUE(km.find("fist")->empty());
  ASSERT_NE(km.find("ok"), nullptr);
  EXPECT_TRUE(km.find("ok")->empty());
  EXPECT_EQ(km.find("palm"), nullptr);
}

TEST(KeymapTest, GestureMayHaveBothFnAndParamMeaning) {
  Keymap km;
  EXPECT_EQ(problems_of(kSystem + "[fn]\n0=UP\n[param]\n0=0\n", &km), std::vector<std::string>{});
  const GestureMeaning* m = km.find("0");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->fn, "UP");
  ASSERT_TRUE(m->param);
  EXPECT_EQ(m->param->digit, 0);
}

TEST(KeymapTest, SeveralGesturesMayShareAMeaning) {
  EXPECT_EQ(problems_of(kSystem + "[fn]\n0=UP\n1=UP\n[param]\n2=LOC1\n3=LOC1\n"),
            std::vector<std::string>{});
}

TEST(KeymapTest, OptionalSystemSymbolsAreBound) {
  Keymap km;
  EXPECT_EQ(problems_of(kSystem +
                            "NEG=n\nDOT=dot\nADD=add\nSUB=sub\nMUL=mul\nDIV=div\n"
                            "ABORT=palm\nUNDO=claw\nDO=do\nDEF=def\nSET=set\n",
                        &km),
            std::vector<std::string>{});
  EXPECT_EQ(km.gesture_for(SystemSymbol::kNeg), "n");
  EXPECT_EQ(km.gesture_for(SystemSymbol::kAbort), "palm");
  EXPECT_EQ(km.gesture_for(SystemSymbol::kUndo), "claw");
  EXPECT_EQ(km.gesture_for(SystemSymbol::kSet), "set");
  EXPECT_TRUE(km.find("palm")->has(SystemSymbol::kAbort));
  EXPECT_FALSE(km.find("palm")->has(SystemSymbol::kUndo));
}

TEST(KeymapTest, DescribeJoinsSymbolsCommandAndParamInThatOrder) {
  Keymap km;
  EXPECT_EQ(problems_of(kSystem + "DO=A\nSET=A\nNEG=sub\nSUB=sub\n[fn]\n0=UP\nfist=\n[param]\n0=3\n1=LOC1\n", &km),
            std::vector<std::string>{});
  EXPECT_EQ(describe(*km.find("A")), "BEGIN / DO / SET");
  EXPECT_EQ(describe(*km.find("D")), "CMD_SEP");
  EXPECT_EQ(describe(*km.find("sub")), "NEG / SUB");
  EXPECT_EQ(describe(*km.find("0")), "UP / digit 3");
  EXPECT_EQ(describe(*km.find("1")), "LOC1");
  EXPECT_EQ(describe(*km.find("fist")), "") << "named with an empty value: known, no meaning";
  EXPECT_EQ(describe(GestureMeaning{}), "");
}

// ---- problems, one by one ----------------------------------------------

TEST(KeymapTest, ReportsLineThatIsNotSectionOrKeyValue) {
  EXPECT_EQ(problems_of(kSystem + "FORWARD\n[fn\n=X\n"),
            (std::vector<std::string>{
                "k.ini:7: expected [section] or key=value, got 'FORWARD'",
                "k.ini:8: expected [section] or key=value, got '[fn'",
                "k.ini:9: missing key before '=' in '=X'",
            }));
}

TEST(KeymapTest, ReportsUnknownSectionOnceAndSkipsItsKeys) {
  EXPECT_EQ(problems_of(kSystem + "[lights]\nfist=ON\nok=OFF\n[fn]\n0=UP\n"),
            (std::vector<std::string>{
                "k.ini:7: unknown section [lights] (expected [system], [fn] or [param])"}));
}

TEST(KeymapTest, ReportsKeyBeforeAnySection) {
  EXPECT_EQ(problems_of("0=UP\n" + kSystem),
            (std::vector<std::string>{"k.ini:1: '0=UP' comes before any [section]"}));
}

TEST(KeymapTest, ReportsUnknownSystemKey) {
  const auto p = problems_of(kSystem + "LOOP=F\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("k.ini:7: unknown [system] key 'LOOP'", 0), 0u) << p[0];
}

TEST(KeymapTest, ReportsSystemKeyGivenTwice) {
  Keymap km;
  EXPECT_EQ(problems_of(kSystem + "begin=F\n", &km),
            (std::vector<std::string>{"k.ini:7: [system] key BEGIN given twice (first at line 2)"}));
  EXPECT_EQ(km.gesture_for(SystemSymbol::kBegin), "A");  // the first one stands
}

TEST(KeymapTest, ReportsGestureDefinedTwiceWithBothLines) {
  Keymap km;
  EXPECT_EQ(problems_of(kSystem +
                            "[fn]\n"      // 7
                            "0=UP\n"      // 8
                            "1=DOWN\n"    // 9
                            "0=LEFT\n"    // 10
                            "[param]\n"   // 11
                            "0=0\n"       // 12
                            "0=\n",       // 13
                        &km),
            (std::vector<std::string>{
                "k.ini:10: gesture '0' is defined twice in [fn] (first at line 8)",
                "k.ini:13: gesture '0' is defined twice in [param] (first at line 12)",
            }));
  EXPECT_EQ(km.find("0")->fn, "UP");
}

TEST(KeymapTest, ReportsMissingRequiredSymbolForTheWholeFile) {
  EXPECT_EQ(problems_of("[system]\nBEGIN=A\nEND=B\nCMD_SEP=D\n"),
            (std::vector<std::string>{
                "k.ini: required [system] key CALL is missing",
                "k.ini: required [system] key PARAM_SEP is missing",
            }));
  EXPECT_EQ(problems_of(""), (std::vector<std::string>{
                                 "k.ini: required [system] key BEGIN is missing",
                                 "k.ini: required [system] key END is missing",
                                 "k.ini: required [system] key CALL is missing",
                                 "k.ini: required [system] key CMD_SEP is missing",
                                 "k.ini: required [system] key PARAM_SEP is missing",
                             }));
}

TEST(KeymapTest, ReportsEmptyRequiredSymbolAtItsLine) {
  EXPECT_EQ(problems_of("[system]\nBEGIN=A\nEND=  ; none\nCALL=C\nCMD_SEP=D\nPARAM_SEP=E\n"),
            (std::vector<std::string>{"k.ini:3: required [system] key END is empty"}));
}

TEST(KeymapTest, ReportsGestureBoundToTwoSystemSymbols) {
  EXPECT_EQ(problems_of(kSystem + "ABORT=B\nUNDO=x\nADD=x\nDO=B\n"),
            (std::vector<std::string>{
                "k.ini:7: gesture 'B' is bound to both END (line 3) and ABORT",
                "k.ini:9: gesture 'x' is bound to both UNDO (line 8) and ADD",
                "k.ini:10: gesture 'B' is bound to both END (line 3) and DO",
            }));
  EXPECT_EQ(problems_of("[system]\nBEGIN=A\nEND=A\nCALL=A\nCMD_SEP=D\nPARAM_SEP=E\n"),
            (std::vector<std::string>{
                "k.ini:3: gesture 'A' is bound to both BEGIN (line 2) and END",
                "k.ini:4: gesture 'A' is bound to both BEGIN (line 2) and CALL",
            }));
}

TEST(KeymapTest, AcceptsAllowedSharings) {
  Keymap km;
  // DO, DEF, SET on BEGIN's gesture.
  EXPECT_EQ(problems_of(kSystem + "DO=A\nDEF=A\nSET=A\n", &km), std::vector<std::string>{});
  EXPECT_TRUE(km.find("A")->has(SystemSymbol::kBegin));
  EXPECT_TRUE(km.find("A")->has(SystemSymbol::kDo));
  EXPECT_TRUE(km.find("A")->has(SystemSymbol::kDef));
  EXPECT_TRUE(km.find("A")->has(SystemSymbol::kSet));
  EXPECT_EQ(km.gesture_for(SystemSymbol::kDef), "A");
  // DO, DEF, SET sharing a gesture of their own.
  EXPECT_EQ(problems_of(kSystem + "DO=F\nDEF=F\nSET=F\n"), std::vector<std::string>{});
  // NEG on SUB's gesture, either order.
  EXPECT_EQ(problems_of(kSystem + "SUB=m\nNEG=m\n", &km), std::vector<std::string>{});
  EXPECT_TRUE(km.find("m")->has(SystemSymbol::kSub));
  EXPECT_TRUE(km.find("m")->has(SystemSymbol::kNeg));
  EXPECT_EQ(problems_of(kSystem + "NEG=m\nSUB=m\n"), std::vector<std::string>{});
}

TEST(KeymapTest, RejectsOtherSharingsOfBeginAndMinus) {
  EXPECT_EQ(problems_of(kSystem + "NEG=m\nADD=m\n"),
            (std::vector<std::string>{"k.ini:8: gesture 'm' is bound to both NEG (line 7) and ADD"}));
  EXPECT_EQ(problems_of(kSystem + "SUB=A\n"),
            (std::vector<std::string>{"k.ini:7: gesture 'A' is bound to both BEGIN (line 2) and SUB"}));
  EXPECT_EQ(problems_of(kSystem + "DEF=C\n"),
            (std::vector<std::string>{"k.ini:7: gesture 'C' is bound to both CALL (line 4) and DEF"}));
}

TEST(KeymapTest, ReportsSystemGestureWithFnOrParamMeaning) {
  EXPECT_EQ(problems_of("[fn]\n"       // 1
                        "A=UP\n"       // 2
                        "B=\n"         // 3: empty is fine
                        "[param]\n"    // 4
                        "E=LOC1\n" +   // 5
                        kSystem),      // 6-11
            (std::vector<std::string>{
                "k.ini:2: gesture 'A' is BEGIN in [system]; it cannot also have a [fn] meaning",
                "k.ini:5: gesture 'E' is PARAM_SEP in [system]; it cannot also have a [param] "
                "meaning",
            }));
}

TEST(KeymapTest, ReportsFnValueThatIsNotACommandName) {
  Keymap km;
  EXPECT_EQ(problems_of(kSystem + "[fn]\n0=1UP\n1=GO-ON\n2=_ok_2\n", &km),
            (std::vector<std::string>{
                "k.ini:8: a [fn] value is a command name ([A-Za-z_][A-Za-z0-9_]*), not '1UP'",
                "k.ini:9: a [fn] value is a command name ([A-Za-z_][A-Za-z0-9_]*), not 'GO-ON'",
            }));
  EXPECT_EQ(km.find("2")->fn, "_ok_2");
  ASSERT_NE(km.find("0"), nullptr);  // still a known gesture
  EXPECT_FALSE(km.find("0")->fn);
}

TEST(KeymapTest, ReportsParamValueThatIsNeitherDigitNorName) {
  EXPECT_EQ(problems_of(kSystem + "[param]\n0=10\n1=-1\n2=2.5\n3=LOC_3\n4=9\n"),
            (std::vector<std::string>{
                "k.ini:8: a [param] value is one digit 0-9 or a name, not '10'",
                "k.ini:9: a [param] value is one digit 0-9 or a name, not '-1'",
                "k.ini:10: a [param] value is one digit 0-9 or a name, not '2.5'",
            }));
}

TEST(KeymapTest, ReportsGestureNameWithForbiddenCharacters) {
  EXPECT_EQ(problems_of(kSystem +
                            "ABORT=x=y\n"     // 7
                            "UNDO=[u]\n"      // 8
                            "[fn]\n"          // 9
                            "two words=UP\n"  // 10
                            "a[b=DOWN\n"      // 11
                            "c]=LEFT\n"),     // 12
            (std::vector<std::string>{
                "k.ini:7: gesture name 'x=y' must not contain white space, '=', '[' or ']'",
                "k.ini:8: gesture name '[u]' must not contain white space, '=', '[' or ']'",
                "k.ini:10: gesture name 'two words' must not contain white space, '=', '[' or ']'",
                "k.ini:11: gesture name 'a[b' must not contain white space, '=', '[' or ']'",
                "k.ini:12: gesture name 'c]' must not contain white space, '=', '[' or ']'",
            }));
}

TEST(KeymapTest, ReportsEveryProblemInOneFileInLineOrder) {
  Keymap km;
  const auto p = problems_of(
      "0=UP\n"           // 1: before any section
      "[system]\n"       // 2
      "BEGIN=A\n"        // 3
      "END=A\n"          // 4: A twice
      "CMD_SEP=D\n"      // 5
      "PARAM_SEP=E\n"    // 6
      "JUMP=J\n"         // 7: unknown key
      "[fn]\n"           // 8
      "1=UP\n"           // 9
      "1=DOWN\n"         // 10: defined twice
      "D=LEFT\n"         // 11: D is CMD_SEP
      "nonsense\n"       // 12
      "[param]\n"        // 13
      "2=22\n"           // 14
      "[extra]\n",       // 15
      &km);
  EXPECT_EQ(p, (std::vector<std::string>{
                   "k.ini: required [system] key CALL is missing",
                   "k.ini:1: '0=UP' comes before any [section]",
                   "k.ini:4: gesture 'A' is bound to both BEGIN (line 3) and END",
                   "k.ini:7: unknown [system] key 'JUMP' (expected BEGIN END CALL CMD_SEP "
                   "PARAM_SEP DO DEF SET NEG DOT ADD SUB MUL DIV ABORT UNDO)",
                   "k.ini:10: gesture '1' is defined twice in [fn] (first at line 9)",
                   "k.ini:11: gesture 'D' is CMD_SEP in [system]; it cannot also have a [fn] "
                   "meaning",
                   "k.ini:12: expected [section] or key=value, got 'nonsense'",
                   "k.ini:14: a [param] value is one digit 0-9 or a name, not '22'",
                   "k.ini:15: unknown section [extra] (expected [system], [fn] or [param])",
               }));
  // What could be read is kept.
  EXPECT_EQ(km.gesture_for(SystemSymbol::kBegin), "A");
  EXPECT_EQ(km.find("1")->fn, "UP");
}

// ---- sets --------------------------------------------------------------

TEST(KeymapTest, BuildsSetBySlotFromFileNames) {
  std::vector<Diagnostic> d;
  const KeymapSet set = build_keymap_set(
      {{"d/0.ini", kSystem}, {"d/03-lights.ini", kSystem + "[fn]\nx=LIGHTS_ON\n"}}, nullptr, &d);
  EXPECT_TRUE(d.empty()) << ::testing::PrintToString(messages(d));
  ASSERT_NE(set.slot(0), nullptr);
  ASSERT_NE(set.slot(3), nullptr);
  EXPECT_EQ(set.slot(3)->slot, 3);
  EXPECT_EQ(set.slot(3)->path, "d/03-lights.ini");
  EXPECT_EQ(set.known_gestures, (std::set<std::string>{"A", "B", "C", "D", "E", "x"}));
}

TEST(KeymapTest, ReportsBadFileName) {
  std::vector<Diagnostic> d;
  const KeymapSet set =
      build_keymap_set({{"d/0.ini", kSystem}, {"d/lights.ini", kSystem + "X\n"}}, nullptr, &d);
  EXPECT_EQ(messages(d),
            (std::vector<std::string>{
                "d/lights.ini: a keymap file is named N.ini or N-anything.ini, N the slot "
                "number; not 'lights.ini'",
                "d/lights.ini:7: expected [section] or key=value, got 'X'",  // still checked
            }));
  EXPECT_EQ(set.slots.size(), 1u);
}

TEST(KeymapTest, ReportsSlotUsedTwice) {
  std::vector<Diagnostic> d;
  const KeymapSet set = build_keymap_set(
      {{"d/0.ini", kSystem}, {"d/1.ini", kSystem}, {"d/1-lights.ini", kSystem}}, nullptr, &d);
  EXPECT_EQ(messages(d), (std::vector<std::string>{
                             "d/1-lights.ini: slot 1 is used by both 1.ini and 1-lights.ini"}));
  EXPECT_EQ(set.slot(1)->path, "d/1.ini");
}

TEST(KeymapTest, ReportsMissingSlotZero) {
  std::vector<Diagnostic> d;
  build_keymap_set({{"d/1.ini", kSystem}}, nullptr, &d);
  EXPECT_EQ(messages(d),
            (std::vector<std::string>{"d: slot 0, the keymap active at start, is missing"}));
}

TEST(KeymapTest, ReportsUnknownGestureAgainstVocabulary) {
  const std::vector<std::string> vocabulary = {"A", "B", "C", "D", "E", "0", "1"};
  std::vector<Diagnostic> d;
  const KeymapSet set = build_keymap_set(
      {{"d/0.ini", kSystem + "ABORT=stop\n[fn]\n0=UP\nQ7=DOWN\n[param]\n1=1\nQ8=\n"}},
      &vocabulary, &d);
  EXPECT_EQ(messages(d), (std::vector<std::string>{
                             "d/0.ini:7: unknown gesture 'stop' in [system]",
                             "d/0.ini:10: unknown gesture 'Q7' in [fn]",
                             "d/0.ini:13: unknown gesture 'Q8' in [param]",
                         }));
  EXPECT_EQ(set.known_gestures, std::set<std::string>(vocabulary.begin(), vocabulary.end()));
}

TEST(KeymapTest, ReadsDirectorySortedByNameWithPathsAsGiven) {
  const TempDir dir("keymap");
  dir.write("1.ini", kSystem + "[fn]\n0=UP\n0=DOWN\n");
  dir.write("0.ini", kSystem + "bad line\n");
  dir.write("notes.txt", "not a keymap");
  // A directory named *.ini is named, not silently left out (were it
  // 3-lights.ini, SET 3 would fail only under water); what cannot be read
  // comes first, the files that were read are checked all the same.
  fs::create_directories(dir.path() + "/old.ini");
  std::vector<Diagnostic> d;
  const KeymapSet set = read_keymap_set(dir.path(), nullptr, &d);
  EXPECT_EQ(messages(d),
            (std::vector<std::string>{
                dir.path() + "/old.ini: cannot read the keymap file: Is a directory",
                dir.path() + "/0.ini:7: expected [section] or key=value, got 'bad line'",
                dir.path() + "/1.ini:9: gesture '0' is defined twice in [fn] (first at line 8)",
            }));
  EXPECT_EQ(set.slots.size(), 2u);

  std::vector<Diagnostic> d2;
  read_keymap_set(dir.path() + "/", nullptr, &d2);  // no doubled slash
  ASSERT_EQ(d2.size(), 3u);
  EXPECT_EQ(d2[0].file, dir.path() + "/old.ini");
  EXPECT_EQ(d2[1].file, dir.path() + "/0.ini");
}

TEST(KeymapTest, ReportsDirectoryWithoutIniFiles) {
  const TempDir dir("keymap");
  dir.write("README.md", "nothing");
  std::vector<Diagnostic> d;
  read_keymap_set(dir.path(), nullptr, &d);
  EXPECT_EQ(messages(d),
            (std::vector<std::string>{dir.path() + ": no keymap file (*.ini) in this directory"}));
}

TEST(KeymapTest, ReportsUnreadableDirectory) {
  std::vector<Diagnostic> d;
  read_keymap_set("/nonexistent/afeis/keymaps", nullptr, &d);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].file, "/nonexistent/afeis/keymaps");
  EXPECT_EQ(d[0].line, 0);

  const TempDir dir("keymap");
  dir.write("0.ini", kSystem);
  std::vector<Diagnostic> d2;
  read_keymap_set(dir.path() + "/0.ini", nullptr, &d2);  // a file, not a directory
  EXPECT_EQ(messages(d2), (std::vector<std::string>{dir.path() +
                                                    "/0.ini: cannot read the keymap directory: Not a directory"}));
  EXPECT_TRUE(d2[0].unreadable);
}

TEST(KeymapTest, ReportsMissingDirectoryWithTheReason) {
  std::vector<Diagnostic> d;
  read_keymap_set("/nonexistent/afeis/keymaps", nullptr, &d);
  EXPECT_EQ(messages(d), (std::vector<std::string>{
                             "/nonexistent/afeis/keymaps: cannot read the keymap directory: No such file or directory"}));
}

// Whatever a *.ini entry of the set is, it is read as a text file or named
// with the reason it cannot be: a directory, a FIFO (never opened for
// reading: that would wait for a writer forever), a dangling link.
TEST(KeymapTest, ReportsKeymapFileThatIsNotARegularFileWithoutOpeningIt) {
  const TempDir dir("keymap");
  dir.write("0.ini", kSystem);
  fs::create_directories(dir.file("1.ini"));
  ASSERT_EQ(::mkfifo(dir.file("2.ini").c_str(), 0644), 0);
  fs::create_symlink(dir.file("nowhere"), dir.file("3.ini"));
  std::vector<Diagnostic> d;
  std::atomic<bool> done{false};
  std::thread reader([&] {
    read_keymap_set(dir.path(), nullptr, &d);
    done = true;
  });
  // A reader blocked on the FIFO is let go (it reads an empty file) and the
  // test fails, rather than hanging.
  const bool returned = afeis::testing::eventually([&] { return done.load(); }, std::chrono::seconds(5));
  if (!returned) {
    const int fd = ::open(dir.file("2.ini").c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
  }
  reader.join();
  EXPECT_TRUE(returned) << "read_keymap_set opened the FIFO for reading";
  EXPECT_EQ(messages(d), (std::vector<std::string>{
                             dir.path() + "/1.ini: cannot read the keymap file: Is a directory",
                             dir.path() + "/2.ini: cannot read the keymap file: not a regular file (a FIFO)",
                             dir.path() + "/3.ini: cannot read the keymap file: No such file or directory",
                         }));
  for (const Diagnostic& x : d) EXPECT_TRUE(x.unreadable) << x.str();
}

// Bytes of a binary file reach a message escaped and cut, never raw.
TEST(KeymapTest, QuotesInputBytesEscapedAndCutInMessages) {
  EXPECT_EQ(problems_of(kSystem + "\x01\xff\xfe junk\n"),
            (std::vector<std::string>{"k.ini:7: expected [section] or key=value, got '\\x01\\xff\\xfe junk'"}));
  EXPECT_EQ(problems_of(kSystem + "[\x1b[31m]\n"),
            (std::vector<std::string>{"k.ini:7: unknown section [\\x1b[31m] (expected [system], [fn] or [param])"}));
  EXPECT_EQ(problems_of(kSystem + "[fn]\n" + std::string(100, 'Q') + "=UP DOWN\n"),
            (std::vector<std::string>{"k.ini:8: a [fn] value is a command name ([A-Za-z_][A-Za-z0-9_]*), not "
                                      "'UP DOWN'"}));
  EXPECT_EQ(problems_of(kSystem + "[fn]\nQ=" + std::string(100, 'x') + "!\n"),
            (std::vector<std::string>{"k.ini:8: a [fn] value is a command name ([A-Za-z_][A-Za-z0-9_]*), not '" +
                                      std::string(40, 'x') + "'... (101 bytes)"}));
  const TempDir dir("keymap");
  dir.write("v.txt", "A\n\xff\xfe \x01\n");
  const auto v = read_vocabulary(dir.file("v.txt"));
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.error().message, dir.file("v.txt") + ":2: gesture name '\\xff\\xfe \\x01' contains white space");
}

TEST(KeymapTest, LoadKeymapSetListsEveryProblemOnePerLine) {
  const TempDir dir("keymap");
  dir.write("1.ini", kSystem + "[fn]\nQ7=UP\n");
  const std::vector<std::string> vocabulary = {"A", "B", "C", "D", "E"};
  const auto r = load_keymap_set(dir.path(), &vocabulary);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, dir.path() + "/1.ini:8: unknown gesture 'Q7' in [fn]\n" +
                                   dir.path() + ": slot 0, the keymap active at start, is missing");

  dir.write("0.ini", kSystem);
  dir.write("1.ini", kSystem);
  const auto ok = load_keymap_set(dir.path(), &vocabulary);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(ok->slots.size(), 2u);
}

// ---- vocabulary --------------------------------------------------------

TEST(KeymapTest, ReadsVocabularySkippingCommentsAndBlanks) {
  const TempDir dir("keymap");
  dir.write("v.txt", "\xEF\xBB\xBF# gestures\r\nA\r\n\r\n  fist  \n\t# indented comment\npalm");
  const auto v = read_vocabulary(dir.path() + "/v.txt");
  ASSERT_TRUE(v.ok()) << v.error().message;
  EXPECT_EQ(v.value(), (std::vector<std::string>{"A", "fist", "palm"}));
}

TEST(KeymapTest, ReportsVocabularyDuplicateAndWhitespaceWithLines) {
  const TempDir dir("keymap");
  dir.write("v.txt", "A\nB\nthumb up\nA\n");
  const auto v = read_vocabulary(dir.path() + "/v.txt");
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.error().message,
            dir.path() + "/v.txt:3: gesture name 'thumb up' contains white space\n" + dir.path() +
                "/v.txt:4: gesture 'A' is listed twice (first at line 1)");
}

TEST(KeymapTest, ReportsUnreadableVocabulary) {
  const auto v = read_vocabulary("/nonexistent/vocabulary.txt");
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.error().message,
            "/nonexistent/vocabulary.txt: cannot read the vocabulary file: No such file or directory");
  const TempDir dir("keymap");
  const auto d = read_vocabulary(dir.path());
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message, dir.path() + ": cannot read the vocabulary file: Is a directory");
}

// ---- the shipped files -------------------------------------------------

TEST(KeymapTest, ShippedVocabularyHasFiftyGestures) {
  const auto v = shipped_vocabulary();
  EXPECT_EQ(v.size(), 50u);
  for (const char* g : {"A", "B", "C", "D", "E", "0", "5", "9", "fist", "palm"}) {
    EXPECT_NE(std::find(v.begin(), v.end(), g), v.end()) << g;
  }
}

TEST(KeymapTest, ShippedKeymapsLoadWithoutProblemsAgainstTheVocabulary) {
  const auto v = shipped_vocabulary();
  for (const char* set : {"paper", "field"}) {
    const auto r = load_keymap_set(kSource + "/keymaps/" + set, &v);
    EXPECT_TRUE(r.ok()) << set << ":\n" << (r.ok() ? "" : r.error().message);
  }
}

TEST(KeymapTest, FieldKeymapHasTheCommandsDigitsLocationsAndUndefinedGestures) {
  const auto v = shipped_vocabulary();
  const auto r = load_keymap_set(kSource + "/keymaps/field", &v);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Keymap* km = r->slot(0);
  ASSERT_NE(km, nullptr);

  // The paper's five signals, BEGIN serving DO/DEF/SET, and all optional ones.
  EXPECT_EQ(km->gesture_for(SystemSymbol::kBegin), "A");
  EXPECT_EQ(km->gesture_for(SystemSymbol::kEnd), "B");
  EXPECT_EQ(km->gesture_for(SystemSymbol::kCall), "C");
  EXPECT_EQ(km->gesture_for(SystemSymbol::kCmdSep), "D");
  EXPECT_EQ(km->gesture_for(SystemSymbol::kParamSep), "E");
  EXPECT_EQ(km->gesture_for(SystemSymbol::kDo), "");
  EXPECT_EQ(km->gesture_for(SystemSymbol::kDef), "");
  EXPECT_EQ(km->gesture_for(SystemSymbol::kSet), "");
  for (SystemSymbol s : {SystemSymbol::kNeg, SystemSymbol::kDot, SystemSymbol::kAdd,
                         SystemSymbol::kSub, SystemSymbol::kMul, SystemSymbol::kDiv,
                         SystemSymbol::kAbort, SystemSymbol::kUndo}) {
    EXPECT_NE(km->gesture_for(s), "") << to_string(s);
  }
  EXPECT_EQ(km->gesture_for(SystemSymbol::kAbort), "palm");

  // Digits on the digit gestures, and nothing else on them.
  for (int d = 0; d <= 9; ++d) {
    const GestureMeaning* m = km->find(std::to_string(d));
    ASSERT_NE(m, nullptr) << d;
    ASSERT_TRUE(m->param) << d;
    EXPECT_TRUE(m->param->is_digit);
    EXPECT_EQ(m->param->digit, d);
    EXPECT_FALSE(m->fn) << "a command on digit gesture " << d;
    EXPECT_EQ(m->system, 0u);
  }

  // Every command once, on its own gesture; LOC1 and LOC2 as named PARAMs.
  std::map<std::string, std::vector<std::string>> by_command;
  std::set<std::string> locations;
  int undefined = 0;
  for (const auto& [gesture, m] : km->gestures) {
    if (m.fn) by_command[*m.fn].push_back(gesture);
    if (m.param && !m.param->is_digit) locations.insert(m.param->name);
    if (m.empty()) ++undefined;
  }
  for (const char* c : {"FORWARD", "BACK", "LEFT", "RIGHT", "UP", "DOWN", "TURN_LEFT",
                        "TURN_RIGHT", "SURFACE", "HOVER", "SNAPSHOT", "CIRCLE", "GOTO", "FOLLOW",
                        "RETURN"}) {
    ASSERT_EQ(by_command[c].size(), 1u) << c;
    EXPECT_TRUE(km->find(by_command[c][0])->param == std::nullopt) << c;
  }
  EXPECT_EQ(by_command.size(), 15u);
  EXPECT_EQ(locations, (std::set<std::string>{"LOC1", "LOC2"}));
  EXPECT_GE(undefined, 10);
}

}  // namespace
}  // namespace afeis::interpreter
