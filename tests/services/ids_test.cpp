// Ids are names, never paths: one rule, checked at every entry.
#include <gtest/gtest.h>

#include <filesystem>

#include "ids.hpp"
#include "interpreter_settings.hpp"
#include "temp_dir.hpp"
#include "vehicle_settings.hpp"

namespace afeis::services {
namespace {

using testing::TempDir;

TEST(IdTest, NamesOfLettersDigitsDotsDashesAndUnderscoresPass) {
  for (const std::string& id : std::vector<std::string>{"sim-1", "interpreter", "camera_2", "a", "B.7", std::string(kMaxIdLength, 'x')}) {
    EXPECT_TRUE(check_id(id, "--id").ok()) << id;
  }
}

TEST(IdTest, EachBrokenRuleIsNamed) {
  struct Case {
    std::string id, rule;
  };
  const Case cases[] = {
      {"", "--id: an id may not be empty"},
      {"../../etc/evil", "--id: '../../etc/evil': must start with a letter or a digit"},
      {"a/b", "--id: 'a/b': may hold only letters, digits and . _ - (an id is a name, not a path)"},
      {".hidden", "must start with a letter or a digit"},
      {"-x", "must start with a letter or a digit"},
      {"*", "must start with a letter or a digit"},
      {"sim 1", "may hold only letters"},
      {std::string(kMaxIdLength + 1, 'x'), "longer than 64 characters"},
      {"caf\xc3\xa9", "--id: 'caf\\xc3\\xa9': may hold only"},
      {std::string("a\nb"), "'a\\x0ab'"},
  };
  for (const auto& c : cases) {
    const Status st = check_id(c.id, "--id");
    ASSERT_FALSE(st.ok()) << c.id;
    EXPECT_NE(st.message().find(c.rule), std::string::npos) << st.message();
  }
}

TEST(IdTest, AProgramIdIsAnInterpreterIdAndANumber) {
  EXPECT_TRUE(check_program_id("interpreter/1", "program").ok());
  EXPECT_TRUE(check_program_id("diver-2/18446744073", "program").ok());
  for (const std::string bad : {"interpreter", "interpreter/", "interpreter/0", "interpreter/01", "interpreter/x",
                                "../x/1", "/1", "a b/1", "interpreter/99999999999999999999"}) {
    EXPECT_FALSE(check_program_id(bad, "program").ok()) << bad;
  }
}

Result<InterpreterSettings> interpreter(const std::vector<std::string>& args) {
  Flags flags = interpreter_flags();
  EXPECT_EQ(flags.parse(args), Flags::Outcome::kRun);
  return read_interpreter_settings(flags);
}

TEST(IdTest, AnInterpreterIdThatIsAPathIsRefusedFromTheFlagAndTheFile) {
  TempDir dir("ids");
  auto a = interpreter({"--keymaps", "keymaps/paper", "--state-dir", dir.path(), "--id", "../../etc/evil"});
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().message.rfind("--id: '../../etc/evil':", 0), 0u) << a.error().message;
  const std::string config = dir.write("i.yaml", "keymaps: keymaps/paper\nid: a/b\n");
  auto b = interpreter({"--config", config, "--state-dir", dir.path()});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("i.yaml:2: id: 'a/b': may hold only"), std::string::npos) << b.error().message;
  const std::string targets =
      dir.write("t.yaml", "keymaps: keymaps/paper\ntargets:\n  variable: 9\n  vehicles: [sim-1, ../x]\n");
  auto c = interpreter({"--config", targets});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("'../x'"), std::string::npos) << c.error().message;
  const std::string sources = dir.write("s.yaml", "keymaps: keymaps/paper\nsources: [camera-1, 'x y']\n");
  auto d = interpreter({"--config", sources});
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("s.yaml:2: sources: 'x y'"), std::string::npos) << d.error().message;
  // Nothing was written anywhere.
  EXPECT_FALSE(std::filesystem::exists(dir.file("a")));
}

TEST(IdTest, AVehicleIdThatIsAPathOrStarIsRefused) {
  for (const std::string id : {"../../etc/evil", "x/y", "*"}) {
    Flags flags = vehicle_flags();
    ASSERT_EQ(flags.parse({"--id", id}), Flags::Outcome::kRun);
    auto s = read_vehicle_settings(flags);
    ASSERT_FALSE(s.ok()) << id;
    EXPECT_EQ(s.error().message.rfind("--id: ", 0), 0u) << s.error().message;
  }
}

}  // namespace
}  // namespace afeis::services
