#include "recognizer_core.hpp"

#include <filesystem>

#include "log.hpp"

namespace afeis::services {

RecognizerCore::RecognizerCore(RecognizerSettings settings)
    : s_(std::move(settings)), recognizer_(*s_.model, s_.segmentation, s_.top_k) {
  const std::string spec = s_.camera;
  camera::SourceOptions options = s_.source;
  options.on_warning = [](const std::string& skipped) { log_warn(skipped); };
  source_ = std::make_unique<camera::ResilientSource>(
      spec, [spec, options] { return camera::open_camera(spec, options); }, camera::Backoff{},
      [](const std::string& fault) { log_warn(fault); });
}

std::string RecognizerCore::model_label() const {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(s_.model_path, ec);
  return (std::filesystem::path(s_.model_path).filename().string() + " (" + std::to_string(ec ? 0 : bytes) +
          " bytes)")
      .substr(0, 127);
}

Result<std::optional<FrameReport>> RecognizerCore::next(std::chrono::milliseconds wait) {
  std::int64_t t_ms = 0;
  const auto before = std::chrono::steady_clock::now();
  AFEIS_TRY(r, source_->read(&frame_, &t_ms, wait));
  const double capture_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - before).count();
  if (*r == camera::ReadStatus::kNotYet) return std::optional<FrameReport>();
  if (*r == camera::ReadStatus::kEnd) {
    if (!ended_) log_info("the camera has ended after " + std::to_string(seq_) + " frames");
    ended_ = true;
    return std::optional<FrameReport>();
  }
  const pipeline::FrameResult f = recognizer_.recognize(frame_);
  FrameReport out;
  out.seq = ++seq_;
  out.t_ms = t_ms;
  out.class_index = f.class_index;
  out.confidence = f.class_index >= 0 ? f.confidence : 0.0f;
  out.top = f.top;
  out.box = f.box;
  out.width = frame_.cols;
  out.height = frame_.rows;
  out.capture_ms = capture_ms;
  out.segment_ms = f.segment_ms;
  out.classify_ms = f.classify_ms;
  const std::string seen =
      f.class_index >= 0 ? class_names()[static_cast<std::size_t>(f.class_index)] : (f.hand ? "?" : "-");
  if (seen != last_seen_) {
    log_debug("frame " + std::to_string(seq_) + ": " + seen);
    last_seen_ = seen;
  }
  return std::optional<FrameReport>(std::move(out));
}

}  // namespace afeis::services
