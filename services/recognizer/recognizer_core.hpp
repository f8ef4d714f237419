// The recognizer service's work, without DDS: the camera (reopened with
// backoff when it fails), segmentation and the CNN, frame by frame. The shell
// (recognizer_service.cpp) publishes each report on gesture/frames and the
// class names on gesture/vocabulary.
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

 private:
  RecognizerSettings s_;
  pipeline::Recognizer recognizer_;
  std::unique_ptr<camera::ResilientSource> source_;
  cv::Mat3b frame_;
  std::uint64_t seq_ = 0;
  bool ended_ = false;
  std::string last_seen_;
};

}  // namespace afeis::services
