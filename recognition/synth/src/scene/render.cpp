// One camera frame: the background through the water, the diver's suit and
// other arm, distractors, the shaded glove, bubbles and specks, then the
// camera's motion blur, noise and compression. Speed matters (>= 200 frames/s
// at 640 x 480 on one core with the hand): every full-frame pass is a flat
// loop over bytes with per-row constants, everything else works on regions.
#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "afeis/synth/random.hpp"
#include "scene_internal.hpp"

namespace afeis::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kWaterGlow = 0.5;  // share of a water row's radiance (shafts) that shows

double rad(double deg) { return deg * kPi / 180.0; }

// HSV (h [deg], s, v in [0, 1]) to B, G, R in [0, 255].
cv::Vec3d hsv_to_bgr(double h, double s, double v) {
  h = std::fmod(h, 360.0);
  if (h < 0.0) h += 360.0;
  const double c = v * s, x = c * (1.0 - std::abs(std::fmod(h / 60.0, 2.0) - 1.0)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h / 60.0)) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  return {255.0 * (b + m), 255.0 * (g + m), 255.0 * (r + m)};
}

// The water between the camera and something at distance d [m].
struct Water {
  cv::Vec3d beta;   // beam attenuation per channel [1/m]
  cv::Vec3d veil;   // veiling light (the water's colour) [DN]
  double brightness = 1.0, gradient = 0.0;
  int height = 480;

  cv::Vec3d transmission(double d) const {
    return {std::exp(-beta[0] * d), std::exp(-beta[1] * d), std::exp(-beta[2] * d)};
  }
  // Daylight at image row y: brighter towards the surface (the top).
  double light(double y) const { return brightness * (1.0 - gradient * y / height); }
  // What a surface of radiance J [DN] at distance d looks like at row y.
  cv::Vec3d through(const cv::Vec3d& J, double d, double y) const {
    const cv::Vec3d t = transmission(d);
    const double l = light(y);
    cv::Vec3d out;
    for (int c = 0; c < 3; ++c) out[c] = l * (J[c] * t[c] + veil[c] * (1.0 - t[c]));
    return out;
  }
};

Water make_water(const FrameParams& p, const SynthConfig& c) {
  Water w;
  for (int ch = 0; ch < 3; ++ch) w.beta[ch] = c.absorption[static_cast<std::size_t>(ch)] * p.absorption_scale + p.turbidity;
  w.veil = hsv_to_bgr(p.water_h, p.water_s, p.water_v);
  w.brightness = p.brightness;
  w.gradient = p.gradient;
  w.height = c.height;
  return w;
}

uchar clamp8(double v) { return static_cast<uchar>(std::clamp(v + 0.5, 0.0, 255.0)); }

// Blends colour `c` into pixel `px` with weight a in [0, 1].
inline void blend_px(cv::Vec3b& px, const cv::Vec3d& c, double a) {
  for (int ch = 0; ch < 3; ++ch) px[ch] = clamp8(px[ch] + (c[ch] - px[ch]) * a);
}

// --- the water pass: background texture crop, tinted and veiled per row ---

void water_pass(const SceneRenderer::Textures& tx, const BackgroundTexture& bg, const FrameParams& p,
                const Water& water, FrameScratch::Work* w, cv::Mat3b* out) {
  const int W = out->cols, H = out->rows;
  const int ox = std::clamp(static_cast<int>(p.background_x * tx.slack_x), 0, tx.slack_x);
  const int oy = std::clamp(static_cast<int>(p.background_y * tx.slack_y), 0, tx.slack_y);
  // Two caustic layers drifting in different directions: their sum ripples.
  const double t = p.time_s;
  const int P = kCausticPeriod;
  auto wrap = [P](double v) { return static_cast<int>(std::fmod(std::fmod(v, P) + P, P)); };
  const int c1x = wrap(37.0 * t + static_cast<double>(p.scene_seed & 0xFF)),
            c1y = wrap(23.0 * t + static_cast<double>((p.scene_seed >> 8) & 0xFF));
  const int c2x = wrap(-29.0 * t + static_cast<double>((p.scene_seed >> 16) & 0xFF)),
            c2y = wrap(31.0 * t + static_cast<double>((p.scene_seed >> 24) & 0xFF));
  w->row_a.resize(48);
  w->row_k.resize(48);
  w->row_v.resize(48);
  std::int32_t* pa = w->row_a.data();
  std::int32_t* pk = w->row_k.data();
  std::int32_t* pv = w->row_v.data();
  const int n = 3 * W;
  for (int y = 0; y < H; ++y) {
    const int ty = y + oy;
    const double d = bg.distance[static_cast<std::size_t>(ty)];
    const double l = water.light(y);
    std::int32_t a[3], k[3], v[3];
    for (int c = 0; c < 3; ++c) {
      double ac, kc, vc;
      if (d >= kFar) {
        ac = kWaterGlow * l;  // shafts and turbulence, stored around 128
        kc = 0.0;
        vc = water.veil[c] * l - 128.0 * kWaterGlow * l;
      } else {
        const double tr = std::exp(-water.beta[c] * d);
        ac = l * tr;
        kc = 0.5 * p.caustics * l * tr;
        vc = water.veil[c] * l * (1.0 - tr);
      }
      a[c] = static_cast<std::int32_t>(ac * 256.0 + 0.5);
      k[c] = static_cast<std::int32_t>(kc * 256.0 + 0.5);
      v[c] = static_cast<std::int32_t>(vc * 256.0 + 128.0);
    }
    for (int j = 0; j < 48; ++j) pa[j] = a[j % 3], pk[j] = k[j % 3], pv[j] = v[j % 3];
    const uchar* src = bg.radiance.ptr<uchar>(ty) + 3 * ox;
    const uchar* s1 = tx.caustics.ptr<uchar>(y + c1y) + 3 * c1x;
    const uchar* s2 = tx.caustics.ptr<uchar>(y + c2y) + 3 * c2x;
    uchar* dst = out->ptr<uchar>(y);
    int i = 0;
    for (; i + 48 <= n; i += 48) {
      for (int j = 0; j < 48; ++j) {
        const std::int32_t val = (src[i + j] * pa[j] + (s1[i + j] + s2[i + j]) * pk[j] + pv[j]) >> 8;
        dst[i + j] = static_cast<uchar>(val < 0 ? 0 : (val > 255 ? 255 : val));
      }
    }
    for (int j = 0; i < n; ++i, ++j) {
      const std::int32_t val = (src[i] * pa[j] + (s1[i] + s2[i]) * pk[j] + pv[j]) >> 8;
      dst[i] = static_cast<uchar>(val < 0 ? 0 : (val > 255 ? 255 : val));
    }
  }
}

