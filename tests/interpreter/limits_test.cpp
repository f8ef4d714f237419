// Bad input at scale: nesting deeper than the limit (checked on a 1 MB
// stack), statements of up to a million signals in linear time with UNDO,
// and the recovery after a rejected statement.
#include <gtest/gtest.h>
#include <pthread.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "afeis/interpreter/interpreter.hpp"

namespace afeis::interpreter {
namespace {

const std::string kRoot = AFEIS_SOURCE_DIR;

KeymapSet field() {
  auto set = load_keymap_set(kRoot + "/keymaps/field");
  EXPECT_TRUE(set.ok()) << set.error().message;
  return set.ok() ? set.value() : KeymapSet{};
}

std::string repeat(const std::string& s, int n) {
  std::string out;
  out.reserve(s.size() * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

// Feeds whitespace-separated gestures; returns every event as JSON.
std::vector<std::string> feed_all(Interpreter& in, const std::string& text) {
  std::vector<std::string> out;
  for (const std::string& g : split_signals(text)) {
    for (const Event& e : in.feed(g).events) out.push_back(to_json(e));
  }
  return out;
}

// Runs `body` in a thread with a 1 MB stack (what `ulimit -s 1024` gives a
// process): a recursion the input controls would crash it.
void on_1mb_stack(const std::function<void()>& body) {
  pthread_attr_t attr;
  ASSERT_EQ(pthread_attr_init(&attr), 0);
  ASSERT_EQ(pthread_attr_setstacksize(&attr, 1024 * 1024), 0);
  pthread_t thread;
  auto run = [](void* f) -> void* {
    (*static_cast<const std::function<void()>*>(f))();
    return nullptr;
  };
  ASSERT_EQ(pthread_create(&thread, &attr, run, const_cast<std::function<void()>*>(&body)), 0);
  ASSERT_EQ(pthread_join(thread, nullptr), 0);
  pthread_attr_destroy(&attr);
}

InterpreterOptions big(std::int64_t max_depth = Limits{}.max_depth) {
  InterpreterOptions o;
  o.limits.max_statement_signals = 1000000;
  o.limits.max_commands = 1000000;
  o.limits.max_steps = 10000000;
  o.limits.max_depth = max_depth;
  o.timeout_ms = 0;
  return o;
}

// ---- nesting ---------------------------------------------------------------

TEST(NestingTest, LoopsNestedBeyondTheLimitAreAnErrorNotACrashOnA1MbStack) {
  for (int n : {101, 1000, 100000}) {
    std::vector<std::string> events;
    on_1mb_stack([&] {
      Interpreter in(field(), big());
      events = feed_all(in, repeat("A 1 A ", n) + "point_up" + repeat(" B", n));
    });
    ASSERT_FALSE(events.empty()) << n;
    // The 101st BEGIN inside the program's loop (signal 300) opens level 101.
    EXPECT_EQ(events[0],
              R"json({"kind":"error","index":300,"signal":"A","rule":"exp","message":"nested too deeply at signal 300: more than 100 loops and function calls inside each other (the limit)"})json")
        << n;
  }
}

TEST(NestingTest, LoopsNestedToTheLimitRunOnA1MbStack) {
  std::vector<std::string> events;
  on_1mb_stack([&] {
    Interpreter in(field(), big());
    events = feed_all(in, repeat("A 1 A ", 100) + "point_up" + repeat(" B", 100));
  });
  EXPECT_EQ(events, (std::vector<std::string>{
                        R"({"kind":"program","commands":[{"name":"FORWARD","args":[]}]})"}));
}

// Function k calls function k-1, so function k nests k levels.
TEST(NestingTest, CallsNestedToTheLimitRunAndBeyondItAreAnErrorOnA1MbStack) {
  // Slot numbers are signed digit by digit: "1 0" is slot 10.
  auto spaced = [](int k) {
    std::string s = std::to_string(k), out;
    for (char c : s) out += std::string(out.empty() ? "" : " ") + c;
    return out;
  };
  std::string defs = "A 1 D point_up B ";
  for (int k = 2; k <= 100; ++k) defs += "A " + spaced(k) + " D C " + spaced(k - 1) + " B ";
  std::vector<std::string> events;
  on_1mb_stack([&] {
    Interpreter in(field(), big());
    events = feed_all(in, defs);
    // The program's commands are at level 1, so the CALL of function 99
    // reaches level 100: the limit.
    auto at_limit = feed_all(in, "A 1 A C 9 9 B");
    events.insert(events.end(), at_limit.begin(), at_limit.end());
    auto beyond = feed_all(in, "A 1 A C 1 0 0 B");
    events.insert(events.end(), beyond.begin(), beyond.end());
  });
  ASSERT_EQ(events.size(), 102u);
  EXPECT_EQ(events[99], R"({"kind":"define","function":100})");
  EXPECT_EQ(events[100], R"({"kind":"program","commands":[{"name":"FORWARD","args":[]}]})");
  EXPECT_NE(events[101].find(R"("rule":"call-fn","message":"nested too deeply at signal )"),
            std::string::npos)
      << events[101];
  EXPECT_NE(events[101].find("function 100 nests 100 levels below this CALL, more than 100 loops "
                             "and function calls inside each other (the limit)"),
            std::string::npos)
      << events[101];
}

TEST(NestingTest, DepthLimitIsConfigurableAndCountsCallsInsideLoopsInsideFunctions) {
  InterpreterOptions o = big(3);
  Interpreter in(field(), o);
  // Function 1: a loop (level 2 under its body's level 1). Function 2 calls
  // it inside a loop: 1 + 1 + 2 = 4 levels, one too many.
  EXPECT_EQ(feed_all(in, "A 1 D A 2 A point_up B B"),
            (std::vector<std::string>{R"({"kind":"define","function":1})"}));
  auto events = feed_all(in, "A 2 D A 2 A C 1 B B");
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events[0],
            R"json({"kind":"error","index":15,"signal":"C","rule":"call-fn","message":"nested too deeply at signal 15: function 1 nests 2 levels below this CALL, more than 3 loops and function calls inside each other (the limit)"})json");
  // Loops alone: level 4 is one too many.
  events = feed_all(in, "A 1 A A 1 A A 1 A point_up B B B");
  EXPECT_EQ(events, (std::vector<std::string>{
                        R"({"kind":"program","commands":[{"name":"FORWARD","args":[]}]})"}));
  events = feed_all(in, "A 1 A A 1 A A 1 A A 1 A point_up B B B B");
  ASSERT_FALSE(events.empty());
  EXPECT_NE(events[0].find("nested too deeply at signal 41: more than 3 loops"), std::string::npos)
      << events[0];
}

TEST(NestingTest, RedefinitionThatTakesACallerBeyondTheLimitIsRefused) {
  Interpreter in(field(), big(3));
  EXPECT_EQ(feed_all(in, "A 1 D point_up B A 2 D C 1 B A 3 D C 2 B").size(), 3u);
  // Function 1 with a loop would make function 3 nest 4 levels.
  auto events = feed_all(in, "A 1 D A 1 A point_down B B");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0],
            R"json({"kind":"error","index":25,"signal":"B","rule":"def-fn","message":"nested too deeply at signal 25: with this definition function 3 would nest 4 levels, more than 3 loops and function calls inside each other (the limit)"})json");
  // The old definition stays.
  EXPECT_EQ(feed_all(in, "A 1 A C 1 B"),
            (std::vector<std::string>{
                R"({"kind":"program","commands":[{"name":"FORWARD","args":[]}]})"}));
}

// ---- long statements ---------------------------------------------------------

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Before the parser was incremental, 10 000 commands took 87 s and 100 000
// would have taken hours; now it is linear (bench/parser_bench.cpp).
TEST(LongStatementTest, HundredThousandCommandsInOneStatementTakeSecondsNotHours) {
  Interpreter in(field(), big());
  const auto t0 = std::chrono::steady_clock::now();
  auto events = feed_all(in, "A 1 A " + repeat("point_up D ", 100000) + "B");
  EXPECT_LT(seconds_since(t0), 60.0) << "a shared CI machine is slow, not 100 times slower";
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].size(), std::string(R"({"kind":"program","commands":[)").size() +
                                  100000 * std::string(R"({"name":"FORWARD","args":[]},)").size() +
                                  1);
}

