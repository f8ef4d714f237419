// Camera sources behind one interface (camera::FrameSource): a V4L2 device, a
// video file or URL (FFmpeg), a GStreamer pipeline (BlueROV2's H.264 over RTP
// on UDP 5600 among them), an image folder, and the synthetic diver. A
// camera that fails or drops is reported and reopened with backoff; reading
// never throws.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "afeis/common/result.hpp"
#include "afeis/camera/frame_source.hpp"

namespace afeis::camera {

// Opens the camera that `spec` names:
//   synthetic:SCRIPT        the synthetic diver performing a gesture script
//   v4l2:/dev/video0        a V4L2 device (also a bare /dev/videoN)
//   file:PATH               a video file (also a bare path ending .avi .mp4 .mkv .mov)
//   rtsp://... http(s)://... udp://...  a stream, through FFmpeg
//   gst:PIPELINE            a GStreamer pipeline ending in appsink
//   bluerov:PORT            BlueROV2's camera: H.264 over RTP on UDP PORT (5600)
//   folder:DIR              the images of DIR (.png .jpg .jpeg .bmp), sorted by name
// Fails naming the spec: an unknown kind, a device or file that does not open
// ("file:clip.avi: no such file"). A live camera (v4l2, a stream, gst,
// bluerov) opens on its own thread: when that takes longer than 0.3 s the
// source is returned still opening (reads answer kNotYet) and a failure to
// open comes as an error from read().
Result<std::unique_ptr<FrameSource>> open_camera(const std::string& spec, const SourceOptions& options);

// The GStreamer pipeline behind `bluerov:PORT`.
std::string bluerov_pipeline(int port);

// Opens a source; used by ResilientSource to reopen one (tests inject faults).
using SourceFactory = std::function<Result<std::unique_ptr<FrameSource>>()>;

// Backoff between reopen attempts: `first`, doubling up to `max`.
struct Backoff {
  std::chrono::milliseconds first{500};
  std::chrono::milliseconds max{8000};
};

// A source that never fails: when the inner source breaks (or cannot be
// opened) it reports the error through `on_fault` once per outage, answers
// kNotYet, and reopens it with backoff. kEnd of the inner source is passed
// on (a finished file is not a fault). A source that is open but gives no
// frame is waited for, reported through `on_fault` once per `quiet` (or
// per two of its frame periods, if longer):
// "bluerov:5600: no frames for 2 s; waiting".
class ResilientSource : public FrameSource {
 public:
  ResilientSource(std::string name, SourceFactory factory, Backoff backoff,
                  std::function<void(const std::string&)> on_fault,
                  std::chrono::milliseconds quiet = std::chrono::seconds(2));

  Result<ReadStatus> read(cv::Mat3b* frame, std::int64_t* t_ms,
                          std::chrono::milliseconds wait = std::chrono::milliseconds(0)) override;
  cv::Size size() const override;
  double fps() const override;
  std::string describe() const override;

  // Times the inner source was opened again after the first.
  int reopen_count() const { return opens_ > 0 ? opens_ - 1 : 0; }
  bool connected() const { return inner_ != nullptr; }

 private:
  std::string name_;
  SourceFactory factory_;
  Backoff backoff_;
  std::function<void(const std::string&)> on_fault_;
  std::unique_ptr<FrameSource> inner_;
  std::chrono::steady_clock::time_point next_try_{};
  std::chrono::milliseconds delay_;
  bool in_outage_ = false;
  int opens_ = 0;
  std::chrono::milliseconds quiet_;
  std::chrono::steady_clock::time_point last_frame_{};
  int quiet_reported_ = 0;  // quiet periods reported since the last frame
  cv::Size last_size_;
  double last_fps_ = 0.0;
};

}  // namespace afeis::camera
