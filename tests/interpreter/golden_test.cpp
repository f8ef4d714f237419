// Runs every tests/interpreter/golden/*.afeis file through the interpreter
// and compares the events with the file's expectations, written in comments:
//   // keymaps: DIR            keymap set, relative to the source root
//   // limit: max_commands=N   (or max_steps=N, max_statement_signals=N)
//   // expect: {json}          the next event, as `afeis dryrun` prints it
//   // end: statement          the input ends mid-statement (default: between)
//   // signals: N              the file holds N signals (a task's complexity)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "afeis/interpreter/interpreter.hpp"

namespace ki = afeis::interpreter;
namespace fs = std::filesystem;

namespace {

const fs::path kRoot = AFEIS_SOURCE_DIR;

struct Golden {
  std::string keymaps;
  ki::Limits limits;
  std::vector<std::string> expect;
  bool ends_mid_statement = false;
  long signals = -1;
  std::string text;
};

Golden read_golden(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream buf;
  buf << in.rdbuf();
  Golden g;
  g.text = buf.str();
  std::istringstream lines(g.text);
  std::string line;
  auto directive = [&line](const std::string& name, std::string* value) {
    const std::string tag = "// " + name + ":";
    auto at = line.find(tag);
    if (at == std::string::npos) return false;
    *value = line.substr(at + tag.size());
    value->erase(0, value->find_first_not_of(' '));
    value->erase(value->find_last_not_of(" \r") + 1);
    return true;
  };
  std::string v;
  while (std::getline(lines, line)) {
    if (directive("keymaps", &v)) g.keymaps = v;
    if (directive("expect", &v)) g.expect.push_back(v);
    if (directive("end", &v)) g.ends_mid_statement = v == "statement";
    if (directive("signals", &v)) g.signals = std::stol(v);
    if (directive("limit", &v)) {
      const auto eq = v.find('=');
      const std::string key = v.substr(0, eq);
      const long long n = std::stoll(v.substr(eq + 1));
      if (key == "max_commands") g.limits.max_commands = n;
      else if (key == "max_steps") g.limits.max_steps = n;
      else if (key == "max_statement_signals") g.limits.max_statement_signals = n;
      else ADD_FAILURE() << path << ": unknown limit " << key;
    }
  }
  return g;
}

std::vector<std::string> golden_files() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(kRoot / "tests/interpreter/golden")) {
    if (e.path().extension() == ".afeis") out.push_back(e.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

class GoldenTest : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenTest, EventsMatchExpectations) {
  const fs::path path = kRoot / "tests/interpreter/golden" / GetParam();
  Golden g = read_golden(path);
  ASSERT_FALSE(g.keymaps.empty()) << path << " has no '// keymaps:' line";
  ASSERT_FALSE(g.expect.empty()) << path << " expects nothing";
  auto keymaps = ki::load_keymap_set((kRoot / g.keymaps).string());
  ASSERT_TRUE(keymaps.ok()) << keymaps.error().message;

  ki::InterpreterOptions options;
  options.limits = g.limits;
  ki::Interpreter interpreter(std::move(keymaps.value()), options);
  std::vector<std::string> got;
  const std::vector<std::string> signals = ki::split_signals(g.text);
  for (const std::string& s : signals) {
    for (const ki::Event& e : interpreter.feed(s).events) got.push_back(ki::to_json(e));
  }
  EXPECT_EQ(got, g.expect) << path;
  EXPECT_EQ(interpreter.in_statement(), g.ends_mid_statement) << path;
  if (g.signals >= 0) {
    EXPECT_EQ(static_cast<long>(signals.size()), g.signals) << path;
  }
}

INSTANTIATE_TEST_SUITE_P(Files, GoldenTest, ::testing::ValuesIn(golden_files()),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string name = p.param.substr(0, p.param.find('.'));
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

}  // namespace
