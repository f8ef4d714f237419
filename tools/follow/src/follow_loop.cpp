// FOLLOW's closed loop: the world, the camera on the vehicle, the
// segmentation, the simulated vehicle and its executor, stepped together.
#include "afeis/follow/follow_loop.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>

#include <opencv2/core.hpp>

#include "afeis/segment/segmentation.hpp"
#include "afeis/synth/hand.hpp"
#include "afeis/synth/scene.hpp"
#include "afeis/vehicle/executor.hpp"

namespace afeis::follow {
namespace {

constexpr double kPi = 3.14159265358979323846;
namespace sy = afeis::synth;

Waypoint lerp(const Waypoint& a, const Waypoint& b, double t) {
  const double f = b.t_s > a.t_s ? std::clamp((t - a.t_s) / (b.t_s - a.t_s), 0.0, 1.0) : 1.0;
  return {t, a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), a.depth + f * (b.depth - a.depth)};
}

// The hand in the camera of a vehicle at `v`, looking along its heading:
// X to the right, Y down, Z ahead [m].
struct InCamera {
  double X, Y, Z;
};
InCamera to_camera(const vehicle::VehicleState& v, const Waypoint& hand) {
  const double h = v.heading * kPi / 180.0;
  const double dx = hand.x - v.x, dy = hand.y - v.y;
  return {-dx * std::sin(h) + dy * std::cos(h), hand.depth - v.depth, dx * std::cos(h) + dy * std::sin(h)};
}

// How the renderer places a hand (SceneRenderer::hand_pose): its distance
// from FrameParams::share, its box centre from pos_x / pos_y in the room its
// size leaves. Measured once on the diver's own hand, then inverted per frame.
class Placement {
 public:
  Placement(const sy::SceneRenderer& renderer, sy::FrameParams p, sy::FrameScratch* scratch) {
    p.share = kShare;
    p.pos_x = p.pos_y = 0.0;
    p.visible = true;
    z0_ = renderer.hand_pose(p, nullptr).wrist_position.z();
    cv::Mat3b frame;
    if (renderer.render(p, scratch, &frame).ok() && !scratch->hand.box.empty()) {
      half_w0_ = 0.5 * scratch->hand.box.width;
      half_h0_ = 0.5 * scratch->hand.box.height;
    }
    cam_ = renderer.config().camera();
  }

  // Sets share, pos_x, pos_y and visible of `p` for a hand at `c`.
  void place(const InCamera& c, sy::FrameParams* p) const {
    p->visible = c.Z > kNearest;
    if (!p->visible) return;
    p->share = z0_ * kShare / c.Z;  // share ∝ 1 / distance
    const double scale = p->share / kShare;
    p->pos_x = pos(cam_.fx * c.X / c.Z + cam_.cx - 0.5 * cam_.width, 0.5 * cam_.width, half_w0_ * scale);
    p->pos_y = pos(cam_.fy * c.Y / c.Z + cam_.cy - 0.5 * cam_.height, 0.5 * cam_.height, half_h0_ * scale);
    // Beyond ±2 the hand has left the frame (render's own rule).
    p->visible = std::abs(p->pos_x) < 2.0 && std::abs(p->pos_y) < 2.0;
  }

 private:
  // The inverse of the renderer's target(): an offset from the centre [px].
  static double pos(double offset, double half_size, double half) {
    const double room = std::max(1.0, half_size - half), mag = std::abs(offset);
    const double sign = offset < 0.0 ? -1.0 : 1.0;
    if (mag <= room) return offset / room;
    return sign * (1.0 + (mag - room) / (2.0 * std::max(1.0, half)));
  }

  static constexpr double kShare = 0.3;    // where it is measured
  static constexpr double kNearest = 0.2;  // nearer than this the camera sees no hand [m]
  double z0_ = 1.0, half_w0_ = 30.0, half_h0_ = 50.0;
  sy::Camera cam_;
};

}  // namespace

Waypoint DiverPath::at(double t) const {
  if (points.empty()) return {t, 0.0, 0.0, 0.0};
  if (t <= points.front().t_s) return lerp(points.front(), points.front(), t);
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (t <= points[i].t_s) return lerp(points[i - 1], points[i], t);
  }
  return lerp(points.back(), points.back(), t);
}

std::vector<DiverPath> standard_paths() {
  std::vector<DiverPath> paths = {
      {"sideways", {{0, 0.9, 0.0, 2.0}, {25, 0.9, 2.5, 2.0}, {50, 0.9, 0.0, 2.0}}},
      {"away", {{0, 0.9, 0.0, 2.0}, {25, 2.6, 0.0, 2.0}, {50, 0.9, 0.0, 2.0}}},
      {"diagonal", {{0, 0.9, 0.0, 2.0}, {25, 1.9, 1.5, 3.0}, {50, 0.9, 0.0, 2.0}}},
  };
  DiverPath around{"around", {{0, 0.9, 0.0, 2.0}, {5, 1.2, 0.0, 2.0}}};
  for (int i = 1; i <= 5; ++i) {  // a quarter circle, 1.2 m out, in 25 s ...
    const double a = kPi / 2 * i / 5;
    around.points.push_back({5.0 + 5.0 * i, 1.2 * std::cos(a), 1.2 * std::sin(a), 2.0});
  }
  around.points.push_back({45, 1.2, 0.0, 2.0});  // ... and back in a straight line
  around.points.push_back({50, 0.9, 0.0, 2.0});
  paths.push_back(around);
  return paths;
}

