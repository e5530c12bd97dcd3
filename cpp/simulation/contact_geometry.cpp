#include "contact_geometry.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace multicontact::simulation {

namespace {

constexpr double kTouch = 1e-12;  // [m] a segment / centre closer than this to a box counts as inside it

// CPython's float ** y is the C library's pow(); x * x and sqrt(x) differ from it by an ulp
// now and then.  The exponent goes through a volatile so that the compiler cannot turn
// pow(x, 2.0) into x * x.
double pyPow(double x, double y) {
  volatile double yy = y;
  return std::pow(x, yy);
}

// R x and R^T x, R row-major, summed left to right
inline void mv(const double* R, const double* x, double* out) {
  const double y0 = R[0] * x[0] + R[1] * x[1] + R[2] * x[2];
  const double y1 = R[3] * x[0] + R[4] * x[1] + R[5] * x[2];
  const double y2 = R[6] * x[0] + R[7] * x[1] + R[8] * x[2];
  out[0] = y0, out[1] = y1, out[2] = y2;
}
inline void mtv(const double* R, const double* x, double* out) {
  const double y0 = R[0] * x[0] + R[3] * x[1] + R[6] * x[2];
  const double y1 = R[1] * x[0] + R[4] * x[1] + R[7] * x[2];
  const double y2 = R[2] * x[0] + R[5] * x[1] + R[8] * x[2];
  out[0] = y0, out[1] = y1, out[2] = y2;
}
inline double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double norm(const double* d) { return pyPow(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], 0.5); }
inline double clip01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }
inline double clampH(double x, double h) { return x > h ? h : (x < -h ? -h : x); }
inline double excess(double x, double h) { return x > h ? x - h : (x < -h ? x + h : 0.0); }

double distBox(const double* x, const double* h) {
  const double e0 = excess(x[0], h[0]), e1 = excess(x[1], h[1]), e2 = excess(x[2], h[2]);
  return pyPow(e0 * e0 + e1 * e1 + e2 * e2, 0.5);
}

/// Blend weight of a support point `ex` [m] shallower than the deepest one: 1 at the deepest,
/// a C1 smoothstep down to 0 at tol.
double weight(double ex, double tol) {
  if (ex <= 0.0) return 1.0;
  if (ex >= tol) return 0.0;
  const double x = 1.0 - ex / tol;
  return x * x * (3.0 - 2.0 * x);
}

/// The box face whose plane the segment [x0, x1] (box frame) must be pushed out through the
/// least: axis i, side sg, the end k deepest behind it.  Ties: first of (x,+), (x,-), (y,+), ...
void leastFace(const double* x0, const double* x1, const double* h, int& bi, double& bs, int& bk) {
  double best = 0.0;
  bool first = true;
  for (int i = 0; i < 3; ++i)
    for (double sg : {1.0, -1.0}) {
      const double m0 = sg * x0[i], m1 = sg * x1[i];
      const double need = h[i] - (m0 <= m1 ? m0 : m1);
      if (first || need < best) {
        first = false;
        best = need, bi = i, bs = sg, bk = m0 <= m1 ? 0 : 1;
      }
    }
}

// The unit normal d / |d| from the robot's axis point to the object's closest point; when the two
// coincide (a sphere centre on the object's axis, two axes that cross: only at a penetration as deep
// as the radii) the previous estimate's normal, or one across the axes (u x v, or any across v), so
// that the estimate stays finite.
void unitNormal(const double* d, const double* u, const double* v, const ContactEstimate& prev, double* n) {
  const double ln = norm(d);
  if (ln > 1e-12) {
    for (int j = 0; j < 3; ++j) n[j] = d[j] / ln;
    return;
  }
  const double* q = prev.normal.data();
  if (std::abs(dot(q, q) - 1.0) < 1e-6) {
    for (int j = 0; j < 3; ++j) n[j] = q[j];
    return;
  }
  double c[3] = {0.0, 0.0, 0.0};
  if (u) c[0] = u[1] * v[2] - u[2] * v[1], c[1] = u[2] * v[0] - u[0] * v[2], c[2] = u[0] * v[1] - u[1] * v[0];
  if (!(norm(c) > 1e-12 * norm(v) * (u ? norm(u) : 1.0))) {  // parallel axes or a sphere: across v
    const int k = std::abs(v[0]) <= std::abs(v[1]) ? (std::abs(v[0]) <= std::abs(v[2]) ? 0 : 2)
                                                   : (std::abs(v[1]) <= std::abs(v[2]) ? 1 : 2);
    const double e[3] = {k == 0 ? 1.0 : 0.0, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0};
    c[0] = e[1] * v[2] - e[2] * v[1], c[1] = e[2] * v[0] - e[0] * v[2], c[2] = e[0] * v[1] - e[1] * v[0];
  }
  const double lc = norm(c);
  for (int j = 0; j < 3; ++j) n[j] = c[j] / lc;
}

