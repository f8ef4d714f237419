// The recognizer service's core without DDS: a synthetic camera through the
// segmentation and the shipped model, report by report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "afeis/cnn/mirror.hpp"
#include "afeis/synth/hand.hpp"

#include "recognizer_core.hpp"
#include "recognizer_settings.hpp"
#include "temp_dir.hpp"

namespace afeis::services {
namespace {

using testing::TempDir;

Result<RecognizerSettings> settings(const std::vector<std::string>& args) {
  Flags flags = recognizer_flags();
  EXPECT_EQ(flags.parse(args), Flags::Outcome::kRun);
  return read_recognizer_settings(flags);
}

TEST(RecognizerCoreTest, ASyntheticDiversGesturesComeOutAsReportsUntilTheEnd) {
  TempDir dir("recognizer_core");
  const std::string script = dir.write("s.script", "A 1.0\n- 0.4\nB 1.0\n");
  const std::string config = dir.write("r.yaml", "realtime: false\nfps: 15\n");
  auto s = settings({"--config", config, "--camera", "synthetic:" + script, "--id", "cam-7"});
  ASSERT_TRUE(s.ok()) << s.error().message;
  RecognizerCore core(std::move(*s));
  EXPECT_EQ(core.class_names().size(), 50u);
  EXPECT_EQ(core.model_label().rfind("gestures.afm (", 0), 0u) << core.model_label();

  std::set<std::string> seen;
  std::uint64_t last_seq = 0;
  for (int i = 0; i < 1000 && !core.ended(); ++i) {
    auto r = core.next(std::chrono::milliseconds(100));
    ASSERT_TRUE(r.ok()) << r.error().message;
    if (!*r) continue;
    const FrameReport& f = **r;
    EXPECT_EQ(f.seq, last_seq + 1);
    last_seq = f.seq;
    EXPECT_EQ(f.width, 640);
    EXPECT_EQ(f.height, 480);
    if (f.class_index >= 0) {
      seen.insert(core.class_names()[static_cast<std::size_t>(f.class_index)]);
      EXPECT_GT(f.confidence, 0.0f);
      EXPECT_GT(f.box.area(), 0);
    } else {
      EXPECT_EQ(f.confidence, 0.0f);
    }
  }
  EXPECT_TRUE(core.ended());
  EXPECT_EQ(core.frames(), last_seq);
  EXPECT_GE(last_seq, 30u);  // 2.4 s at 15 fps
  EXPECT_TRUE(seen.count("A")) << "the diver's A was never recognised";
  EXPECT_TRUE(seen.count("B")) << "the diver's B was never recognised";
}

TEST(RecognizerCoreTest, AFolderCameraSkipsACorruptImageAndReachesItsEnd) {
  TempDir dir("recognizer_core_folder");
  const std::string good = dir.write("a.png", "");
  const std::filesystem::path d = std::filesystem::path(good).parent_path();
  ASSERT_TRUE(cv::imwrite((d / "a.png").string(), cv::Mat3b(120, 160, cv::Vec3b(40, 90, 160))));
  dir.write("b.png", "not an image");
  ASSERT_TRUE(cv::imwrite((d / "c.png").string(), cv::Mat3b(120, 160, cv::Vec3b(40, 90, 160))));
  const std::string config = dir.write("r.yaml", "realtime: false\n");
  auto s = settings({"--config", config, "--camera", "folder:" + d.string()});
  ASSERT_TRUE(s.ok()) << s.error().message;
  RecognizerCore core(std::move(*s));
  for (int i = 0; i < 1000 && !core.ended(); ++i) {
    auto r = core.next(std::chrono::milliseconds(10));
    ASSERT_TRUE(r.ok()) << r.error().message;
  }
  EXPECT_TRUE(core.ended()) << "the folder started over at its corrupt image";
  EXPECT_EQ(core.frames(), 2u);
}

TEST(RecognizerSettingsTest, ABadCameraOrModelIsAUsageErrorNamingIt) {
  auto a = settings({"--camera", "warp:9"});
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("warp:9"), std::string::npos) << a.error().message;
  auto b = settings({});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("no camera"), std::string::npos);
  TempDir dir("recognizer_settings");
  const std::string model = dir.write("bad.afm", "not a model");
  auto c = settings({"--camera", "synthetic:recognition/synth/scripts/task1_down_photo.script", "--model", model});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("bad.afm"), std::string::npos) << c.error().message;
}

