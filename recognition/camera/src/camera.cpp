// Camera sources on OpenCV's videoio (V4L2, FFmpeg, GStreamer), image
// folders, and the reconnecting wrapper.
#include "afeis/camera/camera.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

#include <opencv2/core/utils/logger.hpp>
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

// "0.5", "2": a duration in seconds for messages.
std::string seconds_text(std::chrono::milliseconds d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", static_cast<double>(d.count()) / 1000.0);
  return buf;
}

// What a source skipped and went on without, told at most once a second; the
// ones held back are counted in the next warning.
class SkipWarnings {
 public:
  explicit SkipWarnings(std::function<void(const std::string&)> sink) : sink_(std::move(sink)) {}
  void skipped(const std::string& what) {
    if (!sink_) return;
    const auto now = Clock::now();
    if (told_ && now - last_ < std::chrono::seconds(1)) {
      ++held_;
      return;
    }
    sink_(held_ == 0 ? what : what + " (and " + std::to_string(held_) + " more skipped before it)");
    told_ = true;
    held_ = 0;
    last_ = now;
  }

 private:
  std::function<void(const std::string&)> sink_;
  bool told_ = false;
  Clock::time_point last_;
  int held_ = 0;
};

// OpenCV's own log off while it probes a file: its backends (GStreamer,
// FFmpeg, image sequences) each say why they would not open it, before our
// one message says it better.
class QuietOpenCV {
 public:
  QuietOpenCV() : was_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT)) {}
  ~QuietOpenCV() { cv::utils::logging::setLogLevel(was_); }
  QuietOpenCV(const QuietOpenCV&) = delete;
  QuietOpenCV& operator=(const QuietOpenCV&) = delete;

 private:
  cv::utils::logging::LogLevel was_;
};

// A video file that can be opened for reading, or why not (naming `spec`).
Status check_video_file(const std::string& spec, const std::string& path) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) return Error{spec + ": " + ec.message()};
  if (!std::filesystem::exists(st)) return Error{spec + ": no such file"};
  if (!std::filesystem::is_regular_file(st)) return Error{spec + ": not a regular file"};
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Error{spec + ": cannot read (" + std::strerror(errno) + ")"};
  ::close(fd);
  return Status::Ok();
}

// A V4L2 device node that exists, or why not (naming `spec`): checked here, as
// OpenCV's open runs on the capture's thread and may answer late.
Status check_video_device(const std::string& spec, const std::string& path) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) return Error{spec + ": " + ec.message()};
  if (!std::filesystem::exists(st)) return Error{spec + ": no such device"};
  if (!std::filesystem::is_character_file(st)) return Error{spec + ": not a video device"};
  return Status::Ok();
}

