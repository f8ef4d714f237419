// The afeis program run as a user runs it: a real process, real files, its
// exit code and what it prints.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "run_afeis.hpp"
#include "temp_dir.hpp"

namespace {

using afeis::testing::Outcome;
using afeis::testing::TempDir;
Outcome afeis(const std::string& args, const std::string& input = "") {
  return afeis::testing::run_afeis(args, input);
}

const char* kWorkedExample = "A 1 D A 1 D 1 1 D 2 D A 0 B A 3 A C 1 B";
const char* kWorkedProgram =
    R"({"kind":"program","commands":[{"name":"DOWN","args":[1]},{"name":"SNAPSHOT","args":[]},)"
    R"({"name":"DOWN","args":[1]},{"name":"SNAPSHOT","args":[]},{"name":"DOWN","args":[1]},)"
    R"({"name":"SNAPSHOT","args":[]}]})";

TEST(CliTest, DryrunPrintsThePapersExpansion) {
  Outcome r = afeis(std::string("dryrun --keymaps keymaps/paper --signals '") + kWorkedExample + "'");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, std::string(R"({"kind":"define","function":1})") + "\n" + kWorkedProgram + "\n");
}

TEST(CliTest, DryrunReadsStandardInputWithComments) {
  Outcome r = afeis("dryrun --keymaps keymaps/paper",
                "A 1 D  // DEF 1\nA 1 D 1 1 D 2 D A 0 B\n# call it\nA 3 A C 1 B\n");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find(kWorkedProgram), std::string::npos) << r.out;
}

TEST(CliTest, DryrunExitsOneMidStatementAndOnError) {
  Outcome mid = afeis("dryrun --keymaps keymaps/paper --signals 'A 1 A 0'");
  EXPECT_EQ(mid.code, 1);
  EXPECT_NE(mid.out.find("in the middle of a statement: A 1 A 0"), std::string::npos) << mid.out;
  Outcome bad = afeis("dryrun --keymaps keymaps/paper --signals 'A 1 A E B'");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find(R"("kind":"error","index":3,"signal":"E")"), std::string::npos) << bad.out;
}

TEST(CliTest, DryrunBoundsTheNestingDepthAndSaysWhere) {
  std::string deep;
  for (int i = 0; i < 1000; ++i) deep += "A 1 A ";
  deep += "point_up";
  for (int i = 0; i < 1000; ++i) deep += " B";
  Outcome r = afeis("dryrun --keymaps keymaps/field --max-signals 1000000 --max-depth 3", deep);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find(R"json({"kind":"error","index":9,"signal":"A","rule":"exp","message":"nested too deeply at signal 9: more than 3 loops and function calls inside each other (the limit)"})json"),
            std::string::npos)
      << r.out.substr(0, 2000);
  Outcome bad = afeis("dryrun --keymaps keymaps/field --max-depth 0 --signals 'A'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("max-depth"), std::string::npos) << bad.out;
}

TEST(CliTest, UnknownFlagAndMissingValueAreUsageErrors) {
  Outcome unknown = afeis("dryrun --keymaps keymaps/paper --colour red");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.out.find("unknown flag '--colour'"), std::string::npos) << unknown.out;
  Outcome missing = afeis("dryrun --keymaps");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("'--keymaps' needs a value"), std::string::npos) << missing.out;
  Outcome no_keymaps = afeis("dryrun --signals 'A'");
  EXPECT_EQ(no_keymaps.code, 2);
  Outcome bad_number = afeis("dryrun --keymaps keymaps/paper --max-commands ten --signals A");
  EXPECT_EQ(bad_number.code, 2);
  EXPECT_NE(bad_number.out.find("--max-commands must be a whole number"), std::string::npos);
  EXPECT_EQ(afeis("frobnicate").code, 2);
  EXPECT_EQ(afeis("keymap frobnicate").code, 2);
  EXPECT_EQ(afeis("keymap check").code, 2);
}

// The services check their flags and configuration before they touch DDS:
// a mistake is a usage error naming the file, the line and the key.
TEST(CliTest, ServicesNameABadFlagOrConfigurationAndExitTwo) {
  const TempDir dir("cli_cfg");
  const std::string mode_yaml = dir.write("mode.yaml", "id: x\nconfirmation:\n  mode: edgy\n");
  const std::string key_yaml = dir.write("key.yaml", "id: sim-1\nidd: x\n");
  const std::string range_yaml = dir.write("range.yaml", "sim:\n  speed: -1\n");
  Outcome mode = afeis("interpreter --keymaps keymaps/field --config " + mode_yaml);
  EXPECT_EQ(mode.code, 2);
  EXPECT_NE(mode.out.find("mode.yaml:3: confirmation.mode: 'edgy' is not edge or window"), std::string::npos)
      << mode.out;
  Outcome key = afeis("vehicle --config " + key_yaml);
  EXPECT_EQ(key.code, 2);
  EXPECT_NE(key.out.find("key.yaml:2: unknown key 'idd'"), std::string::npos) << key.out;
  Outcome range = afeis("vehicle --config " + range_yaml);
  EXPECT_EQ(range.code, 2);
  EXPECT_NE(range.out.find("range.yaml:2: sim.speed: -1 is outside [0.01, 20]"), std::string::npos) << range.out;
  Outcome camera = afeis("recognizer --camera v4l3:x");
  EXPECT_EQ(camera.code, 2);
  EXPECT_NE(camera.out.find("camera 'v4l3:x'"), std::string::npos) << camera.out;
  Outcome adapter = afeis("vehicle --adapter mavlink2");
  EXPECT_EQ(adapter.code, 2);
  EXPECT_NE(adapter.out.find("unknown adapter 'mavlink2'"), std::string::npos) << adapter.out;
  Outcome domain = afeis("console --domain 999");
  EXPECT_EQ(domain.code, 2);
  EXPECT_NE(domain.out.find("--domain"), std::string::npos) << domain.out;
  EXPECT_EQ(afeis("interpreter --keymaps keymaps/field --bogus").code, 2);
  EXPECT_EQ(afeis("interpreter").code, 2);  // no keymaps
}