// --- things in the water: drawn with OpenCV's antialiased primitives ---

cv::Scalar scalar(const cv::Vec3d& c) { return cv::Scalar(c[0], c[1], c[2]); }

cv::Point fixed_point(double x, double y) {  // 4 fractional bits for cv::*(shift = 4)
  return {static_cast<int>(std::lround(x * 16.0)), static_cast<int>(std::lround(y * 16.0))};
}

// The diver's body behind the hand: a dark suit seen from the chest up to
// the shoulder (the rest below the frame), a sheen and a strap of the jacket.
void draw_suit(const Water& water, const cv::Point2d& wrist_px, double s, double z, Rng& r,
               cv::Mat3b* out) {
  const double zs = z + r.uniform(0.25, 0.45);
  s *= z / zs;  // pixels per metre at the body
  const cv::Vec3d suit(r.uniform(22, 34), r.uniform(20, 28), r.uniform(18, 26));
  const double cx = wrist_px.x + r.uniform(0.1, 0.3) * s, top = wrist_px.y + r.uniform(-0.05, 0.2) * s;
  const double half = r.uniform(0.2, 0.27) * s;  // half the chest's width
  const double yy = std::clamp(top, 0.0, static_cast<double>(out->rows));
  const cv::Vec3d dark = water.through(suit, zs, yy), lit = water.through(suit * 1.7, zs, yy);
  const double bottom = std::max(top + s, static_cast<double>(out->rows) + 10.0);
  // Shoulders: a rounded top; the flanks run down and out of the frame.
  std::vector<cv::Point> body;
  const int k = 16;
  for (int i = 0; i <= k; ++i) {
    const double a = kPi + kPi * i / k;  // the upper half of an ellipse
    body.push_back(fixed_point(cx + half * std::cos(a), top + 0.35 * half + 0.35 * half * std::sin(a)));
  }
  body.push_back(fixed_point(cx + 1.1 * half, bottom));
  body.push_back(fixed_point(cx - 1.1 * half, bottom));
  cv::fillPoly(*out, std::vector<std::vector<cv::Point>>{body}, scalar(dark), cv::LINE_AA, 4);
  cv::ellipse(*out, fixed_point(cx - 0.5 * half, top + 0.9 * half),
              cv::Size(static_cast<int>(0.3 * half * 16), static_cast<int>(0.8 * half * 16)), 10.0, 0, 360,
              scalar(0.5 * (dark + lit)), cv::FILLED, cv::LINE_AA, 4);
  const cv::Vec3d strap = water.through(cv::Vec3d(45, 45, 45), zs, yy);
  cv::line(*out, fixed_point(cx - 0.6 * half, top + 0.2 * half), fixed_point(cx + 0.3 * half, bottom), scalar(strap),
           std::max(1, static_cast<int>(0.03 * s)), cv::LINE_AA, 4);
}

