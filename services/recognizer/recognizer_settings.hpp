// The recognizer service's settings: its YAML file (deploy/config/recognizer.yaml
// documents every key) and its flags, merged here, with the model and the
// segmentation loaded and the camera spec checked.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "afeis/camera/frame_source.hpp"
#include "afeis/cnn/model_file.hpp"
#include "afeis/common/flags.hpp"
#include "afeis/common/result.hpp"
#include "afeis/segment/segmentation.hpp"
#include "preview.hpp"

namespace afeis::services {

struct RecognizerSettings {
  std::string id = "camera";  // source_id
  std::string camera;         // the camera spec (camera::open_camera)
  std::string model_path;
  std::optional<cnn::Model> model;  // loaded from model_path (always set by read_recognizer_settings)
  // The left hand (docs/recognition.md, "The left hand"): a second model each
  // frame also goes to, the more confident answer winning; "" none (the
  // right hand only). A right-hand model here is run on the mirror image.
  std::string left_model_path;
  std::optional<cnn::Model> left_model;  // loaded from left_model_path when set
  segment::SegmentConfig segmentation;
  camera::SourceOptions source;
  int top_k = 5;
  int wait_for_readers = 0;   // wait until this many gesture/frames readers matched
  // and until, for each service named here ("interpreter"), a participant of
  // it reads both gesture/frames and gesture/vocabulary; with either, until
  // every reader of gesture/vocabulary has acknowledged it
  std::vector<std::string> wait_for;
  double lead_in_s = 0.0;     // then wait this long before the first frame [s]
  bool exit_at_end = false;   // exit when the camera ends (a file or a script)
  // Photos (vehicle/snapshots): the folder the vehicles' photos are saved in,
  // made at start; "" takes none.
  std::string snapshot_dir;
  // The vehicles whose photos this camera takes; {"*"}: every vehicle.
  std::vector<std::string> snapshot_vehicles = {"*"};
  // camera/preview: how often, how wide, how large; fps 0 opens no writer.
  PreviewSettings preview;
};

// Whether each service of `wait_for` ("console") has a participant
// ("afeis console", "afeis interpreter interp-1": run_service's names) among
// both the readers of gesture/frames and those of gesture/vocabulary.
bool wait_for_met(const std::vector<std::string>& wait_for, const std::vector<std::string>& frame_readers,
                  const std::vector<std::string>& vocabulary_readers);

// The command line of `afeis recognizer`.
Flags recognizer_flags();
// Reads --config's file and the flags, loads the model and the segmentation,
// opens the camera once to check its spec, and makes the snapshot folder
// (checked writable first). Errors name the file, line and key, the flag, or
// the camera.
Result<RecognizerSettings> read_recognizer_settings(const Flags& flags);

}  // namespace afeis::services
