// The recognizer service's work, without DDS: the camera (reopened with
// backoff when it fails), segmentation and the CNN, frame by frame, the
// vehicles' photos taken from its frames and the previews for a person
// topside. The shell (recognizer_service.cpp) publishes each report on
// gesture/frames, the class names on gesture/vocabulary and the previews on
// camera/preview, and passes on the requests of vehicle/snapshots.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "afeis/camera/camera.hpp"
#include "afeis/common/result.hpp"
#include "afeis/pipeline/recognizer.hpp"
#include "preview.hpp"
#include "recognizer_settings.hpp"

namespace afeis::services {

// One recognised frame (gesture/frames).
struct FrameReport {
  std::uint64_t seq = 0;         // from 1
  std::int64_t t_ms = 0;         // capture time since the camera opened [ms]
  int class_index = -1;          // into class_names(); -1 none
  float confidence = 0.0f;       // 0 when class_index is -1
  std::vector<std::pair<int, float>> top;  // most probable gestures, highest first
  cv::Rect box;                  // the hand [px]; empty: none
  int width = 0, height = 0;     // the frame [px]
  double capture_ms = 0.0, segment_ms = 0.0, classify_ms = 0.0;  // [ms]
  std::string handedness;        // "right" or "left": whose model answered; "" no hand
};

// A photo a vehicle took (vehicle/snapshots).
struct SnapshotRequest {
  std::string vehicle_id;
  std::uint32_t number = 0;  // the vehicle's photo count with this one: 1, 2, 3 ...
  std::string program_id;    // the program that took it; "" none
  int command_index = -1;    // its command, from 0; -1 none
};

// The photos a recognizer takes for the vehicles: which requests it serves
// and the file each becomes. The next camera frame after a request is saved
// whole (the raw frame, before segmentation) as
// <dir>/<vehicle_id>-<number, at least 4 digits>.jpg, written to a hidden
// temporary file first and renamed, so a reader never sees half a photo. No
// camera, no DDS; time comes in as an argument (a steady clock [ms]).
class SnapshotTaker {
 public:
  // A request waits this long for a frame, then is dropped with a warning:
  // a frame of a later moment is not the photo the vehicle took [ms].
  static constexpr std::int64_t kMaxWaitMs = 2000;

  // `dir` "" takes no photos; `vehicles` {"*"}: every vehicle's.
  SnapshotTaker(std::string dir, std::vector<std::string> vehicles);

  bool enabled() const { return !dir_.empty(); }
  // Whether this camera takes `vehicle_id`'s photos.
  bool serves(const std::string& vehicle_id) const;
  // A request arrived at `now_ms`. Queued, returning true, when it is one of
  // ours; another vehicle's is ignored, and one whose vehicle id breaks the
  // id rule (it becomes a file name) is refused with a warning.
  bool request(SnapshotRequest r, std::int64_t now_ms);
  // Saves `frame` as the photo of every waiting request; returns the paths
  // written, in order. A photo that cannot be written is logged (error) and
  // dropped; the others are still written.
  std::vector<std::string> on_frame(const cv::Mat3b& frame);
  // Drops the requests that have waited longer than kMaxWaitMs at `now_ms`,
  // each with a warning; returns how many.
  int expire(std::int64_t now_ms);
  std::size_t waiting() const { return waiting_.size(); }

  // "sim-1-0007.jpg": the name of photo `number` of `vehicle_id`.
  static std::string file_name(const std::string& vehicle_id, std::uint32_t number);
  // The path photo `r` is saved at: <dir>/file_name(...), or, when a file of
  // that name is there already (a restarted vehicle counts from 1 again),
  // the first free one of <vehicle>-<number>-2.jpg, -3, ...
  std::string path_for(const SnapshotRequest& r) const;

 private:
  struct Waiting {
    SnapshotRequest request;
    std::int64_t since_ms = 0;
  };
  std::string dir_;
  std::vector<std::string> vehicles_;
  std::vector<Waiting> waiting_;
};

class RecognizerCore {
 public:
  explicit RecognizerCore(RecognizerSettings settings);

  // The gestures a FrameReport's class_index counts in.
  const std::vector<std::string>& class_names() const { return recognizer_.class_names(); }
  // The model, for gesture/vocabulary: "gestures.afm (N bytes)", at most 127 characters.
  std::string model_label() const;
  // Reads the next frame, waiting at most `wait`, and recognises it.
  // nullopt: no frame yet, or the camera has ended (ended()). An error is the
  // camera failing; it is reopened on the next calls.
  Result<std::optional<FrameReport>> next(std::chrono::milliseconds wait);
  bool ended() const { return ended_; }
  std::uint64_t frames() const { return seq_; }
  const RecognizerSettings& settings() const { return s_; }

  // Whether this recognizer takes the vehicles' photos (snapshot_dir set).
  bool takes_snapshots() const { return snapshots_.enabled(); }
  // A photo a vehicle took: when it is one of ours, the next frame next()
  // reads is saved as its JPEG (SnapshotTaker). Requests that wait longer
  // than 2 s for a frame are dropped with a warning.
  void on_snapshot_request(SnapshotRequest r);

  // Whether this recognizer makes previews (preview_fps > 0).
  bool makes_previews() const { return preview_.enabled(); }
  // The preview of the frame next() returned last, when one is due at
  // `now_ms` (a steady clock [ms]; PreviewLimiter); at most one per frame.
  // nullopt: none due, none made (it did not fit preview_max_bytes), or no
  // frame since the last call.
  Result<std::optional<Preview>> preview(std::int64_t now_ms);

 private:
  RecognizerSettings s_;
  SnapshotTaker snapshots_;
  pipeline::Recognizer recognizer_;
  std::unique_ptr<camera::ResilientSource> source_;
  cv::Mat3b frame_;
  // The last frame's hand for its preview, kept only when previews are on:
  // the mask is the segmenter's own buffer for that frame, shared, not copied.
  PreviewLimiter preview_;
  cv::Mat1b mask_;
  cv::Rect box_;
  bool preview_frame_ = false;  // frame_ is a recognised frame without a preview yet
  std::uint64_t seq_ = 0;
  bool ended_ = false;
  std::string last_seen_;
};

}  // namespace afeis::services
