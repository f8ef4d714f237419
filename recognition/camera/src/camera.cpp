// Camera sources on OpenCV's videoio (V4L2, FFmpeg, GStreamer), image
// folders, and the reconnecting wrapper.
#include "afeis/camera/camera.hpp"

#include <algorithm>
#include <filesystem>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "afeis/synth/source.hpp"

namespace afeis::camera {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t ms_since(Clock::time_point t0) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t0).count();
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

bool has_video_extension(const std::string& s) {
  std::string ext = std::filesystem::path(s).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".avi" || ext == ".mp4" || ext == ".mkv" || ext == ".mov";
}

// Any frame as 8-bit BGR.
void to_bgr(const cv::Mat& in, cv::Mat3b* out) {
  if (in.type() == CV_8UC3) {
    in.copyTo(*out);
  } else if (in.channels() == 1) {
    cv::cvtColor(in, *out, cv::COLOR_GRAY2BGR);
  } else if (in.channels() == 4) {
    cv::cvtColor(in, *out, cv::COLOR_BGRA2BGR);
  } else {
    in.convertTo(*out, CV_8UC3);
  }
}

// A cv::VideoCapture: a live camera (a failed read is a drop, an error) or a
// file (a failed read is its end).
class CaptureSource : public FrameSource {
 public:
  CaptureSource(cv::VideoCapture cap, std::string spec, bool live, const SourceOptions& options)
      : cap_(std::move(cap)), spec_(std::move(spec)), live_(live), options_(options), start_(Clock::now()) {
    const double fps = cap_.get(cv::CAP_PROP_FPS);
    fps_ = fps > 0 && fps < 1000 ? fps : options.fps;
    size_ = cv::Size(static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH)),
                     static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT)));
  }

  Result<ReadStatus> read(cv::Mat3b* frame, std::int64_t* t_ms, std::chrono::milliseconds) override {
    if (ended_) return ReadStatus::kEnd;
    if (!live_ && options_.realtime) {  // a file plays at its own rate
      const auto due = start_ + std::chrono::microseconds(static_cast<std::int64_t>(1e6 * static_cast<double>(count_) / fps_));
      std::this_thread::sleep_until(due);
    }
    if (!cap_.read(raw_) || raw_.empty()) {
      if (live_) return Error{spec_ + ": no frame (the camera dropped)"};
      if (options_.loop && count_ > 0) {
        cap_.set(cv::CAP_PROP_POS_FRAMES, 0);
        start_ = Clock::now();
        count_ = 0;
        if (cap_.read(raw_) && !raw_.empty()) return deliver(frame, t_ms);
      }
      ended_ = true;
      return ReadStatus::kEnd;
    }
    return deliver(frame, t_ms);
  }
  cv::Size size() const override { return size_; }
  double fps() const override { return fps_; }
  std::string describe() const override {
    return spec_ + " " + std::to_string(size_.width) + "x" + std::to_string(size_.height) + " @" +
           std::to_string(static_cast<int>(std::lround(fps_))) + " fps" + (live_ ? ", live" : ", file");
  }

 private:
  Result<ReadStatus> deliver(cv::Mat3b* frame, std::int64_t* t_ms) {
    to_bgr(raw_, frame);
    size_ = frame->size();
    *t_ms = live_ || options_.realtime ? ms_since(start_)
                                       : static_cast<std::int64_t>(std::lround(1000.0 * static_cast<double>(count_) / fps_));
    ++count_;
    return ReadStatus::kFrame;
  }

  cv::VideoCapture cap_;
  std::string spec_;
  bool live_;
  SourceOptions options_;
  Clock::time_point start_;
  cv::Mat raw_;
  cv::Size size_;
  double fps_ = 30.0;
  std::int64_t count_ = 0;
  bool ended_ = false;
};

// The images of a folder, in name order, at options.fps.
class FolderSource : public FrameSource {
 public:
  FolderSource(std::string dir, std::vector<std::filesystem::path> files, const SourceOptions& options)
      : dir_(std::move(dir)), files_(std::move(files)), options_(options), start_(Clock::now()) {}

  Result<ReadStatus> read(cv::Mat3b* frame, std::int64_t* t_ms, std::chrono::milliseconds wait) override {
    if (next_ >= files_.size()) {
      if (!options_.loop) return ReadStatus::kEnd;
      next_ = 0;
    }
    const auto due = start_ + std::chrono::microseconds(static_cast<std::int64_t>(1e6 * static_cast<double>(shown_) / options_.fps));
    if (options_.realtime && Clock::now() < due) {
      if (Clock::now() + wait < due) {
        std::this_thread::sleep_for(wait);
        return ReadStatus::kNotYet;
      }
      std::this_thread::sleep_until(due);
    }
    const std::filesystem::path& file = files_[next_++];
    cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
    ++shown_;
    if (img.empty()) return Error{file.string() + ": cannot read the image"};
    to_bgr(img, frame);
    size_ = frame->size();
    *t_ms = static_cast<std::int64_t>(std::lround(1000.0 * static_cast<double>(shown_ - 1) / options_.fps));
    return ReadStatus::kFrame;
  }
  cv::Size size() const override { return size_; }
  double fps() const override { return options_.fps; }
  std::string describe() const override {
    return "folder:" + dir_ + " (" + std::to_string(files_.size()) + " images) @" +
           std::to_string(static_cast<int>(std::lround(options_.fps))) + " fps";
  }

 private:
  std::string dir_;
  std::vector<std::filesystem::path> files_;
  SourceOptions options_;
  Clock::time_point start_;
  std::size_t next_ = 0;
  std::int64_t shown_ = 0;
  cv::Size size_;
};

