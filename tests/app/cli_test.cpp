// The afeis program run as a user runs it: a real process, real files, its
// exit code and what it prints.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eventually.hpp"
#include "as_nobody.hpp"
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
  // The web console's address and its ABORT switch, checked before anything starts.
  const std::pair<const char*, const char*> bad_addresses[] = {
      {"console --http 127.0.0.1:99999", "--http: \"127.0.0.1:99999\": the port must be a number from 0 to 65535"},
      {"console --http :8080", "--http: \":8080\": no address before the ':'"},
      {"demo --web localhost:port", "--web: \"localhost:port\": the port must be a number"}};
  for (const auto& [bad, says] : bad_addresses) {
    Outcome http = afeis(bad);
    EXPECT_EQ(http.code, 2) << bad;
    EXPECT_NE(http.out.find(says), std::string::npos) << bad << ": " << http.out;
  }
  Outcome abort = afeis("console --allow-abort");
  EXPECT_EQ(abort.code, 2);
  EXPECT_NE(abort.out.find("--allow-abort: only with --http"), std::string::npos) << abort.out;
  EXPECT_EQ(afeis("demo --allow-abort").code, 2);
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
  EXPECT_NE(no_image.out.find("/no/such.png: cannot open: No such file or directory"), std::string::npos) << no_image.out;
}

// ---- text inputs: every one read alike, every message and JSON line clean ----

// While it lives, lets go of any reader that opened `fifo` for reading (it
// opens the FIFO for writing and closes it: the reader sees an empty file),
// so that a program that wrongly waits on a FIFO fails the test instead of
// hanging it.
class FifoReleaser {
 public:
  explicit FifoReleaser(std::string fifo) : fifo_(std::move(fifo)) {
    ::mkfifo(fifo_.c_str(), 0644);
    thread_ = std::thread([this] {
      afeis::testing::eventually(
          [this] {
            if (stop_) return true;
            const int fd = ::open(fifo_.c_str(), O_WRONLY | O_NONBLOCK);  // ENXIO: no reader
            if (fd >= 0) {
              released_ = true;
              ::close(fd);
            }
            return false;
          },
          std::chrono::seconds(60), std::chrono::milliseconds(20));
    });
  }
  ~FifoReleaser() {
    stop_ = true;
    thread_.join();
  }
  bool released() const { return released_; }

 private:
  std::string fifo_;
  std::atomic<bool> stop_{false}, released_{false};
  std::thread thread_;
};

// Every byte printable ASCII or a line end, and no line longer than `width`.
::testing::AssertionResult is_clean_text(const std::string& out, std::size_t width = 300) {
  std::size_t line = 0;
  for (const char ch : out) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') {
      line = 0;
      continue;
    }
    if (c < 0x20 || c >= 0x7f) return ::testing::AssertionFailure() << "raw byte " << int(c);
    if (++line > width) return ::testing::AssertionFailure() << "a line longer than " << width;
  }
  return ::testing::AssertionSuccess();
}

TEST(CliTest, DryrunRefusesAFramesPathThatIsNotARegularFileNamingTheReason) {
  const TempDir dir("cli_text");
  const std::string loop = dir.file("loop");
  std::filesystem::create_symlink(loop, loop);
  const std::string missing = dir.file("missing.frames");
  const std::string fifo = dir.file("fifo.frames");
  const FifoReleaser releaser(fifo);
  const std::pair<std::string, std::string> cases[] = {
      {dir.path(), "Is a directory"},
      {missing, "No such file or directory"},
      {loop, "Too many levels of symbolic links"},
      {fifo, "not a regular file (a FIFO)"},
  };
  for (const auto& [path, reason] : cases) {
    Outcome r = afeis("dryrun --keymaps keymaps/paper --frames " + path);
    EXPECT_EQ(r.code, 2) << path << ": " << r.out;
    EXPECT_NE(r.out.find(path + ": cannot read the frame file: " + reason), std::string::npos) << r.out;
  }
  EXPECT_FALSE(releaser.released()) << "afeis opened the FIFO for reading";
}