// The diver's other arm: a dark sleeve ending in a dark (not coloured) glove.
void draw_other_arm(const Water& water, const cv::Point2d& wrist_px, double px_per_m, double z,
                    Rng& r, cv::Mat3b* out) {
  const double za = z + r.uniform(0.05, 0.3);
  const double s = px_per_m * z / za;
  const double H = out->rows;
  const cv::Point2d hand(wrist_px.x + r.uniform(0.25, 0.5) * s, wrist_px.y + r.uniform(-0.05, 0.25) * s);
  const cv::Point2d elbow(hand.x + r.uniform(0.0, 0.2) * s, std::max(hand.y + 0.25 * s, H + 0.05 * s));
  const cv::Vec3d sleeve = water.through(cv::Vec3d(30, 26, 24), za, std::clamp(hand.y, 0.0, H));
  const cv::Vec3d glove = water.through(cv::Vec3d(18, 18, 20), za, std::clamp(hand.y, 0.0, H));
  cv::line(*out, fixed_point(elbow.x, elbow.y), fixed_point(hand.x, hand.y), scalar(sleeve),
           std::max(2, static_cast<int>(0.075 * s)), cv::LINE_AA, 4);
  cv::ellipse(*out, fixed_point(hand.x, hand.y - 0.04 * s),
              cv::Size(static_cast<int>(0.045 * s * 16), static_cast<int>(0.07 * s * 16)), r.uniform(-30, 30), 0,
              360, scalar(glove), cv::FILLED, cv::LINE_AA, 4);
}

// Objects of the glove's hue but not its saturation or value: a dark rusty
// lump, a pale faded float, a dull brown fish, a worn rope.
void draw_distractor(const Water& water, const FrameParams& p, double px_per_m, Rng& r, cv::Mat3b* out) {
  const double W = out->cols, H = out->rows;
  const double z = r.uniform(0.7, 2.5);
  const double s = px_per_m / z;  // pixels per metre at the object (px_per_m is at 1 m)
  const double hue = p.glove_h + r.uniform(-10.0, 10.0);
  const int kind = static_cast<int>(r.choice(4));
  // Dull (saturation <= 0.22) or dark (value <= 0.12), never both bright and saturated.
  const bool dark = r.bernoulli(0.5);
  const double sat = dark ? r.uniform(0.5, 0.95) : r.uniform(0.06, 0.22);
  const double val = dark ? r.uniform(0.04, 0.12) : r.uniform(0.45, 0.85);
  const double x = r.uniform(0.0, W), y = r.uniform(0.0, H);
  const double yy = std::clamp(y, 0.0, H);
  const cv::Vec3d base = water.through(hsv_to_bgr(hue, sat, val), z, yy);
  const cv::Vec3d shade = water.through(hsv_to_bgr(hue, sat, val * 0.6), z, yy);
  const double size = r.uniform(0.08, 0.35) * s;
  const double angle = r.uniform(0, 180);
  switch (kind) {
    case 0: {  // a lump
      std::vector<cv::Point> poly;
      const int k = 9;
      for (int i = 0; i < k; ++i) {
        const double a = 2.0 * kPi * i / k, rr = size * r.uniform(0.6, 1.0);
        poly.push_back(fixed_point(x + rr * std::cos(a), y + 0.7 * rr * std::sin(a)));
      }
      cv::fillPoly(*out, std::vector<std::vector<cv::Point>>{poly}, scalar(base), cv::LINE_AA, 4);
      cv::ellipse(*out, fixed_point(x, y + 0.25 * size), cv::Size(static_cast<int>(0.6 * size * 16), static_cast<int>(0.3 * size * 16)),
                  0, 0, 360, scalar(shade), cv::FILLED, cv::LINE_AA, 4);
      break;
    }
    case 1:  // a float
      cv::ellipse(*out, fixed_point(x, y), cv::Size(static_cast<int>(0.5 * size * 16), static_cast<int>(0.5 * size * 16)), 0, 0, 360,
                  scalar(base), cv::FILLED, cv::LINE_AA, 4);
      cv::ellipse(*out, fixed_point(x + 0.1 * size, y + 0.12 * size), cv::Size(static_cast<int>(0.38 * size * 16), static_cast<int>(0.34 * size * 16)), 0,
                  0, 360, scalar(0.5 * (base + shade)), cv::FILLED, cv::LINE_AA, 4);
      break;
    case 2: {  // a fish
      const double ca = std::cos(rad(angle)), sa = std::sin(rad(angle));
      cv::ellipse(*out, fixed_point(x, y), cv::Size(static_cast<int>(0.5 * size * 16), static_cast<int>(0.2 * size * 16)), angle, 0, 360,
                  scalar(base), cv::FILLED, cv::LINE_AA, 4);
      const cv::Point2d tail(x - 0.5 * size * ca, y - 0.5 * size * sa);
      std::vector<cv::Point> fin{fixed_point(tail.x, tail.y),
                                 fixed_point(tail.x - 0.25 * size * ca - 0.15 * size * sa, tail.y - 0.25 * size * sa + 0.15 * size * ca),
                                 fixed_point(tail.x - 0.25 * size * ca + 0.15 * size * sa, tail.y - 0.25 * size * sa - 0.15 * size * ca)};
      cv::fillPoly(*out, std::vector<std::vector<cv::Point>>{fin}, scalar(shade), cv::LINE_AA, 4);
      break;
    }
    default: {  // a rope
      const double ca = std::cos(rad(angle)), sa = std::sin(rad(angle));
      const double len = 2.5 * size;
      cv::line(*out, fixed_point(x - len * ca, y - len * sa), fixed_point(x + len * ca, y + len * sa), scalar(base),
               std::max(1, static_cast<int>(0.12 * size)), cv::LINE_AA, 4);
      break;
    }
  }
}

