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
  // s I e for the unit motion e (0..2 angular, 3..5 linear, the [w; v] order): s times column e of the
  // 6x6, into out[0..5] = (n, f), I e = (Io e_k, e_k x h) for e = k < 3, (h x e_k, m e_k) for e = 3 + k.
  // Written on scalars: a small vector filled by stores at run-time indices and read back whole stalls
  // the load.
  void column(int e, double s, double* out) const {
    const int k = e % 3, k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    double* n = out;
    double* f = out + 3;
    if (e < 3) {
      n[0] = s * Io(0, k), n[1] = s * Io(1, k), n[2] = s * Io(2, k);
      f[k] = 0.0, f[k1] = -s * h[k2], f[k2] = s * h[k1];
    } else {
      n[k] = 0.0, n[k1] = s * h[k2], n[k2] = -s * h[k1];
      f[k] = s * m, f[k1] = 0.0, f[k2] = 0.0;
    }
  }
  // Velocity-product force for angular velocity w, with classical accelerations (see rnea.cpp):
  // I a + v x* I v = I a_classical + (w x Io w, w x (w x h)).
  Force bias(const Vec3& w) const { return {w.cross(Io * w), w.cross(w.cross(h))}; }
  Inertia operator+(const Inertia& o) const { return {m + o.m, h + o.h, Io + o.Io}; }
  Inertia& operator+=(const Inertia& o) { m += o.m; h += o.h; Io += o.Io; return *this; }

};

// out += an inertia whose rotation is already in A's axes (first moment h, rotational inertia Io about
// B's origin), referred to A's origin, B's origin being at r in A:
//   h' = h + m r,  Io' = Io - ([r]x[h]x + [h]x[r]x + m [r]x[r]x) = Io - (u r^T + r u^T) + 2 (r.u) 1,
// u = h + m r / 2  (with [a]x[b]x = b a^T - (a.b) 1). On scalars, inlined: the callers build h and Io
// entry by entry, and a whole-vector load of them would stall.
EIGEN_ALWAYS_INLINE void add_shifted(double m, const Vec3& h, const Mat3& Io, const Vec3& r, Inertia& out) {
  const double r0 = r[0], r1 = r[1], r2 = r[2];
  const double u0 = h[0] + 0.5 * m * r0, u1 = h[1] + 0.5 * m * r1, u2 = h[2] + 0.5 * m * r2;
  const double d = 2.0 * (r0 * u0 + r1 * u1 + r2 * u2);
  const double x01 = Io(0, 1) - u0 * r1 - r0 * u1, x02 = Io(0, 2) - u0 * r2 - r0 * u2, x12 = Io(1, 2) - u1 * r2 - r1 * u2;
  out.Io(0, 0) += Io(0, 0) - 2.0 * u0 * r0 + d;
  out.Io(1, 1) += Io(1, 1) - 2.0 * u1 * r1 + d;
  out.Io(2, 2) += Io(2, 2) - 2.0 * u2 * r2 + d;
  out.Io(0, 1) += x01, out.Io(1, 0) += x01;
  out.Io(0, 2) += x02, out.Io(2, 0) += x02;
  out.Io(1, 2) += x12, out.Io(2, 1) += x12;
  out.h[0] += h[0] + m * r0, out.h[1] += h[1] + m * r1, out.h[2] += h[2] + m * r2;
  out.m += m;
}

// X^T I X: an inertia given in B coordinates, expressed in A coordinates (X : A -> B), added to I_parent
// or returned.
EIGEN_ALWAYS_INLINE void add_to_parent(const Transform& X, const Inertia& I, Inertia& I_parent) {
  const Mat3 Et = X.E.transpose();
  add_shifted(I.m, Et * I.h, Et * I.Io * X.E, X.r, I_parent);
}
inline Inertia transform_to_parent(const Transform& X, const Inertia& I) {
  Inertia out;
  add_to_parent(X, I, out);
  return out;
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
