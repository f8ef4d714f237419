// Config: the checks every mapping gets (a key given twice or written as a
// list is an error), the places its messages name (where), and the files
// load() cannot read.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "afeis/common/config.hpp"
#include "temp_dir.hpp"

namespace afeis {
namespace {

Config parsed(const std::string& text) {
  auto c = Config::parse(text, "f.yaml");
  EXPECT_TRUE(c.ok()) << c.error().message;
  return c.ok() ? c.value() : Config::parse("", "f.yaml").value();
}

std::string parse_error(const std::string& text) {
  auto c = Config::parse(text, "f.yaml");
  return c.ok() ? "(parsed)" : c.error().message;
}

TEST(ConfigItemsTest, RejectsAKeyGivenTwice) {
  EXPECT_EQ(parse_error("a: 1\nb: 2\na: 3\n"), "f.yaml:3: a: given twice (first at line 1)");
  EXPECT_EQ(parsed("env:\n  A: 1\n  A: 2\n").section("env").error().message,
            "f.yaml:3: env.A: given twice (first at line 2)");
}

TEST(ConfigItemsTest, RejectsAKeyThatIsNotAValue) {
  EXPECT_EQ(parse_error("? [a, b]\n: 1\n"), "f.yaml:1: a key must be a value, not a list or mapping");
  EXPECT_EQ(parsed("env:\n  ? {a: 1}\n  : x\n").section("env").error().message,
            "f.yaml:2: env: a key must be a value, not a list or mapping");
}

TEST(ConfigItemsTest, WhereNamesTheKeysLine) {
  const Config c = parsed("a:\nb:\n  - x\n  - y\nc: z\n");
  // The key's line, also for a value that YAML places on a later line.
  EXPECT_EQ(c.where("a"), "f.yaml:1: a");
  EXPECT_EQ(c.where("b"), "f.yaml:2: b");
  EXPECT_EQ(c.where("c"), "f.yaml:5: c");
  // An absent key: the mapping's line.
  EXPECT_EQ(c.where("missing"), "f.yaml:1: missing");
}

TEST(ConfigItemsTest, AnEmptyDocumentStartsAtLineOne) {
  const Config c = parsed("# nothing but a comment\n");
  EXPECT_EQ(c.where("services"), "f.yaml:1: services");
  // No file at all: no line to name.
  EXPECT_EQ(Config::load("").value().where("id"), "(no configuration): id");
}

TEST(ConfigItemsTest, LoadNamesAFileItCannotRead) {
  afeis::testing::TempDir dir("config");
  auto missing = Config::load(dir.file("missing.yaml"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, dir.file("missing.yaml") + ": cannot open: No such file or directory");
  auto directory = Config::load(dir.path());
  ASSERT_FALSE(directory.ok());
  EXPECT_EQ(directory.error().message, dir.path() + ": is a directory, not a file");
}

}  // namespace
}  // namespace afeis
