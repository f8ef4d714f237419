// A camera as the recognizer sees it: a source of frames read until it ends.
// Every camera kind (afeis/camera/camera.hpp) and the synthetic diver
// (afeis/synth/source.hpp) implement this one interface.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include <opencv2/core.hpp>

#include "afeis/common/result.hpp"

namespace afeis::camera {

// How a source delivers frames (sources that cannot honour a field say so in
// their describe()).
struct SourceOptions {
  int width = 640;    // [px]
  int height = 480;   // [px]
  double fps = 30.0;  // frames per second
  // true: frames come at `fps` in wall-clock time, and a frame not read
  // before the next one is due is dropped, as a live camera drops it.
  // false: every frame, as fast as the reader takes them.
  bool realtime = true;
  bool loop = false;        // start over at the end (scripted sources)
  std::uint64_t seed = 1;   // synthetic sources: the scene and its nuisances
  // Where a source reports what it skipped and went on without (a frame or
  // an image that does not decode), at most once a second with a count of
  // the others; none: nowhere.
  std::function<void(const std::string&)> on_warning;
};

enum class ReadStatus {
  kFrame,   // a frame was written
  kNotYet,  // no frame within the wait; ask again
  kEnd,     // the source is finished; every later read says so too
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame, waiting at most `wait` for it. kFrame writes `frame`
  // (BGR, size()) and `t_ms`, the frame's capture time since the source was
  // opened [ms]. Fails (an Error) only when the source breaks (a camera that
  // drops, or cannot be opened): one frame that does not decode is skipped
  // (reported through SourceOptions::on_warning), not an error. "No frame
  // yet" is kNotYet, not an error. Never blocks past `wait` (live cameras
  // are read on a thread of their own).
  virtual Result<ReadStatus> read(cv::Mat3b* frame, std::int64_t* t_ms,
                                  std::chrono::milliseconds wait = std::chrono::milliseconds(0)) = 0;
  virtual cv::Size size() const = 0;
  virtual double fps() const = 0;
  // What it is, for logs: "synthetic:scripts/paper.script 640x480 @30 fps, real time".
  virtual std::string describe() const = 0;
};

}  // namespace afeis::camera
