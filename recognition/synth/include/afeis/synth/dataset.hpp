// Files from the synthetic diver: a labelled training set of camera frames,
// and a gesture script as a video or as an image folder, each with its
// ground truth beside it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "afeis/common/result.hpp"
#include "afeis/synth/scene.hpp"
#include "afeis/synth/script.hpp"

namespace afeis::synth {

struct DatasetOptions {
  std::string out_dir;          // created if missing
  int per_class = 10;           // images per gesture
  std::uint64_t seed = 1;
  int threads = 0;              // 0: every core; the output does not depend on it
  // "png" (lossless, about 16 ms an image at 640 x 480) or "jpg" (quality 95,
  // about 1 ms: for big sets, at the price of one more compression).
  std::string format = "png";
  SynthConfig config;
  // Called on the calling thread about ten times a second and once at the
  // end with (images written, images in all).
  std::function<void(std::int64_t done, std::int64_t total)> progress;
};

struct DatasetSummary {
  std::int64_t images = 0;
  double seconds = 0.0;  // wall-clock time [s]
};

// Writes out_dir/<gesture>/<k>.png (k = 0 .. per_class-1, six digits; .jpg
// for format "jpg") for
// every gesture of gesture_table(), and out_dir/labels.csv: a header, then
// one line per image in index order (index = class * per_class + k) with
// its file, the glove's box in the image (x, y, w, h [px]; empty: 0 0 0 0)
// and its FrameParams. Image `index` is drawn from (seed, index) alone, so
// the files are the same whatever the thread count. Fails naming the first
// file that cannot be written, or an unknown format.
Result<DatasetSummary> write_dataset(const DatasetOptions& options);

// The image files of a frame directory: PNG (small) or BMP (uncompressed:
// read back at almost no cost, as a raw camera's frames arrive).
enum class FrameFormat { kPng, kBmp };

// Renders `script` frame by frame. `path` ending in ".avi" writes an MJPG
// video; anything else is a directory that gets one image per frame
// (000000.png ... or .bmp, `format`). Either way `truth_path` (default:
// path + ".truth.csv") gets `frame,t_ms,label,step` per frame. Returns the
// frame count; fails naming the file that cannot be written.
Result<int> write_script_frames(const Script& script, const ScriptOptions& options,
                                const SynthConfig& config, const std::string& path,
                                std::string truth_path = "", FrameFormat format = FrameFormat::kPng);

}  // namespace afeis::synth
