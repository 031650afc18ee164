#pragma once
// Rigid-body and articulated-body spatial inertias.
#include "pyoptc/spatial/transform.hpp"

namespace pyoptc {

// Rigid-body inertia about the frame origin: mass m, first moment h = m c,
// rotational inertia Io = Ic - m [c]x [c]x about the origin.
//   I m = (Io w + h x v,  m v - h x w)
struct Inertia {
  double m = 0.0;
  Vec3 h = Vec3::Zero();
  Mat3 Io = Mat3::Zero();

  Inertia() = default;
  Inertia(double m_, const Vec3& h_, const Mat3& Io_) : m(m_), h(h_), Io(Io_) {}
  // From mass, center of mass c and rotational inertia Ic about c (all in this frame).
  static Inertia from_com(double mass, const Vec3& c, const Mat3& Ic) {
    const Mat3 cx = skew(c);
    return {mass, mass * c, Ic - mass * cx * cx};
  }

  Force operator*(const Motion& a) const { return {Io * a.w + h.cross(a.v), m * a.v - h.cross(a.w)}; }
  // Velocity-product force for angular velocity w, with classical accelerations (see rnea.cpp):
  // I a + v x* I v = I a_classical + (w x Io w, w x (w x h)).
  Force bias(const Vec3& w) const { return {w.cross(Io * w), w.cross(w.cross(h))}; }
  Inertia operator+(const Inertia& o) const { return {m + o.m, h + o.h, Io + o.Io}; }
  Inertia& operator+=(const Inertia& o) { m += o.m; h += o.h; Io += o.Io; return *this; }

};

// X^T I X: an inertia given in B coordinates, expressed in A coordinates (X : A -> B).
inline Inertia transform_to_parent(const Transform& X, const Inertia& I) {
  const Mat3 Et = X.E.transpose();
  const Vec3 h = Et * I.h;
  const Mat3 Io = Et * I.Io * X.E;
  // Io' = Io - ([r]x[h]x + [h]x[r]x + m [r]x[r]x), with [a]x[b]x = b a^T - (a.b) 1
  const Vec3& r = X.r;
  Mat3 shift = h * r.transpose() + r * h.transpose() + I.m * (r * r.transpose());
  shift.diagonal().array() -= 2.0 * r.dot(h) + I.m * r.squaredNorm();
  return {I.m, h + I.m * r, Io - shift};
}

// Articulated-body inertia, a symmetric 6x6 acting on (w, v):
//   IA = [P  Q ; Q^T  R]   ->  f_ang = P w + Q v,  f_lin = Q^T w + R v
struct ArticulatedInertia {
  Mat6 M = Mat6::Zero();

  ArticulatedInertia() = default;
  explicit ArticulatedInertia(const Inertia& I) {
    M.topLeftCorner<3, 3>() = I.Io;
    M.topRightCorner<3, 3>() = skew(I.h);
    M.bottomLeftCorner<3, 3>() = -skew(I.h);
    M.bottomRightCorner<3, 3>() = I.m * Mat3::Identity();
  }
  Force operator*(const Motion& a) const {
    return {M.topLeftCorner<3, 3>() * a.w + M.topRightCorner<3, 3>() * a.v,
            M.bottomLeftCorner<3, 3>() * a.w + M.bottomRightCorner<3, 3>() * a.v};
  }
  ArticulatedInertia& operator+=(const ArticulatedInertia& o) { M += o.M; return *this; }
  // IA -= s * U1 U2^T  (U as force vectors)
  void subtract_outer(const Force& U1, const Force& U2, double s) {
    Vec6 a, b;
    a << U1.n, U1.f;
    b << U2.n, U2.f;
    M.noalias() -= (s * a) * b.transpose();
  }
};

// X^T IA X for an articulated inertia (X : A -> B), by blocks:
//   rotate every block by E, then shift by r:  R' = R,  Q' = Q + rx R,
//   P' = P - Q rx + rx Q^T - rx R rx.
inline ArticulatedInertia transform_to_parent(const Transform& X, const ArticulatedInertia& IA) {
  const Mat3 Et = X.E.transpose();
  const Mat3 P = Et * IA.M.topLeftCorner<3, 3>() * X.E;
  const Mat3 Q = Et * IA.M.topRightCorner<3, 3>() * X.E;
  const Mat3 R = Et * IA.M.bottomRightCorner<3, 3>() * X.E;
  // rx M computed column-wise as r x M.col(j); M rx = -(rx M^T)^T
  const auto cross_cols = [&X](const Mat3& M) {
    Mat3 out;
    for (int j = 0; j < 3; ++j) out.col(j) = X.r.cross(M.col(j));
    return out;
  };
  const Mat3 rxR = cross_cols(R);
  const Mat3 rxQt = cross_cols(Q.transpose());  // = -(Q rx)^T
  const Mat3 Qp = Q + rxR;
  ArticulatedInertia out;
  out.M.topLeftCorner<3, 3>() = P + rxQt + rxQt.transpose() + cross_cols(rxR.transpose()).transpose();
  out.M.topRightCorner<3, 3>() = Qp;
  out.M.bottomLeftCorner<3, 3>() = Qp.transpose();
  out.M.bottomRightCorner<3, 3>() = R;
  return out;
}

}  // namespace pyoptc
