// The hand rasterizer: exact ray casts against capsules and rounded slabs
// (a slab = its near face + a capsule per edge), visiting only the pixels
// inside each primitive's projected outline (a conservative 2D stadium per
// capsule, the projected polygon per face), near primitives first, depth-
// tested per pixel; capsules four pixels at a time where SSE2 is available.
// A primitive that reaches the camera plane (z <= kNear) is tested at every
// pixel (slow, but only when the hand touches the lens).
#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "afeis/synth/hand_render.hpp"
#include "hand_model.hpp"

namespace afeis::synth {

namespace {

using detail::Capsule;
using detail::Slab;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNear = 1e-3f;  // [m]

// Image-plane rays: pixel (u, v) looks along d = (x, y, 1) with
// x = (u - cx) / fx, y = (v - cy) / fy; a hit at ray parameter t is at
// camera depth z = t.
struct Rays {
  float fx, fy, cx, cy, ifx, ify;
  int width, height;
  explicit Rays(const Camera& c)
      : fx(static_cast<float>(c.fx)), fy(static_cast<float>(c.fy)), cx(static_cast<float>(c.cx)),
        cy(static_cast<float>(c.cy)), ifx(1.0f / fx), ify(1.0f / fy), width(c.width),
        height(c.height) {}
};

// Where the buffers are written and what has been written.
struct Target {
  HandBuffers* out;
  bool glove_overwritten = false;  // the sleeve hid a pixel drawn as glove
  int u0 = std::numeric_limits<int>::max(), v0 = std::numeric_limits<int>::max(), u1 = -1, v1 = -1;
  int gu0 = std::numeric_limits<int>::max(), gv0 = std::numeric_limits<int>::max(), gu1 = -1,
      gv1 = -1;
  void row_written(int v, int first, int last, bool glove) {
    u0 = std::min(u0, first), u1 = std::max(u1, last), v0 = std::min(v0, v), v1 = std::max(v1, v);
    if (glove) {
      gu0 = std::min(gu0, first), gu1 = std::max(gu1, last);
      gv0 = std::min(gv0, v), gv1 = std::max(gv1, v);
    }
  }
};

// A capsule set up for rays from the origin (iq's ray-capsule intersection
// with ro = 0 and an unnormalised direction).
struct CapsuleRay {
  float ax, ay, az, bx, by, bz, bax, bay, baz;
  float baba, inv_baba, baoa, c, aa_c, bb_c, inv_r;

  void init(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float r) {
    ax = a.x(), ay = a.y(), az = a.z(), bx = b.x(), by = b.y(), bz = b.z();
    const Eigen::Vector3d ad = a.cast<double>(), bd = b.cast<double>(), ba = bd - ad;
    bax = static_cast<float>(ba.x()), bay = static_cast<float>(ba.y()), baz = static_cast<float>(ba.z());
    const double bb = std::max(ba.squaredNorm(), 1e-12), bo = -ba.dot(ad), rr = double(r) * r;
    baba = static_cast<float>(bb);
    inv_baba = static_cast<float>(1.0 / bb);
    baoa = static_cast<float>(bo);
    c = static_cast<float>(bb * ad.squaredNorm() - bo * bo - rr * bb);
    aa_c = static_cast<float>(ad.squaredNorm() - rr);
    bb_c = static_cast<float>(bd.squaredNorm() - rr);
    inv_r = 1.0f / r;
  }

