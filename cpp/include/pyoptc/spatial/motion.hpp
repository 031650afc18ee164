#pragma once
// Spatial motion vector (Featherstone): angular part w, linear part v of the
// velocity of the body-fixed point at the coordinate origin.
#include <cmath>

#include <Eigen/Core>

namespace pyoptc {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

struct Force;

struct Motion {
  Vec3 w = Vec3::Zero();  // angular [rad/s]
  Vec3 v = Vec3::Zero();  // linear  [m/s]

  Motion() = default;
  Motion(const Vec3& w_, const Vec3& v_) : w(w_), v(v_) {}
  static Motion Zero() { return Motion(); }

  Motion operator+(const Motion& o) const { return {w + o.w, v + o.v}; }
  Motion operator-(const Motion& o) const { return {w - o.w, v - o.v}; }
  Motion& operator+=(const Motion& o) { w += o.w; v += o.v; return *this; }
  Motion operator*(double s) const { return {w * s, v * s}; }

  // [linear; angular], the order used at the Python boundary (as Pinocchio).
  Vec6 to_vector() const { Vec6 x; x << v, w; return x; }
};

// S = sign * (unit vector e in the [n; f] order of a force column) — a revolute or prismatic joint
// along a coordinate axis (either direction), a free-flyer's columns — or e = -1 for any other S.
// Then S . f = sign f[e], and I S = sign (column e of I).
struct UnitColumn {
  int e = -1;
  double sign = 1.0;
};
inline UnitColumn unit_column(const Motion& S) {
  Vec6 s;
  s << S.w, S.v;
  UnitColumn u;
  for (int r = 0; r < 6; ++r) {
    if (s[r] == 0.0) continue;
    if (u.e >= 0 || std::abs(s[r]) != 1.0) return {};
    u = {r, s[r]};
  }
  return u;
}

// crm(m1) m2 = m1 x m2 (motion cross product)
inline Motion cross(const Motion& m1, const Motion& m2) {
  return {m1.w.cross(m2.w), m1.w.cross(m2.v) + m1.v.cross(m2.w)};
}

}  // namespace pyoptc
