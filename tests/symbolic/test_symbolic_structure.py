"""CasADi twins of coriolis_matrix, coriolis/centrifugal_coefficients and operational_space
against the C++ core (and their rows in pyoptc.crosscheck)."""

import casadi as cs
import numpy as np
import pytest

import pyoptc
import pyoptc.symbolic as ps
from oracles import assert_close, robot_pair
from pyoptc.models import human_arm
from craig import craig_model_with_tip

RTOL = 1e-9


@pytest.mark.parametrize("name", ["panda", "solo12"])
def test_coriolis_matrix_twin(name, rng):
    pair = robot_pair(name)
    fns = ps.functions(pair.model)
    for _ in range(3):
        q, v, _a = pair.random_state(rng)
        assert_close(np.array(fns.coriolis_matrix(q, v)), pyoptc.coriolis_matrix(pair.model, q, v), RTOL, name)
    # SX in -> SX out; MX in -> MX out
    assert isinstance(fns.coriolis_matrix(cs.SX.sym("q", pair.model.nq), cs.SX.sym("v", pair.model.nv)), cs.SX)
    assert isinstance(fns.coriolis_matrix(cs.MX.sym("q", pair.model.nq), cs.MX.sym("v", pair.model.nv)), cs.MX)


def test_coefficient_twins_on_the_human_arm(rng):
    model = human_arm()
    fns = ps.functions(model)
    for _ in range(3):
        q = pyoptc.random_configuration(model, rng)
        assert_close(np.array(fns.coriolis_coefficients(q)), pyoptc.coriolis_coefficients(model, q), RTOL, "B")
        assert_close(np.array(fns.centrifugal_coefficients(q)), pyoptc.centrifugal_coefficients(model, q), RTOL, "Cc")


@pytest.mark.parametrize("part", ["full", "position", [0, 2, 4]])
def test_operational_space_twin(part, rng):
    model = human_arm()
    q, v = pyoptc.random_configuration(model, rng), rng.normal(size=7)
    cpp = pyoptc.operational_space(model, q, v, "hand", part=part)
    outs = ps.functions(model).operational_space("hand", part=part)(q, v)
    for out, x in zip(("Mx", "Vx", "Gx", "J", "Jdot_v"), outs):
        expected = getattr(cpp, out)
        assert_close(np.array(x).reshape(expected.shape), expected, RTOL, out)


def test_crosscheck_rows_and_a_wrong_model_is_flagged():
    model = craig_model_with_tip()
    report = pyoptc.crosscheck(model, samples=2, seed=3)
    assert report.passed, str(report)
    for name in ("coriolis_matrix", "coriolis_coefficients", "centrifugal_coefficients", "operational_space (Mx)"):
        assert report[name].count == 2
    heavier = pyoptc.crosscheck(model, samples=2, symbolic_model=craig_model_with_tip(m2=1.2))
    assert not heavier.passed
    assert not heavier["coriolis_matrix"].passed and not heavier["operational_space (Vx)"].passed
