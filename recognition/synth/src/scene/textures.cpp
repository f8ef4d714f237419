// The scene's precomputed textures: backgrounds (open water with light
// shafts, a pool floor with tiles and lane lines, sand ripples, rocks),
// caustics, sensor noise and the glove's knit. Built once per SynthConfig so
// that a frame only crops, tints and adds them.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/imgproc.hpp>

#include "afeis/synth/random.hpp"
#include "scene_internal.hpp"

namespace afeis::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

// --- value noise: a hashed lattice, smoothly interpolated ---

float lattice(std::int64_t x, std::int64_t y, std::uint64_t seed) {
  const std::uint64_t h = hash_words(seed, static_cast<std::uint64_t>(x), static_cast<std::uint64_t>(y));
  return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}

// Noise in [0, 1) with features about 1 unit apart. `period` > 0 makes it
// tileable with that period (in lattice units).
float value_noise(double x, double y, std::uint64_t seed, std::int64_t period = 0) {
  const double fx = std::floor(x), fy = std::floor(y);
  std::int64_t x0 = static_cast<std::int64_t>(fx), y0 = static_cast<std::int64_t>(fy);
  std::int64_t x1 = x0 + 1, y1 = y0 + 1;
  if (period > 0) {
    auto wrap = [period](std::int64_t v) { return ((v % period) + period) % period; };
    x0 = wrap(x0), x1 = wrap(x1), y0 = wrap(y0), y1 = wrap(y1);
  }
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3.0 - 2.0 * tx), sy = ty * ty * (3.0 - 2.0 * ty);
  const double a = lattice(x0, y0, seed), b = lattice(x1, y0, seed);
  const double c = lattice(x0, y1, seed), d = lattice(x1, y1, seed);
  return static_cast<float>((a + (b - a) * sx) * (1.0 - sy) + (c + (d - c) * sx) * sy);
}

// Fractal noise in about [0, 1): `octaves` of value noise, each twice the
// frequency and half the amplitude of the one before.
float fbm(double x, double y, std::uint64_t seed, int octaves) {
  double sum = 0.0, amp = 0.5, norm = 0.0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * value_noise(x, y, seed + static_cast<std::uint64_t>(o));
    norm += amp;
    x *= 2.0;
    y *= 2.0;
    amp *= 0.5;
  }
  return static_cast<float>(sum / norm);
}

// A smooth field of fractal noise: computed at 1/`down` of the size and
// resized, because low frequencies do not need every pixel.
cv::Mat1f smooth_field(int w, int h, double feature_px, int octaves, std::uint64_t seed, int down) {
  const int sw = std::max(2, w / down + 2), sh = std::max(2, h / down + 2);
  cv::Mat1f small(sh, sw);
  const double f = down / feature_px;
  for (int y = 0; y < sh; ++y)
    for (int x = 0; x < sw; ++x) small(y, x) = fbm(x * f, y * f, seed, octaves);
  cv::Mat1f big;
  cv::resize(small, big, cv::Size((sw - 1) * down, (sh - 1) * down), 0, 0, cv::INTER_CUBIC);
  return big(cv::Rect(0, 0, w, h)).clone();
}

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

cv::Vec3b bgr(double b, double g, double r) {
  return cv::Vec3b(cv::saturate_cast<uchar>(b), cv::saturate_cast<uchar>(g),
                   cv::saturate_cast<uchar>(r));
}

// Where the floor of a background lies: a camera `height` above a flat
// bottom, looking level, the horizon at texture row `horizon`.
struct Floor {
  double f = 560.0;        // focal length [px]
  double height = 2.0;     // camera above the bottom [m]
  double horizon = 100.0;  // texture row of the horizon [px]
  double cx = 400.0;       // texture column of the optical axis [px]
  // Ground coordinates of pixel (x, y) below the horizon: across X, ahead Z [m],
  // and the pixel's footprint on the ground [m].
  bool ground(int x, int y, double* X, double* Z, double* footprint) const {
    const double dy = y + 0.5 - horizon;
    if (dy < 0.5) return false;
    *Z = f * height / dy;
    *X = (x + 0.5 - cx) * *Z / f;
    *footprint = std::max(*Z / f, *Z * *Z / (f * height));
    return true;
  }
  double distance(double Z) const { return std::sqrt(Z * Z + height * height); }
};