// point_link = R^T (pw - p)
inline void finish(const double* p, const double* R, const double* n, const double* pw, ContactEstimate& o) {
  const double d[3] = {pw[0] - p[0], pw[1] - p[1], pw[2] - p[2]};
  mtv(R, d, o.point_link.data());
  o.normal = {n[0], n[1], n[2]};
  o.point_world = {pw[0], pw[1], pw[2]};
}

const char* kindName(Primitive::Kind k) {
  switch (k) {
    case Primitive::Kind::Sphere: return "sphere";
    case Primitive::Kind::Capsule: return "capsule";
    case Primitive::Kind::Box: return "box";
    case Primitive::Kind::Plane: return "plane";
  }
  return "?";
}

}  // namespace

Primitive Primitive::sphere(const Vec3& centre, double radius) {
  Primitive s;
  s.kind = Kind::Sphere, s.centre = centre, s.radius = radius;
  return s;
}
Primitive Primitive::capsule(const Vec3& p0, const Vec3& p1, double radius) {
  Primitive s;
  s.kind = Kind::Capsule, s.p0 = p0, s.p1 = p1, s.radius = radius;
  return s;
}
Primitive Primitive::box(const Vec3& centre, const Mat9& rotation, const Vec3& half_sizes) {
  Primitive s;
  s.kind = Kind::Box, s.centre = centre, s.rotation = rotation, s.half_sizes = half_sizes;
  return s;
}
Primitive Primitive::plane(const Vec3& point, const Vec3& unit_normal) {
  Primitive s;
  s.kind = Kind::Plane, s.point = point, s.normal = unit_normal;
  return s;
}

ContactEstimator::ContactEstimator(const Primitive& robot, const Primitive& object, double tol) {
  using K = Primitive::Kind;
  if (!(std::isfinite(tol) && tol >= 0.0))
    throw std::invalid_argument("tol must be a finite number >= 0, got " + std::to_string(tol));
  tol_ = tol;
  const K a = robot.kind, b = object.kind;
  if (a == K::Sphere && b == K::Plane) pair_ = Pair::SpherePlane;
  else if (a == K::Sphere && b == K::Box) pair_ = Pair::SphereBox;
  else if (a == K::Sphere && b == K::Capsule) pair_ = Pair::SphereCapsule;
  else if (a == K::Capsule && b == K::Plane) pair_ = Pair::CapsulePlane;
  else if (a == K::Capsule && b == K::Box) pair_ = Pair::CapsuleBox;
  else if (a == K::Capsule && b == K::Capsule) pair_ = Pair::CapsuleCapsule;
  else if (a == K::Box && b == K::Plane) pair_ = Pair::BoxPlane;
  else
    throw std::invalid_argument(std::string("no contact estimator for a robot ") + kindName(a) +
                                " against an object " + kindName(b));
  r_ = robot.radius;
  c_ = robot.centre;
  a0_ = robot.p0, a1_ = robot.p1;
  for (int i = 0; i < 3; ++i) ul_[i] = robot.p1[i] - robot.p0[i];
  if (a == K::Box) {
    const auto& Rb = robot.rotation;
    const auto& h = robot.half_sizes;
    int k = 0;
    for (double si : {-1.0, 1.0})
      for (double sj : {-1.0, 1.0})
        for (double sk : {-1.0, 1.0}) {
          const double s[3] = {si * h[0], sj * h[1], sk * h[2]};
          for (int r = 0; r < 3; ++r)
            verts_[k][r] = robot.centre[r] + (s[0] * Rb[3 * r] + s[1] * Rb[3 * r + 1] + s[2] * Rb[3 * r + 2]);
          ++k;
        }
  }
  n_ = object.normal;
  b_ = object.centre, h_ = object.half_sizes, Rb_ = object.rotation;
  e0_ = object.p0;
  for (int i = 0; i < 3; ++i) v_[i] = object.p1[i] - object.p0[i];
  C_ = 0.0 + v_[0] * v_[0] + v_[1] * v_[1] + v_[2] * v_[2];
}