// wait_for: the services a script waits for, each one we know.
TEST(RecognizerSettingsTest, WaitForNamesServices) {
  TempDir dir("recognizer_wait_for");
  const std::string camera = "camera: synthetic:recognition/synth/scripts/task1_down_photo.script\n";
  auto a = settings({"--config", dir.write("a.yaml", camera + "wait_for: interpreter, record\n")});
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_EQ(a->wait_for, (std::vector<std::string>{"interpreter", "record"}));
  const std::string bad = dir.write("b.yaml", camera + "wait_for: interpreter, camera\n");
  auto b = settings({"--config", bad});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find(bad), std::string::npos) << b.error().message;
  EXPECT_NE(b.error().message.find("'camera' is none of interpreter, vehicle, console, record"), std::string::npos)
      << b.error().message;
  auto c = settings({"--config", dir.write("c.yaml", camera + "wait_for: interpreter,,\n")});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("an empty service name"), std::string::npos) << c.error().message;
  auto none = settings({"--config", dir.write("d.yaml", camera)});
  ASSERT_TRUE(none.ok()) << none.error().message;
  EXPECT_TRUE(none->wait_for.empty());
  // --wait-for replaces the file's list (afeis demo --record adds the recorder).
  auto flag = settings({"--config", dir.write("e.yaml", camera + "wait_for: console\n"), "--wait-for",
                        "interpreter, record"});
  ASSERT_TRUE(flag.ok()) << flag.error().message;
  EXPECT_EQ(flag->wait_for, (std::vector<std::string>{"interpreter", "record"}));
  auto cleared = settings({"--config", dir.file("e.yaml"), "--wait-for", ""});
  ASSERT_TRUE(cleared.ok()) << cleared.error().message;
  EXPECT_TRUE(cleared->wait_for.empty());
  auto bad_flag = settings({"--config", dir.file("e.yaml"), "--wait-for", "recorder"});
  ASSERT_FALSE(bad_flag.ok());
  EXPECT_EQ(bad_flag.error().message.rfind("--wait-for 'recorder': 'recorder' is none of", 0), 0u)
      << bad_flag.error().message;
}

// Participants by run_service's names: "afeis console" has no id, an
// interpreter has one; each must read both topics, not one each.
TEST(RecognizerSettingsTest, WaitForIsMetByAParticipantReadingFramesAndVocabulary) {
  const std::vector<std::string> both = {"interpreter", "console"};
  const std::vector<std::string> readers = {"afeis demo", "afeis console", "afeis interpreter interp-1"};
  EXPECT_TRUE(wait_for_met(both, readers, readers));
  EXPECT_TRUE(wait_for_met({}, {}, {}));
  EXPECT_FALSE(wait_for_met(both, {"afeis demo", "afeis console"}, readers));
  EXPECT_FALSE(wait_for_met({"interpreter"}, {"afeis interpreter a"}, {"afeis interpreter b"}));
  EXPECT_FALSE(wait_for_met({"console"}, {"afeis consoles", ""}, {"afeis consoles", ""}));
  EXPECT_FALSE(wait_for_met({"record"}, {"afeis interpreter record"}, {"afeis interpreter record"}));
}