// Light shafts and slow turbulence of the water itself, for rows that show
// no surface: stored around 128, added to the veiling light by the water pass.
void water_glow(const Floor& fl, Rng& r, std::uint64_t seed, BackgroundTexture* t, int rows,
                bool horizon) {
  const int w = t->radiance.cols;
  const cv::Mat1f turb = smooth_field(w, std::max(1, rows), 180.0, 3, seed + 11, 8);
  const double slant = r.uniform(-0.4, 0.4), source = -r.uniform(200.0, 600.0);
  const double shaft_scale = r.uniform(0.02, 0.05), strength = r.uniform(0.5, 1.0);
  for (int y = 0; y < rows; ++y) {
    cv::Vec3b* row = t->radiance.ptr<cv::Vec3b>(y);
    const double depth = y - source;
    // Shafts fade with depth, and out before a horizon (the far bottom is
    // lost in the veil, so no edge shows there).
    const double fade = std::exp(-std::max(0.0, static_cast<double>(y)) / (rows + 200.0));
    const double edge = horizon ? smoothstep(0.0, 0.12 * t->radiance.rows, static_cast<double>(rows - y)) : 1.0;
    for (int x = 0; x < w; ++x) {
      // Shafts fan out from a point above the frame.
      const double u = ((x - fl.cx) - slant * depth) / depth;
      double shaft = value_noise(u / shaft_scale, 0.5, seed + 3);
      shaft = std::pow(shaft, 4.0) * strength * fade;
      const double v = (30.0 * (turb(y, x) - 0.5) + 150.0 * shaft) * edge;
      row[x] = bgr(128.0 + v, 128.0 + v, 128.0 + v);  // 128: no change
    }
  }
}

void make_sand(const Floor& fl, Rng& r, std::uint64_t seed, BackgroundTexture* t) {
  const int w = t->radiance.cols, h = t->radiance.rows;
  const double lambda = r.uniform(0.06, 0.14), angle = r.uniform(-0.6, 0.6);
  const double ca = std::cos(angle), sa = std::sin(angle);
  // Sand's own colour: a pale beige (hue about 38 deg, saturation about 0.3):
  // near an orange glove's hue but far from its saturation.
  const double base_b = r.uniform(135, 160), base_g = r.uniform(170, 190), base_r = r.uniform(190, 210);
  for (int y = 0; y < h; ++y) {
    cv::Vec3b* row = t->radiance.ptr<cv::Vec3b>(y);
    for (int x = 0; x < w; ++x) {
      double X, Z, fp;
      if (!fl.ground(x, y, &X, &Z, &fp)) continue;
      const double warp = 2.5 * value_noise(X / 0.6, Z / 0.6, seed + 1);
      const double phase = 2.0 * kPi * (Z * ca + X * sa) / lambda + warp;
      const double fade = std::clamp(1.0 - 2.5 * fp / lambda, 0.0, 1.0);
      const double ripple = (std::sin(phase) + 0.35 * std::sin(2.0 * phase)) * fade;
      const double grain_fade = std::clamp(1.0 - fp / 0.02, 0.0, 1.0);
      const double grain = (value_noise(X / 0.008, Z / 0.008, seed + 2) - 0.5) * grain_fade;
      const double patch = fbm(X / 1.5, Z / 1.5, seed + 4, 3) - 0.5;
      const double k = 1.0 + 0.13 * ripple + 0.25 * grain + 0.35 * patch;
      row[x] = bgr(base_b * k, base_g * k, base_r * k);
    }
  }
}