void ContactEstimator::estimate(const double* p, const double* R, ContactEstimate& out) const noexcept {
  switch (pair_) {
    case Pair::SpherePlane: return spherePlane(p, R, out);
    case Pair::SphereBox: return sphereBox(p, R, out);
    case Pair::SphereCapsule: return sphereCapsule(p, R, out);
    case Pair::CapsulePlane: return capsulePlane(p, R, out);
    case Pair::CapsuleBox: return capsuleBox(p, R, out);
    case Pair::CapsuleCapsule: return capsuleCapsule(p, R, out);
    case Pair::BoxPlane: return boxPlane(p, R, out);
  }
}

// sphere - plane: centre + radius n, the plane's normal
void ContactEstimator::spherePlane(const double* p, const double* R, ContactEstimate& o) const {
  double cw[3];
  mv(R, c_.data(), cw);
  const double* n = n_.data();
  const double pw[3] = {p[0] + cw[0] + r_ * n[0], p[1] + cw[1] + r_ * n[1], p[2] + cw[2] + r_ * n[2]};
  finish(p, R, n, pw, o);
}

// sphere - box: towards the box point closest to the centre; centre inside: the face of
// least penetration
void ContactEstimator::sphereBox(const double* p, const double* R, ContactEstimate& o) const {
  const double *b = b_.data(), *Rb = Rb_.data(), *h = h_.data();
  double cl[3];
  mv(R, c_.data(), cl);
  const double c[3] = {p[0] + cl[0], p[1] + cl[1], p[2] + cl[2]};
  const double cb[3] = {c[0] - b[0], c[1] - b[1], c[2] - b[2]};
  double x[3];
  mtv(Rb, cb, x);
  const double d[3] = {clampH(x[0], h[0]) - x[0], clampH(x[1], h[1]) - x[1], clampH(x[2], h[2]) - x[2]};
  const double ln = norm(d);
  double n[3];
  if (ln > kTouch) {
    const double u[3] = {d[0] / ln, d[1] / ln, d[2] / ln};
    mv(Rb, u, n);
  } else {
    int i = 0, k = 0;
    double sg = 1.0;
    leastFace(x, x, h, i, sg, k);
    n[0] = -sg * Rb[i], n[1] = -sg * Rb[3 + i], n[2] = -sg * Rb[6 + i];
  }
  const double pw[3] = {c[0] + r_ * n[0], c[1] + r_ * n[1], c[2] + r_ * n[2]};
  finish(p, R, n, pw, o);
}

// sphere - capsule (or cylinder side): towards the closest point of the object's axis
void ContactEstimator::sphereCapsule(const double* p, const double* R, ContactEstimate& o) const {
  const double *b0 = e0_.data(), *v = v_.data();
  double cl[3];
  mv(R, c_.data(), cl);
  const double c[3] = {p[0] + cl[0], p[1] + cl[1], p[2] + cl[2]};
  const double t = clip01(((c[0] - b0[0]) * v[0] + (c[1] - b0[1]) * v[1] + (c[2] - b0[2]) * v[2]) / C_);
  const double d[3] = {b0[0] + t * v[0] - c[0], b0[1] + t * v[1] - c[1], b0[2] + t * v[2] - c[2]};
  double n[3];
  unitNormal(d, nullptr, v, o, n);
  const double pw[3] = {c[0] + r_ * n[0], c[1] + r_ * n[1], c[2] + r_ * n[2]};
  finish(p, R, n, pw, o);
}

