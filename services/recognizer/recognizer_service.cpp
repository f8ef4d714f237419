// afeis recognizer: camera → segmentation → CNN → gesture/frames, the
// model's class names on gesture/vocabulary, a few previews a second on
// camera/preview, and with a snapshot folder the vehicles' photos asked for
// on vehicle/snapshots (docs/dds.md). The shell: reports out, requests in;
// the work is the core's.
#include <algorithm>
#include <chrono>
#include <optional>
#include <sstream>
#include <thread>

#include <opencv2/core/utility.hpp>

#include "recognizer_core.hpp"
#include "recognizer_settings.hpp"
#include "service.hpp"
#include "services.hpp"

namespace afeis::services {
namespace {

class RecognizerService : public Service {
 public:
  explicit RecognizerService(RecognizerSettings settings) : core_(std::move(settings)) {}

  Status open(Node& node) override {
    AFEIS_CHECK(node.open(topic::kFrames, &frames_out_));
    AFEIS_TRY(vocabulary, node.open_writer(topic::kVocabulary));  // written once, here
    node_ = &node;
    vocabulary_out_ = *vocabulary;
    msg::GestureVocabulary v;
    v.source_id(core_.settings().id);
    v.model(core_.model_label());
    for (const auto& n : core_.class_names()) v.classes().push_back(n);
    // Without the vocabulary no interpreter reads our frames: a failure here is fatal.
    AFEIS_CHECK((*vocabulary)->write(v));
    out_.source_id(core_.settings().id);
    if (core_.makes_previews()) {
      AFEIS_CHECK(node.open(topic::kPreview, &preview_out_));
      preview_.source_id(core_.settings().id);
      const PreviewSettings& p = core_.settings().preview;
      std::ostringstream m;  // "4", "0.5": the rate as written
      m << "previews on camera/preview: at most " << p.fps << " a second, " << p.width << " px wide, at most "
        << p.max_bytes << " bytes";
      log_info(m.str());
    }
    if (core_.takes_snapshots()) {
      AFEIS_CHECK(node.open(topic::kSnapshots, &snapshots_in_));
      log_info("photos of " + join(core_.settings().snapshot_vehicles) + " go to " + core_.settings().snapshot_dir);
    }
    if (core_.settings().wait_for_readers > 0) {
      log_info("waiting for " + std::to_string(core_.settings().wait_for_readers) + " reader(s) of gesture/frames");
    }
    if (!core_.settings().wait_for.empty()) {
      log_info("waiting for " + join(core_.settings().wait_for) + " to read gesture/frames and gesture/vocabulary");
    }
    log_info("camera " + core_.settings().camera + ", " + std::to_string(core_.class_names().size()) + " gestures");
    return Status::Ok();
  }

  // The camera read waits (at most 100 ms): no wait for reader news.
  std::chrono::milliseconds period() const override { return std::chrono::milliseconds(0); }

