// A camera as the recognizer sees it: open it from a spec string, then read
// frames until it ends. The synthetic diver is one such camera
// (`synthetic:SCRIPT`); V4L2 devices, files and GStreamer pipelines come later
// behind the same interface.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "afeis/common/result.hpp"
#include "afeis/synth/scene.hpp"
#include "afeis/synth/script.hpp"

namespace afeis::synth {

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
  // drops); "no frame yet" is kNotYet, not an error.
  virtual Result<ReadStatus> read(cv::Mat3b* frame, std::int64_t* t_ms,
                                  std::chrono::milliseconds wait = std::chrono::milliseconds(0)) = 0;
  virtual cv::Size size() const = 0;
  virtual double fps() const = 0;
  // What it is, for logs: "synthetic:scripts/paper.script 640x480 @30 fps, real time".
  virtual std::string describe() const = 0;
};

// The synthetic diver as a camera: renders a gesture script frame by frame.
// Also knows the ground truth of the frame it returned last.
class SyntheticSource : public FrameSource {
 public:
  SyntheticSource(Script script, const SourceOptions& options, const SynthConfig& config);
  ~SyntheticSource() override;

  Result<ReadStatus> read(cv::Mat3b* frame, std::int64_t* t_ms,
                          std::chrono::milliseconds wait = std::chrono::milliseconds(0)) override;
  cv::Size size() const override;
  double fps() const override;
  std::string describe() const override;

  // The truth of the last frame read (kGesture, kTransition or kHidden).
  const FrameTruth& last_truth() const { return truth_; }
  // Frames in one pass of the script.
  int frame_count() const { return timeline_.frame_count(); }

 private:
  SourceOptions options_;
  SceneRenderer renderer_;
  ScriptTimeline timeline_;
  FrameScratch scratch_;
  FrameTruth truth_;
  std::chrono::steady_clock::time_point start_;
  std::int64_t next_ = 0;  // next frame number, counted over loops
};

// Opens the camera `spec` names. Known: `synthetic:SCRIPT` (a gesture script
// file). Fails naming the spec for an unknown kind, or with the script
// reader's file:line message.
Result<std::unique_ptr<FrameSource>> open_source(const std::string& spec, const SourceOptions& options);

}  // namespace afeis::synth
