// afeis trials as a user runs it, on a small slice: the JSON's shape, the
// same table from the same seed whatever the thread count, the report and
// its chart, and clear errors for bad flags.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "run_afeis.hpp"
#include "temp_dir.hpp"

namespace afeis::testing {
namespace {

std::string last_line(const std::string& out) {
  std::string s = out;
  while (!s.empty() && s.back() == '\n') s.pop_back();
  const auto nl = s.rfind('\n');
  return nl == std::string::npos ? s : s.substr(nl + 1);
}

TEST(TrialsCli, SliceIsReproducibleAndShaped) {
  const TempDir dir("trials");
  // One interaction per cell: the closed-loop diver takes twice as long as a
  // script, and two cells are still two items for two threads.
  const std::string slice = "trials --tasks 1,4 --n 1 --variants ten --seed 5 ";
  const Outcome one = run_afeis(slice + "--threads 1 --report '" + dir.path() + "/r.md'");
  ASSERT_EQ(one.code, 0) << one.out;
  const Outcome two = run_afeis(slice + "--threads 2");
  ASSERT_EQ(two.code, 0) << two.out;
  const std::string json = last_line(one.out);
  const std::regex shape(
      R"(\{"cells":\[\{"task":1,"variant":"ten","success":[01],"n":1,"wrong_program":0\},)"
      R"(\{"task":4,"variant":"ten","success":[01],"n":1,"wrong_program":0\}\],"min_success_rate":(0|1)\})");
  // With read-back (the default) no different program is ever sent.
  EXPECT_TRUE(std::regex_match(json, shape)) << json;
  EXPECT_NE(one.out.find("reject threshold 0.8, feedback readback, signals shown on"), std::string::npos) << one.out;
  EXPECT_EQ(json, last_line(two.out)) << "same seed, another thread count";
  // The paper's column is printed beside ours.
  EXPECT_NE(one.out.find("paper S/F"), std::string::npos) << one.out;
  std::ifstream md(dir.path() + "/r.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("| 4 | ten | 10/10 | 10/10 | 10/0 |"), std::string::npos) << text.str();
  const cv::Mat png = cv::imread(dir.path() + "/r.png");
  EXPECT_FALSE(png.empty());
}

TEST(TrialsCli, BadFlagsNamed) {
  struct Case {
    const char* args;
    const char* message;
  };
  for (const Case& c : {Case{"--tasks 9", "--tasks: '9' is not a task (tasks are 1 to 8"},
                        Case{"--tasks 1,1", "--tasks: '1' given twice"},
                        Case{"--variants foo", "--variants: 'foo' is not a variant (minimal, ten or none)"},
                        Case{"--n 0", "--n must be a whole number from 1 to 100000, got '0'"},
                        Case{"--mode fast", "--mode must be 'edge' or 'window', got 'fast'"},
                        Case{"--feedback eyes", "--feedback must be 'none', 'display' or 'readback', got 'eyes'"},
                        Case{"--repeat-gap-ms -1", "--repeat-gap-ms must be a whole number from 0 to 600000, got '-1'"},
                        Case{"--rejection maybe", "--rejection must be 'on' or 'off', got 'maybe'"},
                        Case{"--show-signals yes", "--show-signals must be 'on' or 'off', got 'yes'"},
                        Case{"--reject-threshold 1.5", "--reject-threshold must be a number from 0 to 1, got '1.5' (or 'model')"},
                        Case{"--golden /nonexistent-trials", "/nonexistent-trials: cannot read the task folder"}}) {
    const Outcome r = run_afeis(std::string("trials ") + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
  }
}

}  // namespace
}  // namespace afeis::testing
