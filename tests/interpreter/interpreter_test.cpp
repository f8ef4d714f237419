// The streaming interpreter: what may come next after each signal, the
// timeout, dispositions, limits, and the state kept across statements.
#include "afeis/interpreter/interpreter.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace afeis::interpreter {
namespace {

const std::string kRoot = AFEIS_SOURCE_DIR;

KeymapSet keymaps(const std::string& name) {
  auto set = load_keymap_set(kRoot + "/keymaps/" + name);
  EXPECT_TRUE(set.ok()) << set.error().message;
  return set.ok() ? set.value() : KeymapSet{};
}

// Feeds whitespace-separated gestures; returns every event as JSON.
std::vector<std::string> feed_all(Interpreter& in, const std::string& text, std::int64_t t = 0) {
  std::vector<std::string> out;
  for (const std::string& g : split_signals(text)) {
    for (const Event& e : in.feed(g, t).events) out.push_back(to_json(e));
  }
  return out;
}

using K = SymbolKind;

TEST(InterpreterTest, SaysWhatMayComeNextAfterEachSignal) {
  Interpreter in(keymaps("paper"));
  EXPECT_EQ(in.expected(), (std::set<K>{K::kBegin, K::kDef, K::kSet}));
  in.feed("A");
  EXPECT_EQ(in.expected(), (std::set<K>{K::kDigit}));
  in.feed("1");
  // BEGIN 1 may become a loop (DO), a definition (CMD_SEP), a variable
  // (PARAM_SEP) or a keymap change (END), or the number may go on.
  EXPECT_EQ(in.expected(),
            (std::set<K>{K::kDigit, K::kDo, K::kCmdSep, K::kParamSep, K::kEnd}));
  in.feed("A");
  EXPECT_EQ(in.expected(), (std::set<K>{K::kFn, K::kCall, K::kBegin, K::kSet}));
  in.feed("0");  // FORWARD
  EXPECT_EQ(in.expected(),
            (std::set<K>{K::kCall, K::kDigit, K::kCmdSep, K::kEnd}));
  EXPECT_EQ(in.expected_gestures(), (std::vector<std::string>{"0", "1", "2", "3", "B", "C", "D"}));
  EXPECT_EQ(in.pending().size(), 4u);
}

TEST(InterpreterTest, ExpectationFollowsAKeymapLoadedInsideTheStatement) {
  Interpreter in(keymaps("paper"));
  for (const char* g : {"A", "1", "A", "A", "1"}) in.feed(g);  // BEGIN 1 DO SET 1
  EXPECT_EQ(in.active_keymap(), 0) << "the terminator is still read in keymap 0";
  in.feed("D");
  EXPECT_EQ(in.active_keymap(), 1);
  auto events = feed_all(in, "0 B");  // 0 is UP in keymap 1
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0], R"({"kind":"program","commands":[{"name":"UP","args":[]}]})");
  EXPECT_EQ(in.active_keymap(), 1);
}

InterpreterOptions read_back() {
  InterpreterOptions o;
  o.read_back = true;
  return o;
}

TEST(InterpreterReadBackTest, StatementWaitsForConfirm) {
  Interpreter in(keymaps("field"), read_back());
  EXPECT_TRUE(feed_all(in, "A 2 A thumb_down 1 B").empty()) << "nothing runs before CONFIRM";
  EXPECT_TRUE(in.awaiting_confirmation());
  EXPECT_EQ(in.pending().size(), 6u);
  // A stray shape while it waits changes nothing.
  EXPECT_EQ(in.feed("l_shape").disposition, Disposition::kIgnored);
  EXPECT_EQ(in.pending().size(), 6u);
  EXPECT_EQ(feed_all(in, "ok"),
            (std::vector<std::string>{R"({"kind":"program","commands":[{"name":"DOWN","args":[1]},)"
                                      R"({"name":"DOWN","args":[1]}]})"}));
  EXPECT_FALSE(in.awaiting_confirmation());
  EXPECT_FALSE(in.in_statement());
  // CONFIRM with nothing read back does nothing.
  EXPECT_EQ(in.feed("ok").disposition, Disposition::kIgnored);
}