// Both hands: frames of a synthetic right hand, then the same frames
// flipped left-right (a left hand), through a folder camera, with the shipped
// model as --model and as --left-model (there run on the mirror image).
// Each report names its hand; the flipped ones are the left's, and a point
// to the left mirrored is a point to the right.
TEST(RecognizerCoreTest, WithALeftModelAFlippedHandIsReportedAsTheLeft) {
  TempDir dir("recognizer_core_left");
  const std::filesystem::path d = std::filesystem::path(dir.write("frames/.keep", "")).parent_path();
  std::filesystem::remove(d / ".keep");
  const int per_class = 2;
  pipeline::SyntheticDataset data(synth::SynthConfig{}, segment::SegmentConfig{}, per_class, 33);
  const std::vector<std::string> gestures = {"point_left", "ok"};
  int n = 0;
  for (bool flip : {false, true}) {
    for (const std::string& g : gestures) {
      for (int k = 0; k < per_class; ++k) {
        auto frame = data.frame(static_cast<std::size_t>(*synth::gesture_index(g) * per_class + k));
        ASSERT_TRUE(frame.ok()) << frame.error().message;
        cv::Mat3b out = frame.value();
        if (flip) cv::flip(frame.value(), out, 1);
        char name[32];
        std::snprintf(name, sizeof name, "%02d.png", n++);
        ASSERT_TRUE(cv::imwrite((d / name).string(), out));
      }
    }
  }
  const std::string config = dir.write("r.yaml", "realtime: false\nleft_model: models/gestures.afm\n");
  auto s = settings({"--config", config, "--camera", "folder:" + d.string()});
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_TRUE(s->left_model.has_value());
  RecognizerCore core(std::move(*s));
  std::vector<FrameReport> reports;
  for (int i = 0; i < 1000 && !core.ended(); ++i) {
    auto r = core.next(std::chrono::milliseconds(10));
    ASSERT_TRUE(r.ok()) << r.error().message;
    if (*r) reports.push_back(**r);
  }
  ASSERT_EQ(reports.size(), 8u);
  int right_ok = 0, left_ok = 0;
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const FrameReport& f = reports[i];
    const bool flipped = i >= 4;
    const std::string& g = gestures[(i % 4) / per_class];
    const std::string want = flipped ? cnn::mirror_gesture(g) : g;
    ASSERT_GE(f.class_index, 0) << i;
    const std::string seen = core.class_names()[static_cast<std::size_t>(f.class_index)];
    if (seen == want && f.handedness == (flipped ? "left" : "right")) ++(flipped ? left_ok : right_ok);
    EXPECT_GT(f.classify_ms, 0.0);
  }
  EXPECT_EQ(right_ok, 4);
  EXPECT_EQ(left_ok, 4);
}

TEST(RecognizerSettingsTest, ALeftModelMustNameTheSameGestures) {
  TempDir dir("recognizer_settings_left");
  auto net = cnn::Network::create(cnn::default_architecture(2));
  ASSERT_TRUE(net.ok());
  const std::string other = dir.file("two.afm");
  ASSERT_TRUE(cnn::save_model(cnn::Model{net.value(), {"a", "b"}, 0.0f, cnn::Hand::kLeft}, other).ok());
  const std::string script = "synthetic:recognition/synth/scripts/task1_down_photo.script";
  auto a = settings({"--camera", script, "--left-model", other});
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("--left-model " + other + ": its gestures are not those of"), std::string::npos)
      << a.error().message;
  // A left-hand model as the first: the right hand's goes there.
  auto b = settings({"--camera", script, "--model", other, "--left-model", "models/gestures.afm"});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("is a left-hand one already"), std::string::npos) << b.error().message;
  auto none = settings({"--camera", script});
  ASSERT_TRUE(none.ok()) << none.error().message;
  EXPECT_FALSE(none->left_model.has_value());
}

TEST(RecognizerSettingsTest, TheRejectThresholdIsTheModelsUnlessTheFileOrTheFlagSetsIt) {
  TempDir dir("recognizer_settings_threshold");
  const std::string script = "synthetic:recognition/synth/scripts/task1_down_photo.script";
  auto shipped = cnn::load_model("models/gestures.afm");
  ASSERT_TRUE(shipped.ok()) << shipped.error().message;
  auto d = settings({"--camera", script});
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(d->model->reject_threshold, shipped->reject_threshold);

  const std::string config = dir.write("r.yaml", "camera: " + script + "\nreject_threshold: 0.8\n");
  auto f = settings({"--config", config, "--left-model", "models/gestures.afm"});
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_FLOAT_EQ(f->model->reject_threshold, 0.8f);
  EXPECT_FLOAT_EQ(f->left_model->reject_threshold, 0.8f) << "both hands' models";
  auto flag = settings({"--config", config, "--reject-threshold", "0.6"});
  ASSERT_TRUE(flag.ok()) << flag.error().message;
  EXPECT_FLOAT_EQ(flag->model->reject_threshold, 0.6f) << "the flag wins over the file";

  const std::string bad = dir.write("bad.yaml", "camera: " + script + "\nreject_threshold: 1.5\n");
  auto b = settings({"--config", bad});
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().message.rfind(bad + ":2: reject_threshold", 0), 0u) << b.error().message;
  auto bf = settings({"--camera", script, "--reject-threshold", "high"});
  ASSERT_FALSE(bf.ok());
  EXPECT_EQ(bf.error().message.rfind("--reject-threshold", 0), 0u) << bf.error().message;
}

