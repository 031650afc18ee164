// Featherstone's spatial algebra (spatial.hpp) against its 6x6 matrices: Plücker transforms of
// motions and forces (power m . f invariant), composition, inertias moved between frames, the
// classical-acceleration bias force, and the articulated inertia carried to the parent.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/spatial.hpp"

using namespace pyoptc;

namespace {

test::Rng rng;

Vec3 random3() { return rng.normal(3); }
Motion random_motion() { return {random3(), random3()}; }
Force random_force() { return {random3(), random3()}; }
Transform random_transform() {
  return Transform::from_pose(Eigen::Quaterniond(Eigen::Vector4d(rng.normal(4))).normalized().toRotationMatrix(), random3());
}
Inertia random_inertia() {
  const Mat3 A = Mat3::Random();
  return Inertia::from_com(1.0 + std::abs(rng.normal(1)[0]), random3(), A * A.transpose() + 0.1 * Mat3::Identity());
}
Vec6 wv(const Motion& m) { return (Vec6() << m.w, m.v).finished(); }
Vec6 nf(const Force& f) { return (Vec6() << f.n, f.f).finished(); }
// The 6x6 motion transform on (w, v): X = [E 0; -E [r]x E]
Mat6 matrix(const Transform& X) {
  Mat6 M = Mat6::Zero();
  M.topLeftCorner<3, 3>() = X.E;
  M.bottomRightCorner<3, 3>() = X.E;
  M.bottomLeftCorner<3, 3>() = -X.E * skew(X.r);
  return M;
}
Mat6 matrix(const Inertia& I) {  // on (w, v) -> (n, f)
  Mat6 M;
  M << I.Io, skew(I.h), -skew(I.h), I.m * Mat3::Identity();
  return M;
}

}  // namespace

TEST_CASE("Plücker transforms: X m, X* f = X^-T f, X^-1, X^T and composition agree with the 6x6 matrices") {
  for (int s = 0; s < 10; ++s) {
    const Transform X = random_transform(), Y = random_transform();
    const Motion m = random_motion();
    const Force f = random_force();
    const Mat6 Xm = matrix(X);
    CHECK((wv(X.apply(m)) - Xm * wv(m)).norm() < 1e-13);
    CHECK((nf(X.apply(f)) - Xm.inverse().transpose() * nf(f)).norm() < 1e-12);
    CHECK((wv(X.apply_inverse(X.apply(m))) - wv(m)).norm() < 1e-13);
    CHECK((nf(X.apply_transpose(f)) - Xm.transpose() * nf(f)).norm() < 1e-13);
    CHECK(std::abs(dot(X.apply(m), X.apply(f)) - dot(m, f)) < 1e-12);  // power does not depend on the frame
    CHECK((matrix(Y * X) - matrix(Y) * Xm).norm() < 1e-12);
    CHECK((X.pose().topLeftCorner<3, 3>() - X.rotation()).norm() == 0.0);
  }
}

TEST_CASE("cross products: crm(m1) m2 and the force cross product are the 6x6 [w]x blocks") {
  const Motion a = random_motion(), b = random_motion();
  Mat6 crm = Mat6::Zero();  // [w]x 0; [v]x [w]x
  crm.topLeftCorner<3, 3>() = skew(a.w);
  crm.bottomRightCorner<3, 3>() = skew(a.w);
  crm.bottomLeftCorner<3, 3>() = skew(a.v);
  CHECK((wv(cross(a, b)) - crm * wv(b)).norm() < 1e-14);
}

TEST_CASE("inertias: I m against its 6x6, from_com by the parallel-axis theorem, X^T I X moved to the parent") {
  for (int s = 0; s < 10; ++s) {
    const Inertia I = random_inertia();
    const Motion m = random_motion();
    CHECK((nf(I * m) - matrix(I) * wv(m)).norm() < 1e-13);
    // kinetic energy 1/2 m . I m = 1/2 mass |v_c|^2 + 1/2 w^T Ic w (c the center of mass)
    const Vec3 c = I.h / I.m, vc = m.v + m.w.cross(c);
    const Mat3 Ic = I.Io + I.m * skew(c) * skew(c);
    CHECK(0.5 * dot(m, I * m) == doctest::Approx(0.5 * I.m * vc.squaredNorm() + 0.5 * m.w.dot(Ic * m.w)).epsilon(1e-13));
    const Transform X = random_transform();
    const Inertia parent = transform_to_parent(X, I);
    CHECK((matrix(parent) - matrix(X).transpose() * matrix(I) * matrix(X)).norm() < 1e-12);
    for (int e = 0; e < 6; ++e)
      for (const double sign : {1.0, -1.0}) {
        double column[6];
        I.column(e, sign, column);
        CHECK((Eigen::Map<const Vec6>(column) - sign * matrix(I).col(e)).norm() == 0.0);
      }
  }
}

TEST_CASE("bias force with classical accelerations: I a_spatial + v x* I v = I a_classical + (w x Io w, w x (w x h))") {
  for (int s = 0; s < 10; ++s) {
    const Inertia I = random_inertia();
    const Motion v = random_motion(), a = random_motion();  // a: spatial acceleration
    const Motion a_classical(a.w, a.v + v.w.cross(v.v));
    const Vec6 Iv = matrix(I) * wv(v);
    Mat6 crf = Mat6::Zero();  // v x* = -crm(v)^T
    crf.topLeftCorner<3, 3>() = skew(v.w);
    crf.topRightCorner<3, 3>() = skew(v.v);
    crf.bottomRightCorner<3, 3>() = skew(v.w);
    const Vec6 expected = matrix(I) * wv(a) + crf * Iv;
    CHECK((nf(I * a_classical + I.bias(v.w)) - expected).norm() < 1e-12);
  }
}

TEST_CASE("articulated inertia: IA = I, and its carry X^T (IA - U D^-1 U^T) X to the parent, nj = 0, 1, 3") {
  for (const int nj : {0, 1, 3}) {
    CAPTURE(nj);
    const Inertia I = random_inertia();
    ArticulatedInertia IA;
    IA = I;
    CHECK((IA.M - matrix(I)).norm() == 0.0);
    const Motion m = random_motion();
    CHECK((nf(IA * m) - nf(I * m)).norm() < 1e-14);
    // U = IA S for nj random columns S, D = S^T U (positive definite)
    Eigen::Matrix<double, 6, Eigen::Dynamic> S = Eigen::Matrix<double, 6, Eigen::Dynamic>::Random(6, nj);
    Eigen::Matrix<double, 6, Eigen::Dynamic> U = IA.M * S;
    Force Uf[6];
    for (int k = 0; k < nj; ++k) Uf[k] = Force(U.col(k).head<3>(), U.col(k).tail<3>());
    Mat6 Dinv = Mat6::Zero();
    if (nj) Dinv.topLeftCorner(nj, nj) = (S.transpose() * U).inverse();
    const Transform X = random_transform();
    ArticulatedInertia parent;
    parent.M = Mat6::Identity();  // added to
    add_to_parent(X, IA, Uf, Dinv, nj, parent);
    const Mat6 Ia = IA.M - U * Dinv.topLeftCorner(nj, nj) * U.transpose();
    CHECK((parent.M - Mat6::Identity() - matrix(X).transpose() * Ia * matrix(X)).norm() < 1e-11);
    CHECK((parent.M - parent.M.transpose()).norm() == 0.0);
    if (nj == 1) {
      ArticulatedInertia unrolled;
      add_to_parent<1>(X, IA, Uf, Dinv, 1, unrolled);
      CHECK((unrolled.M - (parent.M - Mat6::Identity())).norm() < 1e-13);
    }
  }
}
