// The synthetic diver as a camera (`synthetic:SCRIPT`): renders a gesture
// script frame by frame behind the camera interface (afeis/camera/frame_source.hpp).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "afeis/camera/frame_source.hpp"
#include "afeis/common/result.hpp"
#include "afeis/synth/scene.hpp"
#include "afeis/synth/script.hpp"

namespace afeis::synth {

using camera::FrameSource;
using camera::ReadStatus;
using camera::SourceOptions;

// The time a real-time source paces its frames by: the steady clock, or in
// a test one that moves only when told, so that "the reader fell behind" is
// a step of the clock and not a sleep.
class PacingClock {
 public:
  using time_point = std::chrono::steady_clock::time_point;
  virtual ~PacingClock() = default;
  virtual time_point now() const = 0;
  // Returns when now() has reached `t` (at once if it has).
  virtual void sleep_until(time_point t) = 0;
};

// std::chrono::steady_clock and std::this_thread::sleep_until; one, shared.
std::shared_ptr<PacingClock> steady_pacing_clock();

// The synthetic diver as a camera: renders a gesture script frame by frame.
// Also knows the ground truth of the frame it returned last.
class SyntheticSource : public FrameSource {
 public:
  // A real-time source (options.realtime) paces itself by `clock`, starting
  // at its now() here.
  SyntheticSource(Script script, const SourceOptions& options, const SynthConfig& config,
                  std::shared_ptr<PacingClock> clock = steady_pacing_clock());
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
  std::shared_ptr<PacingClock> clock_;
  PacingClock::time_point start_;
  std::int64_t next_ = 0;  // next frame number, counted over loops
};

// Opens the camera `spec` names. Known: `synthetic:SCRIPT` (a gesture script
// file). Fails naming the spec for an unknown kind, or with the script
// reader's file:line message.
Result<std::unique_ptr<FrameSource>> open_source(const std::string& spec, const SourceOptions& options);

}  // namespace afeis::synth
