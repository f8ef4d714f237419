// afeis::Config as a service reads its YAML file through it: every getter's
// value, fallback and range, and every error naming the file, the line and
// the key (`svc.yaml:7: confirmation.mode: ...`).
#include "afeis/common/config.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "temp_dir.hpp"

namespace afeis {
namespace {

using afeis::testing::TempDir;
using Texts = std::vector<std::string>;

// A service's file, its line numbers on the right.
const std::string kService =
    "id: diver\n"             // 1
    "rate: 2.5\n"             // 2
    "count: 12\n"             // 3
    "verbose: yes\n"          // 4
    "peers: [a, b]\n"         // 5
    "nothing: ~\n"            // 6
    "blank: \"\"\n"           // 7
    "confirmation:\n"         // 8
    "  mode: edgy\n"          // 9
    "  hold: 3\n"             // 10
    "  window:\n"             // 11
    "    frames: 40\n"        // 12
    "gestures:\n"             // 13
    "  - A\n"                 // 14
    "  - [B, C]\n";           // 15

Config service() {
  auto c = Config::parse(kService, "svc.yaml");
  EXPECT_TRUE(c.ok()) << c.error().message;
  return std::move(c.value());
}

// --- load and parse -------------------------------------------------------------

TEST(ConfigTest, LoadReadsAFileAndNamesItInMessages) {
  TempDir dir("config");
  const std::string p = dir.write("vehicle.yaml", "id: auv\nhold: 9\n");
  auto c = Config::load(p);
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->file(), p);
  EXPECT_EQ(*c->text("id", ""), "auv");
  EXPECT_EQ(c->integer("hold", 0, 5, 0).error().message, p + ":2: hold: 9 is outside [0, 5]");
}

TEST(ConfigTest, LoadNamesAFileItCannotRead) {
  TempDir dir("config");
  const std::string p = dir.file("missing.yaml");
  auto c = Config::load(p);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().message, p + ": cannot open: No such file or directory");
}

TEST(ConfigTest, AnEmptyPathIsAnEmptyConfiguration) {
  auto c = Config::load("");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->file(), "(no configuration)");
  EXPECT_FALSE(c->has("id"));
  EXPECT_EQ(*c->text("id", "fallback"), "fallback");
  EXPECT_EQ(*c->integer("count", 0, 10, 7), 7);
  EXPECT_TRUE(c->only({}).ok());
  EXPECT_EQ(c->where("id"), "(no configuration): id") << "no line to name";
}

TEST(ConfigTest, AFileOfCommentsIsEmpty) {
  auto c = Config::parse("# nothing set yet\n\n", "svc.yaml");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_FALSE(c->has("id"));
  EXPECT_TRUE(c->only({}).ok());
}

TEST(ConfigTest, AParseErrorNamesTheFileAndTheLine) {
  // The wording after the line is yaml-cpp's; the place is ours.
  auto unclosed = Config::parse("id: diver\nrate: [1, 2\ncount: 3\n", "svc.yaml");
  ASSERT_FALSE(unclosed.ok());
  EXPECT_EQ(unclosed.error().message.rfind("svc.yaml:3: ", 0), 0u) << unclosed.error().message;

  auto indented = Config::parse("id: diver\n  rate: 2\n", "svc.yaml");
  ASSERT_FALSE(indented.ok());
  EXPECT_EQ(indented.error().message.rfind("svc.yaml:2: ", 0), 0u) << indented.error().message;
  EXPECT_GT(indented.error().message.size(), std::string("svc.yaml:2: ").size()) << "and says what is wrong";
}

TEST(ConfigTest, AFileThatIsNotAMappingIsAnError) {
  EXPECT_EQ(Config::parse("- id\n- rate\n", "svc.yaml").error().message,
            "svc.yaml:1: expected a mapping of keys to values");
  EXPECT_EQ(Config::parse("# a comment\n\njust words\n", "svc.yaml").error().message,
            "svc.yaml:3: expected a mapping of keys to values");
}

// --- values ---------------------------------------------------------------------------

TEST(ConfigTest, HasIsFalseForAnAbsentOrNullKey) {
  const Config c = service();
  EXPECT_TRUE(c.has("id"));
  EXPECT_TRUE(c.has("blank")) << "an empty string is a value";
  EXPECT_FALSE(c.has("nothing"));
  EXPECT_FALSE(c.has("absent"));
}