TEST(InterpreterReadBackTest, UndoReopensAndAbortDrops) {
  Interpreter in(keymaps("field"), read_back());
  // Ended too early (B after the first command): UNDO takes the END back
  // and the statement goes on as before it.
  feed_all(in, "A 2 A l_shape B");
  ASSERT_TRUE(in.awaiting_confirmation()) << "BEGIN 2 DO SNAPSHOT END is complete";
  EXPECT_EQ(in.feed("claw").disposition, Disposition::kUndone);
  EXPECT_FALSE(in.awaiting_confirmation());
  EXPECT_EQ(in.pending().size(), 4u);
  EXPECT_EQ(feed_all(in, "D thumb_down 1 B"), std::vector<std::string>{});
  EXPECT_EQ(feed_all(in, "ok"),
            (std::vector<std::string>{R"({"kind":"program","commands":[{"name":"SNAPSHOT","args":[]},)"
                                      R"({"name":"DOWN","args":[1]},{"name":"SNAPSHOT","args":[]},)"
                                      R"({"name":"DOWN","args":[1]}]})"}));
  feed_all(in, "A 1 A l_shape B");
  ASSERT_TRUE(in.awaiting_confirmation());
  EXPECT_EQ(in.feed("palm").disposition, Disposition::kAborted);
  EXPECT_FALSE(in.in_statement());
  EXPECT_TRUE(feed_all(in, "ok").empty());
}

TEST(InterpreterReadBackTest, RuleBreakingSignalIsRefusedAlone) {
  Interpreter in(keymaps("field"), read_back());
  feed_all(in, "A 2 A");
  // CMD_SEP straight after DO breaks the rule: refused, the statement stays.
  const FeedResult r = in.feed("D");
  EXPECT_EQ(r.disposition, Disposition::kRejected);
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].kind, Event::Kind::kError);
  EXPECT_EQ(in.pending().size(), 3u);
  EXPECT_FALSE(in.skipping());
  feed_all(in, "l_shape B");
  EXPECT_EQ(feed_all(in, "ok").size(), 1u);
}

TEST(InterpreterReadBackTest, UnconfirmedStatementTimesOut) {
  InterpreterOptions o = read_back();
  o.timeout_ms = 1000;
  Interpreter in(keymaps("field"), o);
  for (const std::string& g : split_signals("A 1 A l_shape B")) in.feed(g, 100);
  ASSERT_TRUE(in.awaiting_confirmation());
  const std::vector<Event> late = in.tick(1200);
  ASSERT_EQ(late.size(), 1u);
  EXPECT_EQ(late[0].kind, Event::Kind::kError);
  EXPECT_FALSE(in.awaiting_confirmation());
  EXPECT_TRUE(in.feed("ok", 1300).events.empty());
}

TEST(InterpreterTest, DispositionNamesWhatBecameOfEachSignal) {
  Interpreter in(keymaps("field"));
  EXPECT_EQ(in.feed("A").disposition, Disposition::kAccepted);
  EXPECT_EQ(in.feed("fist").disposition, Disposition::kIgnored);
  EXPECT_EQ(in.feed("claw").disposition, Disposition::kUndone);
  EXPECT_FALSE(in.in_statement());
  EXPECT_EQ(in.feed("B").disposition, Disposition::kRejected);
  EXPECT_EQ(in.feed("palm").disposition, Disposition::kAborted);
  ASSERT_TRUE(in.last_error().has_value());
  EXPECT_EQ(in.last_error()->error.gesture, "B");
  EXPECT_EQ(in.last_error()->error.index, 3);
}

TEST(InterpreterTest, TimeoutDropsAHalfFinishedStatementOnly) {
  InterpreterOptions options;
  options.timeout_ms = 30000;
  Interpreter in(keymaps("paper"), options);
  feed_all(in, "A 1 D 0 B", 0);  // function 1, complete
  in.feed("A", 1000);
  in.feed("1", 2000);
  EXPECT_TRUE(in.tick(31999).empty());
  auto events = in.tick(32000);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, Event::Kind::kError);
  EXPECT_EQ(events[0].error.rule, "timeout");
  EXPECT_EQ(events[0].error.gesture, "1");
  EXPECT_FALSE(in.in_statement());
  EXPECT_TRUE(in.tick(100000).empty()) << "nothing in progress: nothing to drop";
  EXPECT_EQ(in.functions().count(1), 1u);
  // A late signal drops the old statement before it starts a new one.
  in.feed("A", 200000);
  auto late = in.feed("A", 300000);
  ASSERT_EQ(late.events.size(), 1u);
  EXPECT_EQ(late.events[0].error.rule, "timeout");
  EXPECT_EQ(in.pending().size(), 1u);
}

TEST(InterpreterTest, ZeroTimeoutNeverDrops) {
  InterpreterOptions options;
  options.timeout_ms = 0;
  Interpreter in(keymaps("paper"), options);
  in.feed("A", 0);
  EXPECT_TRUE(in.tick(1000000000).empty());
  EXPECT_TRUE(in.in_statement());
}

