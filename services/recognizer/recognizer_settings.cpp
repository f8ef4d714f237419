#include "recognizer_settings.hpp"

#include <cstdint>

#include "afeis/camera/camera.hpp"
#include "afeis/common/config.hpp"
#include "afeis/pipeline/recognizer.hpp"
#include "ids.hpp"

namespace afeis::services {

Flags recognizer_flags() {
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
  return flags;
}

Result<RecognizerSettings> read_recognizer_settings(const Flags& flags) {
  AFEIS_TRY(loaded, Config::load(flags.get("config").value_or("")));
  const Config& c = *loaded;
  AFEIS_CHECK(c.only({"id", "camera", "model", "segmentation", "width", "height", "fps", "realtime", "loop", "seed",
                      "top_k", "wait_for_readers", "lead_in_s", "exit_at_end"}));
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
  RecognizerSettings s;
  s.id = flags.get("id").value_or(*id);
  s.camera = flags.get("camera").value_or(*camera);
  s.model_path = flags.get("model").value_or(*model);
  const std::string segmentation_path = flags.get("segmentation").value_or(*segmentation);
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
  AFEIS_CHECK(check_id(s.id, flags.has("id") ? std::string("--id") : c.where("id")));
  if (s.camera.empty()) return Error{"no camera: give --camera SPEC or 'camera:' in the configuration"};

  AFEIS_TRY(m, cnn::load_model(s.model_path));
  s.model.emplace(std::move(*m));
  if (!segmentation_path.empty()) {
    AFEIS_TRY(seg, segment::read_segment_config(segmentation_path));
    s.segmentation = *seg;
  }
  // A typo in the camera spec is a usage error, found before anything starts.
  AFEIS_TRY(probe, camera::open_camera(s.camera, s.source));
  return s;
}

}  // namespace afeis::services
