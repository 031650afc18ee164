"""The contact forces along a trajectory as one batch: contact_fext of stacked configurations, pyoptc.rnea / aba /
rnea_derivatives with one wrench per state (fext values (N, 6)), and verify()'s residuals of a plan with point and
surface contacts on a floating base, each against Pinocchio per point (tests/held_frames.py maps the forces)."""
from __future__ import annotations

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem
from pyoptc.ocp.contacts import contact_fext
from pyoptc.ocp.methods import HermiteSimpson
from pyoptc.ocp.solution import Solution
from pyoptc.ocp.solver import Stats
from pyoptc.ocp.trajectory import Trajectory

from held_frames import SOLO_FEET, TALOS_SOLES, pin_rnea_with_forces
from oracles import robot_pair

TALOS_HANDS = ["gripper_left_base_link", "gripper_right_base_link"]  # point contacts (a hand on a wall)


def random_forces(rng, frames: dict, P: int) -> dict:
    """{frame: (P, size)} world forces [N] (and moments [N m]) of a few hundred newtons."""
    return {frame: rng.normal(scale=200.0, size=(P, size)) for frame, size in frames.items()}


@pytest.fixture(scope="module")
def talos():
    return robot_pair("talos")


def test_the_wrenches_of_a_batch_are_pinocchios_at_each_point(talos):
    """Talos with its soles in surface contact (a wrench each) and its hands in point contact (a force each), at 7
    random states: rnea with the batch's wrenches (one per state) is Pinocchio's RNEA with the forces mapped at each
    point, and is bit for bit the per-point computation."""
    rng = np.random.default_rng(29)
    model, P = talos.model, 7
    frames = {**{s: 6 for s in TALOS_SOLES}, **{h: 3 for h in TALOS_HANDS}}
    states = [talos.random_state(rng) for _ in range(P)]
    q, v, a = (np.array(x) for x in zip(*states))
    forces = random_forces(rng, frames, P)
    fext = contact_fext(model, q, forces)
    assert set(fext) == {model.body_names[model.frame_body(f)] for f in frames}
    assert all(w.shape == (P, 6) for w in fext.values())
    tau = pyoptc.rnea(model, q, v, a, fext=fext)
    for i in range(P):
        at_i = {f: x[i] for f, x in forces.items()}
        oracle = pin_rnea_with_forces(talos, q[i], v[i], a[i], at_i)
        np.testing.assert_allclose(tau[i], oracle, rtol=0, atol=1e-9 * np.abs(oracle).max())
        one = contact_fext(model, q[i], at_i)
        np.testing.assert_array_equal(tau[i], pyoptc.rnea(model, q[i], v[i], a[i], fext=one))
        for link, w in one.items():
            np.testing.assert_array_equal(fext[link][i], w)


def test_forward_dynamics_and_derivatives_take_one_wrench_per_state(talos):
    """aba with the batch's wrenches inverts rnea with them (a = aba(q, v, rnea(q, v, a, f), f) at every state), and
    aba, rnea_derivatives and aba_derivatives of the batch are those of each state with its own wrenches; a constant
    wrench (6,) still acts on every state."""
    rng = np.random.default_rng(30)
    model, P = talos.model, 5
    states = [talos.random_state(rng) for _ in range(P)]
    q, v, a = (np.array(x) for x in zip(*states))
    fext = contact_fext(model, q, random_forces(rng, {s: 6 for s in TALOS_SOLES} | {TALOS_HANDS[0]: 3}, P))
    tau = pyoptc.rnea(model, q, v, a, fext=fext)
    np.testing.assert_allclose(pyoptc.aba(model, q, v, tau, fext=fext), a, rtol=0, atol=1e-8 * np.abs(a).max())
    batch = {"aba": pyoptc.aba(model, q, v, tau, fext=fext),
             "rnea_derivatives": pyoptc.rnea_derivatives(model, q, v, a, fext=fext),
             "aba_derivatives": pyoptc.aba_derivatives(model, q, v, tau, fext=fext)}
    for i in range(P):
        one = {link: w[i] for link, w in fext.items()}
        np.testing.assert_array_equal(batch["aba"][i], pyoptc.aba(model, q[i], v[i], tau[i], fext=one))
        for name in ("rnea_derivatives", "aba_derivatives"):
            x = (a if name == "rnea_derivatives" else tau)[i]
            for got, want in zip(batch[name], getattr(pyoptc, name)(model, q[i], v[i], x, fext=one)):
                np.testing.assert_array_equal(got[i], want)
    mixed = {**fext, "torso_2_link": np.arange(6.0)}  # (6,): the same wrench on every state
    for i in range(P):
        one = {link: w[i] for link, w in fext.items()} | {"torso_2_link": np.arange(6.0)}
        np.testing.assert_array_equal(pyoptc.rnea(model, q, v, a, fext=mixed)[i],
                                      pyoptc.rnea(model, q[i], v[i], a[i], fext=one))