void make_rock(const Floor& fl, Rng& r, std::uint64_t seed, BackgroundTexture* t) {
  const int w = t->radiance.cols, h = t->radiance.rows;
  const double cell = r.uniform(0.25, 0.55);
  for (int y = 0; y < h; ++y) {
    cv::Vec3b* row = t->radiance.ptr<cv::Vec3b>(y);
    for (int x = 0; x < w; ++x) {
      double X, Z, fp;
      if (!fl.ground(x, y, &X, &Z, &fp)) continue;
      // Worley noise: the nearest and second nearest jittered cell centres.
      const double u = X / cell, v = Z / cell;
      const double iu = std::floor(u), iv = std::floor(v);
      double f1 = 9.0, f2 = 9.0;
      std::uint64_t id = 0;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const auto cu = static_cast<std::int64_t>(iu) + du, cv_ = static_cast<std::int64_t>(iv) + dv;
          const double px = static_cast<double>(cu) + 0.15 + 0.7 * lattice(cu, cv_, seed + 10);
          const double py = static_cast<double>(cv_) + 0.15 + 0.7 * lattice(cu, cv_, seed + 11);
          const double d = std::hypot(u - px, v - py);
          if (d < f1) {
            f2 = f1;
            f1 = d;
            id = hash_words(seed, static_cast<std::uint64_t>(cu), static_cast<std::uint64_t>(cv_));
          } else if (d < f2) {
            f2 = d;
          }
        }
      }
      const double detail_fade = std::clamp(1.0 - fp / (0.15 * cell), 0.0, 1.0);
      const double crevice = 0.45 + 0.55 * smoothstep(0.0, 0.12 + fp / cell, f2 - f1);
      const double dome = 1.05 - 0.45 * f1;
      const double grain = (value_noise(X / 0.02, Z / 0.02, seed + 12) - 0.5) * detail_fade;
      const double k = (crevice * dome * (1.0 + 0.5 * grain)) * (0.55 + 0.45 * detail_fade) +
                       0.7 * (1.0 - detail_fade) * 0.45;
      // Greys and dull browns (saturation under 0.3); some cells carry algae.
      const double tone = static_cast<double>(id & 0xFF) / 255.0;
      const double grey = 85.0 + 60.0 * static_cast<double>((id >> 8) & 0xFF) / 255.0;
      double b = grey * (1.0 - 0.22 * tone), g = grey * (1.0 - 0.08 * tone), rr = grey;
      if (((id >> 16) & 0xFF) < 50) {  // algae: a dull green
        b = grey * 0.62;
        g = grey * 0.95;
        rr = grey * 0.7;
      }
      row[x] = bgr(b * k, g * k, rr * k);
    }
  }
}

void make_pool(const Floor& fl, Rng& r, BackgroundTexture* t, double wall_distance) {
  const int w = t->radiance.cols, h = t->radiance.rows;
  const double tile = r.uniform(0.12, 0.25), grout = 0.012;
  const double lane_x = r.uniform(-1.2, 1.2), lane_w = r.uniform(0.2, 0.3);
  const double tb = r.uniform(215, 235), tg = r.uniform(205, 225), tr = r.uniform(185, 205);
  auto grout_line = [&](double c, double fp) {  // 0 on a grout line, 1 inside a tile
    const double fr = c / tile - std::floor(c / tile);
    const double d = std::min(fr, 1.0 - fr) * tile;
    const double g = smoothstep(grout * 0.5 - fp * 0.5, grout * 0.5 + fp * 0.5, d);
    const double fade = std::clamp(1.0 - fp / (0.4 * tile), 0.0, 1.0);
    return 1.0 - (1.0 - g) * fade - (grout / tile) * (1.0 - fade);
  };
  const int wall_row = static_cast<int>(fl.horizon + fl.f * fl.height / wall_distance);
  for (int y = 0; y < h; ++y) {
    cv::Vec3b* row = t->radiance.ptr<cv::Vec3b>(y);
    for (int x = 0; x < w; ++x) {
      double X, Z, fp;
      double A, B;  // tile plane coordinates [m]
      bool lane;
      if (y >= wall_row && fl.ground(x, y, &X, &Z, &fp)) {
        A = X;
        B = Z;
        // The lane: a dark stripe along Z, ending in a T before the wall.
        const double end = wall_distance - 1.0;
        lane = (std::abs(X - lane_x) < lane_w * 0.5 && Z < end) ||
               (std::abs(Z - end) < lane_w * 0.5 && std::abs(X - lane_x) < 0.5);
      } else {
        fp = wall_distance / fl.f;
        A = (x + 0.5 - fl.cx) * fp;
        B = fl.height - (y + 0.5 - fl.horizon) * fp;  // height above the floor
        lane = std::abs(A - lane_x) < lane_w * 0.5 && B > 0.3 && B < 1.5;
        if (std::abs(B - 1.3) < lane_w * 0.5 && std::abs(A - lane_x) < 0.4) lane = true;
        if (B < 0.0) B = 0.0;
      }
      const double g = grout_line(A, fp) * grout_line(B, fp);
      const double tint = 1.0 + 0.04 * (lattice(static_cast<std::int64_t>(std::floor(A / tile)),
                                                static_cast<std::int64_t>(std::floor(B / tile)), 99) - 0.5);
      double b = tb * tint, gg = tg * tint, rr = tr * tint;
      if (lane) {
        b = 110.0;
        gg = 45.0;
        rr = 25.0;
      }
      const double k = 0.78 + 0.22 * g;
      row[x] = bgr(b * k, gg * k, rr * k);
    }
  }
}

