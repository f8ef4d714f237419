// Per-image nuisance draws (FrameParams) from a seeded stream, and their
// labels-file line.
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <string>

#include "afeis/synth/random.hpp"
#include "afeis/synth/scene.hpp"

#include <cmath>

namespace afeis::synth {

namespace {

double draw(Rng& r, const Range& range) { return r.uniform(range.lo, range.hi); }

void append(std::string* s, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, ",%.6g", v);
  *s += buf;
}
void append(std::string* s, std::int64_t v) { *s += "," + std::to_string(v); }
void append(std::string* s, std::uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, ",%016" PRIx64, v);
  *s += buf;
}
void append(std::string* s, const std::string& v) { *s += "," + v; }

const std::string& gesture_name(int index) {
  static const std::string kNone = "-";
  const auto& table = gesture_table();
  if (index < 0 || index >= static_cast<int>(table.size())) return kNone;
  return table[static_cast<std::size_t>(index)].name;
}

}  // namespace

Camera SynthConfig::camera() const {
  Camera c = Camera{}.scaled(width, height);
  if (horizontal_fov_deg > 0.0) {
    c.fx = c.fy = 0.5 * width / std::tan(0.5 * horizontal_fov_deg * 3.14159265358979323846 / 180.0);
  }
  return c;
}

const char* background_name(BackgroundKind kind) {
  switch (kind) {
    case BackgroundKind::kOpenWater: return "open_water";
    case BackgroundKind::kPool: return "pool";
    case BackgroundKind::kSand: return "sand";
    case BackgroundKind::kRock: return "rock";
  }
  return "?";
}

FrameParams draw_frame_params(const SynthConfig& c, int gesture, std::uint64_t seed,
                              std::uint64_t index) {
  // One stream per image; the order of the draws below is part of the data
  // set's definition (changing it changes every image of a seed).
  Rng r = Rng::for_item(seed, index, 0);
  FrameParams p;
  p.index = index;
  p.gesture = gesture;
  p.in_plane_deg = draw(r, c.in_plane_deg);
  p.roll_deg = draw(r, c.out_of_plane_deg);
  p.pitch_deg = draw(r, c.out_of_plane_deg);
  p.share = r.log_uniform(std::max(1e-3, c.hand_share.lo), std::max(1e-3, c.hand_share.hi));
  p.pos_x = draw(r, c.position);
  p.pos_y = draw(r, c.position);
  p.hand_scale = draw(r, c.hand_scale);
  p.finger_scale = draw(r, c.finger_scale);
  p.girth_scale = draw(r, c.girth_scale);
  p.jitter_deg = c.joint_jitter_deg;

  double h = c.glove.h + r.uniform(-c.glove_hue_jitter_deg, c.glove_hue_jitter_deg);
  p.glove_h = h < 0.0 ? h + 360.0 : (h >= 360.0 ? h - 360.0 : h);
  p.glove_s = std::clamp(c.glove.s * draw(r, c.glove_saturation), 0.0, 1.0);
  p.glove_v = std::clamp(c.glove.v * draw(r, c.glove_value), 0.0, 1.0);
  p.light_azimuth_deg = draw(r, c.light_azimuth_deg);
  p.light_elevation_deg = draw(r, c.light_elevation_deg);
  p.key_light = draw(r, c.key_light);
  p.ambient = draw(r, c.ambient);
  p.specular = draw(r, c.specular);
  p.fabric = draw(r, c.fabric);

  p.absorption_scale = draw(r, c.absorption_scale);
  p.turbidity = draw(r, c.turbidity);
  p.water_h = draw(r, c.water_hue_deg);
  p.water_s = draw(r, c.water_saturation);
  p.water_v = draw(r, c.water_value);
  p.brightness = draw(r, c.brightness);
  p.gradient = draw(r, c.illumination_gradient);
  const bool caustics = r.bernoulli(c.caustics_probability);
  const double caustics_strength = draw(r, c.caustics);
  p.caustics = caustics ? caustics_strength : 0.0;
  p.particles = static_cast<int>(draw(r, c.particles) + 0.5);
  const bool bubbles = r.bernoulli(c.bubbles_probability);
  const double bubble_count = draw(r, c.bubbles);
  p.bubbles = bubbles ? static_cast<int>(bubble_count + 0.5) : 0;
  p.noise_sigma = draw(r, c.noise_sigma);
  const bool blur = r.bernoulli(c.motion_blur_probability);
  const double blur_px = draw(r, c.motion_blur_px) * c.width / 640.0;
  const double blur_angle = r.uniform(0.0, 180.0);
  p.blur_px = blur ? blur_px : 0.0;
  p.blur_angle_deg = blur ? blur_angle : 0.0;
  const bool jpeg = r.bernoulli(c.jpeg_probability);
  const double quality = draw(r, c.jpeg_quality);
  p.jpeg_quality = jpeg ? std::clamp(static_cast<int>(quality + 0.5), 1, 100) : 0;

  double total = 0.0;
  for (double w : c.background_weights) total += std::max(0.0, w);
  double pick = r.uniform() * total;
  p.background = BackgroundKind::kOpenWater;
  for (int k = 0; k < kBackgroundKinds; ++k) {
    const double w = std::max(0.0, c.background_weights[static_cast<std::size_t>(k)]);
    if (w > 0.0 && pick < w) {
      p.background = static_cast<BackgroundKind>(k);
      break;
    }
    pick -= w;
  }
  p.background_variant = static_cast<int>(r.choice(static_cast<std::size_t>(std::max(1, c.background_variants))));
  p.background_x = r.uniform();
  p.background_y = r.uniform();
  p.suit = r.bernoulli(c.suit_probability);
  p.other_arm = r.bernoulli(c.other_arm_probability);
  const bool distract = r.bernoulli(c.distractor_probability);
  const double distractor_count = draw(r, c.distractors);
  p.distractors = distract ? static_cast<int>(distractor_count + 0.5) : 0;
  p.time_s = r.uniform(0.0, 1000.0);
  p.scene_seed = hash_words(seed, index, 1);
  p.noise_seed = hash_words(seed, index, 2);
  return p;
}

