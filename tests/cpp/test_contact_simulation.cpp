// The contact time stepper inside simulate(): closed forms of a ball and a sliding block, and its refusals.
#include <cmath>

#include <doctest/doctest.h>

#include "pyoptc/errors.hpp"
#include "pyoptc/simulate.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;

namespace {

// A free-floating cube of side a and mass m with a frame at each bottom corner and one at its centre.
std::string cube_urdf(double m, double a) {
  const double I = m * a * a / 6.0, h = a / 2;
  std::string urdf = "<robot name=\"cube\"><link name=\"cube\"><inertial><mass value=\"" + std::to_string(m) +
                     "\"/><inertia ixx=\"" + std::to_string(I) + "\" iyy=\"" + std::to_string(I) + "\" izz=\"" +
                     std::to_string(I) + "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>";
  const double corners[4][2] = {{h, h}, {-h, h}, {-h, -h}, {h, -h}};
  for (int i = 0; i < 4; ++i)
    urdf += "<link name=\"c" + std::to_string(i) + "\"/><joint name=\"j" + std::to_string(i) +
            "\" type=\"fixed\"><parent link=\"cube\"/><child link=\"c" + std::to_string(i) + "\"/><origin xyz=\"" +
            std::to_string(corners[i][0]) + " " + std::to_string(corners[i][1]) + " " + std::to_string(-h) + "\"/></joint>";
  return urdf + "</robot>";
}

struct Run {
  SimulationResult result;
  long slots = 0;
};

Run run(const Model& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0, std::shared_ptr<const ContactGeometry> contacts,
        int steps, Method method = Method::semi_implicit_euler) {
  SimulationOptions opt;
  opt.method = method, opt.dt = 1e-3, opt.steps = steps, opt.contacts = contacts;
  OpenLoop zero;
  zero.tau.rows = Eigen::MatrixXd::Zero(1, model.nv);
  Run r;
  simulate(model, q0, v0, zero, opt, r.result);
  r.slots = long(contacts->frames().size());
  return r;
}

}  // namespace

TEST_CASE("a cube resting on its four corners carries m g, exactly and without sinking") {
  const double m = 2.0, a = 0.2, g = 9.81;
  const auto model = model_from_urdf(cube_urdf(m, a), true, Vec3(0, 0, -g));
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(7), v0 = Eigen::VectorXd::Zero(6);
  q0 << 0, 0, a / 2, 0, 0, 0, 1;
  const auto ground = std::make_shared<GroundContact>(std::vector<std::string>{"c0", "c1", "c2", "c3"}, 0.0, 0.8, 0.0, 0.0);
  const Run r = run(*model, q0, v0, ground, 1000);
  const Eigen::Map<const RowMatrix> forces(r.result.contact_forces.data(), r.result.contact_forces.rows() * 4, 3);
  double fz = 0.0;
  for (int s = 0; s < 4; ++s) fz += r.result.contact_forces(1000, 3 * s + 2);
  CHECK(std::abs(fz - m * g) < 1e-9);
  CHECK(std::abs(r.result.q(1000, 2) - a / 2) < 1e-12);
  CHECK(r.result.contact_active.row(1000).all());
}

TEST_CASE("a block sliding at v0 stops after v0^2 / (2 mu g), at t = v0 / (mu g)") {
  const double m = 1.5, a = 0.1, g = 9.81, mu = 0.4, v = 1.2;
  const auto model = model_from_urdf(cube_urdf(m, a), true, Vec3(0, 0, -g));
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(7), v0 = Eigen::VectorXd::Zero(6);
  q0 << 0, 0, a / 2, 0, 0, 0, 1;
  v0[0] = v;
  const auto ground = std::make_shared<GroundContact>(std::vector<std::string>{"c0", "c1", "c2", "c3"}, 0.0, mu, 0.0, 0.0);
  const Run r = run(*model, q0, v0, ground, 600);
  const double t_stop = v / (mu * g), x_stop = v * v / (2 * mu * g), dt = 1e-3;
  long k = 0;
  while (k < 600 && r.result.v(k, 0) > 0.0) ++k;
  CHECK(std::abs(k * dt - t_stop) <= 1.01 * dt);
  CHECK(std::abs(r.result.q(600, 0) - x_stop) <= v * dt);  // semi-implicit Euler: within one step of travel
  CHECK(std::abs(r.result.q(600, 1)) < 1e-12);
}

TEST_CASE("contacts: not with dopri5, no start inside the ground, frames must move") {
  const auto model = model_from_urdf(cube_urdf(1.0, 0.1), true, Vec3(0, 0, -9.81));
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(7), v0 = Eigen::VectorXd::Zero(6);
  q0 << 0, 0, 0.05, 0, 0, 0, 1;
  const auto ground = std::make_shared<GroundContact>(std::vector<std::string>{"c0", "c1", "c2", "c3"}, 0.0, 0.5, 0.0, 0.0);
  CHECK_THROWS_WITH_AS(run(*model, q0, v0, ground, 10, Method::dopri5), doctest::Contains("not dopri5"), InvalidArgument);
  q0[2] = 0.04;  // every corner 1 cm inside
  CHECK_THROWS_WITH_AS(run(*model, q0, v0, ground, 10), doctest::Contains("'c0' starts 0.01 m"), InvalidArgument);
  const auto unknown = std::make_shared<GroundContact>(std::vector<std::string>{"nope"}, 0.0, 0.5, 0.0, 0.0);
  CHECK_THROWS_WITH_AS(run(*model, q0, v0, unknown, 10), doctest::Contains("unknown frame 'nope'"), InvalidArgument);
  CHECK_THROWS_AS(GroundContact({"c0"}, -0.1, 0.5, 0.0, 0.0), InvalidArgument);
  CHECK_THROWS_AS(GroundContact({"c0"}, 0.0, std::nan(""), 0.0, 0.0), InvalidArgument);
  CHECK_THROWS_AS(GroundContact({}, 0.0, 0.5, 0.0, 0.0), InvalidArgument);
}