  // The ray parameter of the first hit along (x, y, 1) (dd = x² + y² + 1),
  // or a negative value; *axial is the hit's position along the axis
  // (0 at a, 1 at b), which gives the normal.
  float hit(float x, float y, float dd, float* axial) const {
    const float bard = bax * x + bay * y + baz;
    const float ad = ax * x + ay * y + az;
    const float qa = baba * dd - bard * bard;
    const float qb = -baba * ad - baoa * bard;
    const float h = qb * qb - qa * c;
    if (h < 0.0f) return -1.0f;
    bool at_b;
    if (qa > 1e-6f * baba * dd) {
      const float t = (-qb - std::sqrt(h)) / qa;
      const float yy = baoa + t * bard;
      if (yy > 0.0f && yy < baba) {
        *axial = yy * inv_baba;
        return t;
      }
      at_b = yy > 0.0f;
    } else {  // looking along the axis: the nearer end cap
      at_b = bx * x + by * y + bz < ad;
    }
    const float pd = at_b ? bx * x + by * y + bz : ad;
    const float hs = pd * pd - dd * (at_b ? bb_c : aa_c);
    if (hs < 0.0f) return -1.0f;
    *axial = at_b ? 1.0f : 0.0f;
    return (pd - std::sqrt(hs)) / dd;
  }