// A bubble: a thin bright rim, a faint body and a highlight.
void draw_bubble(double cx, double cy, double radius, double strength, cv::Mat3b* out) {
  const int x0 = std::max(0, static_cast<int>(cx - radius - 1)), x1 = std::min(out->cols - 1, static_cast<int>(cx + radius + 1));
  const int y0 = std::max(0, static_cast<int>(cy - radius - 1)), y1 = std::min(out->rows - 1, static_cast<int>(cy + radius + 1));
  static const cv::Vec3d kWhite(235.0, 240.0, 240.0);
  const double inv = 1.0 / radius;
  for (int y = y0; y <= y1; ++y) {
    cv::Vec3b* row = out->ptr<cv::Vec3b>(y);
    for (int x = x0; x <= x1; ++x) {
      const double dx = (x + 0.5 - cx) * inv, dy = (y + 0.5 - cy) * inv;
      const double d = std::sqrt(dx * dx + dy * dy);
      if (d >= 1.0) continue;
      const double edge = std::clamp((1.0 - d) * radius, 0.0, 1.0);  // antialiasing
      const double rim = d > 0.72 ? (d - 0.72) / 0.28 : 0.0;
      const double hx = dx + 0.38, hy = dy + 0.38;
      const double glint = std::max(0.0, 1.0 - (hx * hx + hy * hy) * 12.0);
      const double a = std::min(1.0, (0.12 + 0.7 * rim * rim + glint) * strength) * edge;
      blend_px(row[x], kWhite, a);
    }
  }
}

// A suspended speck of backscatter: a small soft bright dot.
void draw_speck(double cx, double cy, double radius, double a, const cv::Vec3d& c, cv::Mat3b* out) {
  const int x0 = std::max(0, static_cast<int>(cx - radius - 1)), x1 = std::min(out->cols - 1, static_cast<int>(cx + radius + 1));
  const int y0 = std::max(0, static_cast<int>(cy - radius - 1)), y1 = std::min(out->rows - 1, static_cast<int>(cy + radius + 1));
  for (int y = y0; y <= y1; ++y) {
    cv::Vec3b* row = out->ptr<cv::Vec3b>(y);
    for (int x = x0; x <= x1; ++x) {
      const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
      const double f = 1.0 - (dx * dx + dy * dy) / (radius * radius + 0.25);
      if (f > 0.0) blend_px(row[x], c, a * f);
    }
  }
}

// The white of a bubble curtain over `area`: opaque `a` at the middle,
// fading smoothly to nothing at its edges, mottled by the caustic texture.
void draw_froth(const cv::Rect2d& area, double a, const SceneRenderer::Textures& tx, cv::Mat3b* out) {
  const cv::Rect r = cv::Rect(area) & cv::Rect(0, 0, out->cols, out->rows);
  const double cx = area.x + 0.5 * area.width, cy = area.y + 0.5 * area.height;
  const double ihw = 2.0 / area.width, ihh = 2.0 / area.height;
  static const cv::Vec3d kFroth(225.0, 230.0, 228.0);
  for (int y = r.y; y < r.y + r.height; ++y) {
    const double v = (y + 0.5 - cy) * ihh;
    const double by = std::max(0.0, 1.0 - v * v);
    cv::Vec3b* row = out->ptr<cv::Vec3b>(y);
    const uchar* mottle = tx.caustics.ptr<uchar>(y % kCausticPeriod);
    for (int x = r.x; x < r.x + r.width; ++x) {
      const double u = (x + 0.5 - cx) * ihw;
      const double bx = std::max(0.0, 1.0 - u * u);
      const double alpha = a * std::min(1.0, 1.6 * bx * by) * (0.75 + 0.25 * mottle[3 * (x % kCausticPeriod)] / 255.0);
      if (alpha > 0.004) blend_px(row[x], kFroth, alpha);
    }
  }
}

// --- the hand: shaded per pixel from the rasterizer's normals ---

struct HandShading {
  cv::Vec3d glove;   // albedo [DN]
  cv::Vec3d suit;    // the sleeve's albedo [DN]
  cv::Vec3f light;   // unit vector towards the light (camera frame)
  cv::Vec3f half;    // Blinn's half vector with the view direction
  float key = 1.4f, ambient = 0.4f, specular = 0.15f, fabric = 0.08f, caustics = 0.0f;
  float spec_lut[257];
};

