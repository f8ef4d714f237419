// Gesture scripts: the reader (file:line errors) and the timeline that turns
// a script into frames with their ground truth.
#include "afeis/synth/script.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "afeis/common/files.hpp"
#include "afeis/synth/random.hpp"

namespace afeis::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;
// The shortest break between two equal signs (`1 1`) [s].
constexpr double kReformS = 0.6;

// A number in [lo, hi]; the whole word must be the number.
bool parse_seconds(const std::string& word, double lo, double hi, bool lo_open, double* out) {
  char* end = nullptr;
  const double v = std::strtod(word.c_str(), &end);
  if (end == word.c_str() || *end != '\0' || !std::isfinite(v)) return false;
  if (v > hi || v < lo || (lo_open && v <= lo)) return false;
  *out = v;
  return true;
}

double smooth(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace

std::vector<std::string> Script::signals() const {
  std::vector<std::string> out;
  for (const ScriptStep& s : steps)
    if (s.gesture_index >= 0) out.push_back(s.gesture);
  return out;
}

double Script::duration_s() const {
  double t = 0.0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    t += steps[i].hold_s;
    const bool gap = i + 1 < steps.size() && steps[i].gesture_index >= 0 && steps[i + 1].gesture_index >= 0;
    if (gap) t += steps[i].transition_s;
  }
  return t;
}

Result<Script> parse_script(std::string_view text, const std::string& name) {
  Script script;
  script.name = name;
  double hold = kDefaultHoldSeconds, transition = kDefaultTransitionSeconds;
  std::istringstream in{std::string(text)};
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (w.empty()) continue;
    const std::string where = name + ":" + std::to_string(n) + ": ";
    if (w[0] == "hold" || w[0] == "transition") {
      const bool is_hold = w[0] == "hold";
      if (w.size() != 2) return Error{where + "expected '" + w[0] + " SECONDS'"};
      double v = 0.0;
      if (!parse_seconds(w[1], is_hold ? 0.0 : 0.0, is_hold ? 60.0 : 10.0, is_hold, &v)) {
        return Error{where + "bad " + w[0] + " time '" + w[1] + "' (" +
                     (is_hold ? "seconds in (0, 60]" : "seconds in [0, 10]") + ")"};
      }
      (is_hold ? hold : transition) = v;
      continue;
    }
    if (w.size() > 3) {
      return Error{where + "expected 'GESTURE [HOLD [TRANSITION]]', got extra '" + w[3] + "'"};
    }
    ScriptStep step;
    step.gesture = w[0];
    step.line = n;
    step.hold_s = hold;
    step.transition_s = transition;
    if (w[0] != "-") {
      const auto index = gesture_index(w[0]);
      if (!index) return Error{where + "unknown gesture '" + w[0] + "'"};
      step.gesture_index = *index;
    }
    if (w.size() >= 2 && !parse_seconds(w[1], 0.0, 60.0, true, &step.hold_s)) {
      return Error{where + "bad hold time '" + w[1] + "' (seconds in (0, 60])"};
    }
    if (w.size() == 3 && !parse_seconds(w[2], 0.0, 10.0, false, &step.transition_s)) {
      return Error{where + "bad transition time '" + w[2] + "' (seconds in [0, 10])"};
    }
    script.steps.push_back(std::move(step));
  }
  if (script.signals().empty()) return Error{name + ": no gestures"};
  return script;
}

Result<Script> read_script(const std::string& path) {
  // read_file: an ifstream reads a directory as an empty script.
  AFEIS_TRY(text, read_file(path));
  return parse_script(*text, path);
}

std::string FrameTruth::label() const {
  switch (kind) {
    case Kind::kGesture: {
      const auto& table = gesture_table();
      if (gesture_index >= 0 && gesture_index < static_cast<int>(table.size()))
        return table[static_cast<std::size_t>(gesture_index)].name;
      return "?";
    }
    case Kind::kTransition: return "transition";
    case Kind::kHidden: return "hidden";
  }
  return "?";
}