def test_wrenches_for_another_number_of_states_are_refused(talos):
    rng = np.random.default_rng(31)
    model = talos.model
    q, v, a = (np.array(x) for x in zip(*[talos.random_state(rng) for _ in range(4)]))
    with pytest.raises(ValueError, match=r"disagree on N: q has 4 rows, fext\['left_sole_link'\] has 3"):
        pyoptc.rnea(model, q, v, a, fext={"left_sole_link": np.zeros((3, 6))})
    with pytest.raises(ValueError, match=r"fext\['left_sole_link'\] has shape \(4, 3\), expected \(6,\) or \(N, 6\)"):
        pyoptc.aba(model, q, v, a, fext={"left_sole_link": np.zeros((4, 3))})
    # one state and N wrenches: the state repeated under each wrench
    tau = pyoptc.rnea(model, q[0], v[0], a[0], fext={"left_sole_link": np.eye(6)})
    assert tau.shape == (6, model.nv)
    np.testing.assert_array_equal(tau[2], pyoptc.rnea(model, q[0], v[0], a[0], fext={"left_sole_link": np.eye(6)[2]}))


def test_a_wrench_that_overflows_the_result_is_named(talos):
    """Forces of 1e308 N (a hostile plan file's) overflow the torques: the ValueError names the wrench, the largest
    input, not a joint coordinate."""
    rng = np.random.default_rng(32)
    q, v, a = (np.array(x) for x in zip(*[talos.random_state(rng) for _ in range(3)]))
    huge = np.zeros((3, 6))
    huge[1] = 1e308
    for call in (pyoptc.rnea, pyoptc.aba, pyoptc.rnea_derivatives):
        with pytest.raises(ValueError, match=r"row 1 is not finite.*fext\['left_sole_link'\]\[\d\] = 1e\+308"):
            call(talos.model, q, v, a, fext={"left_sole_link": huge})


def test_verify_residuals_of_a_plan_with_point_and_surface_contacts_are_pinocchios():
    """A Hermite-Simpson plan of Solo12 (not a solved one: random motions and forces at its points) with two feet
    in point contact and two in surface contact: verify()'s RNEA residual at each point and on the base rows are
    Pinocchio's RNEA with the planned forces minus the planned torques, and its collocation error is finite
    (its batched forward dynamics ran at every sample)."""
    pair = robot_pair("solo12")
    model, rng, N = pair.model, np.random.default_rng(32), 3
    q0 = np.concatenate([[0, 0, 0.3], [0, 0, 0, 1], [0, 0.8, -1.6] * 2 + [0, -0.8, 1.6] * 2])
    prob = Problem(model, N=N, T=0.6).start(q0).minimize_effort()
    for foot, kind in zip(SOLO_FEET, ["point", "point", "surface", "surface"]):
        prob.contact(foot, phases=[(0.2, 0.6)], kind=kind, friction=0.7)
    spec = prob.spec()
    method = HermiteSimpson(N)
    values = {}
    for suffix, count in (("", N + 1), ("_mid", N)):
        states = [pair.random_state(rng) for _ in range(count)]
        q, v, a = (np.array(x) for x in zip(*states))
        values |= {"q" + suffix: q, "v" + suffix: v, "a" + suffix: a,
                   "tau" + suffix: rng.normal(scale=5.0, size=(count, model.nv)),
                   "contact_forces" + suffix: random_forces(rng, {c.frame: c.size for c in spec.contacts}, count)}
    values["t"], values["t_mid"] = np.linspace(0, 0.6, N + 1), (np.arange(N) + 0.5) * 0.2
    sol = Solution(spec, Trajectory(method=method, form="inverse", T=0.6, **values), Stats(success=True))
    check = sol.verify()
    assert not check.passed  # (random values are no motion)
    pts = sol.points()
    residual = np.array([pin_rnea_with_forces(pair, pts["q"][i], pts["v"][i], pts["a"][i],
                                              {f: x[i] for f, x in pts["contact_forces"].items()}) - pts["tau"][i]
                         for i in range(len(pts["t"]))])
    scale = np.abs(residual).max()
    np.testing.assert_allclose(check.rnea_defect_per_point, np.abs(residual).max(axis=1), rtol=0, atol=1e-9 * scale)
    assert check.base_residual == pytest.approx(np.abs(residual[:, :6]).max(), rel=1e-9)
    assert check.collocation_error.shape == (N, model.nq - 4 + model.nv)
    assert np.all(np.isfinite(check.collocation_error)) and check.collocation_error.max() > 0