void composite_hand(const SceneRenderer::Textures& tx, const HandBuffers& hb, const HandShading& sh,
                    const Water& water, double z0, int fab_x, int fab_y, int caus_x, int caus_y,
                    cv::Mat3b* out) {
  const cv::Rect r = hb.drawn & cv::Rect(0, 0, out->cols, out->rows);
  if (r.empty()) return;
  const cv::Vec3d t0 = water.transmission(z0);
  float tz[3], dtz[3], veil[3];
  for (int c = 0; c < 3; ++c) {
    tz[c] = static_cast<float>(t0[c]);
    dtz[c] = static_cast<float>(-water.beta[c] * t0[c]);  // d t / d z at z0
    veil[c] = static_cast<float>(water.veil[c]);
  }
  const float lx = sh.light[0], ly = sh.light[1], lz = sh.light[2];
  const float hx = sh.half[0], hy = sh.half[1], hz = sh.half[2];
  const float wrap = 0.25f, amb = sh.ambient;
  for (int y = r.y; y < r.y + r.height; ++y) {
    const uchar* part = hb.part.ptr<uchar>(y);
    const cv::Vec3f* nrm = hb.normal.ptr<cv::Vec3f>(y);
    const float* depth = hb.depth.ptr<float>(y);
    const uchar* fab = tx.fabric.ptr<uchar>((y + fab_y) & 63);
    const uchar* caus = tx.caustics.ptr<uchar>(y % out->rows + caus_y);
    cv::Vec3b* dst = out->ptr<cv::Vec3b>(y);
    const float light = static_cast<float>(water.light(y));
    for (int x = r.x; x < r.x + r.width; ++x) {
      const uchar pt = part[x];
      if (pt == 0) continue;
      const cv::Vec3f n = nrm[x];
      const float ndl = n[0] * lx + n[1] * ly + n[2] * lz;
      const float diffuse = std::max(0.0f, (ndl + wrap) * (1.0f / (1.0f + wrap)));
      const float lit = sh.key * (amb + (1.0f - amb) * diffuse);
      float spec = 0.0f;
      if (ndl > 0.0f) {
        const float ndh = std::clamp(n[0] * hx + n[1] * hy + n[2] * hz, 0.0f, 1.0f);
        spec = sh.spec_lut[static_cast<int>(ndh * 256.0f)];
      }
      const float up = std::max(0.0f, -n[1]);  // caustics fall on upward faces
      const float cl = sh.caustics * up * caus[3 * (x + caus_x)];
      const float dz = depth[x] - static_cast<float>(z0);
      float albedo[3];
      float sp;
      if (pt == 1) {
        const float g = fab[(x + fab_x) & 63] * (1.0f / 128.0f);
        const float k = 1.0f + sh.fabric * (g - 1.0f) * 4.0f;
        for (int c = 0; c < 3; ++c) albedo[c] = static_cast<float>(sh.glove[c]) * k;
        sp = sh.specular;
      } else {
        for (int c = 0; c < 3; ++c) albedo[c] = static_cast<float>(sh.suit[c]);
        sp = sh.specular * 0.6f;
      }
      for (int c = 0; c < 3; ++c) {
        const float t = std::clamp(tz[c] + dtz[c] * dz, 0.0f, 1.0f);
        const float J = albedo[c] * lit + 255.0f * sp * spec + cl;
        const float v = light * (J * t + veil[c] * (1.0f - t));
        dst[x][c] = static_cast<uchar>(std::clamp(v + 0.5f, 0.0f, 255.0f));
      }
    }
  }
  // Soften the rasterizer's hard edges (a real lens is not that sharp).
  const cv::Rect soft = (r + cv::Size(4, 4) - cv::Point(2, 2)) & cv::Rect(0, 0, out->cols, out->rows);
  cv::Mat roi = (*out)(soft);
  cv::GaussianBlur(roi, roi, cv::Size(3, 3), 0.6, 0.6, cv::BORDER_REPLICATE);
}

// Motion blur of the hand's region along a direction: the mean of n
// shifted copies (a line kernel), kept only where the hand smears.
void motion_blur(const FrameParams& p, const cv::Rect& drawn, FrameScratch::Work* w, cv::Mat3b* out) {
  const double len = p.blur_px;
  const int n = std::clamp(static_cast<int>(std::lround(len)), 2, 64);
  const double ca = std::cos(rad(p.blur_angle_deg)), sa = std::sin(rad(p.blur_angle_deg));
  const int m = n / 2 + 2;
  const cv::Rect frame(0, 0, out->cols, out->rows);
  const cv::Rect roi = (drawn + cv::Size(2 * m, 2 * m) - cv::Point(m, m)) & frame;
  if (roi.empty()) return;
  // Source with a margin of m on each side, edges replicated.
  cv::copyMakeBorder((*out)(roi), w->roi, m, m, m, m, cv::BORDER_REPLICATE);
  w->accumulate.create(roi.height, roi.width);
  w->accumulate.setTo(cv::Scalar::all(0));
  for (int k = 0; k < n; ++k) {
    const double s = (k - (n - 1) * 0.5) * len / n;
    const int dx = static_cast<int>(std::lround(s * ca)), dy = static_cast<int>(std::lround(s * sa));
    for (int y = 0; y < roi.height; ++y) {
      const uchar* src = w->roi.ptr<uchar>(y + m + dy) + 3 * (m + dx);
      ushort* acc = w->accumulate.ptr<ushort>(y);
      for (int i = 0; i < 3 * roi.width; ++i) acc[i] = static_cast<ushort>(acc[i] + src[i]);
    }
  }
  for (int y = 0; y < roi.height; ++y) {
    const ushort* acc = w->accumulate.ptr<ushort>(y);
    uchar* dst = out->ptr<uchar>(roi.y + y) + 3 * roi.x;
    for (int i = 0; i < 3 * roi.width; ++i) dst[i] = static_cast<uchar>((acc[i] + n / 2) / n);
  }
}