  // The outward unit normal at ray parameter t along (x, y, 1). At grazing
  // hits t is off by a few ppm and (p - axis) / r by up to ~1e-3 in length:
  // one Newton step towards unit length (1 / sqrt(s) ~ (3 - s) / 2 near 1)
  // fixes that without a square root.
  cv::Vec3f normal(float x, float y, float t, float axial) const {
    const float nx = (t * x - ax - bax * axial) * inv_r, ny = (t * y - ay - bay * axial) * inv_r,
                nz = (t - az - baz * axial) * inv_r;
    const float k = 1.5f - 0.5f * (nx * nx + ny * ny + nz * nz);
    return cv::Vec3f(nx * k, ny * k, nz * k);
  }
};

// A disc in the image that contains the projection of a sphere.
struct Disc {
  float u, v, r;
};

// The projection of sphere (c, r) lies within `disc` (the outward radial
// extent of its projected ellipse is the farthest from the projected
// centre); false when the sphere reaches the camera plane or beyond ~85°.
bool bound_sphere(const Eigen::Vector3f& c, float r, const Rays& rays, Disc* disc) {
  if (c.z() - r <= kNear) return false;
  const float dist = c.norm();
  const float theta = std::acos(std::min(1.0f, c.z() / dist));
  const float delta = std::asin(std::min(1.0f, r / dist));
  if (theta + delta > 1.48f) return false;
  disc->u = rays.fx * c.x() / c.z() + rays.cx;
  disc->v = rays.fy * c.y() / c.z() + rays.cy;
  disc->r = std::max(rays.fx, rays.fy) * (std::tan(theta + delta) - std::tan(theta));
  return true;
}

// The set of image points within distance r of segment p0-p1.
struct Stadium {
  float x0, y0, x1, y1, r;
  float ux, uy, len;
  Stadium(const Disc& a, const Disc& b, float radius)
      : x0(a.u), y0(a.v), x1(b.u), y1(b.v), r(radius) {
    const float dx = x1 - x0, dy = y1 - y0;
    len = std::sqrt(dx * dx + dy * dy);
    ux = len > 1e-6f ? dx / len : 1.0f;
    uy = len > 1e-6f ? dy / len : 0.0f;
  }
  // Widens [*lo, *hi] by the stadium's intersection with image row y.
  void row(float y, float* lo, float* hi) const {
    const float r2 = r * r;
    for (int e = 0; e < 2; ++e) {
      const float ex = e ? x1 : x0, ey = e ? y1 : y0, dy = y - ey;
      if (dy * dy <= r2) {
        const float w = std::sqrt(r2 - dy * dy);
        *lo = std::min(*lo, ex - w), *hi = std::max(*hi, ex + w);
      }
    }
    // The band: 0 <= along <= len and |across| <= r, both linear in x.
    float blo = -kInf, bhi = kInf;
    auto clip = [&](float a, float b, float mn, float mx) {  // mn <= a x + b <= mx
      if (std::fabs(a) < 1e-9f) {
        if (b < mn || b > mx) blo = kInf, bhi = -kInf;
        return;
      }
      float p = (mn - b) / a, q = (mx - b) / a;
      if (p > q) std::swap(p, q);
      blo = std::max(blo, p), bhi = std::min(bhi, q);
    };
    const float ry = y - y0;
    clip(ux, uy * ry - ux * x0, 0.0f, len);
    clip(-uy, ux * ry + uy * x0, -r, r);
    if (blo <= bhi) *lo = std::min(*lo, blo), *hi = std::max(*hi, bhi);
  }
};

// Converts a row's [lo, hi] into pixel columns inside the image.
bool columns(float lo, float hi, int width, int* u0, int* u1) {
  if (!(lo <= hi)) return false;
  *u0 = std::max(0, static_cast<int>(std::ceil(lo)));
  *u1 = std::min(width - 1, static_cast<int>(std::floor(hi)));
  return *u0 <= *u1;
}

void rows(float top, float bottom, int height, int* v0, int* v1) {
  *v0 = std::max(0, static_cast<int>(std::ceil(top)));
  *v1 = std::min(height - 1, static_cast<int>(std::floor(bottom)));
}

// One image row of the buffers.
struct Row {
  float* depth;
  cv::Vec3f* normal;
  std::uint8_t* part;
  Row(HandBuffers* out, int v)
      : depth(out->depth.ptr<float>(v)), normal(out->normal.ptr<cv::Vec3f>(v)),
        part(out->part.ptr<std::uint8_t>(v)) {}
};

// Depth-tests and writes one hit.
inline bool write(Target* tg, const Row& row, int u, float t, const cv::Vec3f& n, std::uint8_t part) {
  if (t <= kNear || t >= row.depth[u]) return false;
  row.depth[u] = t;
  row.normal[u] = n;
  if (row.part[u] == detail::kPartGlove && part != detail::kPartGlove) tg->glove_overwritten = true;
  row.part[u] = part;
  return true;
}

constexpr float kMargin = 1.08f;  // on projected radii: the sweep between the sampled spheres
constexpr float kPad = 1.0f;      // [px]

// The nearest depth any point of a primitive can have [m].
float nearest(const Capsule& c) { return std::min(c.a.z(), c.b.z()) - c.r; }
float nearest(const Slab& s) {
  float z = kInf;
  for (int i = 0; i < s.count; ++i) z = std::min(z, s.corner[i].z());
  return z - s.r;
}

// Each draw_* skips pixels that already hold something nearer than the
// primitive can be, so drawing near primitives first saves work.
void draw_capsule(const Capsule& cap, const Rays& rays, Target* tg) {
  if (std::max(cap.a.z(), cap.b.z()) + cap.r <= kNear) return;  // all behind the camera
  const float zmin = nearest(cap);
  CapsuleRay cr;
  cr.init(cap.a, cap.b, cap.r);
  Disc da, db, dm;
  const bool bounded = bound_sphere(cap.a, cap.r, rays, &da) && bound_sphere(cap.b, cap.r, rays, &db) &&
                       bound_sphere(0.5f * (cap.a + cap.b), cap.r, rays, &dm);
  const float radius = bounded ? kMargin * std::max({da.r, db.r, dm.r}) + kPad : 0.0f;
  int v0 = 0, v1 = rays.height - 1;
  if (bounded) rows(std::min(da.v, db.v) - radius, std::max(da.v, db.v) + radius, rays.height, &v0, &v1);
  const Stadium st = bounded ? Stadium(da, db, radius) : Stadium(Disc{0, 0, 0}, Disc{0, 0, 0}, 0);
  HandBuffers* out = tg->out;
  const bool glove = cap.part == detail::kPartGlove;
  for (int v = v0; v <= v1; ++v) {
    int u0 = 0, u1 = rays.width - 1;
    if (bounded) {
      float lo = kInf, hi = -kInf;
      st.row(static_cast<float>(v), &lo, &hi);
      if (!columns(lo, hi, rays.width, &u0, &u1)) continue;
    }
    const float y = (static_cast<float>(v) - rays.cy) * rays.ify;
    const float dd0 = y * y + 1.0f;
    const Row row(out, v);
    const float* depth_row = row.depth;
    int first = -1, last = -1;
    auto put = [&](int u, float x, float t, float axial) {
      if (write(tg, row, u, t, cr.normal(x, y, t, axial), cap.part)) {
        if (first < 0) first = u;
        last = u;
      }
    };
    int u = u0;
#if defined(__SSE2__)
    // Four pixels at a time, branch-free; the same arithmetic as hit().
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
    const __m128 lanes = _mm_set_ps(3.0f, 2.0f, 1.0f, 0.0f);
    const __m128 cx = _mm_set1_ps(rays.cx), ifx = _mm_set1_ps(rays.ifx), zmin4 = _mm_set1_ps(zmin);
    const __m128 near4 = _mm_set1_ps(kNear), dd04 = _mm_set1_ps(dd0);
    const __m128 bax = _mm_set1_ps(cr.bax), bard0 = _mm_set1_ps(cr.bay * y + cr.baz);
    const __m128 ax = _mm_set1_ps(cr.ax), ad0 = _mm_set1_ps(cr.ay * y + cr.az);
    const __m128 bx = _mm_set1_ps(cr.bx), bd0 = _mm_set1_ps(cr.by * y + cr.bz);
    const __m128 baba = _mm_set1_ps(cr.baba), nbaba = _mm_set1_ps(-cr.baba), baoa = _mm_set1_ps(cr.baoa);
    const __m128 c = _mm_set1_ps(cr.c), aa_c = _mm_set1_ps(cr.aa_c), bb_c = _mm_set1_ps(cr.bb_c);
    const __m128 inv_baba = _mm_set1_ps(cr.inv_baba), eps = _mm_set1_ps(1e-6f * cr.baba);
    alignas(16) float ts[4], axials[4];
    for (; u + 3 <= u1; u += 4) {
      const __m128 depth = _mm_loadu_ps(depth_row + u);
      const __m128 open = _mm_cmpgt_ps(depth, zmin4);  // not yet hidden by something nearer
      if (_mm_movemask_ps(open) == 0) continue;
      const __m128 x = _mm_mul_ps(_mm_sub_ps(_mm_add_ps(_mm_set1_ps(static_cast<float>(u)), lanes), cx), ifx);
      const __m128 bard = _mm_add_ps(_mm_mul_ps(bax, x), bard0);
      const __m128 ad = _mm_add_ps(_mm_mul_ps(ax, x), ad0);
      const __m128 bd = _mm_add_ps(_mm_mul_ps(bx, x), bd0);
      const __m128 dd = _mm_add_ps(_mm_mul_ps(x, x), dd04);
      const __m128 qa = _mm_sub_ps(_mm_mul_ps(baba, dd), _mm_mul_ps(bard, bard));
      const __m128 qb = _mm_sub_ps(_mm_mul_ps(nbaba, ad), _mm_mul_ps(baoa, bard));
      const __m128 h = _mm_sub_ps(_mm_mul_ps(qb, qb), _mm_mul_ps(qa, c));
      const __m128 cylinder = _mm_and_ps(open, _mm_cmpge_ps(h, zero));
      if (_mm_movemask_ps(cylinder) == 0) continue;
      const __m128 proper = _mm_cmpgt_ps(qa, _mm_mul_ps(eps, dd));  // not looking along the axis
      const __m128 safe_qa = _mm_or_ps(_mm_and_ps(proper, qa), _mm_andnot_ps(proper, one));
      const __m128 tb = _mm_div_ps(_mm_sub_ps(_mm_sub_ps(zero, qb), _mm_sqrt_ps(_mm_max_ps(h, zero))), safe_qa);
      const __m128 yy = _mm_add_ps(baoa, _mm_mul_ps(tb, bard));
      const __m128 body = _mm_and_ps(proper, _mm_and_ps(_mm_cmpgt_ps(yy, zero), _mm_cmplt_ps(yy, baba)));
      const __m128 at_b = _mm_or_ps(_mm_and_ps(proper, _mm_cmpgt_ps(yy, zero)),
                                    _mm_andnot_ps(proper, _mm_cmplt_ps(bd, ad)));
      const __m128 pd = _mm_or_ps(_mm_and_ps(at_b, bd), _mm_andnot_ps(at_b, ad));
      const __m128 cc = _mm_or_ps(_mm_and_ps(at_b, bb_c), _mm_andnot_ps(at_b, aa_c));
      const __m128 hs = _mm_sub_ps(_mm_mul_ps(pd, pd), _mm_mul_ps(dd, cc));
      const __m128 tc = _mm_div_ps(_mm_sub_ps(pd, _mm_sqrt_ps(_mm_max_ps(hs, zero))), dd);
      const __m128 cap_hit = _mm_andnot_ps(body, _mm_cmpge_ps(hs, zero));
      const __m128 t = _mm_or_ps(_mm_and_ps(body, tb), _mm_andnot_ps(body, tc));
      const __m128 good = _mm_and_ps(_mm_and_ps(cylinder, _mm_or_ps(body, cap_hit)),
                                     _mm_and_ps(_mm_cmpgt_ps(t, near4), _mm_cmplt_ps(t, depth)));
      const int mask = _mm_movemask_ps(good);
      if (mask == 0) continue;
      const __m128 axial = _mm_or_ps(_mm_and_ps(body, _mm_mul_ps(yy, inv_baba)),
                                     _mm_andnot_ps(body, _mm_and_ps(at_b, one)));
      _mm_store_ps(ts, t);
      _mm_store_ps(axials, axial);
      for (int k = 0; k < 4; ++k)
        if (mask & (1 << k)) put(u + k, (static_cast<float>(u + k) - rays.cx) * rays.ifx, ts[k], axials[k]);
    }
#endif
    for (; u <= u1; ++u) {
      if (depth_row[u] <= zmin) continue;
      const float x = (static_cast<float>(u) - rays.cx) * rays.ifx;
      float axial;
      const float t = cr.hit(x, y, x * x + dd0, &axial);
      if (t > 0.0f) put(u, x, t, axial);
    }
    if (first >= 0) tg->row_written(v, first, last, glove);
  }
}

// A rounded slab is the union of its near face (the polygon moved by r
// towards the camera) and its rim (a capsule along each edge): the face is
// drawn here, the rim as capsules, and the depth test makes the union.
void draw_face(const Slab& slab, const Rays& rays, Target* tg) {
  const auto& c = slab.corner;
  const int m = slab.count == 3 ? 3 : 4;
  Eigen::Vector3f n = m == 3 ? (c[1] - c[0]).cross(c[2] - c[0]) : (c[2] - c[0]).cross(c[3] - c[1]);
  if (n.squaredNorm() < 1e-14f) return;  // corners in a line: the rim is all there is
  n.normalize();
  if (n.dot(c[0]) > 0.0f) n = -n;                   // towards the camera
  if (-n.dot(c[0]) <= slab.r + kNear) return;        // the camera is level with it: no face in view
  const float k = n.dot(c[0]) + slab.r;              // the near face: n . p = k (< 0)
  std::array<Eigen::Vector3f, 4> inward;             // n x edge, pointing into the polygon
  std::array<float, 4> inward_k;
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (int i = 0; i < m; ++i) centre += c[i] / static_cast<float>(m);
  // The face's corners in the image; all in front of the camera, or every row.
  std::array<cv::Point2f, 4> q;
  bool bounded = true;
  float top = kInf, bottom = -kInf;
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector3f& p = c[i];
    inward[i] = n.cross(c[(i + 1) % m] - p);
    if (inward[i].dot(centre - p) < 0.0f) inward[i] = -inward[i];
    inward_k[i] = inward[i].dot(p);
    const Eigen::Vector3f f = p + slab.r * n;
    bounded = bounded && f.z() > kNear;
    if (!bounded) continue;
    q[i] = cv::Point2f(rays.fx * f.x() / f.z() + rays.cx, rays.fy * f.y() / f.z() + rays.cy);
    top = std::min(top, q[i].y), bottom = std::max(bottom, q[i].y);
  }
  int v0 = 0, v1 = rays.height - 1;
  if (bounded) rows(top - kPad, bottom + kPad, rays.height, &v0, &v1);
  const float zmin = nearest(slab);
  const cv::Vec3f normal(n.x(), n.y(), n.z());
  const bool glove = slab.part == detail::kPartGlove;
  for (int v = v0; v <= v1; ++v) {
    int u0 = 0, u1 = rays.width - 1;
    const float yv = static_cast<float>(v);
    if (bounded) {  // the projected face's crossing of the band of rows yv ± kPad
      float lo = kInf, hi = -kInf;
      for (int i = 0; i < m; ++i) {
        const cv::Point2f& p = q[i];
        const cv::Point2f& r = q[(i + 1) % m];
        const float ylo = std::max(std::min(p.y, r.y), yv - kPad), yhi = std::min(std::max(p.y, r.y), yv + kPad);
        if (ylo > yhi) continue;
        const float dy = r.y - p.y;
        for (const float ye : {ylo, yhi}) {
          const float x = std::fabs(dy) < 1e-6f ? p.x : p.x + (ye - p.y) / dy * (r.x - p.x);
          lo = std::min(lo, x), hi = std::max(hi, x);
        }
        if (std::fabs(dy) < 1e-6f) lo = std::min({lo, p.x, r.x}), hi = std::max({hi, p.x, r.x});
      }
      if (!columns(lo - kPad, hi + kPad, rays.width, &u0, &u1)) continue;
    }
    const float y = (yv - rays.cy) * rays.ify;
    const float nd0 = n.y() * y + n.z();
    std::array<float, 4> m0;
    for (int i = 0; i < m; ++i) m0[i] = inward[i].y() * y + inward[i].z();
    const Row row(tg->out, v);
    int first = -1, last = -1;
    for (int u = u0; u <= u1; ++u) {
      if (row.depth[u] <= zmin) continue;
      const float x = (static_cast<float>(u) - rays.cx) * rays.ifx;
      const float nd = n.x() * x + nd0;
      if (nd >= 0.0f) continue;
      const float t = k / nd;
      bool inside = true;
      for (int i = 0; i < m && inside; ++i) inside = t * (inward[i].x() * x + m0[i]) >= inward_k[i];
      if (inside && write(tg, row, u, t, normal, slab.part)) {
        if (first < 0) first = u;
        last = u;
      }
    }
    if (first >= 0) tg->row_written(v, first, last, glove);
  }
}

// Makes `out` the camera's size and empty, touching only what the last call drew.
void prepare(const Camera& camera, HandBuffers* out) {
  const cv::Size size(camera.width, camera.height);
  const bool same = out->depth.size() == size && out->normal.size() == size && out->part.size() == size;
  if (!same) {
    out->depth.create(size);
    out->normal.create(size);
    out->part.create(size);
    out->depth.setTo(kInf);
    out->normal.setTo(cv::Vec3f(0, 0, 0));
    out->part.setTo(0);
  } else {
    const cv::Rect r = out->drawn & cv::Rect(0, 0, size.width, size.height);
    if (!r.empty()) {
      out->depth(r).setTo(kInf);
      out->normal(r).setTo(cv::Vec3f(0, 0, 0));
      out->part(r).setTo(0);
    }
  }
  out->box = cv::Rect();
  out->drawn = cv::Rect();
}

}  // namespace

