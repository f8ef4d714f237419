// afeis recognizer: camera → segmentation → CNN → gesture/frames, and the
// model's class names on gesture/vocabulary (docs/dds.md).
#include <chrono>
#include <filesystem>
#include <thread>

#include "afeis/camera/camera.hpp"
#include "afeis/cnn/model_file.hpp"
#include "afeis/common/flags.hpp"
#include "afeis/msg/afeisPubSubTypes.h"
#include "afeis/pipeline/recognizer.hpp"
#include "afeis/common/config.hpp"
#include "node.hpp"
#include "services.hpp"

namespace afeis::services {
namespace {

struct Settings {
  std::string id = "camera";
  std::string camera;
  std::string model;
  std::string segmentation;
  camera::SourceOptions source;
  int top_k = 5;
  int wait_for_readers = 0;   // wait until this many gesture/frames readers matched
  double lead_in_s = 0.0;     // then wait this long before the first frame [s]
  bool exit_at_end = false;   // exit when the camera ends (a file or a script)
};

Result<Settings> read_settings(const Flags& flags) {
  auto loaded = Config::load(flags.get("config").value_or(""));
  if (!loaded.ok()) return loaded.error();
  const Config& c = *loaded;
  if (auto st = c.only({"id", "camera", "model", "segmentation", "width", "height", "fps", "realtime", "loop", "seed",
                        "top_k", "wait_for_readers", "lead_in_s", "exit_at_end"});
      !st.ok()) {
    return Error{st.message()};
  }
  AFEIS_TRY(id, c.text("id", "camera"));
  AFEIS_TRY(camera, c.text("camera", ""));
  AFEIS_TRY(model, c.text("model", pipeline::default_model_path()));
  AFEIS_TRY(segmentation, c.text("segmentation", ""));
  AFEIS_TRY(width, c.integer("width", 16, 8192, 640));
  AFEIS_TRY(height, c.integer("height", 16, 8192, 480));
  AFEIS_TRY(fps, c.number("fps", 0.1, 1000, 30));
  AFEIS_TRY(realtime, c.flag("realtime", true));
  AFEIS_TRY(loop, c.flag("loop", false));
  AFEIS_TRY(seed, c.integer("seed", 0, INT64_MAX, 1));
  AFEIS_TRY(top_k, c.integer("top_k", 1, 8, 5));
  AFEIS_TRY(readers, c.integer("wait_for_readers", 0, 1000, 0));
  AFEIS_TRY(lead_in, c.number("lead_in_s", 0, 600, 0));
  AFEIS_TRY(exit_at_end, c.flag("exit_at_end", false));
  Settings s;
  s.id = flags.get("id").value_or(*id);
  s.camera = flags.get("camera").value_or(*camera);
  s.model = flags.get("model").value_or(*model);
  s.segmentation = flags.get("segmentation").value_or(*segmentation);
  s.source.width = static_cast<int>(*width);
  s.source.height = static_cast<int>(*height);
  s.source.fps = *fps;
  s.source.realtime = *realtime;
  s.source.loop = *loop || flags.has("loop");
  s.source.seed = static_cast<std::uint64_t>(*seed);
  s.top_k = static_cast<int>(*top_k);
  s.wait_for_readers = static_cast<int>(*readers);
  s.lead_in_s = *lead_in;
  s.exit_at_end = *exit_at_end || flags.has("exit-at-end");
  if (s.camera.empty()) return Error{"no camera: give --camera SPEC or 'camera:' in the configuration"};
  return s;
}

}  // namespace

int run_recognizer(const std::vector<std::string>& args) {
  Flags flags("afeis recognizer", "[--config FILE] [--camera SPEC] [FLAGS]",
              "The recognizer service: reads a camera, segments the glove, classifies the hand with the CNN and "
              "publishes every frame on gesture/frames (class or none, confidence, top classes, hand box, stage "
              "timings) and the model's class names on gesture/vocabulary. A camera that fails is reported and "
              "reopened with backoff. Camera specs: synthetic:SCRIPT, v4l2:/dev/video0, file:PATH, rtsp://..., "
              "gst:PIPELINE, bluerov:5600, folder:DIR.");
  flags.value("config", "FILE", "YAML configuration (deploy/config/recognizer.yaml documents every key)")
      .value("id", "ID", "source id (default: config 'id', else 'camera')")
      .value("camera", "SPEC", "the camera (default: config 'camera')")
      .value("model", "MODEL", "the model file (default: config 'model', else the shipped model)")
      .value("segmentation", "YAML", "segmentation configuration (afeis calibrate writes one)")
      .toggle("loop", "start a scripted or file source over at its end")
      .toggle("exit-at-end", "exit when the camera ends (a file or a script)");
  CommonOptions common;
  if (auto exit = parse_service_flags(flags, args, &common)) return *exit;
  auto settings = read_settings(flags);
  if (!settings.ok()) return flags.usage_error(settings.error().message);
  const Settings& s = *settings;
  set_log("recognizer " + s.id, common.log_level);

  auto model = cnn::load_model(s.model);
  if (!model.ok()) return flags.usage_error(model.error().message);
  segment::SegmentConfig seg;
  if (!s.segmentation.empty()) {
    auto c = segment::read_segment_config(s.segmentation);
    if (!c.ok()) return flags.usage_error(c.error().message);
    seg = *c;
  }
  pipeline::Recognizer recognizer(*model, seg, s.top_k);
  // Check the camera spec before anything else: a typo is a usage error.
  {
    auto probe = camera::open_camera(s.camera, s.source);
    if (!probe.ok()) return flags.usage_error(probe.error().message);
  }

  install_stop_handlers();
  auto node = Node::create(common, "afeis recognizer " + s.id);
  if (!node.ok()) return failed(node.error().message);
  auto frames_out = (*node)->writer<msg::GestureFramePubSubType>(topic::kFrames);
  auto vocabulary_out = (*node)->writer<msg::GestureVocabularyPubSubType>(topic::kVocabulary);
  if (!frames_out.ok() || !vocabulary_out.ok()) {
    log_error(!frames_out.ok() ? frames_out.error().message : vocabulary_out.error().message);
    return kExitFailed;
  }
  msg::GestureVocabulary vocabulary;
  vocabulary.source_id(s.id);
  {
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(s.model, ec);
    vocabulary.model((std::filesystem::path(s.model).filename().string() + " (" + std::to_string(ec ? 0 : bytes) +
                      " bytes)")
                         .substr(0, 127));
  }
  for (const auto& n : recognizer.class_names()) vocabulary.classes().push_back(n);
  (*vocabulary_out)->write(vocabulary);

  if (s.wait_for_readers > 0) {
    log_info("waiting for " + std::to_string(s.wait_for_readers) + " reader(s) of gesture/frames");
    while (!stop_requested() && (*frames_out)->matched() < s.wait_for_readers) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  if (s.lead_in_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(s.lead_in_s));

  camera::ResilientSource source(
      s.camera, [&] { return camera::open_camera(s.camera, s.source); }, camera::Backoff{},
      [](const std::string& fault) { log_warn(fault); });
  log_info("camera " + s.camera + ", " + std::to_string(recognizer.class_names().size()) + " gestures, publishing on domain " +
           std::to_string(common.domain));

  const std::int64_t opened_ns = now_ns();
  std::uint64_t seq = 0;
  cv::Mat3b frame;
  msg::GestureFrame out;
  out.source_id(s.id);
  std::string last_seen;
  while (!stop_requested()) {
    std::int64_t t_ms = 0;
    const auto before = std::chrono::steady_clock::now();
    auto r = source.read(&frame, &t_ms, std::chrono::milliseconds(100));
    const double capture_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - before).count();
    if (!r.ok()) {
      log_warn(r.error().message);
      continue;
    }
    if (*r == camera::ReadStatus::kNotYet) continue;
    if (*r == camera::ReadStatus::kEnd) {
      if (s.exit_at_end) break;
      if (last_seen != "end") log_info("the camera has ended; idle until stopped");
      last_seen = "end";
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    const pipeline::FrameResult f = recognizer.recognize(frame);
    out.seq(++seq);
    out.stamp_ns(opened_ns + t_ms * 1000000);
    out.class_index(static_cast<int16_t>(f.class_index));
    out.confidence(f.class_index >= 0 ? f.confidence : 0.0f);
    out.top().clear();
    for (const auto& [cls, p] : f.top) {
      msg::ClassProbability cp;
      cp.class_index(static_cast<int16_t>(cls));
      cp.probability(p);
      out.top().push_back(cp);
    }
    msg::Box box;
    box.x(f.box.x);
    box.y(f.box.y);
    box.width(f.box.width);
    box.height(f.box.height);
    out.hand(box);
    out.width(static_cast<uint16_t>(frame.cols));
    out.height(static_cast<uint16_t>(frame.rows));
    out.capture_ms(static_cast<float>(capture_ms));
    out.segment_ms(static_cast<float>(f.segment_ms));
    out.classify_ms(static_cast<float>(f.classify_ms));
    (*frames_out)->write(out);
    const std::string seen =
        f.class_index >= 0 ? recognizer.class_names()[static_cast<std::size_t>(f.class_index)] : (f.hand ? "?" : "-");
    if (seen != last_seen) {
      log_debug("frame " + std::to_string(seq) + ": " + seen);
      last_seen = seen;
    }
  }
  log_info("stopped after " + std::to_string(seq) + " frames");
  return kExitOk;
}

}  // namespace afeis::services