TEST(CliTest, KeymapFilesDirectoriesAndVocabulariesThatCannotBeReadAreNamedWithTheReason) {
  const TempDir dir("cli_text");
  const std::string fifo_set = dir.file("fifo_set");
  std::filesystem::create_directories(fifo_set);
  const FifoReleaser releaser(fifo_set + "/0.ini");
  const std::string dir_set = dir.file("dir_set");
  std::filesystem::create_directories(dir_set + "/0.ini");
  for (const std::string& command : {std::string("keymap check "), std::string("dryrun --signals A --keymaps ")}) {
    Outcome fifo = afeis(command + fifo_set);
    EXPECT_EQ(fifo.code, 2) << fifo.out;
    EXPECT_NE(fifo.out.find(fifo_set + "/0.ini: cannot read the keymap file: not a regular file (a FIFO)"),
              std::string::npos)
        << fifo.out;
    Outcome sub = afeis(command + dir_set);
    EXPECT_EQ(sub.code, 2) << sub.out;
    EXPECT_NE(sub.out.find(dir_set + "/0.ini: cannot read the keymap file: Is a directory"), std::string::npos)
        << sub.out;
    Outcome none = afeis(command + dir.file("no_set"));
    EXPECT_EQ(none.code, 2) << none.out;
    EXPECT_NE(none.out.find(dir.file("no_set") + ": cannot read the keymap directory: No such file or directory"),
              std::string::npos)
        << none.out;
    Outcome vocabulary = afeis(command + "keymaps/paper --vocabulary " + dir.path());
    EXPECT_EQ(vocabulary.code, 2) << vocabulary.out;
    EXPECT_NE(vocabulary.out.find(dir.path() + ": cannot read the vocabulary file: Is a directory"),
              std::string::npos)
        << vocabulary.out;
  }
  EXPECT_FALSE(releaser.released()) << "afeis opened the FIFO for reading";
}

TEST(CliTest, TextFilesWithoutReadPermissionGetTheReason) {
  const TempDir dir("cli_text");
  const std::string path = dir.write("locked.frames", "0 A 0.9\n");
  std::filesystem::permissions(path, std::filesystem::perms::none);
  // As nobody when the test runs as root (root reads every file); the child
  // says 0 when afeis exited 2 naming the path and the reason.
  const int code = afeis::testing::as_nobody([&] {
    const Outcome r = afeis("dryrun --keymaps keymaps/paper --frames " + path);
    return r.code == 2 && r.out.find(path + ": cannot read the frame file: Permission denied") != std::string::npos
               ? 0
               : 1;
  });
  EXPECT_EQ(code, 0);
}

TEST(CliTest, DryrunSkipsAByteOrderMarkAndAcceptsCrlfInProgramsAndFrames) {
  Outcome program = afeis("dryrun --keymaps keymaps/paper", std::string("\xEF\xBB\xBF") + kWorkedExample + "\r\n");
  EXPECT_EQ(program.code, 0) << program.out;
  EXPECT_NE(program.out.find(kWorkedProgram), std::string::npos) << program.out;

  const TempDir dir("cli_text");
  std::string frames = worked_example_frames();
  for (std::size_t at = 0; (at = frames.find('\n', at)) != std::string::npos; at += 2) frames.insert(at, "\r");
  const std::string path = dir.write("bom.frames", "\xEF\xBB\xBF" + frames);
  Outcome r = afeis("dryrun --keymaps keymaps/paper --frames " + path);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find(kWorkedProgram), std::string::npos) << r.out;
}

TEST(CliTest, DryrunFramesRejectsANumberOutOfRangeNamingTheLineAndField) {
  const TempDir dir("cli_text");
  const std::pair<std::string, std::string> cases[] = {
      {"99999999999999999999 A 0.9", ":1: bad t_ms '99999999999999999999' (whole ms from 0 to 1000000000000000)"},
      {"1000000000000001 A 0.9", ":1: bad t_ms '1000000000000001' (whole ms from 0 to 1000000000000000)"},
      {"-1 A 0.9", ":1: bad t_ms '-1' (whole ms from 0 to 1000000000000000)"},
      {"+5 A 0.9", ":1: bad t_ms '+5' (whole ms from 0 to 1000000000000000)"},
      {"0 A nan", ":1: bad confidence 'nan' (a number from 0 to 1)"},
      {"0 A inf", ":1: bad confidence 'inf' (a number from 0 to 1)"},
      {"0 A 1e999", ":1: bad confidence '1e999' (a number from 0 to 1)"},
      {"0 A 1.5", ":1: bad confidence '1.5' (a number from 0 to 1)"},
      // A stream's clock does not run back; two frames in one ms may come.
      {"10 A 0.9\n10 A 0.9\n5 A 0.9", ":3: t_ms 5 goes back (previous frame 10)"},
  };
  for (const auto& [text, message] : cases) {
    const std::string path = dir.write("bad.frames", text + "\n");
    Outcome r = afeis("dryrun --keymaps keymaps/paper --frames " + path);
    EXPECT_EQ(r.code, 2) << text << ": " << r.out;
    EXPECT_NE(r.out.find(path + message), std::string::npos) << text << ": " << r.out;
  }
}