ScriptTimeline::ScriptTimeline(Script script, ScriptOptions options, const SynthConfig& config)
    : script_(std::move(script)), options_(options) {
  if (!(options_.fps > 0.0)) options_.fps = 30.0;
  // parse_script never returns a script without a gesture; a hand-made one
  // plays as one frame without a hand.
  if (script_.steps.empty()) {
    ScriptStep none;
    none.gesture = "-";
    none.hold_s = 1.0 / options_.fps;
    script_.steps.push_back(none);
  }
  const auto& steps = script_.steps;
  const int n = static_cast<int>(steps.size());
  // The gesture step nearest to i looking back (dir -1) or ahead (+1).
  auto gesture_near = [&](int i, int dir) {
    for (int j = i; j >= 0 && j < n; j += dir)
      if (steps[static_cast<std::size_t>(j)].gesture_index >= 0) return j;
    return -1;
  };
  const int first = gesture_near(0, 1);
  base_ = draw_frame_params(config, first >= 0 ? steps[static_cast<std::size_t>(first)].gesture_index : 0,
                            options_.seed, 0);
  // A video keeps the hand well inside the frame (sway moves it) and blurs
  // only when the hand moves.
  base_.pos_x = std::clamp(base_.pos_x, -0.5, 0.5);
  base_.pos_y = std::clamp(base_.pos_y, -0.4, 0.4);
  base_.blur_px = 0.0;
  frame_height_ = config.height;

  Rng r = Rng::for_item(options_.seed, 0, 3);
  for (int k = 0; k < 4; ++k) {
    sway_period_[k] = r.uniform(options_.sway_period_s.lo, options_.sway_period_s.hi);
    sway_phase_[k] = r.uniform(0.0, 2.0 * kPi);
  }
  double t = 0.0;
  for (int i = 0; i < n; ++i) {
    const ScriptStep& s = steps[static_cast<std::size_t>(i)];
    Segment seg;
    seg.t0 = t;
    seg.t1 = t + s.hold_s;
    if (s.gesture_index >= 0) {
      seg.kind = Segment::Kind::kHold;
      seg.from = seg.to = i;
    } else {
      seg.kind = Segment::Kind::kHidden;
      const int back = gesture_near(i, -1), ahead = gesture_near(i, 1);
      seg.from = back >= 0 ? back : (ahead >= 0 ? ahead : i);  // i: no gesture anywhere
      seg.to = ahead >= 0 ? ahead : seg.from;
    }
    segments_.push_back(seg);
    t = seg.t1;
    if (i + 1 >= n || s.gesture_index < 0 || steps[static_cast<std::size_t>(i) + 1].gesture_index < 0) continue;
    // The move to the next gesture, sometimes out of sight.
    Rng g = Rng::for_item(options_.seed, static_cast<std::uint64_t>(i), 4);
    const bool hidden = g.bernoulli(options_.hidden_probability);
    const double hidden_s = g.uniform(options_.hidden_s.lo, options_.hidden_s.hi);
    const bool curtain = g.bernoulli(0.5);
    Segment gap;
    gap.from = i;
    gap.to = i + 1;
    gap.t0 = t;
    if (hidden) {
      gap.kind = Segment::Kind::kHidden;
      gap.curtain = curtain;
      gap.t1 = t + std::max(s.transition_s, hidden_s);
    } else {
      const bool same = s.gesture_index == steps[static_cast<std::size_t>(i) + 1].gesture_index;
      gap.kind = same ? Segment::Kind::kReform : Segment::Kind::kMove;
      // A diver repeating a sign makes a clear break: at least kReformS.
      gap.t1 = t + (same ? std::max(s.transition_s, kReformS) : s.transition_s);
    }
    if (gap.t1 > gap.t0) segments_.push_back(gap);
    t = gap.t1;
  }
  // Frames at t = i / fps for every t before the end (a small tolerance so
  // that 0.8 s at 30 fps is 24 frames, not 25 by rounding).
  frame_count_ = std::max(1, static_cast<int>(std::ceil(t * options_.fps - 1e-6)));
}

const ScriptTimeline::Segment& ScriptTimeline::segment_at(double t, double* local) const {
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double v, const Segment& s) { return v < s.t0; });
  const Segment& s = it == segments_.begin() ? segments_.front() : *(it - 1);
  const double len = s.t1 - s.t0;
  *local = len > 0.0 ? std::clamp((t - s.t0) / len, 0.0, 1.0) : 1.0;
  return s;
}

FrameTruth ScriptTimeline::truth(int i) const {
  FrameTruth truth;
  truth.t_s = i / options_.fps;
  double local = 0.0;
  const Segment& s = segment_at(truth.t_s + 1e-9, &local);
  truth.step = s.from;
  switch (s.kind) {
    case Segment::Kind::kHold:
      truth.kind = FrameTruth::Kind::kGesture;
      truth.gesture_index = script_.steps[static_cast<std::size_t>(s.from)].gesture_index;
      break;
    case Segment::Kind::kMove:
    case Segment::Kind::kReform: truth.kind = FrameTruth::Kind::kTransition; break;
    case Segment::Kind::kHidden: truth.kind = FrameTruth::Kind::kHidden; break;
  }
  return truth;
}