TEST(LongStatementTest, UndoInALongStatementIsExactAndLinear) {
  Interpreter in(field(), big());
  const auto t0 = std::chrono::steady_clock::now();
  for (const std::string& g : split_signals("A 1 A " + repeat("point_up D ", 50000))) in.feed(g);
  // An adversarial mix: sign, take it back, many times at the deep end.
  for (int i = 0; i < 50000; ++i) {
    in.feed("point_down");  // BACK
    in.feed("claw");        // UNDO
  }
  // Take back the last "point_up D" and end with a different command.
  in.feed("claw");
  in.feed("claw");
  auto events = feed_all(in, "point_down B");
  EXPECT_LT(seconds_since(t0), 60.0);
  ASSERT_EQ(events.size(), 1u);
  const std::string tail = R"({"name":"FORWARD","args":[]},{"name":"BACK","args":[]}]})";
  EXPECT_EQ(events[0].substr(events[0].size() - tail.size()), tail);
  EXPECT_EQ(events[0].size(), std::string(R"({"kind":"program","commands":[)").size() +
                                  49999 * std::string(R"({"name":"FORWARD","args":[]},)").size() +
                                  std::string(R"({"name":"BACK","args":[]}]})").size());
}

// ---- recovery after a rejected statement ------------------------------------