// A video file through cv::VideoCapture: a failed read is its end.
class CaptureSource : public FrameSource {
 public:
  CaptureSource(cv::VideoCapture cap, std::string spec, const SourceOptions& options)
      : cap_(std::move(cap)), spec_(std::move(spec)), options_(options), start_(Clock::now()) {
    const double fps = cap_.get(cv::CAP_PROP_FPS);
    fps_ = fps > 0 && fps < 1000 ? fps : options.fps;
    size_ = cv::Size(static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH)),
                     static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT)));
  }

  Result<ReadStatus> read(cv::Mat3b* frame, std::int64_t* t_ms, std::chrono::milliseconds) override {
    if (ended_) return ReadStatus::kEnd;
    if (options_.realtime) {  // a file plays at its own rate
      const auto due = start_ + std::chrono::microseconds(static_cast<std::int64_t>(1e6 * static_cast<double>(count_) / fps_));
      std::this_thread::sleep_until(due);
    }
    if (!grab()) {
      if (options_.loop && count_ > 0) {
        cap_.set(cv::CAP_PROP_POS_FRAMES, 0);
        start_ = Clock::now();
        count_ = 0;
        if (grab()) return deliver(frame, t_ms);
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
           std::to_string(static_cast<int>(std::lround(fps_))) + " fps, file";
  }

 private:
  bool grab() {
    try {
      return cap_.read(raw_) && !raw_.empty();
    } catch (const cv::Exception&) {
      return false;  // a file that cannot be read on is at its end
    }
  }
  Result<ReadStatus> deliver(cv::Mat3b* frame, std::int64_t* t_ms) {
    to_bgr(raw_, frame);
    size_ = frame->size();
    *t_ms = options_.realtime ? ms_since(start_)
                              : static_cast<std::int64_t>(std::lround(1000.0 * static_cast<double>(count_) / fps_));
    ++count_;
    return ReadStatus::kFrame;
  }

  cv::VideoCapture cap_;
  std::string spec_;
  SourceOptions options_;
  Clock::time_point start_;
  cv::Mat raw_;
  cv::Size size_;
  double fps_ = 30.0;
  std::int64_t count_ = 0;
  bool ended_ = false;
};

// A live camera (V4L2, a stream, a GStreamer pipeline) through
// cv::VideoCapture, opened and read on a thread of its own: OpenCV's open and
// read block with no bound (a GStreamer appsink that never gets a sample, a
// UDP stream whose sender stopped), and read(wait) must not. The thread reads
// one frame ahead and waits for it to be taken (the camera's own buffering
// drops what is not read in time). A source destroyed while the thread is
// blocked in OpenCV leaves it behind: it ends, with its capture, when OpenCV
// returns, or with the process.
class LiveCapture : public FrameSource {
 public:
  // Starts opening `target` and waits up to `open_wait` for the outcome: an
  // error if it failed by then, else the source (still opening, perhaps).
  static Result<std::unique_ptr<FrameSource>> open(const std::string& spec, const std::string& target, int api,
                                                   const SourceOptions& options,
                                                   std::chrono::milliseconds open_wait) {
    auto src = std::unique_ptr<LiveCapture>(new LiveCapture(spec, options));
    try {
      std::thread(run, src->shared_, target, api, options, src->start_).detach();
    } catch (const std::system_error& e) {
      return Error{spec + ": cannot start the thread that reads it (" + e.what() + ")"};
    }
    std::unique_lock<std::mutex> lock(src->shared_->m);
    src->shared_->changed.wait_for(lock, open_wait, [&] { return src->shared_->state != State::kOpening; });
    if (src->shared_->state == State::kFailed) return Error{spec + ": " + src->shared_->error};
    src->take_properties();
    return std::unique_ptr<FrameSource>(std::move(src));
  }

  ~LiveCapture() override {
    {
      std::lock_guard<std::mutex> lock(shared_->m);
      shared_->stop = true;
    }
    shared_->changed.notify_all();
  }

  Result<ReadStatus> read(cv::Mat3b* frame, std::int64_t* t_ms, std::chrono::milliseconds wait) override {
    Shared& s = *shared_;
    std::unique_lock<std::mutex> lock(s.m);
    s.changed.wait_for(lock, wait, [&] { return s.fresh || s.state == State::kFailed || s.state == State::kDropped; });
    take_properties();
    if (s.fresh) {
      to_bgr(s.frame, frame);
      *t_ms = s.t_ms;
      size_ = frame->size();
      s.fresh = false;
      lock.unlock();
      s.changed.notify_all();
      return ReadStatus::kFrame;
    }
    if (s.state == State::kFailed) return Error{spec_ + ": " + s.error};
    if (s.state == State::kDropped) return Error{spec_ + ": no frame (the camera dropped)"};
    return ReadStatus::kNotYet;
  }
  cv::Size size() const override { return size_; }
  double fps() const override { return fps_; }
  std::string describe() const override {
    return spec_ + " " + std::to_string(size_.width) + "x" + std::to_string(size_.height) + " @" +
           std::to_string(static_cast<int>(std::lround(fps_))) + " fps, live";
  }

 private:
  enum class State { kOpening, kOpen, kFailed, kDropped };
  // Between the source and its thread; the thread holds it too, so it may
  // outlive the source.
  struct Shared {
    std::mutex m;
    std::condition_variable changed;
    State state = State::kOpening;
    std::string error;    // kFailed: why
    bool stop = false;    // the source is gone: the thread ends at its next chance
    bool fresh = false;   // `frame` is waiting to be taken
    cv::Mat frame;
    std::int64_t t_ms = 0;
    cv::Size size;        // once open [px]
    double fps = 0.0;     // once open; 0: the camera does not say
  };

  LiveCapture(std::string spec, const SourceOptions& options)
      : shared_(std::make_shared<Shared>()), spec_(std::move(spec)), start_(Clock::now()), fps_(options.fps),
        default_fps_(options.fps) {}

  // With the lock held.
  void take_properties() {
    if (shared_->state == State::kOpening) return;
    if (size_.area() == 0) size_ = shared_->size;
    fps_ = shared_->fps > 0 && shared_->fps < 1000 ? shared_->fps : default_fps_;
  }

  static void run(std::shared_ptr<Shared> s, std::string target, int api, SourceOptions options,
                  Clock::time_point start) {
    cv::VideoCapture cap;
    std::string why;
    try {
      cap.open(target, api);
      if (cap.isOpened() && api == cv::CAP_V4L2) {
        cap.set(cv::CAP_PROP_FRAME_WIDTH, options.width);
        cap.set(cv::CAP_PROP_FRAME_HEIGHT, options.height);
        cap.set(cv::CAP_PROP_FPS, options.fps);
      }
    } catch (const cv::Exception& e) {
      why = " (" + e.msg + ")";
    }
    {
      std::lock_guard<std::mutex> lock(s->m);
      if (!cap.isOpened()) {
        s->state = State::kFailed;
        s->error = "cannot open" + why;
      } else {
        s->state = State::kOpen;
        s->fps = cap.get(cv::CAP_PROP_FPS);
        s->size = cv::Size(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)),
                           static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT)));
      }
    }
    s->changed.notify_all();
    cv::Mat raw;
    while (cap.isOpened()) {
      bool got = false;
      try {
        got = cap.read(raw) && !raw.empty();
      } catch (const cv::Exception&) {
        got = false;  // a camera that throws has dropped
      }
      const std::int64_t t = ms_since(start);
      std::unique_lock<std::mutex> lock(s->m);
      if (!got) {
        s->state = State::kDropped;
        lock.unlock();
        s->changed.notify_all();
        return;
      }
      s->changed.wait(lock, [&] { return s->stop || !s->fresh; });
      if (s->stop) return;
      std::swap(s->frame, raw);
      s->t_ms = t;
      s->fresh = true;
      lock.unlock();
      s->changed.notify_all();
    }
  }

  std::shared_ptr<Shared> shared_;
  std::string spec_;
  Clock::time_point start_;
  cv::Size size_;
  double fps_;
  double default_fps_;
};