void render_hand(const HandGeometry& geometry, const HandPose& pose, const Camera& camera,
                 HandBuffers* out) {
  prepare(camera, out);
  if (camera.width <= 0 || camera.height <= 0) return;
  detail::HandPrimitives prims;
  detail::hand_primitives(geometry, pose, &prims);
  const Rays rays(camera);
  Target tg{out};
  // Everything as capsules and faces, near to far, so that hidden pixels
  // are skipped.
  constexpr int kRims = 4 * detail::kSlabCount;
  std::array<Capsule, detail::kCapsuleCount + kRims> capsules;
  int count = 0;
  for (const Capsule& c : prims.capsule) capsules[count++] = c;
  for (const Slab& s : prims.slab) {
    const int m = s.count == 3 ? 3 : 4;
    for (int i = 0; i < m; ++i) capsules[count++] = Capsule{s.corner[i], s.corner[(i + 1) % m], s.r, s.part};
  }
  std::array<std::pair<float, int>, detail::kCapsuleCount + kRims + detail::kSlabCount> order;
  int n = 0;
  for (int i = 0; i < count; ++i) order[n++] = {nearest(capsules[i]), i};
  for (int i = 0; i < detail::kSlabCount; ++i) order[n++] = {nearest(prims.slab[i]), -1 - i};
  std::sort(order.begin(), order.begin() + n);
  for (int k = 0; k < n; ++k) {
    const int i = order[k].second;
    if (i >= 0)
      draw_capsule(capsules[i], rays, &tg);
    else
      draw_face(prims.slab[-1 - i], rays, &tg);
  }
  if (tg.u1 >= 0) out->drawn = cv::Rect(tg.u0, tg.v0, tg.u1 - tg.u0 + 1, tg.v1 - tg.v0 + 1);
  if (tg.gu1 >= 0) out->box = cv::Rect(tg.gu0, tg.gv0, tg.gu1 - tg.gu0 + 1, tg.gv1 - tg.gv0 + 1);
  // Glove writes bound the glove, unless the sleeve hid some of them: then
  // find the box again among them.
  if (tg.glove_overwritten && !out->box.empty()) {
    const cv::Rect was = out->box;
    int u0 = std::numeric_limits<int>::max(), v0 = u0, u1 = -1, v1 = -1;
    for (int v = was.y; v < was.y + was.height; ++v) {
      const std::uint8_t* part = out->part.ptr<std::uint8_t>(v);
      for (int u = was.x; u < was.x + was.width; ++u) {
        if (part[u] != detail::kPartGlove) continue;
        u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = v;
      }
    }
    out->box = u1 < 0 ? cv::Rect() : cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1);
  }
}