FrameParams ScriptTimeline::frame(int i) const {
  const double t = i / options_.fps;
  double local = 0.0;
  const Segment& s = segment_at(t + 1e-9, &local);
  const auto& steps = script_.steps;
  const int from = steps[static_cast<std::size_t>(s.from)].gesture_index;
  const int to = steps[static_cast<std::size_t>(s.to)].gesture_index;
  FrameParams p = base_;
  if (from < 0) p.visible = false;  // a script of "-" only
  p.index = static_cast<std::uint64_t>(i);
  p.time_s = base_.time_s + t;
  p.noise_seed = hash_words(options_.seed, static_cast<std::uint64_t>(i), 2);
  p.gesture = std::max(0, from);
  p.gesture_to = -1;
  p.blend = 0.0;
  p.relax = 0.0;
  // Sway: slow sines in x, y, rotation and distance.
  auto wave = [&](int k) { return std::sin(2.0 * kPi * t / sway_period_[k] + sway_phase_[k]); };
  p.pos_x += options_.sway_position * wave(0);
  p.pos_y += options_.sway_position * 0.7 * wave(1);
  p.in_plane_deg += options_.sway_rotation_deg * wave(2);
  p.share *= 1.0 + options_.sway_distance * wave(3);
  const double hand_px = p.share * frame_height_;  // hand size [px], for blur lengths
  double blend_rate = 0.0;  // d(blend)/dt [1/s], for motion blur
  double pos_rate = 0.0;    // d(pos_y)/dt [1/s]
  // The hand drops out of the frame and comes back over a segment of `len`
  // seconds, at `at` in [0, 1], leaving and returning over `edge` of it
  // each; returns d(pos_y)/dt for the motion blur.
  auto drop_out = [&p](double at, double edge, double len) {
    const double out = std::min(smooth(at / edge), smooth((1.0 - at) / edge));
    const double start = p.pos_y;
    p.pos_y = start + (2.3 - start) * out;
    p.visible = p.visible && out < 0.999;
    const double u = std::clamp((at < 0.5 ? at : 1.0 - at) / edge, 0.0, 1.0);
    return (2.3 - start) * 6.0 * u * (1.0 - u) / (edge * len);
  };
  switch (s.kind) {
    case Segment::Kind::kHold: break;
    case Segment::Kind::kMove: {
      p.gesture_to = std::max(0, to);
      p.blend = smooth(local);
      const double len = s.t1 - s.t0;
      blend_rate = 6.0 * local * (1.0 - local) / std::max(1e-6, len);
      break;
    }
    case Segment::Kind::kReform: {
      // The hand loosens and drops out of the frame for a moment, then comes
      // back with the sign formed again: a break that shows for every sign
      // (a loosened fist still looks like a fist).
      const double bump = std::sin(kPi * local);
      p.relax = std::min(1.0, 1.6 * bump);
      const double len = std::max(1e-6, s.t1 - s.t0);
      pos_rate = drop_out(local, 0.3, len);
      blend_rate = (p.relax < 1.0 ? 1.6 : 0.0) * kPi * std::abs(std::cos(kPi * local)) / len;
      break;
    }
    case Segment::Kind::kHidden: {
      p.gesture = std::max(0, from);
      p.gesture_to = std::max(0, to);
      p.blend = smooth((local - 0.3) / 0.4);
      const double len = std::max(1e-6, s.t1 - s.t0);
      if (s.curtain) {
        // A bubble curtain drifts in front of the hand and away again.
        p.curtain = std::min(smooth(local / 0.2), smooth((1.0 - local) / 0.2));
        p.bubbles = std::max(p.bubbles, 6);
      } else {
        pos_rate = drop_out(local, 0.35, len);
      }
      break;
    }
  }
  // Motion blur: about the image distance the hand covers in half a frame
  // time (fingers move about half the hand's size during a blend) [px].
  const double blur = 0.5 / options_.fps * (0.5 * hand_px * blend_rate + 0.5 * frame_height_ * pos_rate);
  p.blur_px = blur >= 1.5 ? std::min(blur, 0.05 * frame_height_) : 0.0;
  p.blur_angle_deg = pos_rate > 0.0 ? 90.0 : 80.0;
  return p;
}

}  // namespace afeis::synth
