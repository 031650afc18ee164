#pragma once
// Plücker coordinate transform X from frame A to frame B (Featherstone):
//   E = rotation taking A coordinates to B coordinates, r = origin of B in A coordinates.
//   X m   = (E w, E (v - r x w))                    motion,  A -> B
//   X* f  = (E (n - r x f), E f)                    force,   A -> B
//   X^-1 m = (E^T w, E^T v + r x E^T w)             motion,  B -> A
//   X^T f = (E^T n + r x E^T f, E^T f)              force,   B -> A
// The pose of frame B in frame A is (R = E^T, p = r).
#include <Eigen/Geometry>
#include "pyoptc/spatial/force.hpp"

namespace pyoptc {

inline Mat3 skew(const Vec3& x) {
  Mat3 s;
  s << 0, -x.z(), x.y(), x.z(), 0, -x.x(), -x.y(), x.x(), 0;
  return s;
}

struct Transform {
  Mat3 E = Mat3::Identity();
  Vec3 r = Vec3::Zero();

  Transform() = default;
  Transform(const Mat3& E_, const Vec3& r_) : E(E_), r(r_) {}
  static Transform Identity() { return Transform(); }
  // From the pose (R, p) of B in A.
  static Transform from_pose(const Mat3& R, const Vec3& p) { return {R.transpose(), p}; }

  Motion apply(const Motion& m) const { return {E * m.w, E * (m.v - r.cross(m.w))}; }
  Vec3 rotate(const Vec3& x) const { return E * x; }  // a 3-vector from A to B coordinates
  Force apply(const Force& f) const { return {E * (f.n - r.cross(f.f)), E * f.f}; }
  Motion apply_inverse(const Motion& m) const {
    const Vec3 w = E.transpose() * m.w;
    return {w, E.transpose() * m.v + r.cross(w)};
  }
  Force apply_transpose(const Force& f) const {
    const Vec3 fA = E.transpose() * f.f;
    return {E.transpose() * f.n + r.cross(fA), fA};
  }

  // (X_BC * X_AB) : A -> C
  Transform operator*(const Transform& X_AB) const;

  Mat3 rotation() const { return E.transpose(); }  // orientation of B in A
  Eigen::Matrix4d pose() const {                     // homogeneous pose of B in A
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = E.transpose();
    T.topRightCorner<3, 1>() = r;
    return T;
  }
};

// X_AC = X_BC * X_AB written into X_AC in place: E_AC = E_BC E_AB, r_AC = r_AB + E_AB^T r_BC.
// (Assigning the product's temporary to a stored transform copies it with wide loads of data just
// stored narrowly, a stall; X_AC must not be one of the factors.)
inline void compose(const Transform& X_BC, const Transform& X_AB, Transform& X_AC) {
  X_AC.E.noalias() = X_BC.E * X_AB.E;
  X_AC.r = X_AB.r + X_AB.E.transpose() * X_BC.r;
}

inline Transform Transform::operator*(const Transform& X_AB) const {
  Transform X_AC;
  compose(*this, X_AB, X_AC);
  return X_AC;
}

}  // namespace pyoptc