BackgroundTexture make_background(BackgroundKind kind, int variant, const SynthConfig& c,
                                  int tw, int th) {
  Rng r = Rng::for_item(c.texture_seed, static_cast<std::uint64_t>(kind) * 64 + variant, 7);
  const std::uint64_t seed = r.next();
  BackgroundTexture t;
  t.radiance = cv::Mat3b(th, tw, cv::Vec3b(0, 0, 0));
  t.distance.assign(static_cast<std::size_t>(th), kFar);
  Floor fl;
  fl.f = c.camera().fy;
  fl.cx = tw * 0.5;
  // The camera above the bottom: low over sand and rock (their texture is
  // what a diver sees), higher in a pool (the lane lines reach the wall).
  fl.height = kind == BackgroundKind::kPool ? r.uniform(1.2, 3.0) : r.uniform(0.5, 1.4);
  // Horizon between above the texture (the bottom fills the frame) and 60 %
  // down; open water has none.
  fl.horizon = r.uniform(-0.15, 0.6) * th;
  const int horizon_row = std::clamp(static_cast<int>(std::ceil(fl.horizon)), 0, th);
  double wall = 0.0;
  switch (kind) {
    case BackgroundKind::kOpenWater:
      water_glow(fl, r, seed, &t, th, false);
      return t;
    case BackgroundKind::kPool:
      wall = r.uniform(6.0, 14.0);
      make_pool(fl, r, &t, wall);
      for (int y = 0; y < th; ++y) {
        const double dy = y + 0.5 - fl.horizon;
        const double Z = dy > 0.5 ? std::min(wall, fl.f * fl.height / dy) : wall;
        t.distance[static_cast<std::size_t>(y)] = static_cast<float>(fl.distance(Z));
      }
      return t;
    case BackgroundKind::kSand: make_sand(fl, r, seed, &t); break;
    case BackgroundKind::kRock: make_rock(fl, r, seed, &t); break;
  }
  water_glow(fl, r, seed, &t, horizon_row, true);
  for (int y = horizon_row; y < th; ++y) {
    const double dy = y + 0.5 - fl.horizon;
    t.distance[static_cast<std::size_t>(y)] =
        dy > 0.5 ? static_cast<float>(std::min<double>(kFar, fl.distance(fl.f * fl.height / dy))) : kFar;
  }
  return t;
}

