// Where training and evaluation samples come from: a Dataset yields
// (binary image, label) pairs by index. Plug in any source (synthetic
// rendering, a folder of images) by implementing it; InMemoryDataset holds
// samples already made.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "afeis/cnn/tensor.hpp"
#include "afeis/common/result.hpp"

namespace afeis::cnn {

// A source of labelled binary images of one size.
//
// get() is called concurrently from the trainer's threads and must be
// deterministic: the same index always gives the same sample (the trainer's
// same-seed-same-weights guarantee rests on it). A source that renders on the
// fly derives its randomness from (its seed, index).
class Dataset {
 public:
  virtual ~Dataset() = default;
  // Image size, e.g. (1, 64, 64); channels must be 1.
  virtual Shape shape() const = 0;
  // Number of samples.
  virtual size_t size() const = 0;
  // Names of the classes; a label is an index into this list.
  virtual const std::vector<std::string>& class_names() const = 0;
  // Writes sample `index` (< size()): `pixels` gets h × w bytes, row-major,
  // nonzero = hand (1 or 255), 0 = background; `label` its class. Returns an error naming the
  // sample (for example an unreadable file) when it cannot be produced.
  virtual Status get(size_t index, uint8_t* pixels, int* label) const = 0;
};

// Samples kept in memory, one bit per pixel (a 64 × 64 image takes 512 bytes).
class InMemoryDataset : public Dataset {
 public:
  InMemoryDataset(Shape shape, std::vector<std::string> class_names);

  // Appends a sample: h × w bytes (nonzero = hand) and its label, which must
  // be < class count. Returns an error for a bad label.
  Status add(const uint8_t* pixels, int label);
  // Copies every sample of `source`, using `threads` threads (0: all cores).
  // Fails with the first sample that fails.
  static Result<InMemoryDataset> copy_of(const Dataset& source, int threads = 0);

  Shape shape() const override { return shape_; }
  size_t size() const override { return labels_.size(); }
  const std::vector<std::string>& class_names() const override { return names_; }
  Status get(size_t index, uint8_t* pixels, int* label) const override;
  // The label of sample `index` without decoding its pixels.
  int label(size_t index) const { return labels_[index]; }

 private:
  Shape shape_;
  std::vector<std::string> names_;
  size_t bytes_per_image_;
  std::vector<uint8_t> bits_;
  std::vector<int> labels_;
};

// The samples of `base` at `indices` (a validation split, a subset): indices
// are kept as given; base must outlive the view.
class DatasetView : public Dataset {
 public:
  DatasetView(const Dataset& base, std::vector<size_t> indices)
      : base_(base), indices_(std::move(indices)) {}
  Shape shape() const override { return base_.shape(); }
  size_t size() const override { return indices_.size(); }
  const std::vector<std::string>& class_names() const override { return base_.class_names(); }
  Status get(size_t index, uint8_t* pixels, int* label) const override {
    return base_.get(indices_[index], pixels, label);
  }

 private:
  const Dataset& base_;
  std::vector<size_t> indices_;
};

// The samples of `base` under another list of class names (labels kept):
// the gestures seen by a model with one more class, its reject class, so
// that they can be joined to non-gesture shapes or evaluated by it. `names`
// must list at least base's classes, in its order; base must outlive the view.
class RenamedDataset : public Dataset {
 public:
  RenamedDataset(const Dataset& base, std::vector<std::string> names)
      : base_(base), names_(std::move(names)) {}
  Shape shape() const override { return base_.shape(); }
  size_t size() const override { return base_.size(); }
  const std::vector<std::string>& class_names() const override { return names_; }
  Status get(size_t index, uint8_t* pixels, int* label) const override {
    return base_.get(index, pixels, label);
  }

 private:
  const Dataset& base_;
  std::vector<std::string> names_;
};

// Several datasets of the same image size and class names, one after the
// other (gestures plus non-gesture shapes labelled as a reject class, say).
// The parts must outlive the view.
class ConcatDataset : public Dataset {
 public:
  // Fails when the parts differ in image size or class names, or there are none.
  static Result<ConcatDataset> create(std::vector<const Dataset*> parts);
  Shape shape() const override { return parts_.front()->shape(); }
  size_t size() const override { return total_; }
  const std::vector<std::string>& class_names() const override { return parts_.front()->class_names(); }
  Status get(size_t index, uint8_t* pixels, int* label) const override;

 private:
  explicit ConcatDataset(std::vector<const Dataset*> parts);
  std::vector<const Dataset*> parts_;
  size_t total_ = 0;
};

}  // namespace afeis::cnn