Result<std::unique_ptr<FrameSource>> open_folder(const std::string& dir, const SourceOptions& options) {
  std::error_code ec;
  std::vector<std::filesystem::path> files;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::string ext = it->path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp") files.push_back(it->path());
  }
  if (ec) return Error{"folder:" + dir + ": " + ec.message()};
  if (files.empty()) return Error{"folder:" + dir + ": no image (.png .jpg .jpeg .bmp)"};
  std::sort(files.begin(), files.end());
  return std::unique_ptr<FrameSource>(std::make_unique<FolderSource>(dir, std::move(files), options));
}

Result<std::unique_ptr<FrameSource>> open_capture(const std::string& spec, const std::string& target,
                                                  int api, bool live, const SourceOptions& options) {
  cv::VideoCapture cap;
  try {
    cap.open(target, api);
    if (cap.isOpened() && live && api == cv::CAP_V4L2) {
      cap.set(cv::CAP_PROP_FRAME_WIDTH, options.width);
      cap.set(cv::CAP_PROP_FRAME_HEIGHT, options.height);
      cap.set(cv::CAP_PROP_FPS, options.fps);
    }
  } catch (const cv::Exception& e) {
    return Error{spec + ": cannot open (" + e.msg + ")"};
  }
  if (!cap.isOpened()) return Error{spec + ": cannot open"};
  return std::unique_ptr<FrameSource>(std::make_unique<CaptureSource>(std::move(cap), spec, live, options));
}

}  // namespace

std::string bluerov_pipeline(int port) {
  return "udpsrc port=" + std::to_string(port) +
         " caps=\"application/x-rtp,media=video,clock-rate=90000,encoding-name=H264\" ! "
         "rtph264depay ! h264parse ! avdec_h264 ! videoconvert ! video/x-raw,format=BGR ! "
         "appsink drop=true max-buffers=2 sync=false";
}

Result<std::unique_ptr<FrameSource>> open_camera(const std::string& spec, const SourceOptions& options) {
  if (starts_with(spec, "synthetic:")) return synth::open_source(spec, options);
  if (starts_with(spec, "folder:")) return open_folder(spec.substr(7), options);
  if (starts_with(spec, "v4l2:")) return open_capture(spec, spec.substr(5), cv::CAP_V4L2, true, options);
  if (starts_with(spec, "/dev/video")) return open_capture(spec, spec, cv::CAP_V4L2, true, options);
  if (starts_with(spec, "gst:")) return open_capture(spec, spec.substr(4), cv::CAP_GSTREAMER, true, options);
  if (starts_with(spec, "bluerov:")) {
    char* end = nullptr;
    const long port = std::strtol(spec.c_str() + 8, &end, 10);
    if (*end != '\0' || port <= 0 || port > 65535) return Error{spec + ": expected bluerov:PORT (1-65535)"};
    return open_capture(spec, bluerov_pipeline(static_cast<int>(port)), cv::CAP_GSTREAMER, true, options);
  }
  if (starts_with(spec, "rtsp://") || starts_with(spec, "http://") || starts_with(spec, "https://") ||
      starts_with(spec, "udp://")) {
    return open_capture(spec, spec, cv::CAP_FFMPEG, true, options);
  }
  if (starts_with(spec, "file:")) return open_capture(spec, spec.substr(5), cv::CAP_ANY, false, options);
  if (has_video_extension(spec)) return open_capture(spec, spec, cv::CAP_ANY, false, options);
  return Error{"camera '" + spec +
               "': unknown kind (synthetic:SCRIPT, v4l2:/dev/videoN, file:PATH, rtsp://..., gst:PIPELINE, "
               "bluerov:PORT, folder:DIR)"};
}

ResilientSource::ResilientSource(std::string name, SourceFactory factory, Backoff backoff,
                                 std::function<void(const std::string&)> on_fault)
    : name_(std::move(name)), factory_(std::move(factory)), backoff_(backoff),
      on_fault_(std::move(on_fault)), delay_(backoff.first) {}

Result<ReadStatus> ResilientSource::read(cv::Mat3b* frame, std::int64_t* t_ms, std::chrono::milliseconds wait) {
  if (inner_ == nullptr) {
    if (Clock::now() < next_try_) {
      std::this_thread::sleep_for(std::min(wait, std::chrono::duration_cast<std::chrono::milliseconds>(
                                                     next_try_ - Clock::now())));
      return ReadStatus::kNotYet;
    }
    auto opened = factory_();
    if (!opened.ok()) {
      if (!in_outage_) on_fault_(opened.error().message + "; retrying");
      in_outage_ = true;
      next_try_ = Clock::now() + delay_;
      delay_ = std::min(delay_ * 2, backoff_.max);
      return ReadStatus::kNotYet;
    }
    inner_ = std::move(opened.value());
    ++opens_;
    in_outage_ = false;
    delay_ = backoff_.first;
  }
  Result<ReadStatus> r = inner_->read(frame, t_ms, wait);
  if (!r.ok()) {
    on_fault_(r.error().message + "; reopening " + name_);
    in_outage_ = true;
    inner_.reset();
    next_try_ = Clock::now() + delay_;
    return ReadStatus::kNotYet;
  }
  last_size_ = inner_->size();
  last_fps_ = inner_->fps();
  return r;
}

cv::Size ResilientSource::size() const { return inner_ ? inner_->size() : last_size_; }
double ResilientSource::fps() const { return inner_ ? inner_->fps() : last_fps_; }
std::string ResilientSource::describe() const {
  return inner_ ? inner_->describe() : name_ + " (reconnecting)";
}

}  // namespace afeis::camera
