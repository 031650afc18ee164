#pragma once
// Spatial force vector (Featherstone): moment n about the coordinate origin, force f.
#include "pyoptc/spatial/motion.hpp"

namespace pyoptc {

struct Force {
  Vec3 n = Vec3::Zero();  // moment [N m]
  Vec3 f = Vec3::Zero();  // force  [N]

  Force() = default;
  Force(const Vec3& n_, const Vec3& f_) : n(n_), f(f_) {}
  static Force Zero() { return Force(); }

  Force operator+(const Force& o) const { return {n + o.n, f + o.f}; }
  Force operator-(const Force& o) const { return {n - o.n, f - o.f}; }
  Force& operator+=(const Force& o) { n += o.n; f += o.f; return *this; }
  Force& operator-=(const Force& o) { n -= o.n; f -= o.f; return *this; }
  Force operator*(double s) const { return {n * s, f * s}; }

  // [force; moment], the order used at the Python boundary (as Pinocchio).
  Vec6 to_vector() const { Vec6 x; x << f, n; return x; }
  static Force from_vector(const Vec6& x) { return {x.tail<3>(), x.head<3>()}; }
};

// crf(m) f = m x* f = (w x n + v x f, w x f) (force cross product)
inline Force cross(const Motion& m, const Force& f) { return {m.w.cross(f.n) + m.v.cross(f.f), m.w.cross(f.f)}; }

// power m . f
inline double dot(const Motion& m, const Force& f) { return m.w.dot(f.n) + m.v.dot(f.f); }

}  // namespace pyoptc