TEST(ConfigTest, TextReadsAValueOrTheFallback) {
  const Config c = service();
  EXPECT_EQ(*c.text("id", "x"), "diver");
  EXPECT_EQ(*c.text("rate", "x"), "2.5");
  EXPECT_EQ(*c.text("blank", "x"), "");
  EXPECT_EQ(*c.text("nothing", "x"), "x") << "null stands for 'not set'";
  EXPECT_EQ(*c.text("absent", "x"), "x");
  EXPECT_EQ(c.text("peers", "x").error().message, "svc.yaml:5: peers: expected a value, not a list or mapping");
}

TEST(ConfigTest, NumberReadsWithinAnInclusiveRange) {
  const Config c = service();
  EXPECT_DOUBLE_EQ(*c.number("rate", 0, 10, 1), 2.5);
  EXPECT_DOUBLE_EQ(*c.number("rate", 2.5, 2.5, 1), 2.5);
  EXPECT_DOUBLE_EQ(*c.number("count", 0, 100, 1), 12.0) << "a whole number is a number";
  EXPECT_DOUBLE_EQ(*c.number("absent", 0, 1, 0.5), 0.5);
  EXPECT_EQ(c.number("rate", 0, 1, 0.5).error().message, "svc.yaml:2: rate: 2.5 is outside [0, 1]");
  EXPECT_EQ(c.number("rate", 0.0001, 0.5, 0).error().message, "svc.yaml:2: rate: 2.5 is outside [0.0001, 0.5]");
}

TEST(ConfigTest, NumberNamesAValueThatIsNotANumber) {
  for (const std::string bad : {"fast", "0.5s", "nan", ".inf", "1e999", "''"}) {
    auto c = Config::parse("id: x\nrate: " + bad + "\n", "svc.yaml");
    ASSERT_TRUE(c.ok()) << c.error().message;
    auto v = c->number("rate", 0, 1, 0);
    ASSERT_FALSE(v.ok()) << bad;
    const std::string shown = bad == "''" ? "" : bad;
    EXPECT_EQ(v.error().message, "svc.yaml:2: rate: '" + shown + "' is not a number");
  }
  EXPECT_EQ(service().number("peers", 0, 1, 0).error().message,
            "svc.yaml:5: peers: expected a value, not a list or mapping");
}

TEST(ConfigTest, IntegerReadsAWholeNumberWithinAnInclusiveRange) {
  const Config c = service();
  EXPECT_EQ(*c.integer("count", 0, 12, 1), 12);
  EXPECT_EQ(*c.integer("absent", 0, 12, 4), 4);
  EXPECT_EQ(c.integer("count", 0, 10, 1).error().message, "svc.yaml:3: count: 12 is outside [0, 10]");
  auto neg = Config::parse("offset: -3\n", "svc.yaml");
  EXPECT_EQ(*neg->integer("offset", -5, 5, 0), -3);
  auto max = Config::parse("seed: 9223372036854775807\n", "svc.yaml");
  EXPECT_EQ(*max->integer("seed", 0, INT64_MAX, 0), INT64_MAX);
}

TEST(ConfigTest, IntegerNamesAValueThatIsNotAWholeNumber) {
  for (const std::string bad : {"2.5", "twelve", "12x", "0x10", "99999999999999999999"}) {
    auto c = Config::parse("count: " + bad + "\n", "svc.yaml");
    ASSERT_TRUE(c.ok()) << c.error().message;
    auto v = c->integer("count", 0, 100, 0);
    ASSERT_FALSE(v.ok()) << bad;
    EXPECT_EQ(v.error().message, "svc.yaml:1: count: '" + bad + "' is not a whole number");
  }
}

TEST(ConfigTest, FlagReadsTrueOrFalseInTheirYamlSpellings) {
  for (const std::string yes : {"true", "yes", "on"}) {
    EXPECT_TRUE(*Config::parse("v: " + yes + "\n", "svc.yaml")->flag("v", false)) << yes;
  }
  for (const std::string no : {"false", "no", "off"}) {
    EXPECT_FALSE(*Config::parse("v: " + no + "\n", "svc.yaml")->flag("v", true)) << no;
  }
  const Config c = service();
  EXPECT_TRUE(*c.flag("verbose", false));
  EXPECT_TRUE(*c.flag("absent", true));
  EXPECT_EQ(c.flag("id", false).error().message, "svc.yaml:1: id: 'diver' is not true or false");
}