void sensor_noise(const SceneRenderer::Textures& tx, const FrameParams& p, cv::Mat3b* out) {
  Rng r(p.noise_seed);
  const int ox = static_cast<int>(r.uniform_int(0, kNoisePad - 1)), oy = static_cast<int>(r.uniform_int(0, kNoisePad - 1));
  const std::int32_t s = static_cast<std::int32_t>(std::lround(p.noise_sigma * 4096.0 / kNoiseScale));
  const int n = 3 * out->cols;
  for (int y = 0; y < out->rows; ++y) {
    const short* nz = tx.noise.ptr<short>(y + oy) + 3 * ox;
    uchar* dst = out->ptr<uchar>(y);
    for (int i = 0; i < n; ++i) {
      const std::int32_t v = dst[i] + ((nz[i] * s + 2048) >> 12);
      dst[i] = static_cast<uchar>(v < 0 ? 0 : (v > 255 ? 255 : v));
    }
  }
}

const HandShape& relaxed_hand() {
  // A loosely curled hand, half-way between open and fist: where a diver's
  // hand passes when it re-forms the same sign.
  static const HandShape kRelaxed = [] {
    HandShape s;
    for (int f = kIndex; f < kFingerCount; ++f) s.flex[f] = {40.0, 50.0, 25.0};
    s.flex[kThumb] = {15.0, 20.0, 15.0};
    s.thumb_opposition = 30.0;
    return s;
  }();
  return kRelaxed;
}

double clamp_range(double v, JointRange r) { return std::clamp(v, r.lo, r.hi); }

}  // namespace

FrameScratch::FrameScratch() : work(std::make_unique<Work>()) {}
FrameScratch::~FrameScratch() = default;
FrameScratch::FrameScratch(FrameScratch&&) noexcept = default;
FrameScratch& FrameScratch::operator=(FrameScratch&&) noexcept = default;

SceneRenderer::SceneRenderer(const SynthConfig& config)
    : config_(config), textures_(std::make_unique<Textures>()) {
  config_.width = std::max(16, config_.width);
  config_.height = std::max(16, config_.height);
  config_.background_variants = std::max(1, config_.background_variants);
  build_textures(config_, textures_.get());
}

SceneRenderer::~SceneRenderer() = default;

const SynthConfig& SceneRenderer::config() const { return config_; }

HandPose SceneRenderer::hand_pose(const FrameParams& p, HandGeometry* geometry) const {
  const auto& table = gesture_table();
  const int n = static_cast<int>(table.size());
  const GestureDef& a = table[static_cast<std::size_t>(std::clamp(p.gesture, 0, n - 1))];
  const GestureDef& b = p.gesture_to >= 0 ? table[static_cast<std::size_t>(std::clamp(p.gesture_to, 0, n - 1))] : a;
  HandPose pose;
  pose.shape = blend(a.shape, b.shape, p.blend);
  pose.wrist = blend(a.wrist, b.wrist, p.blend);
  if (p.relax > 0.0) pose.shape = blend(pose.shape, relaxed_hand(), p.relax);
  if (p.jitter_deg > 0.0) {
    Rng r(hash_words(p.scene_seed, 5));
    HandShape& s = pose.shape;
    for (int f = 0; f < kFingerCount; ++f) {
      for (int j = 0; j < 3; ++j) {
        const JointRange range = f == kThumb ? kThumbFlexRange[j] : kFingerFlexRange[j];
        s.flex[f][j] = clamp_range(s.flex[f][j] + r.normal(0.0, p.jitter_deg), range);
      }
      const JointRange spread = f == kThumb ? kThumbSpreadRange : kFingerSpreadRange;
      s.spread[f] = clamp_range(s.spread[f] + r.normal(0.0, 0.5 * p.jitter_deg), spread);
    }
    s.thumb_opposition = clamp_range(s.thumb_opposition + r.normal(0.0, p.jitter_deg), kThumbOppositionRange);
  }
  pose.wrist.yaw += p.in_plane_deg;
  pose.wrist.roll += p.roll_deg;
  pose.wrist.pitch += p.pitch_deg;

  HandGeometry g = scaled_hand(adult_hand(), p.hand_scale, p.girth_scale);
  for (int f = 0; f < kFingerCount; ++f)
    for (double& l : g.segment_length[static_cast<std::size_t>(f)]) l *= p.finger_scale;
  if (geometry != nullptr) *geometry = g;

  // Distance from the share of the frame a canonical hand (wrist to middle
  // fingertip) would cover.
  const Camera cam = config_.camera();
  double hand_length = g.palm_length + g.finger_radius[kMiddle];
  for (double l : g.segment_length[kMiddle]) hand_length += l;
  const double z = cam.fy * hand_length / (std::max(0.02, p.share) * cam.height);
  pose.wrist_position = Eigen::Vector3d(0.0, 0.0, z);

  // Place the posed hand's projected box (its joints, padded by a finger's
  // radius) at the drawn position. Two rounds: projection is not linear.
  for (int round = 0; round < 2; ++round) {
    const HandSkeleton sk = forward_kinematics(g, pose);
    double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9, zsum = 0.0;
    int count = 0;
    auto add = [&](const Eigen::Vector3d& q) {
      const double zz = std::max(0.05, q.z());
      const double u = cam.fx * q.x() / zz + cam.cx, v = cam.fy * q.y() / zz + cam.cy;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
      zsum += zz;
      ++count;
    };
    add(sk.wrist);
    for (const auto& finger : sk.joints)
      for (const auto& q : finger) add(q);
    const double zc = zsum / count;
    const double pad = cam.fx * g.finger_radius[kMiddle] / zc;
    const double half_w = 0.5 * (u1 - u0) + pad, half_h = 0.5 * (v1 - v0) + pad;
    auto target = [](double size, double half, double pos) {
      const double room = std::max(0.0, 0.5 * size - half);
      const double sign = pos < 0.0 ? -1.0 : 1.0, mag = std::abs(pos);
      // Past ±1 the hand walks out of the frame: at ±2 it has just left.
      const double offset = mag <= 1.0 ? mag * room : room + (mag - 1.0) * 2.0 * half;
      return 0.5 * size + sign * offset;
    };
    const double du = target(cam.width, half_w, p.pos_x) - 0.5 * (u0 + u1);
    const double dv = target(cam.height, half_h, p.pos_y) - 0.5 * (v0 + v1);
    pose.wrist_position.x() += du * zc / cam.fx;
    pose.wrist_position.y() += dv * zc / cam.fy;
  }
  return pose;
}

