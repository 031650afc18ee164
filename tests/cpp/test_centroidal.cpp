// Center-of-mass Jacobian and centroidal momentum (centroidal.hpp), and the frame velocities of the
// second-order forward kinematics (kinematics.hpp): identities on the test tree, fixed and floating.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/centroidal.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/integrate.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::VectorXd;

TEST_CASE("A_G v = h_G, its linear rows = mass x J_com, h_G's rate = d/dt h_G, J_com v = d com/dt") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto model = model_from_urdf(test::tree_urdf, floating, Vec3(0, 0, -9.81));
    const int nq = model->nq, nv = model->nv;
    Data data(*model);
    test::Rng rng;
    const VectorXd q = rng.configuration(*model), v = rng.normal(nv), a = rng.normal(nv);
    forward_kinematics(*model, data, q);
    Eigen::Matrix<double, 6, Eigen::Dynamic> A(6, nv);
    Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, nv);
    centroidal_momentum_matrix(*model, data, A);
    com_jacobian(*model, data, J);
    CHECK((A.topRows<3>() - model->total_mass() * J).norm() < 1e-12 * A.norm());
    forward_kinematics(*model, data, q, v, a);
    const Vec6 h = centroidal_momentum(*model, data), rate = centroidal_momentum_rate(*model, data);
    CHECK((A * v - h).norm() < 1e-12 * h.norm());
    // along q(t) = q (+) (v t + a t^2 / 2), v(t) = v + a t (fixed base: exact coordinates)
    if (floating) continue;
    const double step = 1e-6;
    Vec6 hs[2];
    Vec3 cs[2];
    for (int s = 0; s < 2; ++s) {
      const double t = s ? -step : step;
      VectorXd qt(nq);
      integrate_configuration(*model, q, v * t + a * (t * t / 2), qt);
      forward_kinematics(*model, data, qt, v + a * t, VectorXd::Zero(nv));
      hs[s] = centroidal_momentum(*model, data);
      cs[s] = center_of_mass(*model, data);
    }
    CHECK(((hs[0] - hs[1]) / (2 * step) - rate).norm() < 1e-6 * std::max(1.0, rate.norm()));
    CHECK(((cs[0] - cs[1]) / (2 * step) - J * v).norm() < 1e-7);
  }
}

TEST_CASE("frame_velocity = J v in every reference; a frame fixed to the world does not move") {
  const auto model = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  Data data(*model);
  test::Rng rng;
  const VectorXd q = rng.configuration(*model), v = rng.normal(model->nv);
  forward_kinematics(*model, data, q, v, VectorXd::Zero(model->nv));
  for (const Reference ref : {Reference::local, Reference::world_aligned, Reference::world}) {
    Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model->nv);
    frame_jacobian(*model, data, model->frame_id("tool"), ref, J);
    CHECK((frame_velocity(*model, data, model->frame_id("tool"), ref) - J * v).norm() < 1e-12);
  }
  const auto fixed = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  Data fixed_data(*fixed);
  forward_kinematics(*fixed, fixed_data, rng.configuration(*fixed), rng.normal(fixed->nv), rng.normal(fixed->nv));
  CHECK(frame_acceleration(*fixed, fixed_data, fixed->frame_id("base"), Reference::world, true).norm() == 0.0);
}
