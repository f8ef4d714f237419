#include "recognizer_core.hpp"

#include <cstdio>
#include <filesystem>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

#include "ids.hpp"
#include "log.hpp"

namespace afeis::services {

namespace {

std::int64_t steady_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// "photo 2 of sim-1 (program interpreter/1, command 3)", commands counted from 1 as the diver counts.
std::string describe(const SnapshotRequest& r) {
  std::string out = "photo " + std::to_string(r.number) + " of " + r.vehicle_id;
  if (!r.program_id.empty()) {
    out += " (program " + r.program_id;
    if (r.command_index >= 0) out += ", command " + std::to_string(r.command_index + 1);
    out += ")";
  }
  return out;
}

}  // namespace

SnapshotTaker::SnapshotTaker(std::string dir, std::vector<std::string> vehicles)
    : dir_(std::move(dir)), vehicles_(std::move(vehicles)) {}

bool SnapshotTaker::serves(const std::string& vehicle_id) const {
  if (!enabled()) return false;
  for (const auto& v : vehicles_) {
    if (v == kAllVehicles || v == vehicle_id) return true;
  }
  return false;
}

bool SnapshotTaker::request(SnapshotRequest r, std::int64_t now_ms) {
  if (!serves(r.vehicle_id)) {
    if (enabled()) log_debug(describe(r) + ": not a vehicle this camera takes photos for");
    return false;
  }
  // The id becomes a file name: only one that follows the id rule.
  if (auto st = check_id(r.vehicle_id, "a vehicle/snapshots sample's vehicle_id"); !st.ok()) {
    log_warn(st.message() + "; no photo taken");
    return false;
  }
  waiting_.push_back(Waiting{std::move(r), now_ms});
  return true;
}

std::string SnapshotTaker::file_name(const std::string& vehicle_id, std::uint32_t number) {
  char digits[16];
  std::snprintf(digits, sizeof digits, "%04u", static_cast<unsigned>(number));
  return vehicle_id + "-" + digits + ".jpg";
}

std::string SnapshotTaker::path_for(const SnapshotRequest& r) const {
  const std::filesystem::path dir(dir_);
  const std::string name = file_name(r.vehicle_id, r.number);
  std::filesystem::path path = dir / name;
  std::error_code ec;
  const std::string stem = name.substr(0, name.size() - 4);  // without ".jpg"
  for (int k = 2; std::filesystem::exists(path, ec) && k < 10000; ++k) {
    path = dir / (stem + "-" + std::to_string(k) + ".jpg");
  }
  return path.string();
}

std::vector<std::string> SnapshotTaker::on_frame(const cv::Mat3b& frame) {
  std::vector<std::string> saved;
  for (const Waiting& w : waiting_) {
    const std::string path = path_for(w.request);
    const std::filesystem::path final_path(path);
    // Hidden, and still ending in .jpg: imwrite picks the format by the extension.
    const std::string temp = (final_path.parent_path() / ("." + final_path.stem().string() + ".tmp.jpg")).string();
    std::string why;
    try {
      if (!cv::imwrite(temp, frame)) why = "the JPEG could not be written";
    } catch (const cv::Exception& e) {
      why = e.what();
    }
    std::error_code ec;
    if (why.empty()) {
      std::filesystem::rename(temp, final_path, ec);
      if (ec) why = "cannot rename " + temp + ": " + ec.message();
    }
    if (!why.empty()) {
      std::filesystem::remove(temp, ec);
      log_error(describe(w.request) + ": " + path + ": " + why + "; no photo");
      continue;
    }
    if (final_path.filename().string() != file_name(w.request.vehicle_id, w.request.number)) {
      log_warn(describe(w.request) + ": " + file_name(w.request.vehicle_id, w.request.number) +
               " exists already (a restarted vehicle counts from 1 again); saved beside it");
    }
    log_info(describe(w.request) + ": " + path + " (" + std::to_string(frame.cols) + "x" +
             std::to_string(frame.rows) + ")");
    saved.push_back(path);
  }
  waiting_.clear();
  return saved;
}

int SnapshotTaker::expire(std::int64_t now_ms) {
  int n = 0;
  for (auto it = waiting_.begin(); it != waiting_.end();) {
    if (now_ms - it->since_ms <= kMaxWaitMs) {
      ++it;
      continue;
    }
    log_warn(describe(it->request) + ": no camera frame within " + std::to_string(kMaxWaitMs / 1000) +
             " s; no photo taken");
    it = waiting_.erase(it);
    ++n;
  }
  return n;
}

RecognizerCore::RecognizerCore(RecognizerSettings settings)
    : s_(std::move(settings)),
      snapshots_(s_.snapshot_dir, s_.snapshot_vehicles),
      recognizer_(*s_.model, s_.segmentation, s_.top_k, s_.left_model ? &*s_.left_model : nullptr),
      preview_(s_.preview) {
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

void RecognizerCore::on_snapshot_request(SnapshotRequest r) {
  const std::int64_t now = steady_ms();
  snapshots_.expire(now);
  snapshots_.request(std::move(r), now);
}

Result<std::optional<FrameReport>> RecognizerCore::next(std::chrono::milliseconds wait) {
  snapshots_.expire(steady_ms());  // those that waited in vain so far
  preview_frame_ = false;          // the read below may change frame_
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
  // The photo is the raw frame, whole, before segmentation sees it.
  if (snapshots_.waiting() > 0) snapshots_.on_frame(frame_);
  pipeline::FrameResult f = recognizer_.recognize(frame_, t_ms);
  if (preview_.enabled()) {
    mask_ = std::move(f.mask);
    box_ = f.box;
    preview_frame_ = true;
  }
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
  if (f.hand) out.handedness = cnn::hand_name(f.side);
  const std::string seen =
      (f.class_index >= 0 ? class_names()[static_cast<std::size_t>(f.class_index)] : (f.hand ? "?" : "-")) +
      (f.hand && f.side == cnn::Hand::kLeft ? " (left)" : "");
  if (seen != last_seen_) {
    log_debug("frame " + std::to_string(seq_) + ": " + seen);
    last_seen_ = seen;
  }
  return std::optional<FrameReport>(std::move(out));
}

Result<std::optional<Preview>> RecognizerCore::preview(std::int64_t now_ms) {
  if (!preview_frame_ || !preview_.due(now_ms)) return std::optional<Preview>();
  preview_frame_ = false;
  return preview_.offer(frame_, mask_, box_, now_ms);
}

}  // namespace afeis::services
