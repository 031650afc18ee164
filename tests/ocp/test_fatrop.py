"""FATROP behind the solver seam (pyoptc.ocp.fatrop on the stage form of pyoptc.ocp.stagewise), and the
Gauss-Newton Hessian: each against IPOPT with the exact Hessian on small problems (the same optimum, plans
verified by the C++ core), and the refusals that name what to do instead."""
from __future__ import annotations

import casadi as cs
import numpy as np
import pytest

from pyoptc.ocp import FatropSolver, IpoptSolver, Problem
from pyoptc.ocp.stagewise import stagewise

from small_problems import check_verified, double_integrator, hop, hopper, pendulum

pytestmark = pytest.mark.skipif(not cs.has_nlpsol("fatrop"), reason="CasADi without FATROP")


def swing_up(N=12) -> Problem:
    return Problem(pendulum(), N=N, T=1.0).start([0.0]).goal([np.pi]).minimize_effort()


@pytest.mark.parametrize("method, form", [("hermite-simpson", "inverse"), ("trapezoidal", "forward")])
def test_fatrop_reaches_ipopts_optimum_on_the_swing_up(method, form):
    prob = swing_up()
    ipopt = prob.solve(method=method, form=form)
    fatrop = prob.solve(method=method, form=form, solver="fatrop")
    assert ipopt.success and fatrop.success, fatrop.message
    assert fatrop.cost == pytest.approx(ipopt.cost, rel=1e-6)
    np.testing.assert_allclose(fatrop.q, ipopt.q, atol=1e-5)
    check_verified(fatrop)
    assert fatrop.iterations > 0 and fatrop.stats["fatrop"]["return_flag"] == 0
    warm = prob.solve(method=method, form=form, solver="fatrop", guess=ipopt)  # across solvers: from IPOPT's optimum
    assert warm.success and warm.iterations < fatrop.iterations and warm.cost == pytest.approx(ipopt.cost, rel=1e-6)
    for sol in (ipopt, fatrop):  # the time split of the solve: the oracle's functions, derivatives, the rest
        t = sol.timing
        assert t["functions"] > 0 and t["derivatives"] > 0 and t["solver"] > 0
        assert t["functions"] + t["derivatives"] + t["solver"] == pytest.approx(t["solve"], rel=1e-9)


def test_fatrop_on_dependent_contact_rows_fails_saying_to_use_ipopt():
    """At the hop's optimum 7 of its equality rows (the touchdown's, the goal's position and rest) are implied by
    the held foot's (found by Gram-Schmidt on the Jacobian there): IPOPT regularizes them and converges, FATROP's
    Riccati recursion does not; its failure says why and names IPOPT."""
    prob = hop(hopper(), N=8)
    ipopt, fatrop = prob.solve(), prob.solve(solver=FatropSolver({"max_iter": 40}))
    assert ipopt.success
    assert not fatrop.success and "solver='ipopt'" in fatrop.message


def test_fatrop_carries_a_free_horizon_stage_by_stage():
    """Minimum time: T is a decision variable of no stage; the stage form carries it as a state T_k with
    T_k+1 = T_k, and decodes the same T (a nearly bang-bang double integrator: T ~ 2 sqrt(d / a_max))."""
    prob = Problem(double_integrator(effort=4.0), N=10, T=(0.1, 5.0)).start([0.0]).goal([1.0])
    prob.minimize_time().minimize_effort(1e-3)
    ipopt, fatrop = prob.solve(method="trapezoidal"), prob.solve(method="trapezoidal", solver="fatrop")
    assert ipopt.success and fatrop.success, fatrop.message
    assert fatrop.T == pytest.approx(ipopt.T, rel=1e-6)
    assert 2 * np.sqrt(1.0 / 2.0) <= fatrop.T < 1.1 * 2 * np.sqrt(1.0 / 2.0)


def test_the_stage_form_is_the_same_nlp():
    """At the encoded point of any x, the stage form's rows are the original rows at their places, its gap
    rows are zero, its objective is the original's, and it decodes back to x."""
    prob = swing_up(N=6)
    tr = prob.transcribe()
    staged = stagewise(tr.block, tr.w_index, tr.places)
    x = np.random.default_rng(0).normal(size=tr.w_index.size)
    y, p = x[staged.source], tr.arguments(prob.spec()).p
    nlp = staged.block.functions(derivatives=False)["nlp"]
    g, f = (np.asarray(v).ravel() for v in cs.Function("o", [tr.nlp["x"], tr.nlp["p"]], [tr.nlp["g"], tr.nlp["f"]])(x, p))
    h, e = (np.asarray(v).ravel() for v in cs.Function("s", [nlp["x"], nlp["p"]], [nlp["g"], nlp["f"]])(y, p))
    np.testing.assert_allclose(h[staged.row], g, atol=1e-12)
    np.testing.assert_allclose(h[staged.gap], 0.0, atol=1e-12)
    assert e == pytest.approx(f, rel=1e-12)
    np.testing.assert_array_equal(staged.decode(y), x)
    assert staged.N == 6 and sum(staged.nx) + sum(staged.nu) == staged.block.n_x
    assert sum(staged.ng) + int(staged.gap.sum()) == staged.block.n_g


def test_fatrop_refuses_what_it_cannot_take_naming_it():
    prob = swing_up(N=4)
    with pytest.raises(ValueError, match="max_itr"):
        FatropSolver({"max_itr": 5})
    with pytest.raises(ValueError, match="ipopt_options are IPOPT's"):
        prob.solve(solver="fatrop", ipopt_options={"max_iter": 5})
    for hessian in ("limited-memory", "gauss-newton"):
        with pytest.raises(ValueError, match=f"exact Hessian only, not hessian='{hessian}'.*solver='ipopt'"):
            prob.solve(solver="fatrop", hessian=hessian)
    few = prob.solve(solver=FatropSolver({"max_iter": 2}))
    assert not few.success and few.status == "Maximum_Iterations_Exceeded" and "max_iter" in few.message


def test_the_gauss_newton_hessian_reaches_the_exact_optimum():
    """The constraints' curvature left out changes the steps, not the optimum (the KKT conditions are the
    same): same cost, same motion, a verified plan."""
    prob = swing_up()
    exact = prob.solve()
    gn = prob.solve(hessian="gauss-newton")
    assert gn.success, gn.message
    assert gn.cost == pytest.approx(exact.cost, rel=1e-6)
    np.testing.assert_allclose(gn.q, exact.q, atol=1e-5)
    check_verified(gn)


def test_ipopt_is_still_the_default_backend():
    prob = swing_up(N=6)
    assert prob.solve().stats["iter_count"] == prob.solve(solver=IpoptSolver()).stats["iter_count"]
