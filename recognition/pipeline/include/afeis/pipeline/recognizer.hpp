// The per-frame path, camera frame → gesture: segmentation, then the CNN,
// then the unknown answer. And the datasets the trainer and `afeis eval`
// read: the synthetic diver rendered on the fly through the same
// segmentation, and folders of camera frames or silhouettes.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "afeis/cnn/classifier.hpp"
#include "afeis/cnn/dataset.hpp"
#include "afeis/cnn/model_file.hpp"
#include "afeis/common/result.hpp"
#include "afeis/segment/segmentation.hpp"
#include "afeis/synth/scene.hpp"

namespace afeis::pipeline {

// What one frame shows.
struct FrameResult {
  bool hand = false;            // segmentation found a hand
  int class_index = -1;         // -1: no hand, or no gesture it knows (below the threshold,
                                //     or the model's reject class answered)
  int best = -1;                // the most probable gesture, even when rejected; -1 no hand
  float confidence = 0.0f;      // probability of `best`
  std::vector<std::pair<int, float>> top;  // most probable gestures, highest first
  cv::Rect box;                 // the hand [px]
  cv::Mat1b mask;               // the hand's pixels over `box` (segment::Segmentation::mask); empty: no hand
  double segment_ms = 0.0;      // [ms]
  double classify_ms = 0.0;     // [ms]: every model's, with two models both
  cnn::Hand side = cnn::Hand::kRight;  // with a hand: the hand of the model whose answer this is
};

class Recognizer {
 public:
  // `model` gives the network, class names and reject threshold; `top_k`
  // classes are reported per frame. A model whose last class is
  // cnn::kRejectClassName has a reject class: that answer is unknown (-1),
  // and class_names() and every index reported are the gestures only.
  //
  // `left`, when given, is a second model for the other hand: each
  // silhouette goes to both and the more confident answer wins (an accepted
  // gesture before an unknown, then the smaller probability left to the
  // other classes, summed, which still tells two answers at 1.0f apart; the
  // first model on a tie), reported with its model's hand (FrameResult::side). A left-hand
  // model (afeis train --mirror) sees the silhouette as it is; a right-hand
  // one sees it mirrored and its answer is named through the mirror map
  // (cnn/mirror.hpp), which makes the shipped model a left-hand one too. Its
  // gestures must be the first model's, in the same order
  // (same_gestures()).
  Recognizer(const cnn::Model& model, const segment::SegmentConfig& segmentation, int top_k = 5,
             const cnn::Model* left = nullptr);
  ~Recognizer();

  // Recognises one BGR frame. Not thread-safe: one Recognizer per camera.
  // Each frame alone: the largest glove region is the hand.
  FrameResult recognize(const cv::Mat3b& frame);
  // A camera's frame at `t_ms` [ms]: the hand followed from the last frames
  // when another glove is in view (segment::Segmenter::run(frame, t_ms)).
  FrameResult recognize(const cv::Mat3b& frame, std::int64_t t_ms);
  // Forgets the hand followed (a new camera, the next trial).
  void forget_hand() { segmenter_.forget(); }
  // The gestures, indexed by FrameResult::class_index (the reject class not among them).
  const std::vector<std::string>& class_names() const { return names_; }
  // How many models each frame goes to: 1, or 2 with a left-hand model.
  int models() const { return static_cast<int>(slots_.size()); }

 private:
  struct Slot;
  // Classifies the hand segmentation found (none: no hand).
  FrameResult classify(std::optional<segment::Segmentation> hand, double segment_ms);
  segment::Segmenter segmenter_;
  std::vector<std::unique_ptr<Slot>> slots_;
  std::vector<std::string> names_;
  int top_k_;
};

// Whether models `a` and `b` name the same gestures in the same order (a
// reject class, cnn::kRejectClassName last, not counted): the condition for
// running them side by side in one Recognizer.
bool same_gestures(const cnn::Model& a, const cnn::Model& b);

// The model `afeis eval` and the services use when none is given: $AFEIS_MODEL,
// else models/gestures.afm of the data directory (afeis/common/data_dir.hpp).
std::string default_model_path();

// The synthetic diver as a training set: sample i is gesture i / per_class,
// rendered from (seed, i) and segmented as a camera frame would be. When the
// segmentation finds no hand (a hand mostly out of frame), the sample is
// drawn again from (seed, i + k * size()) so that every index has one.
class SyntheticDataset : public cnn::Dataset {
 public:
  SyntheticDataset(const synth::SynthConfig& config, const segment::SegmentConfig& segmentation,
                   int per_class, std::uint64_t seed);
  ~SyntheticDataset() override;

  cnn::Shape shape() const override;
  std::size_t size() const override { return static_cast<std::size_t>(per_class_) * names_.size(); }
  const std::vector<std::string>& class_names() const override { return names_; }
  Status get(std::size_t index, std::uint8_t* pixels, int* label) const override;
  // The camera frame sample `index` was segmented from (for looking at errors).
  Result<cv::Mat3b> frame(std::size_t index) const;

 private:
  // Renders sample `index` into `frame` and segments it into `pixels`.
  Status draw(std::size_t index, cv::Mat3b* frame, std::uint8_t* pixels) const;

  std::unique_ptr<synth::SceneRenderer> renderer_;
  segment::SegmentConfig segmentation_;
  int per_class_;
  std::uint64_t seed_;
  std::vector<std::string> names_;
};

// DIR/<class name>/*.{png,jpg,jpeg,bmp}: camera frames (segmented with
// `segmentation`) or binary silhouettes of any size (grey images: cropped to
// their foreground and resized keeping the aspect ratio). Classes are the
// sub-folders in name order, or, when `class_names` is given, those names in
// that order (a folder of another name is an error). A folder named `raw`
// (kRawFolder: the camera frames afeis collect keeps beside its
// silhouettes, DIR/raw/<class>/) is not a class and is not read. An image
// with no hand fails naming the file.
inline constexpr const char* kRawFolder = "raw";
class FolderDataset : public cnn::Dataset {
 public:
  static Result<std::unique_ptr<FolderDataset>> open(const std::string& dir,
                                                     const segment::SegmentConfig& segmentation,
                                                     const std::vector<std::string>* class_names = nullptr,
                                                     int size = 64);

  cnn::Shape shape() const override { return cnn::Shape{1, size_, size_}; }
  std::size_t size() const override { return files_.size(); }
  const std::vector<std::string>& class_names() const override { return names_; }
  Status get(std::size_t index, std::uint8_t* pixels, int* label) const override;
  // The image file of sample `index`.
  const std::string& file(std::size_t index) const { return files_[index]; }

 private:
  FolderDataset() = default;
  segment::SegmentConfig segmentation_;
  int size_ = 64;
  std::vector<std::string> names_;
  std::vector<std::string> files_;
  std::vector<int> labels_;
};

// The network input of one image file: a camera frame is segmented, a grey
// silhouette cropped and resized. nullopt: no hand found.
Result<std::optional<cv::Mat1b>> image_to_input(const cv::Mat& image,
                                                const segment::SegmentConfig& segmentation, int size);

}  // namespace afeis::pipeline