// The images of a folder, in name order, at options.fps. An image that does
// not decode is skipped with a warning.
class FolderSource : public FrameSource {
 public:
  FolderSource(std::string dir, std::vector<std::filesystem::path> files, const SourceOptions& options)
      : dir_(std::move(dir)), files_(std::move(files)), options_(options), start_(Clock::now()),
        warnings_(options.on_warning) {}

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
    // Past the undecodable images, at most once round the folder.
    cv::Mat img;
    for (std::size_t tried = 0; img.empty(); ++tried) {
      if (next_ >= files_.size()) {
        if (!options_.loop) return ReadStatus::kEnd;
        next_ = 0;
      }
      if (tried == files_.size()) return Error{"folder:" + dir_ + ": no image decodes"};
      const std::filesystem::path& file = files_[next_++];
      std::string why = "cannot decode the image";
      try {
        img = cv::imread(file.string(), cv::IMREAD_COLOR);
      } catch (const cv::Exception& e) {
        why += " (" + e.msg + ")";
      }
      if (img.empty()) warnings_.skipped("folder:" + dir_ + ": skipped " + file.filename().string() + ": " + why);
    }
    ++shown_;
    *frame = img;  // IMREAD_COLOR: 8-bit BGR already, and a buffer of its own: no copy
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
  SkipWarnings warnings_;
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

// How long open_camera waits for a live camera to open before handing it
// over still opening: short, as a service may be asked to stop meanwhile.
constexpr std::chrono::milliseconds kOpenWait{300};

Result<std::unique_ptr<FrameSource>> open_live(const std::string& spec, const std::string& target, int api,
                                               const SourceOptions& options) {
  return LiveCapture::open(spec, target, api, options, kOpenWait);
}

Result<std::unique_ptr<FrameSource>> open_file(const std::string& spec, const std::string& path,
                                               const SourceOptions& options) {
  AFEIS_CHECK(check_video_file(spec, path));
  cv::VideoCapture cap;
  try {
    // FFmpeg alone: the other backends add nothing for a file, and the
    // GStreamer one prints its own criticals (not through OpenCV's log) on
    // a file it cannot read.
    const QuietOpenCV quiet;
    cap.open(path, cv::CAP_FFMPEG);
  } catch (const cv::Exception& e) {
    return Error{spec + ": cannot open (" + e.msg + ")"};
  }
  if (!cap.isOpened()) return Error{spec + ": cannot open (not a video OpenCV can read)"};
  return std::unique_ptr<FrameSource>(std::make_unique<CaptureSource>(std::move(cap), spec, options));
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
  if (starts_with(spec, "v4l2:") || starts_with(spec, "/dev/video")) {
    const std::string device = starts_with(spec, "v4l2:") ? spec.substr(5) : spec;
    AFEIS_CHECK(check_video_device(spec, device));
    return open_live(spec, device, cv::CAP_V4L2, options);
  }
  if (starts_with(spec, "gst:")) return open_live(spec, spec.substr(4), cv::CAP_GSTREAMER, options);
  if (starts_with(spec, "bluerov:")) {
    char* end = nullptr;
    const long port = std::strtol(spec.c_str() + 8, &end, 10);
    if (*end != '\0' || port <= 0 || port > 65535) return Error{spec + ": expected bluerov:PORT (1-65535)"};
    return open_live(spec, bluerov_pipeline(static_cast<int>(port)), cv::CAP_GSTREAMER, options);
  }
  if (starts_with(spec, "rtsp://") || starts_with(spec, "http://") || starts_with(spec, "https://") ||
      starts_with(spec, "udp://")) {
    return open_live(spec, spec, cv::CAP_FFMPEG, options);
  }
  if (starts_with(spec, "file:")) return open_file(spec, spec.substr(5), options);
  if (has_video_extension(spec)) return open_file(spec, spec, options);
  return Error{"camera '" + spec +
               "': unknown kind (synthetic:SCRIPT, v4l2:/dev/videoN, file:PATH, rtsp://..., gst:PIPELINE, "
               "bluerov:PORT, folder:DIR)"};
}

ResilientSource::ResilientSource(std::string name, SourceFactory factory, Backoff backoff,
                                 std::function<void(const std::string&)> on_fault,
                                 std::chrono::milliseconds quiet)
    : name_(std::move(name)), factory_(std::move(factory)), backoff_(backoff),
      on_fault_(std::move(on_fault)), delay_(backoff.first), quiet_(quiet) {}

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
    last_frame_ = Clock::now();
    quiet_reported_ = 0;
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
  if (*r == ReadStatus::kFrame) {
    last_frame_ = Clock::now();
    quiet_reported_ = 0;
  } else if (*r == ReadStatus::kNotYet && quiet_.count() > 0) {
    // A slow source (a folder at 0.2 fps) is quiet between its frames.
    const double fps = inner_->fps();
    const auto quiet = fps > 0 ? std::max(quiet_, std::chrono::milliseconds(static_cast<std::int64_t>(2000.0 / fps)))
                               : quiet_;
    if (Clock::now() - last_frame_ >= quiet * (quiet_reported_ + 1)) {
      ++quiet_reported_;
      on_fault_(name_ + ": no frames for " + seconds_text(quiet * quiet_reported_) + " s; waiting");
    }
  }
  return r;
}

cv::Size ResilientSource::size() const { return inner_ ? inner_->size() : last_size_; }
double ResilientSource::fps() const { return inner_ ? inner_->fps() : last_fps_; }
std::string ResilientSource::describe() const {
  return inner_ ? inner_->describe() : name_ + " (reconnecting)";
}

}  // namespace afeis::camera