TEST(InterpreterTest, IgnoredNoiseDoesNotResetTheTimeout) {
  InterpreterOptions options;
  options.timeout_ms = 1000;
  Interpreter in(keymaps("field"), options);
  in.feed("A", 0);
  in.feed("fist", 900);  // noise on an undefined gesture
  EXPECT_EQ(in.tick(1000).size(), 1u);
}

TEST(InterpreterTest, StatementLengthIsLimited) {
  InterpreterOptions options;
  options.limits.max_statement_signals = 5;
  Interpreter in(keymaps("paper"), options);
  auto events = feed_all(in, "A 1 A 0 1 1");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].find("longer than 5 signals"), std::string::npos) << events[0];
  EXPECT_FALSE(in.in_statement());
}

TEST(InterpreterTest, CommandLimitIsConfigurable) {
  InterpreterOptions options;
  options.limits.max_commands = 3;
  Interpreter small(keymaps("paper"), options);
  const std::string three =
      R"({"kind":"program","commands":[{"name":"FORWARD","args":[]},)"
      R"({"name":"FORWARD","args":[]},{"name":"FORWARD","args":[]}]})";
  EXPECT_EQ(feed_all(small, "A 3 A 0 B"), std::vector<std::string>{three});
  auto events = feed_all(small, "A 2 A 0 D 1");  // LEFT is the 4th command
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].find("more than 3 commands"), std::string::npos) << events[0];
}

TEST(InterpreterTest, ErrorRestoresTheKeymapOfTheStatementStart) {
  Interpreter in(keymaps("paper"));
  feed_all(in, "A 1 A A 1 D");  // SET 1 inside a loop: keymap 1 now
  EXPECT_EQ(in.active_keymap(), 1);
  feed_all(in, "E");  // PARAM_SEP where a command must come
  EXPECT_FALSE(in.in_statement());
  EXPECT_EQ(in.active_keymap(), 0);
}

TEST(InterpreterTest, UndoRestoresTheKeymapAndExpectation) {
  Interpreter in(keymaps("field"));
  feed_all(in, "A 1 A");
  const auto before = in.expected();
  in.feed("point_up");
  in.feed("claw");  // UNDO
  EXPECT_EQ(in.expected(), before);
  EXPECT_EQ(in.pending().size(), 3u);
}

TEST(InterpreterTest, DefinitionKeepsItsSource) {
  Interpreter in(keymaps("paper"));
  feed_all(in, "A 1 D A 1 D 1 1 D 2 D A 0 B");
  ASSERT_EQ(in.functions().count(1), 1u);
  const Function& f = in.functions().at(1);
  EXPECT_EQ(f.source, split_signals("A 1 D A 1 D 1 1 D 2 D A 0 B"));
  EXPECT_EQ(f.source_keymap, 0);
  EXPECT_EQ(f.body.size(), 4u);  // SET 1; DOWN 1; SNAPSHOT; SET 0
}

TEST(InterpreterTest, VariablesAreCommittedOnlyWhenTheProgramSucceeds) {
  Interpreter in(keymaps("field"));
  feed_all(in, "A 1 E 4 B");
  // var1 += 1, then divide by a variable that is not set: the program fails.
  auto events = feed_all(in, "A 1 A crossed C 1 E 1 D vulcan C 1 E C 2 B");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].find("variable 2 is not set"), std::string::npos);
  EXPECT_EQ(in.variables().at(1), 4.0);
}

TEST(InterpreterTest, AnUnknownGestureIsQuotedEscapedAndCutInItsMessage) {
  Interpreter in(keymaps("paper"));
  const FeedResult r = in.feed(std::string("\x1b[2J") + std::string(100, 'Q'));
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].error.message,
            "unknown gesture '\\x1b[2J" + std::string(33, 'Q') + "'... (104 bytes): no keymap or vocabulary has it");
}

TEST(JsonTest, NumbersPrintShortestAndStringsEscape) {
  EXPECT_EQ(json_number(1.0), "1");
  EXPECT_EQ(json_number(-2.5), "-2.5");
  EXPECT_EQ(json_number(0.1), "0.1");
  EXPECT_EQ(json_string("a\"b\\c\n"), R"("a\"b\\c\n")");
}

TEST(SplitSignalsTest, SkipsCommentsAndWhitespace) {
  EXPECT_EQ(split_signals("A 1 D  // DEF 1\n\tB # end\r\nC"),
            (std::vector<std::string>{"A", "1", "D", "B", "C"}));
}

}  // namespace
}  // namespace afeis::interpreter
