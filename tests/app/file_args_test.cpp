// Every file argument of the afeis subcommands (other than dryrun and keymap)
// fed a directory, a missing file and a path where nothing can be written:
// each is a clear error naming the path and a usage exit (2, or 1 where the
// command documents it), never an abort; the check comes before the work;
// and a standard output that cannot be written is an error, not a silent 0.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "run_afeis.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using afeis::testing::Outcome;
using afeis::testing::run_afeis;
using afeis::testing::TempDir;

// One bad path given to one file argument: the command (with {} where the
// path goes), the exit code it must give, and what the message must contain
// besides the path.
struct BadPath {
  std::string command;
  std::string path;
  int code;
  std::string says;
};

// The files every row may use: a good image, a good configuration, a plain
// file, a directory.
struct Files {
  TempDir dir{"file_args"};
  std::string image, script, dir_path, plain, missing, no_folder;
  Files() {
    image = dir.file("glove.png");
    cv::Mat3b f(120, 160, cv::Vec3b(120, 90, 30));
    cv::imwrite(image, f);
    script = dir.write("one.script", "palm 0.1 0\n");
    dir_path = dir.file("a_dir");
    fs::create_directories(dir_path);
    fs::create_directories(dir_path + ".png");
    fs::create_directories(dir_path + ".avi");
    plain = dir.write("plain.txt", "x\n");
    missing = dir.file("missing.yaml");
    no_folder = dir.file("no/such/folder/");
  }
};

std::string with(const std::string& command, const std::string& path) {
  std::string c = command;
  c.replace(c.find("{}"), 2, path);
  return c;
}

std::vector<BadPath> table(const Files& f) {
  const std::string d = f.dir_path, m = f.missing, nf = f.no_folder;
  const std::string img = f.image;
  const std::string cal = "calibrate --image " + img + " --out " + f.dir.file("g.yaml");
  const std::string train = "train --data synthetic --per-class 1 --epochs 1 --out " + f.dir.file("m.afm");
  const std::string eval = "eval --data synthetic --per-class 1";
  return {
      // afeis synth dataset: --out DIR (a missing folder is made).
      {"synth dataset --per-class 1 --seed 1 --size 32x32 --out {}", f.plain, 2, "is not a directory"},
      {"synth dataset --per-class 1 --seed 1 --size 32x32 --out {}", "/proc/x", 2, "cannot create it in /proc"},
      // afeis synth video: --script FILE, --out FILE.avi or DIR.
      {"synth video --out " + f.dir.file("v.avi") + " --script {}", d, 2, "cannot read the script: Is a directory"},
      {"synth video --out " + f.dir.file("v.avi") + " --script {}", m, 2,
       "cannot read the script: No such file or directory"},
      {"synth video --script " + f.script + " --out {}", d + ".avi", 2, "is a directory"},
      {"synth video --script " + f.script + " --out {}", "/proc/x.avi", 2, "cannot create files in /proc"},
      {"synth video --script " + f.script + " --out {}", f.plain, 2, "is not a directory"},
      // afeis synth sheet: --out FILE.png.
      {"synth sheet --out {}", d + ".png", 2, "is a directory"},
      {"synth sheet --out {}", nf + "s.png", 2, "does not exist"},
      {"synth sheet --out {}", "/proc/x.png", 2, "cannot create files in /proc"},
      {"synth sheet --out {}", f.dir.file("s.xyz"), 2, "OpenCV cannot write '.xyz' images"},
      // afeis calibrate: --image, --config, --out, --preview.
      {"calibrate --out " + f.dir.file("g.yaml") + " --image {}", d, 2, "is a directory, not a file"},
      {"calibrate --out " + f.dir.file("g.yaml") + " --image {}", m, 2, "cannot open: No such file"},
      {"calibrate --out " + f.dir.file("g.yaml") + " --image {}", f.plain, 2, "not an image OpenCV can read"},
      {cal + " --config {}", d, 2, "is a directory, not a file"},
      {cal + " --config {}", m, 2, "cannot open: No such file"},
      {"calibrate --image " + img + " --out {}", d, 2, "is a directory"},
      {"calibrate --image " + img + " --out {}", nf + "g.yaml", 2, "does not exist"},
      {"calibrate --image " + img + " --out {}", "/proc/x", 2, "cannot create files in /proc"},
      {cal + " --preview {}", d + ".png", 2, "is a directory"},
      {cal + " --preview {}", "/proc/x.png", 2, "cannot create files in /proc"},
      {cal + " --preview {}", f.dir.file("p.xyz"), 2, "OpenCV cannot write '.xyz' images"},
      // afeis train: --data (1, as before), --segmentation, --out, --curves, --confusion.
      {"train --out " + f.dir.file("m.afm") + " --data {}", m, 1, "not a directory of class folders"},
      {"train --out " + f.dir.file("m.afm") + " --data {}", f.plain, 1, "not a directory of class folders"},
      {train + " --segmentation {}", d, 2, "is a directory, not a file"},
      {train + " --segmentation {}", m, 2, "cannot open: No such file"},
      {"train --data synthetic --out {}", d, 2, "is a directory"},
      {"train --data synthetic --out {}", nf + "m.afm", 2, "does not exist"},
      {"train --data synthetic --out {}", "/proc/x", 2, "cannot create files in /proc"},
      {train + " --curves {}", d + ".png", 2, "is a directory"},
      {train + " --curves {}", "/proc/x.png", 2, "cannot create files in /proc"},
      {train + " --curves {}", f.dir.file("c.xyz"), 2, "OpenCV cannot write '.xyz' images"},
      {train + " --confusion {}", d + ".png", 2, "is a directory"},
      {train + " --confusion {}", "/proc/x.png", 2, "cannot create files in /proc"},
      {train + " --confusion {}", f.dir.file("c.xyz"), 2, "OpenCV cannot write '.xyz' images"},
      // afeis eval: --model (1, as before), --data (1), --segmentation, --errors DIR.
      {eval + " --model {}", d, 1, "is a directory, not a file"},
      {eval + " --model {}", m, 1, "cannot open: No such file"},
      {eval + " --model {}", f.plain, 1, "not an AFEIS model file"},
      {"eval --data {}", m, 1, "not a directory of class folders"},
      {eval + " --segmentation {}", d, 2, "is a directory, not a file"},
      {eval + " --segmentation {}", m, 2, "cannot open: No such file"},
      {eval + " --errors {}", f.plain, 2, "is not a directory"},
      {eval + " --errors {}", "/proc/x", 2, "cannot create it in /proc"},
      // The services' files: read with the settings, before DDS (exit 2).
      {"recognizer --camera synthetic:x --model {}", d, 2, "is a directory, not a file"},
      {"recognizer --camera synthetic:x --model {}", m, 2, "cannot open: No such file"},
      {"recognizer --camera synthetic:x --segmentation {}", d, 2, "is a directory, not a file"},
      {"recognizer --camera synthetic:x --segmentation {}", m, 2, "cannot open: No such file"},
      {"recognizer --config {}", d, 2, "is a directory, not a file"},
      {"recognizer --config {}", m, 2, "cannot open: No such file"},
      {"interpreter --keymaps keymaps/field --config {}", d, 2, "is a directory, not a file"},
      {"interpreter --keymaps keymaps/field --config {}", m, 2, "cannot open: No such file"},
      {"vehicle --config {}", d, 2, "is a directory, not a file"},
      {"vehicle --config {}", m, 2, "cannot open: No such file"},
  };
}