// The files in `dir`, hidden ones too, sorted.
std::vector<std::string> files_in(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// A frame with something in it: a gradient, so the JPEG is not trivial.
cv::Mat3b test_frame(int width, int height) {
  cv::Mat3b f(height, width);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) f(y, x) = cv::Vec3b(static_cast<uchar>(x % 256), static_cast<uchar>(y % 256), 90);
  }
  return f;
}

TEST(SnapshotTakerTest, NamesAPhotoByVehicleAndNumberOfAtLeastFourDigits) {
  EXPECT_EQ(SnapshotTaker::file_name("sim-1", 7), "sim-1-0007.jpg");
  EXPECT_EQ(SnapshotTaker::file_name("rov", 12345), "rov-12345.jpg");
}

TEST(SnapshotTakerTest, SavesTheNextFrameWholeAsAJpegForTheVehiclesItServes) {
  TempDir dir("snapshots");
  SnapshotTaker taker(dir.path(), {"sim-1", "sim-3"});
  EXPECT_TRUE(taker.serves("sim-3"));
  EXPECT_FALSE(taker.request({"sim-2", 1, "i/1", 0}, 0)) << "another camera's vehicle";
  EXPECT_TRUE(taker.request({"sim-1", 7, "i/1", 2}, 0));
  EXPECT_EQ(taker.waiting(), 1u);
  const auto saved = taker.on_frame(test_frame(320, 240));
  ASSERT_EQ(saved, std::vector<std::string>{dir.file("sim-1-0007.jpg")});
  EXPECT_EQ(taker.waiting(), 0u);
  const cv::Mat photo = cv::imread(saved[0], cv::IMREAD_COLOR);
  ASSERT_FALSE(photo.empty());
  EXPECT_EQ(photo.cols, 320);
  EXPECT_EQ(photo.rows, 240);
  EXPECT_EQ(files_in(dir.path()), std::vector<std::string>{"sim-1-0007.jpg"}) << "no temporary file left";
  EXPECT_TRUE(taker.on_frame(test_frame(320, 240)).empty()) << "one photo per request";
}

TEST(SnapshotTakerTest, EveryVehicleWithStarAndNoneWithoutAFolder) {
  TempDir dir("snapshots_all");
  EXPECT_TRUE(SnapshotTaker(dir.path(), {"*"}).serves("anything"));
  SnapshotTaker off("", {"*"});
  EXPECT_FALSE(off.enabled());
  EXPECT_FALSE(off.request({"sim-1", 1, "", -1}, 0));
}

TEST(SnapshotTakerTest, ARequestWithNoFrameWithinTwoSecondsIsDropped) {
  TempDir dir("snapshots_late");
  SnapshotTaker taker(dir.path(), {"*"});
  ASSERT_TRUE(taker.request({"sim-1", 1, "i/1", 0}, 1000));
  ASSERT_TRUE(taker.request({"sim-1", 2, "i/1", 1}, 2500));
  EXPECT_EQ(taker.expire(1000 + SnapshotTaker::kMaxWaitMs), 0);
  EXPECT_EQ(taker.expire(1001 + SnapshotTaker::kMaxWaitMs), 1);
  const auto saved = taker.on_frame(test_frame(64, 48));
  EXPECT_EQ(saved, std::vector<std::string>{dir.file("sim-1-0002.jpg")});
}

TEST(SnapshotTakerTest, APhotoOfTheSameNameIsKeptAndTheNewOneSavedBesideIt) {
  TempDir dir("snapshots_again");
  const std::string earlier = dir.write("sim-1-0001.jpg", "the photo before the vehicle restarted");
  SnapshotTaker taker(dir.path(), {"*"});
  ASSERT_TRUE(taker.request({"sim-1", 1, "i/9", 0}, 0));
  EXPECT_EQ(taker.on_frame(test_frame(64, 48)), std::vector<std::string>{dir.file("sim-1-0001-2.jpg")});
  std::ifstream in(earlier);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "the photo before the vehicle restarted");
}

