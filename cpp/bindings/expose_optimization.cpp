// Optimization: the linear-quadratic OCP solver (ocp_qp.hpp); the bindings convert, the solver decides.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <mutex>
#include <numeric>
#include <optional>
#include <type_traits>

#include "arrays.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/ocp_qp.hpp"

namespace py = pybind11;

namespace pyoptc::bind {

using Vectors = std::vector<Eigen::VectorXd>;

static void check_count(size_t got, size_t want, const char* what) {
  if (got != want)
    throw InvalidArgument(std::string("solve_ocp_qp: ") + what + " must have " + std::to_string(want) +
                          " stages, got " + std::to_string(got));
}

static py::array_t<double> stacked(const Vectors& v, Eigen::Index n) {
  py::array_t<double> out({static_cast<py::ssize_t>(v.size()), static_cast<py::ssize_t>(n)});
  auto a = out.mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i)
    for (Eigen::Index j = 0; j < n; ++j) a(static_cast<py::ssize_t>(i), j) = v[i][j];
  return out;
}

// An array of real numbers as float64, C-ordered (a NumPy array of those is read in place), else InvalidArgument:
// complex, object, string or date entries are refused by name (a cast would drop an imaginary part silently)
static Array numbers(const py::handle& h, const std::string& what) {
  const py::array raw = py::array::ensure(h);  // (as NumPy reads it, not cast yet)
  if (!raw) PyErr_Clear();
  const char kind = raw ? raw.dtype().kind() : 'O';
  Array a = kind == 'f' || kind == 'i' || kind == 'u' || kind == 'b' ? Array::ensure(raw)
                                                                    : py::reinterpret_steal<Array>(py::handle());
  if (!a) {
    PyErr_Clear();
    throw InvalidArgument("solve_ocp_qp: " + what + " must be an array of real numbers" +
                          (raw ? ", got dtype " + std::string(py::str(raw.dtype())) : std::string()));
  }
  return a;
}