// capsule - plane: the axis point deepest along n (ends within tol blended) + radius n
void ContactEstimator::capsulePlane(const double* p, const double* R, ContactEstimate& o) const {
  const double* n = n_.data();
  double m[3];
  mtv(R, n, m);  // the plane normal in the link frame
  const double *a0 = a0_.data(), *a1 = a1_.data();
  const double d0 = dot(m, a0), d1 = dot(m, a1);
  const double dm = d0 > d1 ? d0 : d1;
  const double w0 = weight(dm - d0, tol_), w1 = weight(dm - d1, tol_);
  const double s = w1 / (w0 + w1);
  double pl[3], pr[3];
  for (int i = 0; i < 3; ++i) pl[i] = a0[i] + s * (a1[i] - a0[i]) + r_ * m[i];
  mv(R, pl, pr);
  o.point_link = {pl[0], pl[1], pl[2]};
  o.normal = {n[0], n[1], n[2]};
  o.point_world = {p[0] + pr[0], p[1] + pr[1], p[2] + pr[2]};
}

// capsule - box: the closest points of the axis segment and the box (ends within tol of the
// minimum blended); the axis meeting the box: the face of least translation.  The closest
// parameter s* is the root of sum_i u_i excess_i(s), non-decreasing and linear between the
// (at most 6) slab crossings, found by a walk over them.
void ContactEstimator::capsuleBox(const double* p, const double* R, ContactEstimate& o) const {
  const double *b = b_.data(), *Rb = Rb_.data(), *h = h_.data();
  const double hx = h[0], hy = h[1], hz = h[2];
  double ra[3], uw[3], x0[3], u[3];
  mv(R, a0_.data(), ra);
  const double a0[3] = {p[0] + ra[0], p[1] + ra[1], p[2] + ra[2]};
  mv(R, ul_.data(), uw);
  const double ab[3] = {a0[0] - b[0], a0[1] - b[1], a0[2] - b[2]};
  mtv(Rb, ab, x0);  // box frame
  mtv(Rb, uw, u);
  const double x1[3] = {x0[0] + u[0], x0[1] + u[1], x0[2] + u[2]};
  auto g = [&](double s) {
    return u[0] * excess(x0[0] + s * u[0], hx) + u[1] * excess(x0[1] + s * u[1], hy) +
           u[2] * excess(x0[2] + s * u[2], hz);
  };
  double s = 0.0;
  double glo = g(0.0);
  if (glo >= 0.0) {
    s = 0.0;
  } else {
    const double g1 = g(1.0);
    if (g1 <= 0.0) {
      s = 1.0;
    } else {
      double bps[7];
      int nb = 0;
      for (int i = 0; i < 3; ++i) {
        if (u[i] == 0.0) continue;
        for (double t : {(h[i] - x0[i]) / u[i], (-h[i] - x0[i]) / u[i]})
          if (0.0 < t && t < 1.0) {
            int j = nb++;  // insertion sort, ascending
            while (j > 0 && bps[j - 1] > t) bps[j] = bps[j - 1], --j;
            bps[j] = t;
          }
      }
      bps[nb++] = 1.0;
      double slo = 0.0;
      for (int j = 0; j < nb; ++j) {
        const double t = bps[j];
        const double gt = t == 1.0 ? g1 : g(t);
        if (gt >= 0.0) {
          s = slo + (t - slo) * (-glo) / (gt - glo);
          break;
        }
        slo = t, glo = gt;
      }
    }
  }
  double x[3] = {x0[0] + s * u[0], x0[1] + s * u[1], x0[2] + s * u[2]};
  const double dmin = distBox(x, h);
  double n[3], pa[3];
  if (dmin > kTouch) {
    const double w0 = weight(distBox(x0, h) - dmin, tol_), w1 = weight(distBox(x1, h) - dmin, tol_);
    if (w0 > 0.0 || w1 > 0.0) {  // line contact: blend with the ends
      const double ws = 1.0 - (w0 > w1 ? w0 : w1);
      s = (w1 + ws * s) / (w0 + w1 + ws);
      for (int i = 0; i < 3; ++i) x[i] = x0[i] + s * u[i];
    }
    const double d[3] = {clampH(x[0], hx) - x[0], clampH(x[1], hy) - x[1], clampH(x[2], hz) - x[2]};
    const double ln = norm(d);
    const double dn[3] = {d[0] / ln, d[1] / ln, d[2] / ln};
    mv(Rb, dn, n);
    for (int i = 0; i < 3; ++i) pa[i] = a0[i] + s * uw[i];
  } else {  // the axis meets the box
    int i = 0, k = 0;
    double sg = 1.0;
    leastFace(x0, x1, h, i, sg, k);
    n[0] = -sg * Rb[i], n[1] = -sg * Rb[3 + i], n[2] = -sg * Rb[6 + i];
    for (int j = 0; j < 3; ++j) pa[j] = k == 0 ? a0[j] : a0[j] + uw[j];
  }
  const double pw[3] = {pa[0] + r_ * n[0], pa[1] + r_ * n[1], pa[2] + r_ * n[2]};
  finish(p, R, n, pw, o);
}