// Runs every row of the table whose command starts with one of `commands`.
void expect_named_errors(const std::vector<std::string>& commands) {
  const Files files;
  int rows = 0;
  for (const BadPath& row : table(files)) {
    bool mine = false;
    for (const std::string& c : commands) mine = mine || row.command.rfind(c + " ", 0) == 0;
    if (!mine) continue;
    ++rows;
    const std::string command = with(row.command, row.path);
    const Outcome r = run_afeis(command);
    EXPECT_EQ(r.code, row.code) << command << "\n" << r.out;
    EXPECT_NE(r.out.find(row.path), std::string::npos) << command << "\n" << r.out;
    EXPECT_NE(r.out.find(row.says), std::string::npos) << command << "\n" << r.out;
    EXPECT_EQ(r.out.find("terminate called"), std::string::npos) << command << "\n" << r.out;
    EXPECT_EQ(r.out.find("internal error"), std::string::npos) << command << "\n" << r.out;
  }
  EXPECT_GT(rows, 0);
}

// One test per subcommand (each process starts in about a second here; all
// of them in one test would near ctest's timeout).
TEST(FileArgsTest, SynthNamesEveryBadFileArgument) { expect_named_errors({"synth"}); }
TEST(FileArgsTest, CalibrateNamesEveryBadFileArgument) { expect_named_errors({"calibrate"}); }
TEST(FileArgsTest, TrainNamesEveryBadFileArgument) { expect_named_errors({"train"}); }
TEST(FileArgsTest, EvalNamesEveryBadFileArgument) { expect_named_errors({"eval"}); }
TEST(FileArgsTest, ServicesNameEveryBadFileArgument) {
  expect_named_errors({"recognizer", "interpreter", "vehicle"});
}

// The outputs are checked before the frames are rendered: the run fails at
// once, and says nothing of rendering or training.
TEST(FileArgsTest, TrainChecksItsOutputsBeforeRenderingAFrame) {
  for (const std::string& flags :
       {std::string("--out /proc/nope/m.afm"), std::string("--out /proc/x"),
        std::string("--out m.afm --curves /proc/x.png"), std::string("--out m.afm --confusion curves.xyz")}) {
    const Outcome r = run_afeis("train --data synthetic --per-class 1000 " + flags);
    EXPECT_EQ(r.code, 2) << flags << "\n" << r.out;
    EXPECT_NE(r.out.find("afeis train: --"), std::string::npos) << flags << "\n" << r.out;
    EXPECT_EQ(r.out.find("rendering"), std::string::npos) << flags << "\n" << r.out;
    EXPECT_EQ(r.out.find("epoch 1"), std::string::npos) << flags << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(std::string(AFEIS_SOURCE_DIR) + "/m.afm"));
}