TEST(SnapshotTakerTest, AVehicleIdThatIsNoFileNameIsRefused) {
  TempDir dir("snapshots_bad_id");
  SnapshotTaker taker(dir.path(), {"*"});
  EXPECT_FALSE(taker.request({"../evil", 1, "", -1}, 0));
  EXPECT_FALSE(taker.request({".hidden", 1, "", -1}, 0));
  EXPECT_EQ(taker.waiting(), 0u);
}

TEST(SnapshotTakerTest, APhotoThatCannotBeWrittenIsDroppedAndTheNextStillTaken) {
  TempDir dir("snapshots_gone");
  const std::string folder = dir.file("photos");
  std::filesystem::create_directories(folder);
  SnapshotTaker taker(folder, {"*"});
  ASSERT_TRUE(taker.request({"sim-1", 1, "", -1}, 0));
  std::filesystem::remove_all(folder);  // the folder went away (a card unmounted)
  EXPECT_TRUE(taker.on_frame(test_frame(64, 48)).empty());
  EXPECT_EQ(taker.waiting(), 0u);
  std::filesystem::create_directories(folder);
  ASSERT_TRUE(taker.request({"sim-1", 2, "", -1}, 0));
  EXPECT_EQ(taker.on_frame(test_frame(64, 48)).size(), 1u);
}

TEST(RecognizerCoreTest, ASnapshotRequestSavesTheNextCameraFrameAtTheCamerasResolution) {
  TempDir dir("recognizer_snapshot");
  const std::string script = dir.write("s.script", "A 1.0\n");
  const std::string config = dir.write("r.yaml", "realtime: false\nwidth: 400\nheight: 300\n");
  const std::string photos = dir.file("photos/new");  // made by the settings
  auto s = settings({"--config", config, "--camera", "synthetic:" + script, "--snapshot-dir", photos});
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->snapshot_vehicles, std::vector<std::string>{"*"});
  RecognizerCore core(std::move(*s));
  ASSERT_TRUE(core.takes_snapshots());
  ASSERT_TRUE(std::filesystem::is_directory(photos));
  core.on_snapshot_request({"sim-1", 1, "interpreter/1", 0});
  std::optional<FrameReport> report;
  for (int i = 0; i < 100 && !report; ++i) {
    auto r = core.next(std::chrono::milliseconds(100));
    ASSERT_TRUE(r.ok()) << r.error().message;
    report = *r;
  }
  ASSERT_TRUE(report);
  const cv::Mat photo = cv::imread(photos + "/sim-1-0001.jpg", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(photo.empty());
  EXPECT_EQ(photo.cols, report->width);
  EXPECT_EQ(photo.rows, report->height);
  EXPECT_EQ(photo.cols, 400);
  EXPECT_EQ(photo.channels(), 3) << "the camera's colour frame, not the segmentation's mask";
}

TEST(RecognizerSettingsTest, TheSnapshotFolderAndVehiclesAreCheckedAtStart) {
  TempDir dir("recognizer_snapshot_settings");
  const std::string camera = "synthetic:recognition/synth/scripts/task1_down_photo.script";
  const std::string file = dir.write("a-file", "");
  auto a = settings({"--camera", camera, "--snapshot-dir", file + "/photos"});
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().message.rfind("--snapshot-dir " + file + "/photos: ", 0), 0u) << a.error().message;
  EXPECT_NE(a.error().message.find("is not a directory"), std::string::npos) << a.error().message;

  const std::string config = dir.write("r.yaml", "camera: " + camera + "\nsnapshot_dir: " + file + "\n");
  auto b = settings({"--config", config});
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().message.rfind(config + ":2: snapshot_dir " + file + ": is not a directory", 0), 0u)
      << b.error().message;

  auto c = settings({"--camera", camera, "--snapshot-vehicles", "sim-1, sim-2"});
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->snapshot_vehicles, (std::vector<std::string>{"sim-1", "sim-2"}));
  EXPECT_EQ(c->snapshot_dir, "") << "off by default";
  for (const std::string bad : {"sim-1,,sim-2", "*,sim-1", "../x"}) {
    auto d = settings({"--camera", camera, "--snapshot-vehicles", bad});
    ASSERT_FALSE(d.ok()) << bad;
    EXPECT_EQ(d.error().message.rfind("--snapshot-vehicles", 0), 0u) << d.error().message;
  }
}

}  // namespace
}  // namespace afeis::services