std::string FrameParams::csv_header() {
  return "index,gesture,gesture_to,blend,relax,in_plane_deg,roll_deg,pitch_deg,share,pos_x,pos_y,"
         "hand_scale,finger_scale,girth_scale,jitter_deg,visible,glove_h,glove_s,glove_v,"
         "light_azimuth_deg,light_elevation_deg,key_light,ambient,specular,fabric,absorption_scale,"
         "turbidity,water_h,water_s,water_v,brightness,gradient,caustics,particles,bubbles,"
         "curtain,noise_sigma,blur_px,blur_angle_deg,jpeg_quality,background,background_variant,"
         "background_x,background_y,suit,other_arm,distractors,time_s,scene_seed,noise_seed";
}

std::string FrameParams::csv_row() const {
  std::string s = std::to_string(index);
  append(&s, gesture_name(gesture));
  append(&s, gesture_to < 0 ? std::string("-") : gesture_name(gesture_to));
  for (double v : {blend, relax, in_plane_deg, roll_deg, pitch_deg, share, pos_x, pos_y, hand_scale,
                   finger_scale, girth_scale, jitter_deg}) {
    append(&s, v);
  }
  append(&s, std::int64_t{visible});
  for (double v : {glove_h, glove_s, glove_v, light_azimuth_deg, light_elevation_deg, key_light,
                   ambient, specular, fabric, absorption_scale, turbidity, water_h, water_s, water_v,
                   brightness, gradient, caustics}) {
    append(&s, v);
  }
  append(&s, std::int64_t{particles});
  append(&s, std::int64_t{bubbles});
  for (double v : {curtain, noise_sigma, blur_px, blur_angle_deg}) append(&s, v);
  append(&s, std::int64_t{jpeg_quality});
  append(&s, std::string(background_name(background)));
  append(&s, std::int64_t{background_variant});
  append(&s, background_x);
  append(&s, background_y);
  append(&s, std::int64_t{suit});
  append(&s, std::int64_t{other_arm});
  append(&s, std::int64_t{distractors});
  append(&s, time_s);
  append(&s, scene_seed);
  append(&s, noise_seed);
  return s;
}

HsvRange glove_hsv_range(const Hsv& glove) {
  // Skewed towards higher hue for a warm glove: as red fades with distance
  // an orange glove turns yellow. A green glove's upper side stays short of
  // the blue-green water, whose veil pulls dark green things towards cyan.
  const double h = glove.h / 2.0;  // OpenCV hue, 0-180
  // A warm glove also darkens further before the water's veil could pass
  // for it.
  const bool warm = glove.h < 60.0;
  const double up = warm ? 18.0 : 6.0;
  HsvRange r;
  r.lo = cv::Scalar(std::max(0.0, h - 8.0), 0.4 * 255.0, (warm ? 0.2 : 0.25) * 255.0);
  r.hi = cv::Scalar(std::min(180.0, h + up), 255.0, 255.0);
  return r;
}

}  // namespace afeis::synth