TEST(ConfigTest, TextsReadsAListOrASingleValue) {
  const Config c = service();
  EXPECT_EQ(*c.texts("peers"), (Texts{"a", "b"}));
  EXPECT_EQ(*c.texts("id"), Texts{"diver"}) << "one value is a list of one";
  EXPECT_EQ(*c.texts("absent"), Texts{});
  EXPECT_EQ(*c.texts("nothing"), Texts{});
  auto block = Config::parse("peers:\n  - a\n  - b\nnone: []\n", "svc.yaml");
  EXPECT_EQ(*block->texts("peers"), (Texts{"a", "b"}));
  EXPECT_EQ(*block->texts("none"), Texts{});
}

TEST(ConfigTest, TextsNamesTheItemThatIsNotAValue) {
  const Config c = service();
  EXPECT_EQ(c.texts("gestures").error().message, "svc.yaml:15: gestures[1]: expected a value, not a list or mapping")
      << "the line of the item, not of the key";
  EXPECT_EQ(c.texts("confirmation").error().message.substr(0, 9), "svc.yaml:");
  EXPECT_NE(c.texts("confirmation").error().message.find(" confirmation: expected a list"), std::string::npos);
}

// --- sections, only(), where() ---------------------------------------------------------

TEST(ConfigTest, ASectionNamesItsKeysWithTheirPath) {
  const Config c = service();
  auto s = c.section("confirmation");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->file(), "svc.yaml");
  EXPECT_EQ(*s->text("mode", ""), "edgy");
  EXPECT_EQ(s->integer("hold", 0, 2, 0).error().message, "svc.yaml:10: confirmation.hold: 3 is outside [0, 2]");
  auto w = s->section("window");
  ASSERT_TRUE(w.ok()) << w.error().message;
  EXPECT_EQ(w->integer("frames", 1, 30, 1).error().message,
            "svc.yaml:12: confirmation.window.frames: 40 is outside [1, 30]");
}

TEST(ConfigTest, AnAbsentSectionIsEmpty) {
  const Config c = service();
  auto s = c.section("recognition");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_FALSE(s->has("threshold"));
  EXPECT_DOUBLE_EQ(*s->number("threshold", 0, 1, 0.95), 0.95);
  EXPECT_TRUE(s->only({}).ok());
  EXPECT_EQ(s->where("threshold"), "svc.yaml: recognition.threshold");
}

TEST(ConfigTest, ASectionThatIsNotAMappingIsAnError) {
  const Config c = service();
  EXPECT_EQ(c.section("id").error().message, "svc.yaml:1: id: expected a mapping of keys to values");
  EXPECT_EQ(c.section("peers").error().message, "svc.yaml:5: peers: expected a mapping of keys to values");
}

TEST(ConfigTest, OnlyNamesTheFirstUnknownKeyAndTheKnownOnes) {
  const Config c = service();
  EXPECT_TRUE(c.only({"id", "rate", "count", "verbose", "peers", "nothing", "blank", "confirmation", "gestures"}).ok());
  EXPECT_EQ(c.only({"id", "count"}).message(), "svc.yaml:2: unknown key 'rate' (known: count, id)");
  auto s = c.section("confirmation");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->only({"mode", "window"}).message(),
            "svc.yaml:10: unknown key 'confirmation.hold' (known: mode, window)");
}

TEST(ConfigTest, LookingUpAnAbsentKeyDoesNotMakeItPresent) {
  // Config looks keys up with yaml-cpp's non-const operator[], which leaves a
  // placeholder for a key it does not find; has() and only() must still see
  // just the keys that were written.
  const Config c = service();
  (void)c.text("typo", "");
  (void)c.has("other");
  (void)c.where("third");
  (void)c.section("fourth");
  EXPECT_FALSE(c.has("typo"));
  EXPECT_TRUE(c.only({"id", "rate", "count", "verbose", "peers", "nothing", "blank", "confirmation", "gestures"}).ok());
}

TEST(ConfigTest, WhereNamesTheFileTheLineAndTheKey) {
  const Config c = service();
  EXPECT_EQ(c.where("count"), "svc.yaml:3: count");
  EXPECT_EQ(c.where("absent"), "svc.yaml:1: absent") << "an absent key: where its mapping starts";
  auto s = c.section("confirmation");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->where("hold"), "svc.yaml:10: confirmation.hold");
  EXPECT_EQ(s->where("absent"), "svc.yaml:9: confirmation.absent");
}

}  // namespace
}  // namespace afeis
