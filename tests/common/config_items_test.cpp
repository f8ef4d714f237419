// Config's lists of mappings (items), mappings of arbitrary keys (keys), the
// places its messages name (where), and the checks every mapping gets: a
// key given twice or written as a list is an error.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "afeis/common/config.hpp"
#include "eventually.hpp"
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

TEST(ConfigItemsTest, ReadsAListOfMappingsInOrder) {
  const Config c = parsed(
      "services:\n"
      "  - name: a\n"
      "    run: [console]\n"
      "  - {name: b, restart: always}\n");
  auto items = c.items("services");
  ASSERT_TRUE(items.ok()) << items.error().message;
  ASSERT_EQ(items->size(), 2u);
  const Config& a = (*items)[0];
  const Config& b = (*items)[1];
  EXPECT_EQ(a.text("name", "").value(), "a");
  EXPECT_EQ(a.texts("run").value(), std::vector<std::string>{"console"});
  EXPECT_EQ(b.text("restart", "never").value(), "always");
  EXPECT_FALSE(b.has("run"));
  // Each entry is named by its index in messages, from 0.
  EXPECT_EQ(a.where(), "f.yaml:2: services[0]");
  EXPECT_EQ(a.where("run"), "f.yaml:3: services[0].run");
  EXPECT_EQ(b.where("restart"), "f.yaml:4: services[1].restart");
  EXPECT_EQ(b.only({"name"}).message(), "f.yaml:4: unknown key 'services[1].restart' (known: name)");
}

TEST(ConfigItemsTest, ItemsInsideASectionCarryItsPrefix) {
  const Config c = parsed("set:\n  services:\n    - name: a\n");
  auto set = c.section("set");
  ASSERT_TRUE(set.ok()) << set.error().message;
  auto items = set->items("services");
  ASSERT_TRUE(items.ok()) << items.error().message;
  ASSERT_EQ(items->size(), 1u);
  EXPECT_EQ((*items)[0].where("name"), "f.yaml:3: set.services[0].name");
}

TEST(ConfigItemsTest, AbsentOrEmptyListHasNoItems) {
  const Config c = parsed("a: []\nb:\n");
  for (const char* key : {"a", "b", "missing"}) {
    auto items = c.items(key);
    ASSERT_TRUE(items.ok()) << key << ": " << items.error().message;
    EXPECT_TRUE(items->empty()) << key;
  }
}

TEST(ConfigItemsTest, RejectsAValueThatIsNotAListOfMappings) {
  EXPECT_EQ(parsed("services: console\n").items("services").error().message,
            "f.yaml:1: services: expected a list of mappings");
  EXPECT_EQ(parsed("services: {name: a}\n").items("services").error().message,
            "f.yaml:1: services: expected a list of mappings");
  // The entry that is not a mapping, on its own line.
  EXPECT_EQ(parsed("services:\n  - name: a\n  - console\n").items("services").error().message,
            "f.yaml:3: services[1]: expected a mapping of keys to values");
  EXPECT_EQ(parsed("services:\n  - [a, b]\n").items("services").error().message,
            "f.yaml:2: services[0]: expected a mapping of keys to values");
}

TEST(ConfigItemsTest, KeysInFileOrder) {
  const Config c = parsed("env:\n  ZED: 1\n  ALPHA: two\n  EMPTY:\nother: x\n");
  auto env = c.section("env");
  ASSERT_TRUE(env.ok()) << env.error().message;
  // A key without a value is listed, and has() tells it apart.
  EXPECT_EQ(env->keys(), (std::vector<std::string>{"ZED", "ALPHA", "EMPTY"}));
  EXPECT_FALSE(env->has("EMPTY"));
  EXPECT_EQ(env->text("ALPHA", "").value(), "two");
  EXPECT_EQ(c.keys(), (std::vector<std::string>{"env", "other"}));
}

TEST(ConfigItemsTest, KeysOfNothingIsEmpty) {
  EXPECT_TRUE(parsed("").keys().empty());
  EXPECT_TRUE(parsed("a: 1\n").section("missing").value().keys().empty());
}

TEST(ConfigItemsTest, RejectsAKeyGivenTwice) {
  EXPECT_EQ(parse_error("a: 1\nb: 2\na: 3\n"), "f.yaml:3: a: given twice (first at line 1)");
  EXPECT_EQ(parsed("env:\n  A: 1\n  A: 2\n").section("env").error().message,
            "f.yaml:3: env.A: given twice (first at line 2)");
  EXPECT_EQ(parsed("services:\n  - name: a\n    run: [x]\n    run: [y]\n").items("services").error().message,
            "f.yaml:4: services[0].run: given twice (first at line 3)");
}

TEST(ConfigItemsTest, RejectsAKeyThatIsNotAValue) {
  EXPECT_EQ(parse_error("? [a, b]\n: 1\n"), "f.yaml:1: a key must be a value, not a list or mapping");
  EXPECT_EQ(parsed("env:\n  ? {a: 1}\n  : x\n").section("env").error().message,
            "f.yaml:2: env: a key must be a value, not a list or mapping");
}

TEST(ConfigItemsTest, WhereNamesTheKeysLineAndAListEntrysLine) {
  const Config c = parsed("a:\nb:\n  - x\n  - y\nc: z\n");
  // The key's line, also for a value that YAML places on a later line.
  EXPECT_EQ(c.where("a"), "f.yaml:1: a");
  EXPECT_EQ(c.where("b"), "f.yaml:2: b");
  EXPECT_EQ(c.where("b", 1), "f.yaml:4: b[1]");
  // No such entry: the key itself.
  EXPECT_EQ(c.where("b", 2), "f.yaml:2: b");
  EXPECT_EQ(c.where("c", 0), "f.yaml:5: c");
  // An absent key: the mapping's line.
  EXPECT_EQ(c.where("missing"), "f.yaml:1: missing");
  EXPECT_EQ(c.where(), "f.yaml:1");
  EXPECT_EQ(c.texts("b").value(), (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(parsed("b: [x, [y]]\n").texts("b").error().message,
            "f.yaml:1: b[1]: expected a value, not a list or mapping");
}

TEST(ConfigItemsTest, AnEmptyDocumentStartsAtLineOne) {
  const Config c = parsed("# nothing but a comment\n");
  EXPECT_EQ(c.where(), "f.yaml:1");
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
  // A FIFO (or a device) is refused before anything is read: opening one for
  // reading would wait for a writer for ever. A writer that never comes is
  // let in below only to unblock a load that waited.
  const std::string fifo = dir.file("fifo.yaml");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::atomic<bool> done{false};
  std::string fifo_error;
  std::thread loader([&] {
    auto r = Config::load(fifo);
    fifo_error = r.ok() ? "(loaded)" : r.error().message;
    done = true;
  });
  const bool in_time = afeis::testing::eventually([&] { return done.load(); }, std::chrono::seconds(2));
  if (!in_time) ::close(::open(fifo.c_str(), O_WRONLY | O_NONBLOCK));
  loader.join();
  EXPECT_TRUE(in_time) << "Config::load waited on a FIFO";
  EXPECT_EQ(fifo_error, fifo + ": cannot open: not a regular file (a FIFO)");
  auto device = Config::load("/dev/zero");
  ASSERT_FALSE(device.ok());
  EXPECT_EQ(device.error().message, "/dev/zero: cannot open: not a regular file (a character device)");
  auto loaded = Config::load(dir.write("ok.yaml", "items:\n  - {a: 1}\n"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->items("items").value().at(0).where("a"), dir.file("ok.yaml") + ":2: items[0].a");
}

}  // namespace
}  // namespace afeis