// Caustics: the bright web that surface waves focus onto the bottom. The
// edges of a (tileable, warped) Worley pattern.
cv::Mat1b caustic_tile(std::uint64_t seed) {
  constexpr int P = kCausticPeriod, cells = 8;
  cv::Mat1b tile(P, P);
  for (int y = 0; y < P; ++y) {
    for (int x = 0; x < P; ++x) {
      const double wx = 6.0 * (value_noise(x / 32.0, y / 32.0, seed + 1, P / 32) - 0.5);
      const double wy = 6.0 * (value_noise(x / 32.0, y / 32.0, seed + 2, P / 32) - 0.5);
      const double u = (x + wx) * cells / P, v = (y + wy) * cells / P;
      const double iu = std::floor(u), iv = std::floor(v);
      double f1 = 9.0, f2 = 9.0;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const auto cu = static_cast<std::int64_t>(iu) + du, cv_ = static_cast<std::int64_t>(iv) + dv;
          const auto wu = ((cu % cells) + cells) % cells, wv = ((cv_ % cells) + cells) % cells;
          const double px = static_cast<double>(cu) + lattice(wu, wv, seed + 3), py = static_cast<double>(cv_) + lattice(wu, wv, seed + 4);
          const double d = std::hypot(u - px, v - py);
          if (d < f1) {
            f2 = f1;
            f1 = d;
          } else if (d < f2) {
            f2 = d;
          }
        }
      }
      const double e = std::exp(-(f2 - f1) / 0.07);
      tile(y, x) = cv::saturate_cast<uchar>(255.0 * e);
    }
  }
  return tile;
}

cv::Mat1b fabric_tile(std::uint64_t seed) {
  // Knit: columns of V-shaped stitches, 4 px wide and 4 px high, plus fuzz.
  cv::Mat1b tile(64, 64);
  Rng r(seed);
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      const double u = (x % 4) / 4.0, v = (y % 4) / 4.0;
      const double vee = std::cos(2.0 * kPi * (v + 0.5 * std::abs(u - 0.5)));
      const double gap = (x % 4 == 0) ? -0.6 : 0.0;
      const double fuzz = r.uniform(-0.5, 0.5);
      tile(y, x) = cv::saturate_cast<uchar>(128.0 + 60.0 * (0.6 * vee + gap + 0.5 * fuzz));
    }
  }
  return tile;
}

}  // namespace

void build_textures(const SynthConfig& c, SceneRenderer::Textures* out) {
  const int w = c.width, h = c.height;
  out->slack_x = std::max(16, w / 4);
  out->slack_y = std::max(16, h / 2);
  const int tw = w + out->slack_x, th = h + out->slack_y;
  const int variants = std::max(1, c.background_variants);
  for (int k = 0; k < kBackgroundKinds; ++k) {
    auto& list = out->backgrounds[static_cast<std::size_t>(k)];
    list.clear();
    for (int v = 0; v < variants; ++v)
      list.push_back(make_background(static_cast<BackgroundKind>(k), v, c, tw, th));
  }

  const cv::Mat1b tile = caustic_tile(hash_words(c.texture_seed, 101));
  out->caustics.create(h + kCausticPeriod, w + kCausticPeriod);
  for (int y = 0; y < out->caustics.rows; ++y) {
    const uchar* src = tile.ptr<uchar>(y % kCausticPeriod);
    cv::Vec3b* dst = out->caustics.ptr<cv::Vec3b>(y);
    for (int x = 0; x < out->caustics.cols; ++x) {
      const uchar v = src[x % kCausticPeriod];
      dst[x] = cv::Vec3b(v, v, v);
    }
  }

  Rng nr(hash_words(c.texture_seed, 102));
  out->noise.create(h + kNoisePad, w + kNoisePad);
  for (int y = 0; y < out->noise.rows; ++y) {
    cv::Vec3s* row = out->noise.ptr<cv::Vec3s>(y);
    for (int x = 0; x < out->noise.cols; ++x) {
      for (int ch = 0; ch < 3; ++ch) {
        const double n = std::clamp(nr.normal(), -4.0, 4.0);
        row[x][ch] = static_cast<short>(std::lround(n * kNoiseScale));
      }
    }
  }
  out->fabric = fabric_tile(hash_words(c.texture_seed, 103));
}

}  // namespace afeis::synth