// Random bytes, in words of 2 to 8 with a byte >= 0x80 in each, so that no
// word is a gesture of the paper's keymap: every word is an error line.
std::string random_words(std::uint32_t seed, int words) {
  std::mt19937 rng(seed);
  std::string out;
  for (int w = 0; w < words; ++w) {
    const int n = 2 + static_cast<int>(rng() % 7);
    std::string word;
    for (int i = 0; i < n; ++i) {
      char c;
      do c = static_cast<char>(rng() & 0xff);
      while (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v' || c == '#' || c == '/');
      word += c;
    }
    word[rng() % word.size()] = static_cast<char>(0x80 | (rng() & 0x7f));
    out += word + (w % 8 == 7 ? "\n" : " ");
  }
  return out;
}

// Checks with Python's strict decoder and parser that every line of `out`
// is one JSON value in valid UTF-8; the count of lines goes to `lines`.
::testing::AssertionResult every_line_is_json(const std::string& out, int* lines) {
  const TempDir dir("cli_json");
  const std::string path = dir.write("out.jsonl", out);
  const std::string result = dir.file("count");
  const std::string cmd = "python3 -c 'import json,sys\n"
                          "t=open(sys.argv[1],\"rb\").read().decode(\"utf-8\")\n"
                          "ls=t.split(\"\\n\")[:-1]\n"
                          "[json.loads(l) for l in ls]\n"
                          "open(sys.argv[2],\"w\").write(str(len(ls)))' '" +
                          path + "' '" + result + "' 2>&1";
  std::string err;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return ::testing::AssertionFailure() << "cannot run python3";
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) err.append(buf, n);
  if (::pclose(p) != 0) return ::testing::AssertionFailure() << err;
  std::ifstream in(result);
  in >> *lines;
  return ::testing::AssertionSuccess();
}

TEST(CliTest, DryrunPrintsValidJsonWhateverTheBytes) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    // Each random word after an A (BEGIN): every one breaks a statement of its
    // own, so every one is quoted in an error line (no skipping between them).
    std::string words;
    for (char c : random_words(seed, 200)) {
      if (words.empty() || words.back() == ' ' || words.back() == '\n') words += "A ";
      words += c;
    }
    Outcome r = afeis("dryrun --keymaps keymaps/paper", words);
    EXPECT_EQ(r.code, 1) << r.out;  // every word an error
    int lines = 0;
    EXPECT_TRUE(every_line_is_json(r.out, &lines));
    EXPECT_EQ(lines, 200);
  }
  // The gesture field of a frame file, and the signal lines it makes.
  const TempDir dir("cli_text");
  const std::string words = random_words(4, 10);
  std::string frames;
  std::int64_t t = 0;
  std::size_t at = 0;
  for (int w = 0; w < 10; ++w) {
    const std::size_t end = words.find_first_of(" \n", at);
    const std::string word = words.substr(at, end - at);
    at = end + 1;
    for (int i = 0; i < 10; ++i, t += 33) frames += std::to_string(t) + " " + word + " 0.9\n";
    for (int i = 0; i < 10; ++i, t += 33) frames += std::to_string(t) + " - 0\n";
  }
  const std::string path = dir.write("random.frames", frames);
  Outcome r = afeis("dryrun --keymaps keymaps/paper --frames " + path);
  EXPECT_EQ(r.code, 1) << r.out;
  int lines = 0;
  EXPECT_TRUE(every_line_is_json(r.out, &lines));
  // A signal for each word; the first one's error, then one skip event
  // (docs/grammar.md: the later words are skipped to the next statement start).
  EXPECT_EQ(lines, 12);
}

TEST(CliTest, MessagesShowTheBytesOfABinaryFileEscapedAndCut) {
  const TempDir dir("cli_text");
  std::string junk = "\x7f" "ELF\x02\x01\x01";
  for (int i = 0; i < 300; ++i) junk += static_cast<char>((i * 37) & 0xff);
  const std::string set = dir.file("binary_set");
  dir.write("binary_set/0.ini", "[system]\nBEGIN=A\nEND=B\nCALL=C\nCMD_SEP=D\nPARAM_SEP=E\n" + junk + "\n");
  Outcome check = afeis("keymap check " + set);
  EXPECT_EQ(check.code, 1) << check.out;
  EXPECT_TRUE(is_clean_text(check.out)) << check.out;
  EXPECT_NE(check.out.find("\\x7fELF\\x02\\x01\\x01"), std::string::npos) << check.out;

  const std::string frames = dir.write("binary.frames", "0 A 0.9\n" + junk + "\n");
  Outcome dryrun = afeis("dryrun --keymaps keymaps/paper --frames " + frames);
  EXPECT_EQ(dryrun.code, 2) << dryrun.out;
  EXPECT_TRUE(is_clean_text(dryrun.out)) << dryrun.out;
  EXPECT_NE(dryrun.out.find(frames + ":2: "), std::string::npos) << dryrun.out;
}

}  // namespace
