// Dataset, video and frame-folder files: what they contain, and that the
// dataset does not depend on the number of threads.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "afeis/synth/dataset.hpp"
#include "temp_dir.hpp"

namespace afeis::synth {
namespace {

namespace fs = std::filesystem;
using afeis::testing::TempDir;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

SynthConfig tiny() {
  SynthConfig c;
  c.width = 96;
  c.height = 72;
  c.background_variants = 1;
  return c;
}

TEST(DatasetTest, WritesEveryGestureAndALabelLinePerImage) {
  const TempDir tmp("dataset");
  const fs::path dir = tmp.file("dataset_a");
  DatasetOptions o;
  o.out_dir = dir.string();
  o.per_class = 2;
  o.seed = 5;
  o.threads = 2;
  o.config = tiny();
  std::int64_t last_done = -1, last_total = -1;
  o.progress = [&](std::int64_t done, std::int64_t total) { last_done = done, last_total = total; };
  auto summary = write_dataset(o);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_EQ(summary->images, 100);
  EXPECT_EQ(last_done, 100);  // the last progress call reports the whole
  EXPECT_EQ(last_total, 100);
  for (const GestureDef& g : gesture_table()) {
    for (const char* k : {"000000.png", "000001.png"}) {
      const cv::Mat img = cv::imread((dir / g.name / k).string());
      ASSERT_FALSE(img.empty()) << g.name << "/" << k;
      EXPECT_EQ(img.size(), cv::Size(96, 72));
    }
  }
  std::istringstream labels(read(dir / "labels.csv"));
  std::string header, line;
  std::getline(labels, header);
  EXPECT_EQ(header.rfind("file,box_x,box_y,box_w,box_h,index,gesture,", 0), 0u) << header;
  int rows = 0;
  while (std::getline(labels, line)) {
    // Row i names its file and gesture: class i / 2, image i % 2.
    const GestureDef& g = gesture_table()[static_cast<std::size_t>(rows / 2)];
    const std::string file = g.name + "/00000" + std::to_string(rows % 2) + ".png";
    EXPECT_EQ(line.rfind(file + ",", 0), 0u) << line;
    EXPECT_NE(line.find("," + std::to_string(rows) + "," + g.name + ","), std::string::npos) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 100);
}

TEST(DatasetTest, OutputIsTheSameWhateverTheThreadCount) {
  const TempDir tmp("dataset");
  const fs::path one = tmp.file("dataset_t1"), two = tmp.file("dataset_t3");
  DatasetOptions o;
  o.per_class = 1;
  o.seed = 9;
  o.config = tiny();
  o.out_dir = one.string();
  o.threads = 1;
  ASSERT_TRUE(write_dataset(o).ok());
  o.out_dir = two.string();
  o.threads = 3;  // more threads than cores: another interleaving
  ASSERT_TRUE(write_dataset(o).ok());
  EXPECT_EQ(read(one / "labels.csv"), read(two / "labels.csv"));
  int compared = 0;
  for (const GestureDef& g : gesture_table()) {
    const fs::path f = fs::path(g.name) / "000000.png";
    EXPECT_EQ(read(one / f), read(two / f)) << f;
    ++compared;
  }
  EXPECT_EQ(compared, 50);
  // Another seed, other images.
  const fs::path other = tmp.file("dataset_s");
  o.out_dir = other.string();
  o.seed = 10;
  ASSERT_TRUE(write_dataset(o).ok());
  EXPECT_NE(read(one / "A" / "000000.png"), read(other / "A" / "000000.png"));
}

TEST(DatasetTest, WritesJpegWhenAsked) {
  const TempDir tmp("dataset");
  const fs::path dir = tmp.file("dataset_jpg");
  DatasetOptions o;
  o.out_dir = dir.string();
  o.per_class = 1;
  o.config = tiny();
  o.format = "jpg";
  ASSERT_TRUE(write_dataset(o).ok());
  EXPECT_EQ(cv::imread((dir / "palm" / "000000.jpg").string()).size(), cv::Size(96, 72));
  EXPECT_FALSE(fs::exists(dir / "palm" / "000000.png"));
  EXPECT_NE(read(dir / "labels.csv").find("\npalm/000000.jpg,"), std::string::npos);
  o.format = "gif";
  auto bad = write_dataset(o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "dataset: unknown image format 'gif' (png or jpg)");
}

TEST(DatasetTest, AnUnwritableDirectoryIsNamed) {
  const TempDir tmp("dataset");
  const fs::path file = tmp.file("dataset_file");
  std::ofstream(file) << "not a directory";
  DatasetOptions o;
  o.out_dir = file.string();
  o.config = tiny();
  auto r = write_dataset(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(file.string()), std::string::npos) << r.error().message;
  o.out_dir = (file.parent_path() / "x").string();
  o.per_class = 0;
  EXPECT_FALSE(write_dataset(o).ok());
}

TEST(DatasetTest, ScriptBecomesAVideoWithItsGroundTruth) {
  const TempDir tmp("dataset");
  const fs::path dir = tmp.file("video");
  const fs::path avi = dir / "worked.avi";
  auto script = parse_script("A 0.4\nB 0.4\n", "two.script");
  ASSERT_TRUE(script.ok());
  ScriptOptions so;
  so.hidden_probability = 0.0;
  auto frames = write_script_frames(*script, so, tiny(), avi.string());
  ASSERT_TRUE(frames.ok()) << frames.error().message;
  EXPECT_EQ(*frames, 12 + 9 + 12);
  cv::VideoCapture cap(avi.string());
  ASSERT_TRUE(cap.isOpened());
  int read_back = 0;
  for (cv::Mat f; cap.read(f); ++read_back) EXPECT_EQ(f.size(), cv::Size(96, 72));
  EXPECT_EQ(read_back, *frames);
  std::istringstream truth(read(fs::path(avi.string() + ".truth.csv")));
  std::string line;
  std::getline(truth, line);
  EXPECT_EQ(line, "frame,t_ms,label,step");
  std::getline(truth, line);
  EXPECT_EQ(line, "0,0,A,0");
  int rows = 1;
  std::string last;
  while (std::getline(truth, line)) ++rows, last = line;
  EXPECT_EQ(rows, *frames);
  EXPECT_EQ(last, "32,1067,B,1");
}

TEST(DatasetTest, ScriptBecomesAFolderOfFrames) {
  const TempDir tmp("dataset");
  const fs::path dir = tmp.file("frames");
  auto script = parse_script("palm 0.2 0\n", "one.script");
  ASSERT_TRUE(script.ok());
  auto frames = write_script_frames(*script, ScriptOptions{}, tiny(), dir.string(), (dir.string() + ".csv"));
  ASSERT_TRUE(frames.ok()) << frames.error().message;
  ASSERT_EQ(*frames, 6);
  for (int i = 0; i < 6; ++i) EXPECT_FALSE(cv::imread((dir / ("00000" + std::to_string(i) + ".png")).string()).empty());
  EXPECT_FALSE(fs::exists(dir / "000006.png"));
  EXPECT_TRUE(fs::exists(dir.string() + ".csv"));
}

TEST(DatasetTest, ScriptBecomesAFolderOfBitmaps) {
  const TempDir tmp("dataset");
  const fs::path dir = tmp.file("frames");
  auto script = parse_script("palm 0.2 0\n", "one.script");
  ASSERT_TRUE(script.ok());
  auto frames = write_script_frames(*script, ScriptOptions{}, tiny(), dir.string(), "", FrameFormat::kBmp);
  ASSERT_TRUE(frames.ok()) << frames.error().message;
  ASSERT_EQ(*frames, 6);
  // The same pixels as the PNG folder's, uncompressed.
  auto png = write_script_frames(*script, ScriptOptions{}, tiny(), tmp.file("png"));
  ASSERT_TRUE(png.ok()) << png.error().message;
  for (int i = 0; i < 6; ++i) {
    const cv::Mat bmp = cv::imread((dir / ("00000" + std::to_string(i) + ".bmp")).string());
    ASSERT_FALSE(bmp.empty()) << i;
    const cv::Mat ref = cv::imread((fs::path(tmp.file("png")) / ("00000" + std::to_string(i) + ".png")).string());
    EXPECT_EQ(cv::norm(bmp, ref, cv::NORM_INF), 0.0) << i;
  }
  EXPECT_FALSE(fs::exists(dir / "000000.png"));
}

}  // namespace
}  // namespace afeis::synth