struct DiverCamera::Impl {
  explicit Impl(const sy::SynthConfig& sc) : renderer(sc) {}
  sy::SceneRenderer renderer;
  sy::FrameScratch scratch;
  sy::FrameParams params;
  std::optional<Placement> placement;
  std::optional<segment::Segmenter> segmenter;
  cv::Mat3b frame;
  std::uint64_t frames = 0;
};

Result<std::unique_ptr<DiverCamera>> DiverCamera::create(const LoopConfig& config) {
  const auto gesture = sy::gesture_index(config.gesture);
  if (!gesture) return Error{"follow loop: unknown gesture '" + config.gesture + "'"};
  sy::SynthConfig sc;
  sc.width = config.width;
  sc.height = config.height;
  std::unique_ptr<DiverCamera> cam(new DiverCamera());
  cam->impl_ = std::make_unique<Impl>(sc);
  Impl& m = *cam->impl_;
  // The hand's place, time and sensor noise change per frame; the rest stays.
  m.params = sy::draw_frame_params(sc, *gesture, config.seed, 0);
  m.params.curtain = 0.0;
  m.placement.emplace(m.renderer, m.params, &m.scratch);
  m.segmenter.emplace(segment::SegmentConfig{});
  return cam;
}

DiverCamera::~DiverCamera() = default;
int DiverCamera::width() const { return impl_->renderer.config().width; }
int DiverCamera::height() const { return impl_->renderer.config().height; }

Result<DiverCamera::Shot> DiverCamera::shoot(const vehicle::VehicleState& pose, const Waypoint& hand, double t_s) {
  Impl& m = *impl_;
  const InCamera c = to_camera(pose, hand);
  m.placement->place(c, &m.params);
  m.params.time_s = t_s;
  m.params.noise_seed = m.params.scene_seed + 7919 * ++m.frames;
  AFEIS_CHECK(m.renderer.render(m.params, &m.scratch, &m.frame));
  Shot shot;
  shot.distance = std::sqrt(c.X * c.X + c.Y * c.Y + c.Z * c.Z);
  if (const auto found = m.segmenter->run(m.frame)) {
    shot.found = true;
    shot.x = found->box.x;
    shot.y = found->box.y;
    shot.width = found->box.width;
    shot.height = found->box.height;
  }
  return shot;
}

Result<LoopResult> run_follow_loop(const LoopConfig& config, const DiverPath& path) {
  if (!(config.fps > 0 && config.step_s > 0 && config.duration_s > 0 && config.latency_s >= 0)) {
    return Error{"follow loop: fps, step_s and duration_s must be > 0, latency_s >= 0"};
  }
  AFEIS_TRY(camera, DiverCamera::create(config));

  vehicle::SimVehicle sim(config.sim);
  // The vehicle at its depth before the swim starts.
  interpreter::Command down{"DOWN", {interpreter::Value::of(config.start_depth)}};
  if (auto st = sim.start(down); !st.ok()) return Error{"follow loop: DOWN " + st.message()};
  while (sim.step(config.step_s).kind == vehicle::Progress::Kind::kRunning) {
  }
  vehicle::Executor exec(sim);
  interpreter::Program program = config.program;
  if (program.empty()) {
    program = {interpreter::Command{"SNAPSHOT", {interpreter::Value::of(1.0)}}, interpreter::Command{"FOLLOW", {}}};
  }
  const vehicle::ExecEvent accepted = exec.submit("follow", program);
  if (accepted.kind != vehicle::ExecEvent::Kind::kAccepted) return Error{"follow loop: " + accepted.reason};

  struct Pending {
    double capture_s;
    vehicle::HandSighting sighting;
  };
  std::deque<Pending> pending;  // found, not yet delivered (latency)
  LoopResult r;
  double sum_distance = 0.0, next_frame = 0.0;  // [m], [s]
  r.min_distance = 1e9;
  vehicle::VehicleState before = sim.state();
  const long steps = std::lround(config.duration_s / config.step_s);
  long frame_index = 0;
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * config.step_s;  // counted, not summed: no drift
    if (t + 1e-9 >= next_frame) {
      next_frame = static_cast<double>(++frame_index) / config.fps;
      AFEIS_TRY(shot, (*camera)->shoot(sim.state(), path.at(t), t));
      ++r.frames;
      const double d = shot->distance;
      sum_distance += d;
      r.min_distance = std::min(r.min_distance, d);
      r.max_distance = std::max(r.max_distance, d);
      if (d >= r.band_lo && d <= r.band_hi) ++r.frames_in_band;
      if (shot->found) {
        ++r.frames_with_hand;
        pending.push_back({t, vehicle::HandSighting{shot->x, shot->y, shot->width, shot->height, (*camera)->width(),
                                                    (*camera)->height(), 0.0}});
      }
    }
    while (!pending.empty() && pending.front().capture_s + config.latency_s <= t + 1e-9) {
      vehicle::HandSighting s = pending.front().sighting;
      s.age_s = t - pending.front().capture_s;
      sim.on_hand(s);
      pending.pop_front();
    }
    for (const vehicle::ExecEvent& e : exec.tick(config.step_s)) {
      if (e.kind != vehicle::ExecEvent::Kind::kCommandStarted) r.ended = vehicle::to_string(e);
    }
    const vehicle::VehicleState v = sim.state();
    r.vehicle_travel += std::hypot(v.x - before.x, v.y - before.y);
    before = v;
  }
  if (!exec.idle()) r.ended.clear();
  r.mean_distance = r.frames ? sum_distance / r.frames : 0.0;
  return r;
}

}  // namespace afeis::follow