TEST(CliTest, EverySubcommandHasHelp) {
  for (const char* cmd : {"--help", "dryrun --help", "keymap --help", "keymap check --help",
                          "calibrate --help", "recognizer --help", "interpreter --help", "vehicle --help",
                          "console --help", "launch --help", "demo --help"}) {
    Outcome r = afeis(cmd);
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_NE(r.out.find("usage: afeis"), std::string::npos) << cmd << ": " << r.out;
  }
}

TEST(CliTest, KeymapCheckAcceptsTheShippedSets) {
  for (const char* dir : {"keymaps/paper", "keymaps/field"}) {
    Outcome r = afeis(std::string("keymap check ") + dir + " --vocabulary keymaps/vocabulary.txt");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find(": ok"), std::string::npos) << r.out;
  }
}

TEST(CliTest, KeymapCheckReportsEveryProblemWithFileAndLine) {
  Outcome r = afeis("keymap check tests/app/bad_keymaps");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("tests/app/bad_keymaps/0.ini:8:"), std::string::npos) << r.out;   // UNDO=B
  EXPECT_NE(r.out.find("tests/app/bad_keymaps/0.ini:12:"), std::string::npos) << r.out;  // 0 twice
  EXPECT_NE(r.out.find("tests/app/bad_keymaps/0.ini:14:"), std::string::npos) << r.out;  // [colours]
  Outcome dryrun = afeis("dryrun --keymaps tests/app/bad_keymaps --signals A");
  EXPECT_EQ(dryrun.code, 2) << dryrun.out;
  EXPECT_NE(dryrun.out.find("0.ini:12:"), std::string::npos) << dryrun.out;
}

TEST(CliTest, KeymapCheckNamesGesturesOutsideTheVocabulary) {
  Outcome r = afeis("keymap check keymaps/paper --vocabulary tests/app/small_vocabulary.txt");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("unknown gesture"), std::string::npos) << r.out;
}

// A diver signing the worked example at 30 frames/s: each gesture held
// 0.8 s, 0.3 s of transient frames between gestures (other classes, no hand,
// low confidence), as the paper's palm-to-fist figure shows.
std::string worked_example_frames() {
  std::string out = "# t_ms gesture confidence\n";
  long t = 0;
  int k = 0;
  const char* transient[] = {"C", "-", "3", "E"};
  for (const char* g : {"A", "1", "D", "A", "1", "D", "1", "1", "D", "2", "D", "A", "0", "B",
                               "A", "3", "A", "C", "1", "B"}) {
    for (int i = 0; i < 24; ++i, t += 33) out += std::to_string(t) + " " + std::string(g) + " 0.93\n";
    for (int i = 0; i < 9; ++i, t += 33, ++k) {
      const std::string noise = transient[k % 4];
      out += std::to_string(t) + " " + noise + (noise == "-" ? " 0\n" : " 0.4\n");
    }
  }
  return out;
}

TEST(CliTest, DryrunFramesGoThroughTheConfirmationFilter) {
  const TempDir dir("cli_frames");
  const std::string path = dir.write("worked.frames", worked_example_frames());
  Outcome r = afeis("dryrun --keymaps keymaps/paper --frames " + path);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find(kWorkedProgram), std::string::npos) << r.out;
  std::size_t signals = 0;
  for (std::size_t at = 0; (at = r.out.find("\"kind\":\"signal\"", at)) != std::string::npos; ++at) {
    ++signals;
  }
  EXPECT_EQ(signals, 20u) << r.out;  // one per held gesture, none for the transients
}

TEST(CliTest, DryrunFramesRejectsABadLineNamingIt) {
  const TempDir dir("cli_frames");
  const std::string path = dir.write("bad.frames", "0 A 0.9\n33 A\n");
  Outcome r = afeis("dryrun --keymaps keymaps/paper --frames " + path);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(path + ":2:"), std::string::npos) << r.out;
}

TEST(CliTest, CalibrateWritesAConfigurationThatFindsTheGlove) {
  const TempDir dir("cli_calibrate");
  const std::string img = dir.file("glove.png");
  const std::string out = dir.file("glove.yaml");
  const std::string preview = dir.file("glove_preview.png");
  cv::Mat3b f(240, 320, cv::Vec3b(120, 90, 30));
  cv::ellipse(f, {160, 140}, {40, 60}, 0, 0, 360, cv::Scalar(30, 200, 40), cv::FILLED);  // green
  cv::imwrite(img, f);
  Outcome r = afeis("calibrate --image " + img + " --roi 110,70,100,140 --out " + out + " --preview " + preview);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("hand found at 120,80"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(out));
  EXPECT_EQ(cv::imread(preview).size(), cv::Size(640, 240));
  Outcome bad_roi = afeis("calibrate --image " + img + " --roi 1,2,3 --out " + out);
  EXPECT_EQ(bad_roi.code, 2);
  EXPECT_NE(bad_roi.out.find("--roi must be x,y,w,h"), std::string::npos) << bad_roi.out;
  Outcome no_image = afeis("calibrate --image /no/such.png --out " + out);
  EXPECT_EQ(no_image.code, 2);
  EXPECT_NE(no_image.out.find("/no/such.png: cannot read"), std::string::npos) << no_image.out;
}

}  // namespace