// capsule - capsule (or cylinder side): the closest points of the two axis segments
void ContactEstimator::capsuleCapsule(const double* p, const double* R, ContactEstimate& o) const {
  const double *b0 = e0_.data(), *v = v_.data();
  const double C = C_;
  double ra[3], u[3];
  mv(R, a0_.data(), ra);
  const double a0[3] = {p[0] + ra[0], p[1] + ra[1], p[2] + ra[2]};
  mv(R, ul_.data(), u);
  const double w0[3] = {a0[0] - b0[0], a0[1] - b0[1], a0[2] - b0[2]};
  const double A = dot(u, u), B = dot(u, v), D = dot(u, w0), E = dot(v, w0);
  const double den = A * C - B * B;
  double s = den > 1e-12 * A * C ? clip01((B * E - C * D) / den) : 0.0;
  double t = (B * s + E) / C;
  if (t < 0.0 || t > 1.0) {
    t = clip01(t);
    s = clip01((B * t - D) / A);
  }
  const double pa[3] = {a0[0] + s * u[0], a0[1] + s * u[1], a0[2] + s * u[2]};
  const double d[3] = {b0[0] + t * v[0] - pa[0], b0[1] + t * v[1] - pa[1], b0[2] + t * v[2] - pa[2]};
  double n[3];
  unitNormal(d, u, v, o, n);
  const double pw[3] = {pa[0] + r_ * n[0], pa[1] + r_ * n[1], pa[2] + r_ * n[2]};
  finish(p, R, n, pw, o);
}

// box (robot) - plane: the weighted centroid of the vertices (deepest 1, a smoothstep to 0
// over tol above it)
void ContactEstimator::boxPlane(const double* p, const double* R, ContactEstimate& o) const {
  const double* n = n_.data();
  double m[3], d[8];
  mtv(R, n, m);
  double dm = 0.0;
  for (int k = 0; k < 8; ++k) {
    d[k] = dot(m, verts_[k].data());
    if (k == 0 || d[k] > dm) dm = d[k];
  }
  double sw = 0.0, sx = 0.0, sy = 0.0, sz = 0.0;
  for (int k = 0; k < 8; ++k) {
    const double w = weight(dm - d[k], tol_);
    if (w > 0.0) {
      sw += w;
      sx += w * verts_[k][0];
      sy += w * verts_[k][1];
      sz += w * verts_[k][2];
    }
  }
  const double pl[3] = {sx / sw, sy / sw, sz / sw};
  double pr[3];
  mv(R, pl, pr);
  o.point_link = {pl[0], pl[1], pl[2]};
  o.normal = {n[0], n[1], n[2]};
  o.point_world = {p[0] + pr[0], p[1] + pr[1], p[2] + pr[2]};
}

}  // namespace multicontact::simulation