TEST(FileArgsTest, TrainChecksChannelsBeforeRenderingAFrame) {
  const TempDir dir("file_args");
  const Outcome r = run_afeis("train --data synthetic --per-class 1000 --channels 8,x --out " + dir.file("m.afm"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--channels must be C1,C2,D"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("rendering"), std::string::npos) << r.out;
}

TEST(FileArgsTest, EvalChecksErrorsAndNonGesturesBeforeEvaluating) {
  const Outcome errors = run_afeis("eval --data synthetic --per-class 1000 --errors /proc/x");
  EXPECT_EQ(errors.code, 2) << errors.out;
  EXPECT_EQ(errors.out.find("rendering"), std::string::npos) << errors.out;
  const Outcome non = run_afeis("eval --data synthetic --per-class 1000 --non-gestures -1");
  EXPECT_EQ(non.code, 2) << non.out;
  EXPECT_NE(non.out.find("--non-gestures"), std::string::npos) << non.out;
  EXPECT_EQ(non.out.find("rendering"), std::string::npos) << non.out;
}

TEST(FileArgsTest, SynthChecksItsOutputBeforeRenderingAFrame) {
  const Outcome r = run_afeis("synth dataset --per-class 1000 --seed 1 --out /proc/x");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(r.out.find("afeis synth dataset: 0/"), std::string::npos) << r.out;  // no progress line
}

// Calibrate writes nothing when one of its outputs is unusable.
TEST(FileArgsTest, CalibrateWritesNoConfigurationWhenThePreviewCannotBeWritten) {
  const Files f;
  const std::string out = f.dir.file("g.yaml");
  const Outcome r = run_afeis("calibrate --image " + f.image + " --out " + out + " --preview /proc/x.png");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(out)) << r.out;
}

// The commands that print results, each with its standard output on a full
// disk: the lost output is an error (exit non-zero) said on stderr.
std::vector<std::string> printing_commands(const TempDir& dir) {
  const std::string image = dir.file("glove.png");
  cv::Mat3b f(120, 160, cv::Vec3b(120, 90, 30));
  cv::imwrite(image, f);
  return {
      "--help",
      "dryrun --keymaps keymaps/paper --signals 'A 1 D A 1 D 1 1 D 2 D A 0 B A 3 A C 1 B'",
      "keymap check keymaps/paper",
      "synth sheet --thumb 32 --out " + dir.file("sheet.png"),
      "synth video --script " + dir.write("one.script", "palm 0.1 0\n") + " --size 32x32 --out " + dir.file("v"),
      "calibrate --image " + image + " --out " + dir.file("g.yaml"),
      "eval --data synthetic --per-class 1",
  };
}

TEST(FileArgsTest, AStandardOutputOnAFullDiskIsAnError) {
  const TempDir dir("file_args");
  for (const std::string& command : printing_commands(dir)) {
    const Outcome r = afeis::testing::run_afeis_stdout_to(command, "/dev/full");
    EXPECT_NE(r.code, 0) << command << "\n" << r.out;
    EXPECT_NE(r.code, -1) << command << ": killed by a signal\n" << r.out;
    EXPECT_NE(r.out.find("cannot write the standard output: No space left on device"), std::string::npos)
        << command << "\n" << r.out;
  }
}

// The console prints until stopped: once its output cannot be written it
// stops (exit 1) instead of running on with nobody reading. A private DDS
// domain; --duration bounds it should it not stop.
// `afeis ARGS` (through sh) with its standard output a pipe whose reader has
// closed it before the start: every write fails with EPIPE.
Outcome run_into_closed_pipe(const std::string& args, const TempDir& dir) {
  int fds[2];
  if (::pipe(fds) != 0) return {};
  ::close(fds[0]);
  const std::string err = dir.file("stderr");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], 1);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(e, 2);
    const std::string cmd = std::string("cd '") + AFEIS_SOURCE_DIR + "' && exec '" + AFEIS_BINARY + "' " + args +
                            " </dev/null";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  Outcome r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  r.out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return r;
}

TEST(FileArgsTest, AStandardOutputWhoseReaderIsGoneIsAnError) {
  const TempDir dir("file_args");
  for (const std::string& command : printing_commands(dir)) {
    const Outcome r = run_into_closed_pipe(command, dir);
    EXPECT_NE(r.code, 0) << command << "\n" << r.out;
    EXPECT_NE(r.code, -1) << command << ": killed by a signal (SIGPIPE)\n" << r.out;
    EXPECT_NE(r.out.find("cannot write the standard output: Broken pipe"), std::string::npos)
        << command << "\n" << r.out;
  }
}

}  // namespace
