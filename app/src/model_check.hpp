// Checking a model before the dive: what `afeis eval --keymaps` and `afeis
// keymap check --model` share (docs/recognition.md, "Checking a model before
// the dive"). The confusions are measured by eval's own code path
// (train_command.cpp); the pair analysis is afeis/interpreter/confusion.hpp.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "afeis/common/flags.hpp"
#include "afeis/common/result.hpp"
#include "afeis/interpreter/confusion.hpp"

namespace afeis::app {

// `afeis eval`'s default seed: synthetic frames that `afeis train`'s default
// seed never drew.
inline constexpr const char* kEvalSeed = "1000003";
// --confusion-threshold's default, in percent.
inline constexpr const char* kConfusionThreshold = "1";

// A model's answers on a data set.
struct ModelConfusion {
  std::string model_path;
  double accuracy = 0.0;
  std::size_t samples = 0;
  interpreter::ConfusionMatrix matrix;  // the model's classes, its reject class marked
};

// The confusion matrix of the model at `model_path` on `data` ("synthetic":
// `per_class` frames of each gesture from `seed`, through the default
// segmentation; or a folder DIR/<gesture>/*.png), exactly as `afeis eval`
// measures it. Errors name the model file or the data.
Result<ModelConfusion> measure_confusion(const std::string& model_path, const std::string& data, int per_class,
                                         std::uint64_t seed, int threads);

// --confusion-threshold PCT (0-100, default 1) as a share (0.01).
Result<double> confusion_threshold(const Flags& flags);

// Prints each conflict's warning line to `out`; returns how many. When a
// single error already exceeds `threshold` for the pair with the fewest
// samples, a note says so first: such rates are too coarse to trust.
std::size_t print_conflicts(std::ostream& out, const interpreter::ConfusionMatrix& m, double threshold,
                            const std::vector<interpreter::KeymapConflict>& conflicts);

}  // namespace afeis::app
