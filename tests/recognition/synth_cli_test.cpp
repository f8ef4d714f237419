// `afeis synth` run as a user runs it: exit codes, messages and the files
// each tool claims to write.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "run_afeis.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using afeis::testing::Outcome;
using afeis::testing::TempDir;

Outcome afeis(const std::string& args) { return afeis::testing::run_afeis(args); }

int lines(const fs::path& p) {
  std::ifstream in(p);
  int n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

TEST(SynthCliTest, HelpListsTheTools) {
  Outcome r = afeis("synth --help");
  EXPECT_EQ(r.code, 0);
  for (const char* tool : {"dataset", "video", "sheet"}) EXPECT_NE(r.out.find(tool), std::string::npos) << r.out;
  EXPECT_NE(afeis("--help").out.find("synth"), std::string::npos);
  EXPECT_EQ(afeis("synth").code, 2);
  Outcome bad = afeis("synth paint");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("unknown tool 'paint'"), std::string::npos) << bad.out;
}

TEST(SynthCliTest, DatasetWritesImagesAndLabels) {
  const TempDir tmp("synth_cli");
  const fs::path dir = tmp.file("dataset");  // the tool makes it
  Outcome r = afeis("synth dataset --out '" + dir.string() + "' --per-class 1 --seed 4 --size 96x72");
  ASSERT_EQ(r.code, 0) << r.out;
  int images = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) images += e.path().extension() == ".png";
  EXPECT_EQ(images, 50);
  EXPECT_EQ(lines(dir / "labels.csv"), 51);
  const cv::Mat img = cv::imread((dir / "thumb_up" / "000000.png").string());
  EXPECT_EQ(img.size(), cv::Size(96, 72));
  // Not a terminal: the progress is a plain line.
  EXPECT_NE(r.out.find("afeis synth dataset: 50/50 (100%)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("50 images"), std::string::npos) << r.out;
}

TEST(SynthCliTest, DatasetFlagsAreChecked) {
  const TempDir tmp("synth_cli");
  const std::string x = tmp.file("x");  // never written: every call is refused
  Outcome missing = afeis("synth dataset --out " + x + " --seed 1");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("missing --per-class"), std::string::npos) << missing.out;
  Outcome unknown = afeis("synth dataset --out " + x + " --per-class 1 --seed 1 --colour red");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.out.find("unknown flag '--colour'"), std::string::npos) << unknown.out;
  Outcome size = afeis("synth dataset --out " + x + " --per-class 1 --seed 1 --size 640by480");
  EXPECT_EQ(size.code, 2);
  EXPECT_NE(size.out.find("--size must be WIDTHxHEIGHT"), std::string::npos) << size.out;
  Outcome value = afeis("synth dataset --out " + x + " --seed 1 --per-class");
  EXPECT_EQ(value.code, 2);
  EXPECT_FALSE(fs::exists(x));
}

TEST(SynthCliTest, VideoWritesTheScriptWithItsGroundTruth) {
  const TempDir dir("synth_cli");
  const fs::path script = dir.write("s.script", "A 0.3\nB 0.3\n");
  const fs::path avi = dir.file("out.avi");
  Outcome r = afeis("synth video --script '" + script.string() + "' --out '" + avi.string() +
                    "' --fps 10 --size 96x72 --seed 2 --hidden 0");
  ASSERT_EQ(r.code, 0) << r.out;
  cv::VideoCapture cap(avi.string());
  ASSERT_TRUE(cap.isOpened());
  int frames = 0;
  for (cv::Mat f; cap.read(f);) ++frames;
  EXPECT_EQ(frames, 3 + 3 + 3);  // 0.3 s hold, 0.3 s transition, 0.3 s hold at 10 fps
  EXPECT_EQ(lines(avi.string() + ".truth.csv"), frames + 1);
  // A bad script is a usage error naming file and line.
  dir.write("s.script", "A\nbogus 1\n");
  Outcome bad = afeis("synth video --script '" + script.string() + "' --out '" + avi.string() + "'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find(script.string() + ":2: unknown gesture 'bogus'"), std::string::npos) << bad.out;
  // --frames is a directory's image format, png or bmp.
  dir.write("s.script", "A 0.3\n");
  Outcome format = afeis("synth video --script '" + script.string() + "' --out '" + dir.file("f") + "' --frames gif");
  EXPECT_EQ(format.code, 2);
  EXPECT_NE(format.out.find("--frames 'gif': want png or bmp"), std::string::npos) << format.out;
  Outcome video = afeis("synth video --script '" + script.string() + "' --out '" + avi.string() + "' --frames bmp");
  EXPECT_EQ(video.code, 2);
  EXPECT_NE(video.out.find("--frames is for a directory --out"), std::string::npos) << video.out;
}

TEST(SynthCliTest, ShippedScriptRendersAsFrames) {
  const TempDir tmp("synth_cli");
  const fs::path dir = tmp.file("frames");  // the tool makes it, and frames.truth.csv beside it
  Outcome r = afeis("synth video --script recognition/synth/scripts/task1_down_photo.script --out '" +
                    dir.string() + "' --fps 5 --size 64x48");
  ASSERT_EQ(r.code, 0) << r.out;
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(dir)) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs + 1, lines(dir.string() + ".truth.csv"));
  EXPECT_GT(pngs, 8 * 4);  // 8 gestures of 0.8 s at 5 fps
}

TEST(SynthCliTest, SheetDrawsTheFiftyGestures) {
  const TempDir tmp("synth_cli");
  const fs::path png = tmp.file("sheet.png");
  Outcome r = afeis("synth sheet --out '" + png.string() + "' --thumb 48 --columns 10");
  ASSERT_EQ(r.code, 0) << r.out;
  const cv::Mat sheet = cv::imread(png.string());
  ASSERT_FALSE(sheet.empty());
  EXPECT_GE(sheet.cols, 10 * 48);
  EXPECT_GE(sheet.rows, 5 * 48);
  EXPECT_EQ(afeis("synth sheet").code, 2);
}

}  // namespace