Status SceneRenderer::render(const FrameParams& p, FrameScratch* scratch, cv::Mat3b* out) const {
  const int gestures = static_cast<int>(gesture_table().size());
  if (p.gesture < 0 || p.gesture >= gestures) {
    return Error{"render: gesture index " + std::to_string(p.gesture) + " out of range [0, " +
                 std::to_string(gestures) + ")"};
  }
  if (p.gesture_to >= gestures) {
    return Error{"render: gesture_to index " + std::to_string(p.gesture_to) + " out of range"};
  }
  const auto& variants = textures_->backgrounds[static_cast<std::size_t>(p.background)];
  if (p.background_variant < 0 || p.background_variant >= static_cast<int>(variants.size())) {
    return Error{"render: background_variant " + std::to_string(p.background_variant) +
                 " out of range [0, " + std::to_string(variants.size()) + ")"};
  }
  const SynthConfig& c = config_;
  const Camera cam = c.camera();
  FrameScratch::Work* w = scratch->work.get();
  out->create(c.height, c.width);
  const Water water = make_water(p, c);

  // 1. The background through the water.
  water_pass(*textures_, variants[static_cast<std::size_t>(p.background_variant)], p, water, w, out);

  // 2. The hand's geometry (needed first: the suit sits behind it).
  HandGeometry geometry;
  const HandPose pose = hand_pose(p, &geometry);
  HandBuffers& hb = scratch->hand;
  if (p.visible) {
    render_hand(geometry, pose, cam, &hb);
  } else if (hb.part.rows != c.height || hb.part.cols != c.width) {
    render_hand(geometry, pose, cam, &hb);  // allocates the buffers
  }
  const bool hand_drawn = p.visible;
  if (!hand_drawn) {
    // Clear what a previous frame drew (the rasterizer clears only `drawn`).
    HandPose away = pose;
    away.wrist_position = Eigen::Vector3d(0.0, 0.0, -10.0);  // behind the camera: nothing drawn
    render_hand(geometry, away, cam, &hb);
  }
  const double z = pose.wrist_position.z();
  const cv::Point2d wrist_px(cam.fx * pose.wrist_position.x() / z + cam.cx,
                             cam.fy * pose.wrist_position.y() / z + cam.cy);
  const double px_per_m = cam.fx;  // at 1 m

  // 3. Behind the hand: distractors, the suit, the other arm.
  Rng dr(hash_words(p.scene_seed, 20));
  for (int i = 0; i < p.distractors; ++i) draw_distractor(water, p, px_per_m, dr, out);
  // The body stays when the hand leaves the frame: anchor it where the hand
  // would be at the frame's edge.
  cv::Point2d body_px = wrist_px;
  if (p.suit || p.other_arm) {
    if (std::abs(p.pos_x) > 1.0 || std::abs(p.pos_y) > 1.0) {
      FrameParams q = p;
      q.pos_x = std::clamp(q.pos_x, -1.0, 1.0);
      q.pos_y = std::clamp(q.pos_y, -1.0, 1.0);
      const Eigen::Vector3d wq = hand_pose(q, nullptr).wrist_position;
      body_px = cv::Point2d(cam.fx * wq.x() / wq.z() + cam.cx, cam.fy * wq.y() / wq.z() + cam.cy);
    }
  }
  Rng sr(hash_words(p.scene_seed, 21));
  if (p.suit) draw_suit(water, body_px, px_per_m / z, z, sr, out);
  if (p.other_arm) draw_other_arm(water, body_px, px_per_m / z, z, sr, out);

  // 4. The glove and sleeve, shaded.
  if (hand_drawn) {
    HandShading sh;
    sh.glove = hsv_to_bgr(p.glove_h, p.glove_s, p.glove_v);
    sh.suit = cv::Vec3d(30, 26, 24);
    const double az = rad(p.light_azimuth_deg), el = rad(p.light_elevation_deg);
    const cv::Vec3d L(std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el), -std::sin(el));
    cv::Vec3d Hv = L + cv::Vec3d(0, 0, -1);
    Hv /= cv::norm(Hv);
    sh.light = cv::Vec3f(static_cast<float>(L[0]), static_cast<float>(L[1]), static_cast<float>(L[2]));
    sh.half = cv::Vec3f(static_cast<float>(Hv[0]), static_cast<float>(Hv[1]), static_cast<float>(Hv[2]));
    sh.key = static_cast<float>(p.key_light);
    sh.ambient = static_cast<float>(p.ambient);
    sh.specular = static_cast<float>(p.specular);
    sh.fabric = static_cast<float>(p.fabric);
    sh.caustics = static_cast<float>(0.6 * p.caustics);
    for (int i = 0; i <= 256; ++i) sh.spec_lut[i] = static_cast<float>(std::pow(i / 256.0, 28.0));
    // The knit follows the hand; caustics stay in the water.
    const int fab_x = static_cast<int>(std::lround(-wrist_px.x)) & 63;
    const int fab_y = static_cast<int>(std::lround(-wrist_px.y)) & 63;
    const int caus_x = static_cast<int>(p.scene_seed % kCausticPeriod);
    const int caus_y = static_cast<int>((p.scene_seed >> 12) % kCausticPeriod);
    composite_hand(*textures_, hb, sh, water, z, fab_x, fab_y, caus_x, caus_y, out);
  }

  // 5. In front: specks of backscatter, bubbles, a bubble curtain.
  const double scale = c.width / 640.0;
  Rng br(hash_words(p.scene_seed, 22));
  const double W = c.width, H = c.height;
  for (int i = 0; i < p.particles; ++i) {
    // Specks drift slowly; in a video they move with time.
    const double x = std::fmod(br.uniform(0, W) + p.time_s * br.uniform(-6, 6) * scale + 100 * W, W);
    const double y = std::fmod(br.uniform(0, H) + p.time_s * br.uniform(-4, 8) * scale + 100 * H, H);
    const double radius = br.uniform(0.6, 1.8) * scale;
    const double a = br.uniform(0.25, 0.8);
    const cv::Vec3d col = water.veil * 0.6 + cv::Vec3d(120, 120, 110);
    draw_speck(x, y, std::max(0.6, radius), a, col, out);
  }
  auto rising_bubble = [&](Rng& r, const cv::Rect2d& area, double rmin, double rmax, double strength) {
    const double radius = r.uniform(rmin, rmax) * scale;
    const double speed = r.uniform(0.25, 0.6) * H;  // [px/s]
    const double span = area.height + 2.0 * radius;
    const double y = area.y + area.height + radius - std::fmod(r.uniform(0, span) + speed * p.time_s, span);
    const double x = area.x + r.uniform(0, area.width) + 3.0 * scale * std::sin(6.0 * p.time_s + r.uniform(0, 6.3));
    draw_bubble(x, y, radius, strength, out);
  };
  for (int i = 0; i < p.bubbles; ++i) rising_bubble(br, cv::Rect2d(0, 0, W, H), 2.0, 12.0, 1.0);
  if (p.curtain > 0.0) {
    // A sheet of bubbles over the hand's region, and the white of the froth.
    const cv::Rect area0 = hb.box.empty() ? cv::Rect(static_cast<int>(wrist_px.x) - 40, static_cast<int>(wrist_px.y) - 100, 80, 100)
                                          : hb.box;
    const cv::Rect2d area(area0.x - 0.5 * area0.width, area0.y - 0.35 * area0.height, 2.0 * area0.width,
                          1.7 * area0.height);
    draw_froth(area, std::min(0.85, 0.75 * p.curtain), *textures_, out);
    // Bubbles, denser towards the middle of the sheet.
    const int count = static_cast<int>(p.curtain * area.width * area.height / (90.0 * scale * scale));
    Rng cr(hash_words(p.scene_seed, 23));
    for (int i = 0; i < count; ++i) {
      const double u = 0.5 * (cr.uniform() + cr.uniform());
      const cv::Rect2d column(area.x + u * area.width, area.y, 1.0, area.height);
      rising_bubble(cr, column, 2.0, 8.0, 1.2);
    }
  }

  // 6. The camera: motion blur, sensor noise, compression.
  if (hand_drawn && p.blur_px >= 1.5) motion_blur(p, hb.drawn, w, out);
  if (p.noise_sigma > 0.0) sensor_noise(*textures_, p, out);
  if (p.jpeg_quality > 0) {
    try {
      cv::imencode(".jpg", *out, w->jpeg, {cv::IMWRITE_JPEG_QUALITY, p.jpeg_quality});
      cv::imdecode(w->jpeg, cv::IMREAD_COLOR, &w->decoded);
      if (w->decoded.size() == out->size()) w->decoded.copyTo(*out);
    } catch (const cv::Exception& e) {
      return Error{std::string("render: JPEG round trip failed: ") + e.what()};
    }
  }
  return Status::Ok();
}

}  // namespace afeis::synth
