"""A single rigid body (a URDF with one link and no joint): nv = 0 fixed, nv = 6 floating. The cross-check,
pyoptc check, operational space (C++ and CasADi) and the OCP take it: results from closed forms (a body
that cannot move has empty dynamics; a free body falls at g), errors that name the problem."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

import pyoptc
import pyoptc.symbolic as ps
from pyoptc.cli import main
from pyoptc.ocp import Problem

from robots import DATA

SINGLE = str(DATA / "odd_single_link.urdf")  # 2.5 kg, CoM (0.1, 0.2, 0.3)


@pytest.mark.parametrize("floating", [False, True], ids=["fixed", "floating"])
def test_crosscheck_and_pyoptc_check_run_on_a_single_body(floating, capsys):
    model = pyoptc.Model.from_urdf(SINGLE, floating_base=floating)
    assert model.nv == (6 if floating else 0)
    report = pyoptc.crosscheck(model, samples=2)
    assert report.passed, report
    assert report["operational_space (Mx)"].count > 0 and not report["operational_space (Mx)"].skipped
    args = ["check", SINGLE, "--samples", "2"] + (["--floating-base"] if floating else [])
    assert main(args) == 0
    assert "PASSED" in capsys.readouterr().out


def test_operational_space_of_a_body_that_cannot_move():
    """nv = 0: J is (6, 0), J M^-1 J^T = 0, so the undamped form is singular (ValueError naming the frame) and
    the damped one is Lambda = I / lambda^2 with no bias and no gravity term, in C++ and in CasADi alike."""
    model = pyoptc.Model.from_urdf(SINGLE)
    q = v = np.zeros(0)
    with pytest.raises(ValueError, match="only_link.*singular"):
        pyoptc.operational_space(model, q, v, "only_link")
    damped = pyoptc.operational_space(model, q, v, "only_link", damping=0.1)
    assert np.allclose(damped.Mx, np.eye(6) / 0.01, rtol=1e-12) and damped.J.shape == (6, 0)
    assert np.allclose(damped.Vx, 0.0) and np.allclose(damped.Gx, 0.0)
    Mx, Vx, Gx, J, Jdot_v = ps.functions(model).operational_space("only_link", damping=0.1)(q, v)
    assert np.allclose(np.array(Mx), damped.Mx, rtol=1e-12) and np.array(J).shape == (6, 0)
    assert np.allclose(np.array(Vx), 0.0) and np.allclose(np.array(Gx), 0.0)


def test_the_ocp_refuses_a_body_that_cannot_move_and_drops_a_free_one():
    fixed = pyoptc.Model.from_urdf(SINGLE)
    with pytest.raises(ValueError, match="no joint that moves.*floating_base=True"):
        Problem(fixed, N=4, T=1.0)
    free = pyoptc.Model.from_urdf(SINGLE, floating_base=True)
    prob = Problem(free, N=4, T=1.0).start([0, 0, 0, 0, 0, 0, 1.0]).minimize_effort()
    with pytest.warns(UserWarning, match="floating base has no contacts.*can only fall"):
        sol = prob.solve()
    assert sol.success and sol.verify().passed
    # a free body released at rest falls as z = -g t^2 / 2 (its base frame's origin too: it does not turn)
    assert sol.q[-1, 2] == pytest.approx(-0.5 * 9.81 * 1.0, rel=1e-9)
    assert np.abs(sol.q[:, 3:6]).max() < 1e-12 and not [w for w in sol.warnings if "collocation error" in w]
    with warnings.catch_warnings():  # no alarm without gravity: it floats
        warnings.simplefilter("error")
        Problem(free.copy_with(gravity=[0, 0, 0]), N=4, T=1.0).start([0, 0, 0, 0, 0, 0, 1.0]).minimize_effort().solve()
