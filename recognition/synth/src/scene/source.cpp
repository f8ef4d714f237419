// Camera sources: the interface's factory and the synthetic diver's camera.
#include "afeis/synth/source.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

namespace afeis::synth {

namespace {

SynthConfig config_for(const SourceOptions& o) {
  SynthConfig c;
  c.width = o.width;
  c.height = o.height;
  return c;
}

class SteadyPacingClock : public PacingClock {
 public:
  time_point now() const override { return std::chrono::steady_clock::now(); }
  void sleep_until(time_point t) override { std::this_thread::sleep_until(t); }
};

}  // namespace

std::shared_ptr<PacingClock> steady_pacing_clock() {
  static const std::shared_ptr<PacingClock> clock = std::make_shared<SteadyPacingClock>();
  return clock;
}

SyntheticSource::SyntheticSource(Script script, const SourceOptions& options, const SynthConfig& config,
                                 std::shared_ptr<PacingClock> clock)
    : options_(options),
      renderer_(config),
      timeline_(std::move(script),
                [&] {
                  ScriptOptions so;
                  so.fps = options.fps;
                  so.seed = options.seed;
                  return so;
                }(),
                renderer_.config()),
      clock_(std::move(clock)),
      start_(clock_->now()) {}

SyntheticSource::~SyntheticSource() = default;

Result<ReadStatus> SyntheticSource::read(cv::Mat3b* frame, std::int64_t* t_ms,
                                         std::chrono::milliseconds wait) {
  const std::int64_t count = timeline_.frame_count();
  if (!options_.loop && next_ >= count) return ReadStatus::kEnd;
  if (options_.realtime) {
    using Duration = PacingClock::time_point::duration;
    const double period_s = 1.0 / options_.fps;
    auto due = [&](std::int64_t n) {
      return start_ +
             std::chrono::duration_cast<Duration>(std::chrono::duration<double>(static_cast<double>(n) * period_s));
    };
    const PacingClock::time_point now = clock_->now();
    // A live camera does not queue: skip frames whose successor is already due.
    const auto elapsed = std::chrono::duration<double>(now - start_).count();
    const auto latest = static_cast<std::int64_t>(std::floor(elapsed / period_s));
    if (latest > next_) next_ = latest;
    if (!options_.loop && next_ >= count) return ReadStatus::kEnd;
    if (now < due(next_)) {
      const auto until = std::min(due(next_), now + wait);
      clock_->sleep_until(until);
      if (clock_->now() < due(next_)) return ReadStatus::kNotYet;
    }
  }
  const int i = static_cast<int>(next_ % count);
  const FrameParams p = timeline_.frame(i);
  Status s = renderer_.render(p, &scratch_, frame);
  if (!s.ok()) return Error{describe() + ": " + s.message()};
  truth_ = timeline_.truth(i);
  *t_ms = static_cast<std::int64_t>(std::llround(static_cast<double>(next_) * 1000.0 / options_.fps));
  ++next_;
  return ReadStatus::kFrame;
}

cv::Size SyntheticSource::size() const { return {renderer_.config().width, renderer_.config().height}; }

double SyntheticSource::fps() const { return options_.fps; }

std::string SyntheticSource::describe() const {
  char fps[32];
  std::snprintf(fps, sizeof fps, "%g", options_.fps);
  return "synthetic:" + timeline_.script().name + " " + std::to_string(size().width) + "x" +
         std::to_string(size().height) + " @" + fps + " fps, " +
         (options_.realtime ? "real time" : "as fast as possible") + (options_.loop ? ", looping" : "");
}

Result<std::unique_ptr<FrameSource>> open_source(const std::string& spec, const SourceOptions& options) {
  if (!(options.fps > 0.0 && options.fps <= 1000.0)) {
    return Error{spec + ": frame rate must be in (0, 1000] frames/s"};
  }
  if (options.width < 16 || options.height < 16 || options.width > 8192 || options.height > 8192) {
    return Error{spec + ": frame size " + std::to_string(options.width) + "x" +
                 std::to_string(options.height) + " outside 16x16 to 8192x8192"};
  }
  const std::string prefix = "synthetic:";
  if (spec.rfind(prefix, 0) == 0) {
    const std::string path = spec.substr(prefix.size());
    if (path.empty()) return Error{spec + ": missing the script file (synthetic:SCRIPT)"};
    auto script = read_script(path);
    if (!script.ok()) return script.error();
    return std::unique_ptr<FrameSource>(
        std::make_unique<SyntheticSource>(std::move(script.value()), options, config_for(options)));
  }
  return Error{"unknown camera source '" + spec + "' (known: synthetic:SCRIPT)"};
}

}  // namespace afeis::synth
