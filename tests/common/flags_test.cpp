// afeis::Flags and run_tool as a subcommand uses them: values, toggles and
// positionals, every usage error with the flag it names and what it prints,
// number ranges, --help, and a command's tools.
#include "afeis/common/flags.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace afeis {
namespace {

using Args = std::vector<std::string>;

// Collects what the code under test prints to std::cout and std::cerr.
class CapturedOutput {
 public:
  CapturedOutput() : old_out_(std::cout.rdbuf(out_.rdbuf())), old_err_(std::cerr.rdbuf(err_.rdbuf())) {}
  ~CapturedOutput() {
    std::cout.rdbuf(old_out_);
    std::cerr.rdbuf(old_err_);
  }
  CapturedOutput(const CapturedOutput&) = delete;
  CapturedOutput& operator=(const CapturedOutput&) = delete;

  std::string out() const { return out_.str(); }
  std::string err() const { return err_.str(); }

 private:
  std::ostringstream out_, err_;
  std::streambuf* old_out_;
  std::streambuf* old_err_;
};

// The flags of a made-up subcommand, "afeis check".
Flags check_flags() {
  Flags f("afeis check", "--keymaps DIR [--signals S] [--verbose] FILE", "Checks a file against a keymap set.");
  f.value("keymaps", "DIR", "the keymap set", "keymaps")
      .value("signals", "S", "signals to feed")
      .value("count", "N", "how many", "5")
      .toggle("verbose", "says more")
      .positionals("FILE", 1);
  return f;
}

// What a usage error prints for "afeis check".
std::string usage_error(const std::string& message) {
  return "afeis check: " + message +
         "\n"
         "usage: afeis check --keymaps DIR [--signals S] [--verbose] FILE\n"
         "see 'afeis check --help'\n";
}

// Parses `args` with check_flags(); `err` receives what went to stderr.
Flags::Outcome parse(Flags& f, const Args& args, std::string* err = nullptr) {
  CapturedOutput out;
  const Flags::Outcome o = f.parse(args);
  if (err != nullptr) *err = out.err();
  return o;
}

// --- values, toggles, positionals ---------------------------------------------

TEST(FlagsTest, AValueFollowsItsFlagOrAnEqualsSign) {
  Flags f = check_flags();
  ASSERT_EQ(parse(f, {"--keymaps", "maps/demo", "--signals=A,B,=C", "script.afeis"}), Flags::Outcome::kRun);
  EXPECT_EQ(f.get("keymaps"), "maps/demo");
  EXPECT_EQ(f.get("signals"), "A,B,=C") << "only the first '=' splits";
  EXPECT_TRUE(f.has("keymaps"));
  EXPECT_EQ(f.args(), Args{"script.afeis"});
}

TEST(FlagsTest, AValueMayBeEmptyOrStartWithOneDash) {
  Flags f = check_flags();
  ASSERT_EQ(parse(f, {"--signals=", "--count", "-3", "-"}), Flags::Outcome::kRun);
  EXPECT_EQ(f.get("signals"), "");
  EXPECT_TRUE(f.has("signals"));
  EXPECT_EQ(f.get("count"), "-3");
  EXPECT_EQ(f.args(), Args{"-"}) << "a dash alone is a positional (standard input)";
}

TEST(FlagsTest, TheLastOfARepeatedFlagWins) {
  Flags f = check_flags();
  ASSERT_EQ(parse(f, {"--count", "1", "x", "--count=2"}), Flags::Outcome::kRun);
  EXPECT_EQ(f.get("count"), "2");
}

TEST(FlagsTest, AFlagNotGivenHasItsFallback) {
  Flags f = check_flags();
  ASSERT_EQ(parse(f, {"x"}), Flags::Outcome::kRun);
  EXPECT_FALSE(f.has("keymaps"));
  EXPECT_EQ(f.get("keymaps"), "keymaps");
  EXPECT_EQ(f.get("signals"), std::nullopt) << "no fallback";
  EXPECT_EQ(f.get("no-such-flag"), std::nullopt);
}

TEST(FlagsTest, AToggleIsGivenOrNot) {
  Flags on = check_flags();
  ASSERT_EQ(parse(on, {"--verbose", "x"}), Flags::Outcome::kRun);
  EXPECT_TRUE(on.has("verbose"));
  EXPECT_EQ(on.args(), Args{"x"}) << "a toggle takes no value from the next argument";

  Flags off = check_flags();
  ASSERT_EQ(parse(off, {"x"}), Flags::Outcome::kRun);
  EXPECT_FALSE(off.has("verbose"));
}

TEST(FlagsTest, PositionalsKeepTheirOrderAmongFlags) {
  Flags f("afeis cat", "FILE...", "Prints files.");
  f.toggle("verbose", "says more").positionals("FILE...", 1);
  ASSERT_EQ(parse(f, {"a", "--verbose", "b", "c"}), Flags::Outcome::kRun);
  EXPECT_EQ(f.args(), (Args{"a", "b", "c"})) << "'...' in the names allows more than the required count";
}

// --- usage errors ----------------------------------------------------------------

TEST(FlagsTest, AMissingPositionalIsAnError) {
  Flags f = check_flags();
  std::string err;
  EXPECT_EQ(parse(f, {"--verbose"}, &err), Flags::Outcome::kError);
  EXPECT_EQ(err, usage_error("missing FILE"));
}

TEST(FlagsTest, AnExtraPositionalIsAnError) {
  Flags f = check_flags();
  std::string err;
  EXPECT_EQ(parse(f, {"one", "two"}, &err), Flags::Outcome::kError);
  EXPECT_EQ(err, usage_error("unexpected argument 'two'"));

  Flags none("afeis list", "", "Lists.");
  EXPECT_EQ(parse(none, {"x"}, &err), Flags::Outcome::kError) << "no positionals() means none";
}

TEST(FlagsTest, AnUnknownFlagIsNamed) {
  std::string err;
  Flags f = check_flags();
  EXPECT_EQ(parse(f, {"--keymap", "maps", "x"}, &err), Flags::Outcome::kError);
  EXPECT_EQ(err, usage_error("unknown flag '--keymap'"));
  Flags g = check_flags();
  EXPECT_EQ(parse(g, {"--keymap=maps", "x"}, &err), Flags::Outcome::kError);
  EXPECT_EQ(err, usage_error("unknown flag '--keymap'")) << "named without its value";
  Flags h = check_flags();
  EXPECT_EQ(parse(h, {"-v", "x"}, &err), Flags::Outcome::kError);
  EXPECT_EQ(err, usage_error("unknown flag '-v'")) << "no short flags but -h";
}

TEST(FlagsTest, AMissingValueIsNamedWithWhatItShouldBe) {
  std::string err;
  Flags f = check_flags();
  EXPECT_EQ(parse(f, {"x", "--keymaps"}, &err), Flags::Outcome::kError);
  EXPECT_EQ(err, usage_error("flag '--keymaps' needs a value (DIR)"));
  Flags g = check_flags();
  EXPECT_EQ(parse(g, {"--keymaps", "--verbose", "x"}, &err), Flags::Outcome::kError);
  EXPECT_EQ(err, usage_error("flag '--keymaps' needs a value (DIR)")) << "a flag is not a value";
}

TEST(FlagsTest, AToggleTakesNoValue) {
  Flags f = check_flags();
  std::string err;
  EXPECT_EQ(parse(f, {"--verbose=yes", "x"}, &err), Flags::Outcome::kError);
  EXPECT_EQ(err, usage_error("flag '--verbose' takes no value"));
}

TEST(FlagsTest, UsageErrorPrintsTheMessageAndReturnsTheUsageExitCode) {
  Flags f = check_flags();
  CapturedOutput out;
  EXPECT_EQ(f.usage_error("--keymaps: no such directory"), kExitUsage);
  EXPECT_EQ(out.err(), usage_error("--keymaps: no such directory"));
  EXPECT_EQ(out.out(), "");
}

// --- numbers ------------------------------------------------------------------------

TEST(FlagsTest, GetIntReadsAWholeNumberWithinItsRange) {
  Flags f = check_flags();
  ASSERT_EQ(parse(f, {"--count", "10", "x"}), Flags::Outcome::kRun);
  auto n = f.get_int("count", 1, 10);
  ASSERT_TRUE(n.ok()) << n.error().message;
  EXPECT_EQ(*n, 10) << "the range is inclusive";

  Flags neg = check_flags();
  ASSERT_EQ(parse(neg, {"--count=-5", "x"}), Flags::Outcome::kRun);
  EXPECT_EQ(*neg.get_int("count", -5, 5), -5);

  Flags big = check_flags();
  ASSERT_EQ(parse(big, {"--count=9223372036854775807", "x"}), Flags::Outcome::kRun);
  EXPECT_EQ(*big.get_int("count", 0, INT64_MAX), INT64_MAX);

  Flags fallback = check_flags();
  ASSERT_EQ(parse(fallback, {"x"}), Flags::Outcome::kRun);
  EXPECT_EQ(*fallback.get_int("count", 1, 10), 5) << "the fallback is read the same way";
}

TEST(FlagsTest, GetIntNamesTheFlagTheRangeAndTheValue) {
  for (const std::string bad : {"0", "11", "7x", "7.5", "", "0x7", "99999999999999999999"}) {
    Flags f = check_flags();
    ASSERT_EQ(parse(f, {"--count=" + bad, "x"}), Flags::Outcome::kRun);
    auto n = f.get_int("count", 1, 10);
    ASSERT_FALSE(n.ok()) << bad;
    EXPECT_EQ(n.error().message, "--count must be a whole number from 1 to 10, got '" + bad + "'");
  }
  Flags absent = check_flags();
  ASSERT_EQ(parse(absent, {"x"}), Flags::Outcome::kRun);
  EXPECT_EQ(absent.get_int("signals", 1, 10).error().message, "--signals must be a whole number from 1 to 10, got ''")
      << "not given and no fallback";
}

TEST(FlagsTest, GetDoubleReadsANumberWithinItsRange) {
  Flags f("afeis run", "", "Runs.");
  f.value("rate", "R", "how often", "0.25").value("lr", "X", "learning rate");
  ASSERT_EQ(parse(f, {"--lr", "1e-3"}), Flags::Outcome::kRun);
  EXPECT_DOUBLE_EQ(*f.get_double("rate", 0, 1), 0.25);
  EXPECT_DOUBLE_EQ(*f.get_double("lr", 1e-6, 1), 0.001);
  EXPECT_DOUBLE_EQ(*f.get_double("rate", 0.25, 0.25), 0.25) << "the range is inclusive";
}

TEST(FlagsTest, GetDoubleNamesTheFlagTheRangeAndTheValue) {
  for (const std::string bad : {"1.5", "-0.1", "half", "0.5s", "", "nan", "inf", "-inf", "1e999"}) {
    Flags f("afeis run", "", "Runs.");
    f.value("rate", "R", "how often");
    ASSERT_EQ(parse(f, {"--rate=" + bad}), Flags::Outcome::kRun);
    auto v = f.get_double("rate", 0, 1);
    ASSERT_FALSE(v.ok()) << bad;
    EXPECT_EQ(v.error().message, "--rate must be a number from 0 to 1, got '" + bad + "'");
  }
  Flags f("afeis run", "", "Runs.");
  f.value("lr", "X", "learning rate", "0");
  EXPECT_EQ(f.get_double("lr", 1e-7, 86400).error().message, "--lr must be a number from 1e-07 to 86400, got '0'")
      << "bounds as a person writes them";
}

// --- help ----------------------------------------------------------------------------

TEST(FlagsTest, HelpPrintsUsageFlagsAndFallbacksToStdout) {
  const std::string help =
      "usage: afeis check --keymaps DIR [--signals S] [--verbose] FILE\n"
      "\n"
      "Checks a file against a keymap set.\n"
      "\n"
      "flags:\n"
      "  --keymaps DIR             the keymap set (default keymaps)\n"
      "  --signals S               signals to feed\n"
      "  --count N                 how many (default 5)\n"
      "  --verbose                 says more\n"
      "  --help                    this text\n";
  for (const std::string h : {"--help", "-h"}) {
    Flags f = check_flags();
    CapturedOutput out;
    EXPECT_EQ(f.parse({h}), Flags::Outcome::kHelp) << "even with FILE missing";
    EXPECT_EQ(out.out(), help);
    EXPECT_EQ(out.err(), "");
  }
}

TEST(FlagsTest, HelpPutsTheTextOfALongFlagOnTheNextLine) {
  Flags f("afeis x", "", "X.");
  f.value("a-rather-long-flag-name", "VALUE", "what it does", "");
  CapturedOutput out;
  f.print_help();
  EXPECT_NE(out.out().find("  --a-rather-long-flag-name VALUE\n" + std::string(28, ' ') + "what it does\n"),
            std::string::npos)
      << out.out();
  EXPECT_EQ(out.out().find("(default"), std::string::npos) << "an empty fallback is not shown";
}

TEST(FlagsTest, HelpStopsTheParseWhereItStands) {
  Flags f = check_flags();
  std::string err;
  EXPECT_EQ(parse(f, {"--nope", "--help"}, &err), Flags::Outcome::kError) << "arguments are read in order";
  Flags g = check_flags();
  CapturedOutput out;
  EXPECT_EQ(g.parse({"--help", "--nope"}), Flags::Outcome::kHelp);
}

// --- run_tool ------------------------------------------------------------------------

Args g_tool_args;
int dataset_tool(const Args& args) {
  g_tool_args = args;
  return 7;
}
int sheet_tool(const Args&) { return 0; }

const std::vector<Tool> kTools = {{"dataset", "draws a data set", dataset_tool},
                                  {"sheet", "draws a contact sheet", sheet_tool}};

const std::string kToolHelp =
    "usage: afeis synth TOOL [FLAGS]\n"
    "\n"
    "Synthetic frames.\n"
    "\n"
    "  dataset  draws a data set\n"
    "  sheet    draws a contact sheet\n"
    "\n"
    "'afeis synth TOOL --help' tells more.\n";

TEST(RunToolTest, RunsTheNamedToolWithTheRestAndReturnsItsExitCode) {
  g_tool_args.clear();
  CapturedOutput out;
  EXPECT_EQ(run_tool("afeis synth", "Synthetic frames.", kTools, {"dataset", "--per-class", "3", "out"}), 7);
  EXPECT_EQ(g_tool_args, (Args{"--per-class", "3", "out"}));
  EXPECT_EQ(out.err(), "");
}

TEST(RunToolTest, HelpListsTheToolsAndSucceeds) {
  CapturedOutput out;
  EXPECT_EQ(run_tool("afeis synth", "Synthetic frames.", kTools, {"--help"}), kExitOk);
  EXPECT_EQ(out.out(), kToolHelp);
  CapturedOutput again;
  EXPECT_EQ(run_tool("afeis synth", "Synthetic frames.", kTools, {"-h"}), kExitOk);
}

TEST(RunToolTest, AMissingOrUnknownToolIsAUsageError) {
  {
    CapturedOutput out;
    EXPECT_EQ(run_tool("afeis synth", "Synthetic frames.", kTools, {}), kExitUsage);
    EXPECT_EQ(out.err(), "afeis synth: missing the tool name\n" + kToolHelp);
    EXPECT_EQ(out.out(), "");
  }
  {
    CapturedOutput out;
    EXPECT_EQ(run_tool("afeis synth", "Synthetic frames.", kTools, {"datset", "x"}), kExitUsage);
    EXPECT_EQ(out.err(), "afeis synth: unknown tool 'datset'\n" + kToolHelp);
  }
}

}  // namespace
}  // namespace afeis
