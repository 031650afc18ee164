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
  // I times the unit motion e (0..2 angular, 3..5 linear, the [w; v] order): column e of the 6x6.
  Force column(int e) const {
    const int k = e % 3, k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    Vec3 a = Vec3::Zero(), b = Vec3::Zero();  // e_k x h = (.., -h_k2 at k1, h_k1 at k2)
    a[k1] = -h[k2], a[k2] = h[k1];
    if (e < 3) return {Io.col(k), a};  // (Io e_k, -h x e_k)
    b[k] = m;
    return {-a, b};  // (h x e_k, m e_k)
  }
  // Velocity-product force for angular velocity w, with classical accelerations (see rnea.cpp):
  // I a + v x* I v = I a_classical + (w x Io w, w x (w x h)).
  Force bias(const Vec3& w) const { return {w.cross(Io * w), w.cross(w.cross(h))}; }
  Inertia operator+(const Inertia& o) const { return {m + o.m, h + o.h, Io + o.Io}; }
  Inertia& operator+=(const Inertia& o) { m += o.m; h += o.h; Io += o.Io; return *this; }

};

// An inertia whose rotation is already in A's axes (first moment h, rotational inertia Io about
// B's origin), referred to A's origin, B's origin being at r in A:
//   h' = h + m r,  Io' = Io - ([r]x[h]x + [h]x[r]x + m [r]x[r]x),  with [a]x[b]x = b a^T - (a.b) 1
inline Inertia shifted(double m, const Vec3& h, const Mat3& Io, const Vec3& r) {
  Mat3 shift = h * r.transpose() + r * h.transpose() + m * (r * r.transpose());
  shift.diagonal().array() -= 2.0 * r.dot(h) + m * r.squaredNorm();
  return {m, h + m * r, Io - shift};
}

// X^T I X: an inertia given in B coordinates, expressed in A coordinates (X : A -> B).
inline Inertia transform_to_parent(const Transform& X, const Inertia& I) {
  const Mat3 Et = X.E.transpose();
  return shifted(I.m, Et * I.h, Et * I.Io * X.E, X.r);
}

// Articulated-body inertia, a symmetric 6x6 acting on (w, v):
//   IA = [P  Q ; Q^T  R]   ->  f_ang = P w + Q v,  f_lin = Q^T w + R v
struct ArticulatedInertia {
  Mat6 M = Mat6::Zero();

  ArticulatedInertia() = default;
  // IA = [Io  [h]x ; -[h]x  m 1], written entry by entry in place (a temporary built in blocks
  // and then copied would stall the copy: its wide loads cannot take the narrow stores' data).
  ArticulatedInertia& operator=(const Inertia& I) {
    const double hx = I.h.x(), hy = I.h.y(), hz = I.h.z();
    M.topLeftCorner<3, 3>() = I.Io;
    M(0, 3) = 0.0, M(0, 4) = -hz, M(0, 5) = hy;
    M(1, 3) = hz, M(1, 4) = 0.0, M(1, 5) = -hx;
    M(2, 3) = -hy, M(2, 4) = hx, M(2, 5) = 0.0;
    M.bottomLeftCorner<3, 3>() = M.topRightCorner<3, 3>().transpose();
    M.bottomRightCorner<3, 3>() = I.m * Mat3::Identity();
    return *this;
  }
  Force operator*(const Motion& a) const {
    return {M.topLeftCorner<3, 3>() * a.w + M.topRightCorner<3, 3>() * a.v,
            M.bottomLeftCorner<3, 3>() * a.w + M.bottomRightCorner<3, 3>() * a.v};
  }
  ArticulatedInertia& operator+=(const ArticulatedInertia& o) { M += o.M; return *this; }
  // IA -= s * U1 U2^T  (U as force vectors)
  void subtract_outer(const Force& U1, const Force& U2, double s) {
    const Vec3 sn = s * U1.n, sf = s * U1.f;  // by blocks: no packed 6-vector copies
    M.topLeftCorner<3, 3>().noalias() -= sn * U2.n.transpose();
    M.topRightCorner<3, 3>().noalias() -= sn * U2.f.transpose();
    M.bottomLeftCorner<3, 3>().noalias() -= sf * U2.n.transpose();
    M.bottomRightCorner<3, 3>().noalias() -= sf * U2.f.transpose();
  }
};

// IA_parent += X^T IA X for an articulated inertia (X : A -> B), by blocks:
//   rotate every block by E, then shift by r:  R' = R,  Q' = Q + rx R,
//   P' = P - Q rx + rx Q^T - rx R rx.
// Added into the parent in place, block by block (see operator= on the copy of a temporary).
inline void add_to_parent(const Transform& X, const ArticulatedInertia& IA, ArticulatedInertia& IA_parent) {
  const Mat3 Et = X.E.transpose();
  const Mat3 P = Et * IA.M.topLeftCorner<3, 3>() * X.E;
  const Mat3 Q = Et * IA.M.topRightCorner<3, 3>() * X.E;
  const Mat3 R = Et * IA.M.bottomRightCorner<3, 3>() * X.E;
  const Mat3 rx = skew(X.r);
  const Mat3 rxR = rx * R;
  const Mat3 rxQt = rx * Q.transpose();  // = -(Q rx)^T
  const Mat3 Qp = Q + rxR;
  Mat6& out = IA_parent.M;
  out.topLeftCorner<3, 3>() += P + rxQt + rxQt.transpose() - rxR * rx;
  out.topRightCorner<3, 3>() += Qp;
  out.bottomLeftCorner<3, 3>() += Qp.transpose();
  out.bottomRightCorner<3, 3>() += R;
}

}  // namespace pyoptc