  Result<bool> turn() override {
    const RecognizerSettings& s = core_.settings();
    if (snapshots_in_ != nullptr) {
      AFEIS_TRY(n, snapshots_in_->take([&](const msg::SnapshotRequest& m, const auto&) {
        core_.on_snapshot_request(
            {m.vehicle_id().to_string(), m.number(), m.program_id().to_string(), m.command_index()});
      }));
    }
    if (!started_) {
      // Waits in short turns, so that a stop request is seen within one.
      // Every reader of the vocabulary must have it too: secure, a reader may
      // match our writers seconds after our writers matched it (its key
      // tokens lost once and resent by Fast DDS 2.9.1's key-exchange writer
      // 3 s later; docs/tether.md, "Secure discovery"), while an interpreter
      // ignores the frames it has no vocabulary for.
      const bool waits = s.wait_for_readers > 0 || !s.wait_for.empty();
      if (waits && (frames_out_->matched() < s.wait_for_readers || !awaited_services_read() ||
                    !vocabulary_acknowledged())) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        return true;
      }
      const auto now = std::chrono::steady_clock::now();
      if (!lead_in_end_) {
        lead_in_end_ = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(s.lead_in_s));
      }
      if (now < *lead_in_end_) {
        std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(*lead_in_end_ - now,
                                                                                  std::chrono::milliseconds(50)));
        return true;
      }
      started_ = true;
    }
    auto report = core_.next(std::chrono::milliseconds(100));
    if (!report.ok()) {
      log_warn(report.error().message);  // the camera is reopened on the next turns
      return true;
    }
    if (!*report) {
      if (!core_.ended()) return true;
      if (s.exit_at_end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));  // idle until stopped (seen within 0.1 s)
      return true;
    }
    // A frame's t_ms counts from when its source opened: at the first read
    // (a synthetic camera takes seconds to set up, after the wait above) and
    // again after a reopen. Its first frame anchors that clock to ours, so
    // that stamp_ns is the frame's time, not seconds before it.
    if (opened_ns_ == 0 || (*report)->t_ms < last_t_ms_) opened_ns_ = now_ns() - (*report)->t_ms * 1000000;
    last_t_ms_ = (*report)->t_ms;
    publish(**report);
    if (preview_out_ != nullptr) publish_preview(**report);
    return true;
  }

  void close() override { log_info("stopped after " + std::to_string(core_.frames()) + " frames"); }

 private:
  // wait_for_met() with the participants our writers have matched: the
  // first reader of gesture/frames to match is often another (the demo's
  // own, a recorder), and with security each pair of participants matches
  // seconds apart.
  bool awaited_services_read() const {
    return wait_for_met(core_.settings().wait_for, node_->matched_reader_names(frames_out_->raw()),
                        node_->matched_reader_names(vocabulary_out_->raw()));
  }

  void publish(const FrameReport& f) {
    out_.seq(f.seq);
    out_.stamp_ns(opened_ns_ + f.t_ms * 1000000);
    out_.class_index(static_cast<int16_t>(f.class_index));
    out_.confidence(f.confidence);
    out_.top().clear();
    for (const auto& [cls, p] : f.top) {
      msg::ClassProbability cp;
      cp.class_index(static_cast<int16_t>(cls));
      cp.probability(p);
      out_.top().push_back(cp);
    }
    msg::Box box;
    box.x(f.box.x);
    box.y(f.box.y);
    box.width(f.box.width);
    box.height(f.box.height);
    out_.hand(box);
    out_.width(static_cast<uint16_t>(f.width));
    out_.height(static_cast<uint16_t>(f.height));
    out_.capture_ms(static_cast<float>(f.capture_ms));
    out_.segment_ms(static_cast<float>(f.segment_ms));
    out_.classify_ms(static_cast<float>(f.classify_ms));
    out_.handedness(f.handedness);
    // A best-effort stream: a lost frame is what the confirmation window is
    // for. A failed write is logged once per run of failures.
    auto st = frames_out_->write(out_);
    if (!st.ok() && !write_failing_) log_warn(st.message() + " (frame " + std::to_string(f.seq) + ")");
    write_failing_ = !st.ok();
  }

  // The frame's preview when one is due: best effort, like the frames; a
  // failure is logged once per run of failures and never stops the camera.
  void publish_preview(const FrameReport& f) {
    auto p = core_.preview(steady_ms());
    if (!p.ok()) {
      if (!preview_failing_) log_warn(p.error().message + " (frame " + std::to_string(f.seq) + "); no preview");
      preview_failing_ = true;
      return;
    }
    if (!*p) return;
    Preview& picture = **p;
    preview_.seq(f.seq);
    preview_.stamp_ns(opened_ns_ + f.t_ms * 1000000);  // as the frame's gesture/frames sample
    preview_.width(static_cast<uint16_t>(picture.width));
    preview_.height(static_cast<uint16_t>(picture.height));
    preview_.frame_width(static_cast<uint16_t>(f.width));
    preview_.frame_height(static_cast<uint16_t>(f.height));
    preview_.jpeg(std::move(picture.jpeg));
    auto st = preview_out_->write(preview_);
    if (!st.ok() && !preview_failing_) log_warn(st.message() + " (preview of frame " + std::to_string(f.seq) + ")");
    preview_failing_ = !st.ok();
  }

  static std::int64_t steady_ms() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  static std::string join(const std::vector<std::string>& ids) {
    std::string out;
    for (const auto& id : ids) out += (out.empty() ? "" : ", ") + id;
    return out == kAllVehicles ? "every vehicle" : out;
  }

  // Whether every reader matched has acknowledged the vocabulary.
  bool vocabulary_acknowledged() const {
    return vocabulary_out_->raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 0)) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

  RecognizerCore core_;
  Writer<msg::GestureFrame>* frames_out_ = nullptr;
  Writer<msg::GestureVocabulary>* vocabulary_out_ = nullptr;
  const Node* node_ = nullptr;
  Reader<msg::SnapshotRequest>* snapshots_in_ = nullptr;  // only with snapshot_dir
  Writer<msg::CameraPreview>* preview_out_ = nullptr;        // only with preview_fps > 0
  msg::GestureFrame out_;
  msg::CameraPreview preview_;
  bool started_ = false;
  std::optional<std::chrono::steady_clock::time_point> lead_in_end_;  // once readers are there
  bool write_failing_ = false;
  bool preview_failing_ = false;  // making or writing the last preview failed
  std::int64_t opened_ns_ = 0;  // our clock when the source's t_ms was 0
  std::int64_t last_t_ms_ = 0;
};

}  // namespace

int run_recognizer(const std::vector<std::string>& args) {
  // OpenCV's calls on one 640x480 frame are too small to share: its worker
  // pool spent 13 % of this process's CPU waking up and spinning for them,
  // for no gain (perf at 30 fps; docs/deploy.md, "What it costs").
  cv::setNumThreads(1);
  ServiceDef<RecognizerSettings> def{
      recognizer_flags(), read_recognizer_settings,
      [](const RecognizerSettings& s) { return "recognizer " + s.id; },
      [](RecognizerSettings&& s, const CommonOptions&) -> Result<std::unique_ptr<Service>> {
        return std::unique_ptr<Service>(std::make_unique<RecognizerService>(std::move(s)));
      },
      [](const RecognizerSettings& s) { return s.id; }};
  return run_service(std::move(def), args);
}

}  // namespace afeis::services