HandPose canonical_pose(int index, const Camera& camera) {
  HandPose pose;
  const auto& table = gesture_table();
  if (index < 0 || index >= static_cast<int>(table.size())) return pose;
  pose.shape = table[index].shape;
  pose.wrist = table[index].wrist;
  pose.wrist_position = Eigen::Vector3d(0.0, 0.0, 0.5);
  if (camera.width <= 0 || camera.height <= 0) return pose;
  const HandGeometry hand = adult_hand();
  HandBuffers buf;
  // Render to find the glove, then move it to the centre at the same depth
  // (twice: the move changes the perspective a little).
  for (int pass = 0; pass < 2; ++pass) {
    render_hand(hand, pose, camera, &buf);
    if (buf.box.empty()) break;
    const double du = buf.box.x + 0.5 * (buf.box.width - 1) - camera.cx;
    const double dv = buf.box.y + 0.5 * (buf.box.height - 1) - camera.cy;
    pose.wrist_position.x() -= du * pose.wrist_position.z() / camera.fx;
    pose.wrist_position.y() -= dv * pose.wrist_position.z() / camera.fy;
  }
  return pose;
}

cv::Mat1b canonical_mask(int index, const Camera& camera) {
  cv::Mat1b mask(std::max(camera.height, 0), std::max(camera.width, 0), std::uint8_t{0});
  if (index < 0 || index >= static_cast<int>(gesture_table().size()) || mask.empty()) return mask;
  HandBuffers buf;
  render_hand(adult_hand(), canonical_pose(index, camera), camera, &buf);
  cv::compare(buf.part, detail::kPartGlove, mask, cv::CMP_EQ);
  return mask;
}

}  // namespace afeis::synth
