"""Solution.track() of contact plans (pyoptc.ocp.contact_tracking): the plan's torques plus joint PD in the
contact simulator, with the plan's ground; a body standing on its foot stays carried by m g, the hopper's
jump lands where it was planned, the deviations measure what they say (a run equal to the plan has none,
a shifted or late one the shift and the delay), and what the ground cannot represent is refused by name.
The Solo12 jump: tests/ocp/test_legged_examples.py."""
from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem
from pyoptc.ocp.contact_tracking import ContactRun, plan_deviations

from small_problems import G, body, hopper
from small_problems import hop as hop_problem


@functools.lru_cache(maxsize=None)
def standing(kind="point"):
    model = body(com=[0.0, 0.0, 0.0])
    prob = Problem(model, N=6, T=0.5).start(np.concatenate([[0.0, 0.0, 0.1], [0, 0, 0, 1]]))
    prob.contact("foot", phases=[(0.0, 0.5)], kind=kind, friction=0.5)
    prob.goal(frame="body", position=[0.0, 0.0, 0.1])
    prob.minimize_contact_forces(1e-3)
    return model, prob.solve()


@functools.lru_cache(maxsize=None)
def hop():
    """The hopper pushes off, flies and lands: contact in [0, 0.3] and [0.6, 1.0] s (as tests/ocp/test_contacts.py)."""
    model = hopper()
    return model, hop_problem(model).solve()


def test_a_body_standing_on_its_foot_stays_put_carried_by_m_g():
    model, sol = standing()
    assert sol.success, sol.status
    run = sol.track()
    assert isinstance(run, ContactRun) and run.contacts.frames == ["foot"] and run.contacts.friction == 0.5
    assert run.contact_forces.shape == (len(run.t), 1, 3) and run.contact_active.all()
    np.testing.assert_allclose(run.contact_forces[:, 0, 2], model.total_mass * G, rtol=1e-9)
    d = run.deviations
    assert np.abs(d.base_position).max() < 1e-9 and d.base_orientation.max() < 1e-9
    assert d.touchdown == {"foot": []} and d.liftoff == {"foot": []} and d.slip["foot"] < 1e-9
    assert "lands 0.0 mm from the planned end" in str(d)


def test_the_hopper_lands_where_and_when_it_was_planned():
    """Its leg pushes with the planned torque, it flies and lands. Measured (dt = 1 ms): 0.1 mm from the planned
    end, the base at most 8.8 mm off the plan on the way, touchdown 34 ms early and liftoff 13 ms late, no slip.
    The plan lands at rest, its foot coming down tangentially, so a few mm of height are tens of ms: the times are
    bounded by the plan's own resolution, one interval h = T / N = 50 ms."""
    model, sol = hop()
    assert sol.success, sol.status
    run = sol.track()
    d = run.deviations
    h = sol.T / sol.N
    (planned, executed), = d.touchdown["foot"]
    assert planned == pytest.approx(0.6) and abs(executed - planned) < h
    (planned_off, executed_off), = d.liftoff["foot"]
    assert planned_off == pytest.approx(0.3) and abs(executed_off - planned_off) < h
    assert np.linalg.norm(d.landing) < 1e-3 and np.linalg.norm(d.base_position, axis=1).max() < 0.02
    assert d.slip["foot"] < 1e-3
    # in contact while the plan flies: the early touchdown and the late liftoff, nothing else
    assert d.unplanned_contact["foot"] == pytest.approx((planned - executed) + (executed_off - planned_off), abs=2e-3)
    flight = (run.t > executed_off) & (run.t < executed)
    assert flight.sum() > 200 and not run.contact_active[flight].any()  # it flies (the plan: 300 ms)
    assert run.contact_active[run.t < 0.3 - h].all()


def test_deviations_measure_what_they_say():
    """A run that is the plan itself has no deviation; the base shifted by 3 cm lands 3 cm off; a contact pushing
    20 ms late touches down 20 ms late; one pushing in flight touches down then, in unplanned contact."""
    model, sol = hop()
    t = np.linspace(0.0, sol.T, 1001)
    ref = sol.sample(t)
    active = ((t <= 0.3 + 1e-9) | (t >= 0.6 - 1e-9))[:, None]
    run = pyoptc.SimulationResult(t, ref.q, ref.v, ref.a, ref.tau, np.zeros(len(t)), "rk4",
                                  contact_forces=np.zeros((len(t), 1, 3)), contact_active=active)
    d = plan_deviations(sol, model, run, ref, ["foot"])
    assert np.abs(d.base_position).max() == 0.0 and np.abs(d.base_orientation).max() < 1e-7
    assert d.touchdown["foot"] == [(0.6, pytest.approx(0.6))] and d.foot_landing["foot"][0] < 1e-9
    assert d.liftoff["foot"][0][1] == pytest.approx(0.301) and d.unplanned_contact["foot"] == 0.0
    shifted = ref.q.copy()
    shifted[:, 0] += 0.03
    late = active.copy()
    late[(t >= 0.6 - 1e-9) & (t < 0.62 - 1e-9)] = False
    d = plan_deviations(sol, model, dataclasses.replace(run, q=shifted, contact_active=late), ref, ["foot"])
    np.testing.assert_allclose(d.landing, [0.03, 0.0, 0.0], atol=1e-12)
    assert d.touchdown["foot"][0][1] == pytest.approx(0.62) and d.unplanned_contact["foot"] == 0.0
    assert d.foot_landing["foot"][0] == pytest.approx(0.03, abs=1e-3)  # (and where the foot went in 20 ms)
    late[(t >= 0.45 - 1e-9) & (t < 0.46 - 1e-9)] = True  # a stumble: 10 ms touching in flight
    d = plan_deviations(sol, model, dataclasses.replace(run, contact_active=late), ref, ["foot"])
    assert d.touchdown["foot"][0][1] == pytest.approx(0.45) and d.unplanned_contact["foot"] == pytest.approx(0.01)


def test_what_the_ground_cannot_hold_is_refused_by_name():
    _, sol = hop()
    with pytest.raises(ValueError, match="pd-feedforward"):
        sol.track(controller="computed-torque")
    with pytest.raises(ValueError, match="method must be one of"):
        sol.track(method="dopri5")
    with pytest.raises(ValueError, match="GroundContact"):
        sol.track(contacts="foot")
    _, surface = standing("surface")
    with pytest.raises(ValueError, match="surface contacts \\(foot\\)"):
        surface.track()
    # the user's own ground: the foot 1 cm above a lower floor falls onto it and keeps standing
    run = sol.track(contacts=pyoptc.GroundContact(["foot"], friction=0.8, height=-0.01))
    assert run.contacts.height == -0.01 and np.isfinite(run.q).all()
