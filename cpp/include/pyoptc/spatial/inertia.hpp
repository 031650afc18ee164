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
  // 6x6, into out[0], out[stride], .., out[5 stride] = (n, f), I e = (Io e_k, e_k x h) for e = k < 3,
  // (h x e_k, m e_k) for e = 3 + k.
  // Written on scalars: a small vector filled by stores at run-time indices and read back whole stalls
  // the load.
  void column(int e, double s, double* out, long stride = 1) const {
    const int k = e % 3, k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    double* n[3] = {out, out + stride, out + 2 * stride};
    double* f[3] = {out + 3 * stride, out + 4 * stride, out + 5 * stride};
    if (e < 3) {
      *n[0] = s * Io(0, k), *n[1] = s * Io(1, k), *n[2] = s * Io(2, k);
      *f[k] = 0.0, *f[k1] = -s * h[k2], *f[k2] = s * h[k1];
    } else {
      *n[k] = 0.0, *n[k1] = s * h[k2], *n[k2] = -s * h[k1];
      *f[k] = s * m, *f[k1] = 0.0, *f[k2] = 0.0;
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
};

// IA_parent += X^T (IA - U D^-1 U^T) X for an articulated inertia IA (X : A -> B) and the nj columns U
// of IA S. By blocks, every block rotated, B' = E^T B E, then shifted by r,
// rx = [r]x:
//   R' = R,  Q' = Q + rx R,  P' = P - Q rx + rx Q^T - rx R rx = P + rx Q^T + (rx Q'^T)^T,
// so that P'_ij = P_ij + (r x Q_j.)_i + (r x Q'_i.)_j, with Q_j. row j of Q; and the rank-nj term as
// (X^T U) D^-1 (X^T U)^T, so that IA - U D^-1 U^T is never stored. On scalars (a matrix built entry by
// entry and read back whole, as skew(r) was, or the reverse, stalls the loads), the symmetric blocks
// only on and above the diagonal, added into the parent in place and mirrored. NJ: nj when fixed at
// compile time (the loops unrolled), else -1.
template <int NJ = -1>
EIGEN_ALWAYS_INLINE void add_to_parent(const Transform& X, const ArticulatedInertia& IA, const Force* U,
                                       const Mat6& Dinv, int nj, ArticulatedInertia& IA_parent) {
  if (NJ >= 0) nj = NJ;
  const Mat6& A = IA.M;
  const Mat3& E = X.E;
  const double r[3] = {X.r[0], X.r[1], X.r[2]};
  // (r x w)_i for the 3-vector w = (w0, w1, w2)
  auto cross = [&r](int i, double w0, double w1, double w2) {
    return i == 0 ? r[1] * w2 - r[2] * w1 : i == 1 ? r[2] * w0 - r[0] * w2 : r[0] * w1 - r[1] * w0;
  };
  double P[3][3], Q[3][3], R[3][3];
  {
    double tP[3][3], tQ[3][3], tR[3][3];  // B E
    for (int a = 0; a < 3; ++a)
      for (int j = 0; j < 3; ++j) {
        tP[a][j] = A(a, 0) * E(0, j) + A(a, 1) * E(1, j) + A(a, 2) * E(2, j);
        tQ[a][j] = A(a, 3) * E(0, j) + A(a, 4) * E(1, j) + A(a, 5) * E(2, j);
        tR[a][j] = A(3 + a, 3) * E(0, j) + A(3 + a, 4) * E(1, j) + A(3 + a, 5) * E(2, j);
      }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        Q[i][j] = E(0, i) * tQ[0][j] + E(1, i) * tQ[1][j] + E(2, i) * tQ[2][j];
        if (j < i) continue;
        P[i][j] = E(0, i) * tP[0][j] + E(1, i) * tP[1][j] + E(2, i) * tP[2][j];
        R[i][j] = E(0, i) * tR[0][j] + E(1, i) * tR[1][j] + E(2, i) * tR[2][j];
      }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < i; ++j) P[i][j] = P[j][i], R[i][j] = R[j][i];
  }
  double Qp[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Qp[i][j] = Q[i][j] + cross(i, R[0][j], R[1][j], R[2][j]);
  double y[6][6], w[6][6];  // [k][entry]: X^T U_k = (E^T n + r x E^T f, E^T f), and (X^T U D^-1)_k
  for (int k = 0; k < nj; ++k) {
    const Vec3& n = U[k].n;
    const Vec3& f = U[k].f;
    for (int e = 0; e < 3; ++e) y[k][3 + e] = E(0, e) * f[0] + E(1, e) * f[1] + E(2, e) * f[2];
    for (int e = 0; e < 3; ++e)
      y[k][e] = E(0, e) * n[0] + E(1, e) * n[1] + E(2, e) * n[2] + cross(e, y[k][3], y[k][4], y[k][5]);
  }
  for (int k = 0; k < nj; ++k)
    for (int e = 0; e < 6; ++e) {
      w[k][e] = 0.0;
      for (int l = 0; l < nj; ++l) w[k][e] += y[l][e] * Dinv(l, k);
    }
  double B[6][6];  // X^T IA X on and above the diagonal
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) B[i][j] = P[i][j] + cross(i, Q[j][0], Q[j][1], Q[j][2]) + cross(j, Qp[i][0], Qp[i][1], Qp[i][2]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      B[i][3 + j] = Qp[i][j];
      if (j >= i) B[3 + i][3 + j] = R[i][j];
    }
  Mat6& out = IA_parent.M;
  for (int b = 0; b < 6; ++b)
    for (int a = 0; a <= b; ++a) {
      double x = B[a][b];
      for (int k = 0; k < nj; ++k) x -= w[k][a] * y[k][b];
      out(a, b) += x;
      if (a != b) out(b, a) += x;
    }
}

}  // namespace pyoptc
