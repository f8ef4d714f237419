// Dataset, video and frame-folder writers. The dataset renders on several
// threads; each image depends on (seed, index) only, so the files do not
// depend on the thread count or on which thread drew what.
#include "afeis/synth/dataset.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

namespace afeis::synth {

namespace fs = std::filesystem;

namespace {

// Writes an image: PNG fast (level 1, run-length strategy: lossless, so the
// settings change the file size, never the pixels) or JPEG at quality 95.
Status write_image(const std::string& path, const cv::Mat& image) {
  const bool jpeg = path.size() >= 4 && path.compare(path.size() - 4, 4, ".jpg") == 0;
  const std::vector<int> png{cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_RLE};
  const std::vector<int> jpg{cv::IMWRITE_JPEG_QUALITY, 95};
  try {
    if (!cv::imwrite(path, image, jpeg ? jpg : png)) return Error{path + ": cannot write the image"};
  } catch (const cv::Exception& e) {
    return Error{path + ": cannot write the image (" + e.what() + ")"};
  }
  return Status::Ok();
}

Status make_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec)) {
    return Error{dir.string() + ": cannot create the directory" + (ec ? " (" + ec.message() + ")" : "")};
  }
  return Status::Ok();
}

std::string number6(std::int64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06lld", static_cast<long long>(v));
  return buf;
}

}  // namespace

Result<DatasetSummary> write_dataset(const DatasetOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (o.out_dir.empty()) return Error{"dataset: no output directory"};
  if (o.per_class < 1) return Error{"dataset: per_class must be at least 1"};
  if (o.format != "png" && o.format != "jpg") {
    return Error{"dataset: unknown image format '" + o.format + "' (png or jpg)"};
  }
  const std::string extension = "." + o.format;
  const auto& table = gesture_table();
  const fs::path root(o.out_dir);
  for (const GestureDef& g : table) {
    Status s = make_dir(root / g.name);
    if (!s.ok()) return Error{s.message()};
  }
  const SceneRenderer renderer(o.config);
  const std::int64_t total = static_cast<std::int64_t>(table.size()) * o.per_class;
  std::vector<std::string> rows(static_cast<std::size_t>(total));
  std::atomic<std::int64_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::int64_t error_index = total;
  std::string error;

  auto work = [&] {
    FrameScratch scratch;
    cv::Mat3b image;
    for (;;) {
      const std::int64_t i = next.fetch_add(1);
      if (i >= total || failed.load()) return;
      const int gesture = static_cast<int>(i / o.per_class);
      const std::int64_t k = i % o.per_class;
      const FrameParams p = draw_frame_params(renderer.config(), gesture, o.seed, static_cast<std::uint64_t>(i));
      const std::string file = table[static_cast<std::size_t>(gesture)].name + "/" + number6(k) + extension;
      Status s = renderer.render(p, &scratch, &image);
      if (s.ok()) s = write_image((root / file).string(), image);
      if (!s.ok()) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (i < error_index) error_index = i, error = s.message();
        failed.store(true);
        return;
      }
      const cv::Rect& b = scratch.hand.box;
      rows[static_cast<std::size_t>(i)] = file + "," + std::to_string(b.x) + "," + std::to_string(b.y) + "," +
                                          std::to_string(b.width) + "," + std::to_string(b.height) + "," +
                                          p.csv_row();
      done.fetch_add(1);
    }
  };
  int threads = o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, 256);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(work);
  while (done.load() < total && !failed.load()) {
    if (o.progress) o.progress(done.load(), total);
    // Sleep in short steps so a small job does not wait a whole period.
    for (int s = 0; s < 10 && done.load() < total && !failed.load(); ++s)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (std::thread& t : pool) t.join();
  if (failed.load()) return Error{error};
  if (o.progress) o.progress(done.load(), total);

  const std::string labels = (root / "labels.csv").string();
  std::ofstream out(labels, std::ios::binary);
  out << "file,box_x,box_y,box_w,box_h," << FrameParams::csv_header() << "\n";
  for (const std::string& row : rows) out << row << "\n";
  out.close();
  if (!out) return Error{labels + ": cannot write the labels"};
  DatasetSummary summary;
  summary.images = total;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

Result<int> write_script_frames(const Script& script, const ScriptOptions& options,
                                const SynthConfig& config, const std::string& path,
                                std::string truth_path, FrameFormat format) {
  if (path.empty()) return Error{"video: no output file"};
  if (truth_path.empty()) truth_path = path + ".truth.csv";
  const SceneRenderer renderer(config);
  const ScriptTimeline timeline(script, options, renderer.config());
  const bool video = path.size() >= 4 && path.compare(path.size() - 4, 4, ".avi") == 0;
  cv::VideoWriter writer;
  const cv::Size size(renderer.config().width, renderer.config().height);
  if (video) {
    const fs::path parent = fs::path(path).parent_path();
    if (!parent.empty()) {
      Status s = make_dir(parent);
      if (!s.ok()) return Error{s.message()};
    }
    try {
      writer.open(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), timeline.fps(), size);
    } catch (const cv::Exception& e) {
      return Error{path + ": cannot open the video (" + e.what() + ")"};
    }
    if (!writer.isOpened()) return Error{path + ": cannot open the video for writing (MJPG .avi)"};
  } else {
    Status s = make_dir(path);
    if (!s.ok()) return Error{s.message()};
  }
  std::ofstream truth(truth_path, std::ios::binary);
  if (!truth) return Error{truth_path + ": cannot write the ground truth"};
  truth << "frame,t_ms,label,step\n";
  FrameScratch scratch;
  cv::Mat3b image;
  for (int i = 0; i < timeline.frame_count(); ++i) {
    Status s = renderer.render(timeline.frame(i), &scratch, &image);
    if (!s.ok()) return Error{path + ": frame " + std::to_string(i) + ": " + s.message()};
    if (video) {
      try {
        writer.write(image);
      } catch (const cv::Exception& e) {
        return Error{path + ": cannot write frame " + std::to_string(i) + " (" + e.what() + ")"};
      }
    } else {
      s = write_image((fs::path(path) / (number6(i) + (format == FrameFormat::kBmp ? ".bmp" : ".png"))).string(),
                      image);
      if (!s.ok()) return Error{s.message()};
    }
    const FrameTruth t = timeline.truth(i);
    truth << i << "," << std::llround(t.t_s * 1000.0) << "," << t.label() << "," << t.step << "\n";
  }
  writer.release();
  truth.close();
  if (!truth) return Error{truth_path + ": cannot write the ground truth"};
  return timeline.frame_count();
}

}  // namespace afeis::synth
