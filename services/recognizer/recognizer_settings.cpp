#include "recognizer_settings.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <set>
#include <system_error>

#include "afeis/camera/camera.hpp"
#include "afeis/common/config.hpp"
#include "afeis/common/files.hpp"
#include "afeis/pipeline/recognizer.hpp"
#include "ids.hpp"

namespace afeis::services {

Flags recognizer_flags() {
  Flags flags("afeis recognizer", "[--config FILE] [--camera SPEC] [FLAGS]",
              "The recognizer service: reads a camera, segments the glove, classifies the hand with the CNN and "
              "publishes every frame on gesture/frames (class or none, confidence, top classes, hand box, stage "
              "timings) and the model's class names on gesture/vocabulary. A camera that fails is reported and "
              "reopened with backoff. Camera specs: synthetic:SCRIPT, v4l2:/dev/video0, file:PATH, rtsp://..., "
              "gst:PIPELINE, bluerov:5600, folder:DIR. With --snapshot-dir it is also the vehicles' photo camera: "
              "for each photo a vehicle takes (SNAPSHOT, on vehicle/snapshots) it saves the next full-resolution "
              "frame as a JPEG.");
  flags.value("config", "FILE", "YAML configuration (deploy/config/recognizer.yaml documents every key)")
      .value("id", "ID", "source id (default: config 'id', else 'camera')")
      .value("camera", "SPEC", "the camera (default: config 'camera')")
      .value("model", "MODEL", "the model file (default: config 'model', else the shipped model)")
      .value("left-model", "MODEL",
             "a left-hand model (afeis train --mirror) run beside --model on every frame; the more confident "
             "answer wins and gesture/frames says which hand (default: config 'left_model', else none: the right "
             "hand only)")
      .value("reject-threshold", "P",
             "a hand whose most probable gesture is below this probability (0-1) is unknown (default: config "
             "'reject_threshold', else the model file's)")
      .value("segmentation", "YAML", "segmentation configuration (afeis calibrate writes one)")
      .toggle("loop", "start a scripted or file source over at its end")
      .toggle("exit-at-end", "exit when the camera ends (a file or a script)")
      .value("snapshot-dir", "DIR",
             "save a photo for each SNAPSHOT a vehicle takes (vehicle/snapshots): the next camera frame as "
             "DIR/<vehicle>-<number>.jpg; DIR is made if missing (default: config 'snapshot_dir', else none)")
      .value("snapshot-vehicles", "LIST",
             "the vehicles whose photos this camera takes: ids separated by commas, or * for every vehicle "
             "(default: config 'snapshot_vehicles', else *)")
      .value("wait-for", "LIST",
             "a script starts once these services read gesture/frames and gesture/vocabulary: names separated "
             "by commas, of interpreter, vehicle, console, record; \"\" none (default: config 'wait_for', else "
             "none)")
      .value("preview-fps", "N",
             "camera/preview pictures per second at most, 0-30; 0: none (default: config 'preview_fps', else 4)");
  return flags;
}

namespace {

// The items of a list separated by commas, blanks around them trimmed; an
// empty one is an error that says what an item is (`empty`).
Result<std::vector<std::string>> comma_items(const std::string& list, const std::string& what,
                                             const std::string& empty) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = list.find(',', start);
    std::string item = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto first = item.find_first_not_of(" \t");
    item = first == std::string::npos ? "" : item.substr(first, item.find_last_not_of(" \t") - first + 1);
    if (item.empty()) return Error{what + " '" + list + "': " + empty};
    out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// "sim-1, sim-2" or "*": the vehicles whose photos this camera takes.
Result<std::vector<std::string>> parse_vehicles(const std::string& list, const std::string& what) {
  AFEIS_TRY(out, comma_items(list, what, "an empty vehicle id (ids separated by commas, or *)"));
  for (const auto& item : *out) {
    if (item != kAllVehicles) AFEIS_CHECK(check_id(item, what));
  }
  if (out->size() > 1 && std::find(out->begin(), out->end(), kAllVehicles) != out->end()) {
    return Error{what + " '" + list + "': * (every vehicle) stands alone"};
  }
  return out;
}

// "interpreter, console": the services whose readers a script waits for;
// "" none.
Result<std::vector<std::string>> parse_services(const std::string& list, const std::string& what) {
  static const std::set<std::string> kServices = {"interpreter", "vehicle", "console", "record"};
  if (list.find_first_not_of(" \t") == std::string::npos) return std::vector<std::string>{};
  AFEIS_TRY(out, comma_items(list, what, "an empty service name"));
  for (const auto& item : *out) {
    if (kServices.count(item) == 0) {
      return Error{what + " '" + list + "': '" + item + "' is none of interpreter, vehicle, console, record"};
    }
  }
  return out;
}

}  // namespace

bool wait_for_met(const std::vector<std::string>& wait_for, const std::vector<std::string>& frame_readers,
                  const std::vector<std::string>& vocabulary_readers) {
  for (const auto& service : wait_for) {
    const std::string named = "afeis " + service;
    const bool found = std::any_of(frame_readers.begin(), frame_readers.end(), [&](const std::string& name) {
      return (name == named || name.rfind(named + " ", 0) == 0) &&
             std::find(vocabulary_readers.begin(), vocabulary_readers.end(), name) != vocabulary_readers.end();
    });
    if (!found) return false;
  }
  return true;
}

Result<RecognizerSettings> read_recognizer_settings(const Flags& flags) {
  AFEIS_TRY(loaded, Config::load(flags.get("config").value_or("")));
  const Config& c = *loaded;
  AFEIS_CHECK(c.only({"id", "camera", "model", "left_model", "reject_threshold", "segmentation", "width", "height", "fps", "realtime", "loop", "seed",
                      "top_k", "wait_for_readers", "wait_for", "lead_in_s", "exit_at_end", "snapshot_dir",
                      "snapshot_vehicles", "preview_fps", "preview_width", "preview_max_bytes"}));
  AFEIS_TRY(id, c.text("id", "camera"));
  AFEIS_TRY(camera, c.text("camera", ""));
  AFEIS_TRY(model, c.text("model", pipeline::default_model_path()));
  AFEIS_TRY(left_model, c.text("left_model", ""));
  AFEIS_TRY(segmentation, c.text("segmentation", ""));
  AFEIS_TRY(width, c.integer("width", 16, 8192, 640));
  AFEIS_TRY(height, c.integer("height", 16, 8192, 480));
  AFEIS_TRY(fps, c.number("fps", 0.1, 1000, 30));
  AFEIS_TRY(realtime, c.flag("realtime", true));
  AFEIS_TRY(loop, c.flag("loop", false));
  AFEIS_TRY(seed, c.integer("seed", 0, INT64_MAX, 1));
  AFEIS_TRY(top_k, c.integer("top_k", 1, 8, 5));
  AFEIS_TRY(readers, c.integer("wait_for_readers", 0, 1000, 0));
  AFEIS_TRY(wait_for, c.text("wait_for", ""));
  AFEIS_TRY(lead_in, c.number("lead_in_s", 0, 600, 0));
  AFEIS_TRY(exit_at_end, c.flag("exit_at_end", false));
  AFEIS_TRY(snapshot_dir, c.text("snapshot_dir", ""));
  AFEIS_TRY(snapshot_vehicles, c.text("snapshot_vehicles", kAllVehicles));
  AFEIS_TRY(preview_fps, c.number("preview_fps", 0, 30, 4));
  AFEIS_TRY(preview_width, c.integer("preview_width", 80, 1280, 320));
  AFEIS_TRY(preview_max_bytes, c.integer("preview_max_bytes", 2000, 65536, 24000));  // the IDL's bound
  RecognizerSettings s;
  s.id = flags.get("id").value_or(*id);
  s.camera = flags.get("camera").value_or(*camera);
  s.model_path = flags.get("model").value_or(*model);
  s.left_model_path = flags.get("left-model").value_or(*left_model);
  const std::string segmentation_path = flags.get("segmentation").value_or(*segmentation);
  s.source.width = static_cast<int>(*width);
  s.source.height = static_cast<int>(*height);
  s.source.fps = *fps;
  s.source.realtime = *realtime;
  s.source.loop = *loop || flags.has("loop");
  s.source.seed = static_cast<std::uint64_t>(*seed);
  s.top_k = static_cast<int>(*top_k);
  s.wait_for_readers = static_cast<int>(*readers);
  AFEIS_TRY(services, parse_services(flags.get("wait-for").value_or(*wait_for),
                                     flags.has("wait-for") ? std::string("--wait-for") : c.where("wait_for")));
  s.wait_for = std::move(*services);
  s.lead_in_s = *lead_in;
  s.exit_at_end = *exit_at_end || flags.has("exit-at-end");
  AFEIS_CHECK(check_id(s.id, flags.has("id") ? std::string("--id") : c.where("id")));
  s.snapshot_dir = flags.get("snapshot-dir").value_or(*snapshot_dir);
  const std::string snapshot_dir_what =
      flags.has("snapshot-dir") ? std::string("--snapshot-dir") : c.where("snapshot_dir");
  AFEIS_TRY(vehicles, parse_vehicles(flags.get("snapshot-vehicles").value_or(*snapshot_vehicles),
                                     flags.has("snapshot-vehicles") ? std::string("--snapshot-vehicles")
                                                                    : c.where("snapshot_vehicles")));
  s.snapshot_vehicles = std::move(*vehicles);
  s.preview.fps = *preview_fps;
  if (flags.has("preview-fps")) {
    AFEIS_TRY(fps_flag, flags.get_double("preview-fps", 0, 30));
    s.preview.fps = *fps_flag;
  }
  s.preview.width = static_cast<int>(*preview_width);
  s.preview.max_bytes = static_cast<std::size_t>(*preview_max_bytes);
  if (s.camera.empty()) return Error{"no camera: give --camera SPEC or 'camera:' in the configuration"};

  AFEIS_TRY(m, cnn::load_model(s.model_path));
  s.model.emplace(std::move(*m));
  // The rejection threshold: the flag, the key, else the model file's (each model's own).
  std::optional<double> threshold;
  if (flags.has("reject-threshold")) {
    AFEIS_TRY(t, flags.get_double("reject-threshold", 0, 1));
    threshold = *t;
  } else if (c.has("reject_threshold")) {
    AFEIS_TRY(t, c.number("reject_threshold", 0, 1, 0));
    threshold = *t;
  }
  if (threshold) s.model->reject_threshold = static_cast<float>(*threshold);
  if (!s.left_model_path.empty()) {
    const std::string what = flags.has("left-model") ? std::string("--left-model") : c.where("left_model");
    if (s.model->hand == cnn::Hand::kLeft) {
      return Error{what + ": the model " + s.model_path + " is a left-hand one already; give the right hand's as --model"};
    }
    AFEIS_TRY(left, cnn::load_model(s.left_model_path));
    if (!pipeline::same_gestures(*s.model, *left)) {
      return Error{what + " " + s.left_model_path + ": its gestures are not those of " + s.model_path +
                   " (the same names in the same order)"};
    }
    s.left_model.emplace(std::move(*left));
    if (threshold) s.left_model->reject_threshold = static_cast<float>(*threshold);
  }
  if (!segmentation_path.empty()) {
    AFEIS_TRY(seg, segment::read_segment_config(segmentation_path));
    s.segmentation = *seg;
  }
  // A typo in the camera spec is a usage error, found before anything starts.
  AFEIS_TRY(probe, camera::open_camera(s.camera, s.source));
  if (!s.snapshot_dir.empty()) {
    // Like every output folder: proved writable before the work starts, not at the first photo.
    if (Status st = check_output_dir(s.snapshot_dir); !st.ok()) return Error{snapshot_dir_what + " " + st.message()};
    std::error_code ec;
    std::filesystem::create_directories(s.snapshot_dir, ec);
    if (ec) return Error{snapshot_dir_what + " " + s.snapshot_dir + ": cannot create it: " + ec.message()};
  }
  return s;
}

}  // namespace afeis::services