// A vector (1-D array of real numbers), copied
static Eigen::VectorXd vector_of(const py::handle& h, const std::string& what) {
  const Array a = numbers(h, what);
  if (a.ndim() != 1)
    throw InvalidArgument("solve_ocp_qp: " + what + " must be a vector (1 dimension), got " +
                          std::to_string(a.ndim()) + " dimensions");
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

// One stage's block of an argument: float64, row-major (C order), borrowed from an Array
struct Block {
  const double* data;
  Eigen::Index rows, cols;
};

// Per-stage matrices (dims 2) or vectors (dims 1) from one stacked array (n, ...) or a sequence of arrays, each
// read in place (a NumPy float64 C-ordered array as it is; anything else converted once), its Array kept in
// ``keep`` for as long as the blocks are read. (Copying each stage into Eigen here, and again into the solver's
// form, was 11 % of a Solo12 jump's barrier step, and the allocations 18 %, by perf.)
static std::vector<Block> per_stage(const py::handle& h, const char* name, int dims, std::vector<Array>& keep) {
  std::vector<Block> out;
  if (py::isinstance<py::array>(h) && py::reinterpret_borrow<py::array>(h).ndim() == dims + 1) {
    const Array& a = keep.emplace_back(numbers(h, name));
    const py::ssize_t rows = a.shape(1), cols = dims == 2 ? a.shape(2) : 1;
    for (py::ssize_t k = 0; k < a.shape(0); ++k) out.push_back({a.data() + k * rows * cols, rows, cols});
    return out;
  }
  if (!py::isinstance<py::sequence>(h) || py::isinstance<py::str>(h))
    throw InvalidArgument(std::string("solve_ocp_qp: ") + name + " must be a sequence of " +
                          (dims == 2 ? "matrices" : "vectors") + " (one per stage) or their stacked array");
  size_t k = 0;
  for (const py::handle item : py::reinterpret_borrow<py::sequence>(h)) {
    const std::string what = std::string(name) + " of stage " + std::to_string(k++);
    const Array& a = keep.emplace_back(numbers(item, what));
    if (a.ndim() != dims)
      throw InvalidArgument("solve_ocp_qp: " + what + " must have " + std::to_string(dims) + " dimensions, got " +
                            std::to_string(a.ndim()));
    out.push_back({a.data(), a.shape(0), dims == 2 ? a.shape(1) : 1});
  }
  return out;
}

// The stages as views of the caller's arrays (their counts checked: N of A, B, b, S, R, r, D, N + 1 of the
// others), with the arrays they borrow: keep them alive while the views are read
struct Stages {
  std::vector<Array> arrays;
  std::vector<OcpQpStageView> views;
};

static void to_stages(const py::handle& A_, const py::handle& B_, const py::handle& b_, const py::handle& Q_,
                      const py::handle& S_, const py::handle& R_, const py::handle& q_, const py::handle& r_,
                      const py::handle& C_, const py::handle& D_, const py::handle& lg_, const py::handle& ug_,
                      Stages& out) {
  std::vector<Array>& keep = out.arrays;  // (the blocks point into the arrays' buffers, which their handles own)
  const auto A = per_stage(A_, "A", 2, keep), B = per_stage(B_, "B", 2, keep), Q = per_stage(Q_, "Q", 2, keep),
             S = per_stage(S_, "S", 2, keep), R = per_stage(R_, "R", 2, keep), C = per_stage(C_, "C", 2, keep),
             D = per_stage(D_, "D", 2, keep), b = per_stage(b_, "b", 1, keep), q = per_stage(q_, "q", 1, keep),
             r = per_stage(r_, "r", 1, keep), lg = per_stage(lg_, "lg", 1, keep), ug = per_stage(ug_, "ug", 1, keep);
  const size_t N = A.size();
  check_count(B.size(), N, "B");
  check_count(b.size(), N, "b");
  check_count(S.size(), N, "S");
  check_count(R.size(), N, "R");
  check_count(r.size(), N, "r");
  check_count(D.size(), N, "D");
  check_count(Q.size(), N + 1, "Q");
  check_count(q.size(), N + 1, "q");
  check_count(C.size(), N + 1, "C");
  check_count(lg.size(), N + 1, "lg");
  check_count(ug.size(), N + 1, "ug");
  const Block none{nullptr, 0, 0};  // (the last stage's A, B, b, S, R, r, D)
  auto matrix = [](const Block& m) { return OcpQpStageView::row_major(m.data, m.rows, m.cols); };
  auto vector = [](const Block& v) { return OcpQpStageView::Vector(v.data, v.rows); };
  for (size_t k = 0; k <= N; ++k) {
    const bool last = k == N;
    const Block& Ak = last ? none : A[k];
    const Block& Bk = last ? none : B[k];
    const Block& Sk = last ? none : S[k];
    const Block& Rk = last ? none : R[k];
    const Block& Dk = last ? none : D[k];
    const Block& bk = last ? none : b[k];
    const Block& rk = last ? none : r[k];
    out.views.emplace_back(matrix(Ak), matrix(Bk), matrix(Q[k]), matrix(Sk), matrix(Rk), matrix(C[k]), matrix(Dk),
                           vector(bk), vector(q[k]), vector(rk), vector(lg[k]), vector(ug[k]));
  }
}

// The per-stage vectors end to end (rows entries in all)
static Eigen::VectorXd joined(const Vectors& v, Eigen::Index rows) {
  Eigen::VectorXd out(rows);
  Eigen::Index at = 0;
  for (const Eigen::VectorXd& x : v) out.segment(at, x.size()) = x, at += x.size();
  return out;
}

// A flat array of every stage's rows, stacked, split into the stages' (their sizes)
static Vectors split(const Eigen::VectorXd& flat, const std::vector<Eigen::Index>& sizes, const char* name) {
  const Eigen::Index rows = std::accumulate(sizes.begin(), sizes.end(), Eigen::Index{0});
  if (flat.size() != rows)
    throw InvalidArgument(std::string("ocp_qp_barrier_step: ") + name + " must have " + std::to_string(rows) +
                          " entries (every stage's rows, stacked), got " + std::to_string(flat.size()));
  Vectors out;
  Eigen::Index at = 0;
  for (const Eigen::Index n : sizes) out.push_back(flat.segment(at, n)), at += n;
  return out;
}

// The point's flat arrays (each the stages' rows stacked) split by stage
static OcpQpBarrierPoint barrier_point(const std::vector<Eigen::Index>& sizes, const py::object& slack_lower,
                                       const py::object& slack_upper, const py::object& multiplier_lower,
                                       const py::object& multiplier_upper) {
  OcpQpBarrierPoint point;
  const py::object* flat[] = {&slack_lower, &slack_upper, &multiplier_lower, &multiplier_upper};
  std::vector<Eigen::VectorXd>* parts[] = {&point.slack_lower, &point.slack_upper, &point.multiplier_lower,
                                           &point.multiplier_upper};
  const char* names[] = {"slack_lower", "slack_upper", "multiplier_lower", "multiplier_upper"};
  for (int p = 0; p < 4; ++p) *parts[p] = split(vector_of(*flat[p], names[p]), sizes, names[p]);
  return point;
}

// A barrier system and its sizes, for its steps' arrays; step() serialized (it runs without the GIL and
// writes the system's workspace)
struct BarrierSystem {
  OcpQpBarrierSystem system;
  Eigen::Index nx, nu;
  std::vector<Eigen::Index> sizes;  // each stage's rows
  std::mutex busy;

  py::dict step(double mu, const py::object& lg, const py::object& ug) {
    if (lg.is_none() != ug.is_none())
      throw InvalidArgument("ocp_qp_barrier_step: give both moved bounds lg and ug, or neither");
    OcpQpBarrierStep res;
    if (lg.is_none()) {
      py::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(busy);
      res = system.step(mu);
    } else {
      const Vectors lower = split(vector_of(lg, "lg"), sizes, "lg"), upper = split(vector_of(ug, "ug"), sizes, "ug");
      py::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(busy);
      res = system.step(mu, lower, upper);
    }
    const Eigen::Index rows = std::accumulate(sizes.begin(), sizes.end(), Eigen::Index{0});
    py::dict out;
    out["ok"] = res.ok;
    out["status"] = res.status;
    out["primal_residual"] = res.primal_residual;
    out["dual_residual"] = res.dual_residual;
    out["factorizations"] = res.factorizations;
    if (!res.ok) return out;
    out["x"] = stacked(res.x, nx);
    out["u"] = stacked(res.u, nu);
    out["slack_lower"] = joined(res.direction.slack_lower, rows);
    out["slack_upper"] = joined(res.direction.slack_upper, rows);
    out["multiplier_lower"] = joined(res.direction.multiplier_lower, rows);
    out["multiplier_upper"] = joined(res.direction.multiplier_upper, rows);
    out["costates"] = stacked(res.costates, nx);
    py::list feedback;
    for (const auto& K : res.feedback) feedback.append(py::cast(K));
    out["feedback"] = feedback;
    return out;
  }
};

static std::unique_ptr<BarrierSystem> barrier_system(
    const py::object& A, const py::object& B, const py::object& b, const py::object& Q, const py::object& S,
    const py::object& R, const py::object& q, const py::object& r, const py::object& C, const py::object& D,
    const py::object& lg, const py::object& ug, const py::object& x_init_, const py::object& slack_lower,
    const py::object& slack_upper, const py::object& multiplier_lower, const py::object& multiplier_upper,
    double feedback_weight) {
  Stages stages;
  to_stages(A, B, b, Q, S, R, q, r, C, D, lg, ug, stages);
  const Eigen::VectorXd x_init = vector_of(x_init_, "x_init");
  std::vector<Eigen::Index> sizes;
  for (const OcpQpStageView& stage : stages.views) sizes.push_back(stage.lg.size());
  const Eigen::Index nu = stages.views.size() > 1 ? stages.views[0].B.cols() : 0;
  const OcpQpBarrierPoint point = barrier_point(sizes, slack_lower, slack_upper, multiplier_lower, multiplier_upper);
  py::gil_scoped_release release;  // (released before, so re-acquired before, the arrays of stages are let go)
  return std::unique_ptr<BarrierSystem>(
      new BarrierSystem{OcpQpBarrierSystem(stages.views, x_init, point, feedback_weight), x_init.size(), nu,
                        std::move(sizes), {}});
}

void expose_optimization(py::module_& m) {
  m.def(
      "solve_ocp_qp",
      [](const py::object& A, const py::object& B, const py::object& b, const py::object& Q, const py::object& S,
         const py::object& R, const py::object& q, const py::object& r, const py::object& C, const py::object& D,
         const py::object& lg, const py::object& ug, const py::object& x_init_, double tolerance,
         int max_iterations, double feedback_weight, const std::optional<Vectors>& active_set) {
        Stages stages;
        to_stages(A, B, b, Q, S, R, q, r, C, D, lg, ug, stages);
        const Eigen::VectorXd x_init = vector_of(x_init_, "x_init");
        const size_t N = stages.views.size() - 1;
        const Eigen::Index nu = N ? stages.views[0].B.cols() : 0;
        OcpQpActiveSet guess;  // (read as numbers: 0.5 or 2**40 are refused, not truncated or wrapped)
        for (const Eigen::VectorXd& a : active_set.value_or(Vectors{})) {
          Eigen::VectorXi g(a.size());
          for (Eigen::Index i = 0; i < a.size(); ++i) g[i] = (a[i] == -1.0 || a[i] == 0.0 || a[i] == 1.0) ? static_cast<int>(a[i]) : 2;
          guess.push_back(g);
        }
        OcpQpResult res;
        {
          py::gil_scoped_release release;
          res = solve_ocp_qp(stages.views, x_init, {tolerance, max_iterations, feedback_weight}, guess);
        }
        py::dict out;
        out["x"] = stacked(res.x, x_init.size());
        out["u"] = stacked(res.u, nu);
        py::list mult;
        for (const auto& v : res.multipliers) mult.append(py::cast(v));
        out["multipliers"] = mult;
        out["costates"] = stacked(res.costates, x_init.size());
        py::list feedback;
        for (const auto& K : res.feedback) feedback.append(py::cast(K));
        out["feedback"] = feedback;
        py::list active;
        for (const auto& a : res.active_set) active.append(py::cast(a));
        out["active_set"] = active;
        out["warm_started"] = res.warm_started;
        out["factorizations"] = res.factorizations;
        out["iterations"] = res.iterations;
        out["converged"] = res.converged;
        out["status"] = res.status;
        out["objective"] = res.objective;
        out["violation"] = res.violation;
        out["complementarity"] = res.complementarity;
        out["dual_residual"] = res.dual_residual;
        return out;
      },
      py::arg("A"), py::arg("B"), py::arg("b"), py::arg("Q"), py::arg("S"), py::arg("R"), py::arg("q"), py::arg("r"),
      py::arg("C"), py::arg("D"), py::arg("lg"), py::arg("ug"), py::arg("x_init"), py::kw_only(),
      py::arg("tolerance") = 1e-10, py::arg("max_iterations") = 100, py::arg("feedback_weight") = 0.0,
      py::arg("active_set") = py::none(),
      R"(Solve the linear-quadratic optimal control problem with stage rows

    min  sum_{k<N} 1/2 [x;u]^T [[Q, S^T], [S, R]] [x;u] + q^T x + r^T u  +  1/2 x_N^T Q_N x_N + q_N^T x_N
    s.t. x_0 = x_init,  x_{k+1} = A_k x_k + B_k u_k + b_k,
         lg_k <= C_k x_k + D_k u_k <= ug_k   (k = 0..N; no D_N; +-inf drops a side; lg = ug: an equality)

by a primal-dual interior point (Mehrotra's predictor-corrector) with a Riccati recursion over the stages for
each Newton step (Rao, Wright & Rawlings 1998; HPIPM's method): O(N (nx + nu)^3) per iteration. Units: the
problem's own (the solver is dimensionless).

A, B, b, S, R, r, D: N stages each (sequences or stacked arrays): A (nx, nx), B (nx, nu), b (nx,), S (nu, nx),
R (nu, nu), r (nu,), D (ng_k, nu); Q (nx, nx), q (nx,), C (ng_k, nx), lg, ug (ng_k,): N + 1 stages (the last
the terminal one); ng_k may differ per stage (0: an empty (0, nx) C and (0, nu) D). Q and R are symmetrized;
the Hessian must be positive definite on the controls once the rows' barrier is added (positive
semi-definite on the states). tolerance: on the complementarity, the rows' violation and the reduced
gradient, relative to the data's largest entries.

Returns {x (N + 1, nx), u (N, nu), multipliers: N + 1 arrays (ng_k,) in CasADi's conic sign convention
(> 0 where the upper bound is active, < 0 on a lower one; near the solution from the active set's
equality-constrained problem, exact to round-off; at a degenerate vertex, more active rows than the variables
they bind as a friction pyramid at a zero force, one choice of the right signs among many), costates
(N + 1, nx): the multipliers pi_k of the dynamics into x_k (pi_0 of x_0 = x_init; pi_N = dL/dx_N,
pi_k = dL/dx_k + A_k^T pi_(k+1) with L = objective + multipliers^T rows), feedback: N
arrays K_k (nu, nx), the gains of the Riccati factorization of the last Newton system (du_k = K_k dx_k + k_k
minimizes the step's quadratic model over
dx_(k+1) = A_k dx_k + B_k du_k with each stage's Hessian [[Q, S^T], [S, R]] + G^T diag(w) G + E^T E / delta:
E the equality rows, delta = 1e-6 / max|H|, G the inequality rows with the barrier's weights w = lambda / s,
or, once the solution is polished, w = 1e6 max|H| / |row|^2 (at most 1 / delta) on the active rows and 0 on the others; with no rows, the
finite-horizon LQR's gains; feedback_weight > 0: instead at the returned iterate with every weight capped,
w = min(lambda / s, feedback_weight) and feedback_weight on the equality rows, rows held softly; for a
closed-loop rollout of a nonlinear model; empty if no factorization succeeded), active_set: N + 1 int arrays
(ng_k,), the rows held at the solution (+1 the upper bound, -1 the lower one, 0 free; 0 on equality rows; a
row whose multiplier exceeds 1e-3 times its slack: an unpolished solution's weakly active rows count as held),
warm_started, iterations (interior-point iterations), factorizations (the Riccati factorizations in all: the
iterations, the active sets tried and the gains; the solve's cost), converged, status ("converged": complementary and feasible to the tolerance and
stationary, polished, or else no longer moving, or the barrier weights of the active rows overflowed there;
"max_iterations"; "singular": a stage's Newton system could not be
factored before, the Hessian not positive definite on the controls or the rows infeasible; "diverged": a
non-finite step, the rows likely infeasible; x and u are then the last finite iterate), objective,
violation (the rows' largest excess over their bounds), complementarity (s^T lambda / m), dual_residual
(the largest reduced gradient of the Lagrangian along the controls)}.
active_set (optional): a guess of that active set in the same form (a previous solve's, e.g. the last SQP
iteration's QP), a warm start: that set's equality-constrained problem is solved first and corrected by the
primal-dual active-set update (a few Riccati factorizations); the interior point runs only if that does not
reach the solution (warm_started False). The result is the same solution either way, to the tolerance.
ValueError on inconsistent sizes, non-finite data, lg > ug, or an active_set guess not of N + 1 arrays (ng_k,)
of -1, 0, 1.)");

  m.def(
      "ocp_qp_barrier_step",
      [](const py::object& A, const py::object& B, const py::object& b, const py::object& Q, const py::object& S,
         const py::object& R, const py::object& q, const py::object& r, const py::object& C, const py::object& D,
         const py::object& lg, const py::object& ug, const py::object& x_init, const py::object& slack_lower,
         const py::object& slack_upper, const py::object& multiplier_lower, const py::object& multiplier_upper,
         double mu, double feedback_weight) {
        if (!(mu > 0) || !std::isfinite(mu)) throw InvalidArgument("ocp_qp_barrier_step: mu must be finite and > 0");
        return barrier_system(A, B, b, Q, S, R, q, r, C, D, lg, ug, x_init, slack_lower, slack_upper,
                              multiplier_lower, multiplier_upper, feedback_weight)
            ->step(mu, py::none(), py::none());
      },
      py::arg("A"), py::arg("B"), py::arg("b"), py::arg("Q"), py::arg("S"), py::arg("R"), py::arg("q"), py::arg("r"),
      py::arg("C"), py::arg("D"), py::arg("lg"), py::arg("ug"), py::arg("x_init"), py::kw_only(),
      py::arg("slack_lower"), py::arg("slack_upper"), py::arg("multiplier_lower"), py::arg("multiplier_upper"),
      py::arg("mu"), py::arg("feedback_weight") = 0.0,
      R"(One Newton step of the barrier subproblem of solve_ocp_qp's problem (the same stages and x_init) from a
given primal-dual point of its rows: an interior point's iteration on a nonlinear OCP whose linearization
this QP is, with its slacks and multipliers carried across the iterations (FATROP's, IPOPT's).

The point, each the stages' rows stacked (sum_k ng_k,): slack_lower (row - lg), slack_upper (ug - row), > 0 on
each side with a finite bound, multiplier_lower, multiplier_upper (> 0 there; an equality row's multiplier,
free, in multiplier_upper); the other entries are not read. From the rollout of x_init with u = 0 and that point, one
Newton step of the KKT system with s o lambda = mu (mu > 0), its Riccati factorization with the barrier
weights lambda / s. Units: the problem's own (the solver is dimensionless).

Returns {ok (False: the Newton system could not be factored, or the step is not finite), status,
primal_residual (at the point: the largest |row + slack - bound|), dual_residual (there: the largest reduced
gradient of the Lagrangian along the controls), factorizations, and when ok: x (N + 1, nx), u (N, nu) (the
rollout plus the step), slack_lower, slack_upper, multiplier_lower, multiplier_upper (the steps, same layout,
0 where not read), costates (N + 1, nx) at the full step's iterate (as solve_ocp_qp's), feedback (N gains
K_k (nu, nx), as solve_ocp_qp's: the Newton system's, or with feedback_weight > 0 its weights capped)}. The
equality rows are solved exactly (the regularized step refined on the same factorization). ValueError as
solve_ocp_qp's, and on a point of the wrong sizes, a non-positive or non-finite slack or multiplier of a
bounded side, or mu <= 0. One step of OcpQpBarrierSystem, which gives several from one factorization.)");

  py::class_<BarrierSystem>(m, "OcpQpBarrierSystem",
                            R"(The Newton system of ocp_qp_barrier_step at one primal-dual point, factored once: its
steps for several mu (an interior point whose mu falls at the same iterate) and with the rows' bounds
moved (IPOPT's second-order correction: the same rows, point and factorization; Waechter &
Biegler, Math. Prog. 106, 2006, sec. 2.4), each by one backward and forward solve on that
factorization.
OcpQpBarrierSystem(stages, x_init, point).step(mu) is ocp_qp_barrier_step(stages, x_init, point, mu=mu),
to the bit.)")
      .def(py::init(&barrier_system), py::arg("A"), py::arg("B"), py::arg("b"), py::arg("Q"), py::arg("S"),
           py::arg("R"), py::arg("q"), py::arg("r"), py::arg("C"), py::arg("D"), py::arg("lg"), py::arg("ug"),
           py::arg("x_init"), py::kw_only(), py::arg("slack_lower"), py::arg("slack_upper"),
           py::arg("multiplier_lower"), py::arg("multiplier_upper"), py::arg("feedback_weight") = 0.0,
           R"(The system of ocp_qp_barrier_step's stages, x_init and point (its arguments but mu; its ValueErrors).)")
      .def("step", &BarrierSystem::step, py::arg("mu"), py::kw_only(), py::arg("lg") = py::none(),
           py::arg("ug") = py::none(),
           R"(The step toward s o lambda = mu (mu > 0), ocp_qp_barrier_step's dict (ok False, status "singular",
if the system could not be factored). lg, ug (sum_k ng_k,) each, the stages' rows stacked as the point's
arrays: the step of the same rows with these bounds instead (a second-order correction's), which must keep the
rows' equalities (lg = ug) and finite sides, lg <= ug (ValueError naming the stage and row otherwise).)")
      .def_property_readonly("factorizations", [](const BarrierSystem& s) { return s.system.factorizations(); },
                             "The Riccati factorizations made (1, or 2 with feedback_weight > 0: the gains' own).");
}

}  // namespace pyoptc::bind