TEST(RecoveryTest, AfterARejectedStatementOneSkipEventThenSilenceUntilAStatementStart) {
  Interpreter in(field());
  // An unknown gesture breaks the statement at signal 3; the rest of it
  // would have been an error per signal.
  auto events = feed_all(in, "A 1 A nonsense point_up D point_up D point_up");
  EXPECT_EQ(events, (std::vector<std::string>{
                        R"({"kind":"error","index":3,"signal":"nonsense","rule":"signal","message":"unknown gesture 'nonsense': no keymap or vocabulary has it"})",
                        R"({"kind":"skip","index":4,"signal":"point_up","message":"skipping signals up to the next statement start (BEGIN, DEF or SET) after the rejected statement"})"}));
  EXPECT_TRUE(in.skipping());
  FeedResult r = in.feed("D");
  EXPECT_EQ(r.disposition, Disposition::kIgnored);
  EXPECT_TRUE(r.events.empty());
  r = in.feed("also_nonsense");
  EXPECT_TRUE(r.events.empty()) << "unknown gestures are skipped too";
  // The next statement start ends the skipping.
  EXPECT_EQ(feed_all(in, "B A 1 A point_up B"),
            (std::vector<std::string>{
                R"({"kind":"program","commands":[{"name":"FORWARD","args":[]}]})"}));
  EXPECT_FALSE(in.skipping());
}

TEST(RecoveryTest, AMillionSignalsAfterOneMistakeGiveTwoLinesNotAMillion) {
  Interpreter in(field(), big());
  std::size_t lines = 0;
  lines += feed_all(in, "A 1 A point_up E pinch pinch").size();  // a malformed number
  for (int i = 0; i < 1000000; ++i) lines += in.feed(i % 2 ? "D" : "point_up").events.size();
  EXPECT_EQ(lines, 2u);
}

TEST(RecoveryTest, AbortEndsTheSkipping) {
  Interpreter in(field());
  auto events = feed_all(in, "point_up point_up palm point_up");
  ASSERT_EQ(events.size(), 4u);
  EXPECT_NE(events[0].find(R"("kind":"error")"), std::string::npos);
  EXPECT_NE(events[1].find(R"("kind":"skip")"), std::string::npos);
  EXPECT_EQ(events[2], R"({"kind":"abort"})");
  EXPECT_NE(events[3].find(R"("kind":"error","index":3)"), std::string::npos)
      << "after ABORT a signal that cannot start a statement is an error again";
}

}  // namespace
}  // namespace afeis::interpreter
