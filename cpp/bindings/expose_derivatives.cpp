// rnea_derivatives / aba_derivatives: converted and batched as rnea / aba (expose_algorithms.cpp);
// integrate / difference: the tangent-space convention (q (+) d) those derivatives are taken in.
#include <array>
#include <utility>

#include "arrays.hpp"
#include "state_arguments.hpp"
#include "pyoptc/derivatives.hpp"
#include "pyoptc/integrate.hpp"

namespace pyoptc::bind {

template <size_t K, size_t... J>
static std::array<Eigen::Map<Eigen::MatrixXd>, K> maps(const std::array<double*, K>& p, long offset, long nv,
                                                        std::index_sequence<J...>) {
  return {Eigen::Map<Eigen::MatrixXd>(p[J] + offset, nv, nv)...};
}

// K outputs of shape (nv, nv), or (N, nv, nv) for a batch evaluated with the GIL released, written
// into the K arrays of the tuple `out` when it is not None (each checked by output());
// f(i, outputs) fills item i of each, as column-major Eigen maps of the C-ordered buffers (then
// transposed in place: no temporary, no second pass over memory).
template <size_t K, class F>
static py::tuple evaluate_matrices(long N, long nv, const py::handle& out, const std::vector<const Input*>& inputs,
                                   F&& f) {
  const auto shape = batch_shape(N, {nv, nv});
  if (!out.is_none() && !(py::isinstance<py::tuple>(out) && py::len(out) == K))
    throw InvalidArgument("out must be a tuple of " + std::to_string(K) + " arrays, one per result, or None");
  std::vector<py::array_t<double>> arrays;
  std::array<double*, K> p;
  // New results are views of one (K, *shape) array: one allocation, which the C library keeps for
  // the next call, where K separate ones of a large batch were returned to the system on each call
  // and paid a page fault per 4 kB when written again (Talos, 100 states: ~12 us a state).
  std::vector<py::ssize_t> block_shape = shape;
  block_shape.insert(block_shape.begin(), py::ssize_t(K));
  const py::array_t<double> block = out.is_none() ? py::array_t<double>(block_shape) : py::array_t<double>();
  for (size_t j = 0; j < K; ++j) {
    if (out.is_none())
      arrays.push_back(py::reinterpret_borrow<py::array_t<double>>(block[py::int_(j)]));
    else
      arrays.push_back(output(PyTuple_GET_ITEM(out.ptr(), j), shape, "out[" + std::to_string(j) + "]", inputs, arrays));
    p[j] = arrays[j].mutable_data();
  }
  using Map = Eigen::Map<Eigen::MatrixXd>;
  const auto item = [&](long i) {
    std::array<Map, K> m = maps(p, i * nv * nv, nv, std::make_index_sequence<K>());
    f(i, m);
    for (auto& x : m) x.transposeInPlace();
  };
  if (N < 0) {
    item(0);
  } else {
    py::gil_scoped_release release;
    for (long i = 0; i < N; ++i) item(i);
  }
  for (size_t j = 0; j < K; ++j) check_finite_result(p[j], nv * nv, N < 0 ? 1 : N, inputs);
  if (!out.is_none()) return py::reinterpret_borrow<py::tuple>(out);
  py::tuple result(K);
  for (size_t j = 0; j < K; ++j) result[j] = arrays[j];
  return result;
}

void expose_derivatives(py::module_& m) {
  m.def(
      "rnea_derivatives",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& a, const py::object& fext,
         const py::handle& out) {
        StateArguments in(model, q, v, a, "a", fext);
        return evaluate_matrices<2>(in.batch, model.nv, out, in.inputs(), [&](long i, auto& d) {
          rnea_derivatives(model, *in.data, in.q.row(i), in.v.row(i), in.x.row(i), d[0], d[1], in.fext(i));
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("a"), py::arg("fext") = py::none(), py::kw_only(),
      py::arg("out") = py::none(),
      R"doc(Analytical derivatives of inverse dynamics tau = rnea(q, v, a, fext): (dtau_dq, dtau_dv).

q (nq,), v (nv,), a (nv,) give two (nv, nv) matrices; (N, nq), (N, nv), (N, nv) give (N, nv, nv)
ones. dtau_dq [N m/rad | N/m] is taken in the tangent space: q is perturbed as q (+) dq, dq (nv,),
for a floating base the pose M exp(dq) with dq = [linear; angular] in the base frame (as v;
Pinocchio's convention). dtau_dv [N m s/rad | N s/m] includes friction: viscous b, plus
c (1 - tanh^2(v/eps)) / eps for a smoothed Coulomb law (the step c sign(v) counts 0). The third
derivative, dtau/da, is the mass matrix crba(model, q) (armature included).
fext: optional {link name: wrench (6,) [fx, fy, fz, tx, ty, tz]} as for rnea, held fixed in the
links' frames. O(n d) recursive algorithm (Carpentier & Mansard, RSS 2018), d the tree's depth.
out: optional tuple of two preallocated float64 C-contiguous writeable arrays of the results' shape,
(nv, nv) or (N, nv, nv), distinct, written in place; the tuple is returned.)doc");

  m.def(
      "aba_derivatives",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& tau, const py::object& fext,
         const py::handle& out) {
        StateArguments in(model, q, v, tau, "tau", fext);
        return evaluate_matrices<3>(in.batch, model.nv, out, in.inputs(), [&](long i, auto& d) {
          aba_derivatives(model, *in.data, in.q.row(i), in.v.row(i), in.x.row(i), d[0], d[1], d[2], in.fext(i));
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("fext") = py::none(), py::kw_only(),
      py::arg("out") = py::none(),
      R"doc(Analytical derivatives of forward dynamics a = aba(q, v, tau, fext): (da_dq, da_dv, da_dtau).

q (nq,), v (nv,), tau (nv,) give three (nv, nv) matrices; (N, .) batches give (N, nv, nv) ones.
Units for revolute joints: da_dq [1/s^2], da_dv [1/s], da_dtau [1/(kg m^2)] (prismatic rows and
columns in m instead of rad).
da_dtau = M(q)^-1 and da_dx = -M^-1 dtau_dx at (q, v, aba(q, v, tau)), dtau_dx from
rnea_derivatives (same tangent-space convention for q, friction and fext). M is factored with the
tree's sparsity (L^T D L, Featherstone 2008, sec. 6.5). Raises ValueError when M(q) is singular.
out: optional tuple of three preallocated float64 C-contiguous writeable arrays of the results'
shape, (nv, nv) or (N, nv, nv), distinct, written in place; the tuple is returned.)doc");

  using VecMap = Eigen::Map<Eigen::VectorXd>;
  m.def(
      "integrate",
      [](const Model& model, const py::handle& q, const py::handle& d, const py::handle& out) {
        const Input Q = to_input(q, "q", model.nq, true), D = to_input(d, "d", model.nv, true);
        check_configuration(model, Q);
        return evaluate(batch_size({&Q, &D}), {model.nq}, out, {&Q, &D}, [&](long i, double* p) {
          integrate_configuration(model, Q.row(i), D.row(i), VecMap(p, model.nq));
        });
      },
      py::arg("model"), py::arg("q"), py::arg("d"), py::kw_only(), py::arg("out") = py::none(),
      R"doc(q (+) d: the configuration reached from q (nq,) along the tangent vector d (nv,) — the perturbation
in which rnea_derivatives and aba_derivatives are taken. Returns (nq,), or (N, nq) for (N, .) batches.

A 1-dof joint moves q_k + d_k [rad | m]. A floating base (position p, unit quaternion Q, rotation R)
moves to p + R d_lin and Q (x) exp(d_ang), d = [linear; angular] in the base frame (as v). This is
Pinocchio's integrate to first order in d; Pinocchio couples translation and rotation (exp on SE(3)),
and the two agree exactly when d_lin or d_ang is zero. The quaternion q[3:7] = [qx, qy, qz, qw]
may have any non-zero length; the result's has length 1. out: optional preallocated array of the
result's shape (float64, C-contiguous, writeable), written in place and returned.)doc");

  m.def(
      "difference",
      [](const Model& model, const py::handle& q0, const py::handle& q1, const py::handle& out) {
        const Input Q0 = to_input(q0, "q0", model.nq, true), Q1 = to_input(q1, "q1", model.nq, true);
        check_configuration(model, Q0);
        check_configuration(model, Q1);
        return evaluate(batch_size({&Q0, &Q1}), {model.nv}, out, {&Q0, &Q1}, [&](long i, double* p) {
          difference_configuration(model, Q0.row(i), Q1.row(i), VecMap(p, model.nv));
        });
      },
      py::arg("model"), py::arg("q0"), py::arg("q1"), py::kw_only(), py::arg("out") = py::none(),
      R"doc(The tangent vector d (nv,) with integrate(model, q0, d) = q1 (q0, q1 (nq,) or (N, nq) batches; returns
(nv,) or (N, nv)). A 1-dof joint gives q1_k - q0_k [rad | m]; a floating base d_lin = R0^T (p1 - p0)
and d_ang = log(conj(Q0) (x) Q1) in the base frame, the rotation of the shorter way (|d_ang| <= pi;
Q and -Q are the same orientation). out: optional preallocated array of the result's shape (float64,
C-contiguous, writeable), written in place and returned.)doc");

  m.def(
      "integrate_derivatives",
      [](const Model& model, const py::handle& q, const py::handle& d, const py::handle& out) {
        const Input Q = to_input(q, "q", model.nq, true), D = to_input(d, "d", model.nv, true);
        check_configuration(model, Q);
        return evaluate_matrices<2>(batch_size({&Q, &D}), model.nv, out, {&Q, &D}, [&](long i, auto& J) {
          integrate_derivatives(model, Q.row(i), D.row(i), J[0], J[1]);
        });
      },
      py::arg("model"), py::arg("q"), py::arg("d"), py::kw_only(), py::arg("out") = py::none(),
      R"doc(The Jacobians (dq_dq, dq_dd) of q1 = integrate(model, q, d) in the tangent spaces, Pinocchio's
dIntegrate ARG0 and ARG1: integrate(q1, dq_dq e) = integrate(integrate(q, e), d) and
integrate(q1, dq_dd e) = integrate(q, d + e) to first order in e (nv,).

q (nq,), d (nv,) give two (nv, nv) matrices; (N, nq), (N, nv) batches give (N, nv, nv) ones. Block
diagonal, functions of d alone: 1 for a 1-dof joint; a ball joint (rotation vector w of d) Exp(w)^T
and the right Jacobian of SO(3) Jr(w) (Sola, Deray & Atchuthan, "A micro Lie theory", 2018); a
floating base (which moves on R^3 x SO(3), as integrate) adds the position rows Exp(w)^T [I, -[d_lin]x]
and Exp(w)^T. Entries are dimensionless (rad/rad, m/m), the base's -[d_lin]x block [m/rad]. Equal to
Pinocchio's for fixed-base models; for a floating base only at d = 0 (Pinocchio's SE(3) exp couples
translation and rotation). out: optional tuple of two preallocated float64
C-contiguous writeable arrays of the results' shape, distinct, written in place; the tuple is returned.)doc");

  m.def(
      "difference_derivatives",
      [](const Model& model, const py::handle& q0, const py::handle& q1, const py::handle& out) {
        const Input Q0 = to_input(q0, "q0", model.nq, true), Q1 = to_input(q1, "q1", model.nq, true);
        check_configuration(model, Q0);
        check_configuration(model, Q1);
        return evaluate_matrices<2>(batch_size({&Q0, &Q1}), model.nv, out, {&Q0, &Q1}, [&](long i, auto& J) {
          difference_derivatives(model, Q0.row(i), Q1.row(i), J[0], J[1]);
        });
      },
      py::arg("model"), py::arg("q0"), py::arg("q1"), py::kw_only(), py::arg("out") = py::none(),
      R"doc(The Jacobians (dd_dq0, dd_dq1) of d = difference(model, q0, q1) in the tangent spaces, Pinocchio's
dDifference ARG0 and ARG1: difference(integrate(q0, e), q1) = d + dd_dq0 e and
difference(q0, integrate(q1, e)) = d + dd_dq1 e to first order in e (nv,).

q0, q1 (nq,) give two (nv, nv) matrices; (N, nq) batches give (N, nv, nv) ones. Block diagonal: -1 and 1
for a 1-dof joint; a ball joint (w its rows of d) -Jl(w)^-1 and Jr(w)^-1 of SO(3); a floating base adds
the position rows [-I, [d_lin]x] and Exp(w). Entries are dimensionless (rad/rad, m/m), the base's [d_lin]x
block [m/rad]. dd_dq1 is the inverse of integrate_derivatives' dq_dd at
(q0, d). At a relative turn of exactly pi (where difference jumps to the other shorter way) they are
those of the turn difference returns. out: as for integrate_derivatives.)doc");
}

}  // namespace pyoptc::bind
