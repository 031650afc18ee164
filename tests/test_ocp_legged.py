"""Floating-base trajectory optimization with contacts (pyoptc.ocp with Model(floating_base=True)).

Oracles: the closed-form ballistic flight of the center of mass and the conservation of angular
momentum of a torque-free rigid body (Euler's equations, here integrated by scipy to 1e-12 as an
independent reference), m g carried by the contact of a body at rest, the order of accuracy of the
base integration against a fine RK4 integration of dq/dt = q (x) (w, 0) / 2, and the C++ core's
RNEA with the contact wrenches (Solution.verify)."""
from __future__ import annotations

import functools

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem
from pyoptc.ocp import base as fb
from small_problems import hopper

G = 9.81
COM = np.array([0.05, -0.02, 0.03])
INERTIA = np.array([[0.20, 0.01, -0.02], [0.01, 0.25, 0.015], [-0.02, 0.015, 0.30]])


def body(mass=2.0, com=COM, inertia=INERTIA):
    """One rigid body on a free flyer, with a massless 'foot' frame 0.1 m below its origin."""
    b = pyoptc.ModelBuilder("body", mass=mass, com=com, inertia=inertia)
    b.add_link("foot", "body", joint="fixed", xyz=[0.0, 0.0, -0.1])
    return b.build(floating_base=True, gravity=[0.0, 0.0, -G])


def quat(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([np.sin(angle / 2) * axis, [np.cos(angle / 2)]])


# ------------------------------------------------------------------ free flight


def free_flight(N, method="hermite-simpson", form="inverse", omega=(0.3, -0.5, 2.0), T=0.6):
    model = body()
    q0 = np.concatenate([[0.1, 0.2, 1.0], quat([1, 2, 3], 0.4)])
    v0 = np.concatenate([[0.5, -0.3, 2.0], omega])
    prob = Problem(model, N=N, T=T).start(q0, v0).minimize_effort()
    return model, prob, prob.solve(method=method, form=form)


def angular_momentum(model, q, v):
    """World angular momentum about the center of mass: R I_c w (the body's own inertia about its com)."""
    R = fb.quaternion_rotation(q[:, 3:7])
    return np.einsum("kij,jl,kl->ki", R, INERTIA, v[:, 3:6])


def ballistic_error(model, sol):
    """Max distance [m] of the com at the knots from its closed-form flight c0 + c'0 t + g t^2 / 2."""
    c = np.array([pyoptc.center_of_mass(model, q) for q in sol.q])
    R0 = fb.quaternion_rotation(sol.q[0, 3:7])
    c_dot0 = R0 @ (sol.v[0, :3] + np.cross(sol.v[0, 3:6], COM))  # velocity of the com at t = 0
    t = sol.t[:, None]
    return np.abs(c - (c[0] + c_dot0 * t + 0.5 * np.array([0, 0, -G]) * t ** 2)).max()


def test_free_body_flies_ballistically_and_keeps_its_angular_momentum():
    model, prob, sol = free_flight(16)
    assert sol.success, sol.message
    # the com's flight is exact up to the discretization error of the spinning body, O(h^4)
    coarse = ballistic_error(model, sol)
    fine = ballistic_error(model, free_flight(32)[2])
    assert coarse < 1e-6 and fine < coarse / 10, (coarse, fine)
    L = angular_momentum(model, sol.q, sol.v)
    assert np.abs(L - L[0]).max() < 1e-5 * np.linalg.norm(L[0])
    assert np.abs(np.linalg.norm(sol.q[:, 3:7], axis=1) - 1).max() < 1e-9
    assert np.abs(sol.tau).max() == 0.0  # nothing acts on it
    check = sol.verify()
    assert check.rnea_defect < 1e-8 and check.base_residual < 1e-8
    assert check.quaternion_norm_error < 1e-9
    assert np.isnan(check.rollout_q_error) and "no RK4 rollout" in str(check)  # (not "drift nan")
    assert check.boundary_error["start_q"] == 0.0 and check.boundary_error["start_v"] == 0.0  # (fixed, not relaxed)


def rk4(f, x0, t_end, steps=4000):
    """Classical Runge-Kutta with ``steps`` steps: the independent reference (error ~ (t_end / steps)^4)."""
    x, h = np.array(x0, dtype=float), t_end / steps
    for k in range(steps):
        t = k * h
        k1 = f(t, x)
        k2 = f(t + h / 2, x + h / 2 * k1)
        k3 = f(t + h / 2, x + h / 2 * k2)
        k4 = f(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def rigid_body_reference(q0, w0, t_end):
    """Torque-free rigid body: Euler's equations I w' = -w x I w in the body frame and the quaternion
    kinematics q' = q (x) (w, 0) / 2, by RK4."""
    I_inv = np.linalg.inv(INERTIA)

    def f(_, x):
        q, w = x[:4], x[4:]
        dq = 0.5 * fb.quaternion_multiply(q, np.concatenate([w, [0.0]]))
        return np.concatenate([dq, I_inv @ (-np.cross(w, INERTIA @ w))])

    x = rk4(f, np.concatenate([q0, w0]), t_end, steps=500)
    return x[:4] / np.linalg.norm(x[:4]), x[4:]


@pytest.mark.parametrize("method, order", [("trapezoidal", 2), ("hermite-simpson", 4)])
def test_spinning_body_converges_at_the_order_of_the_method(method, order):
    """The torque-free spin solved by the NLP against an independent integration: halving h divides
    the error of the final orientation by about 2^order."""
    errors = []
    for N in (8, 16):
        model, prob, sol = free_flight(N, method=method, omega=(1.0, -2.0, 4.0), T=0.5)
        assert sol.success
        q_ref, w_ref = rigid_body_reference(sol.q[0, 3:7], sol.v[0, 3:6], sol.T)
        errors.append(fb.quaternion_angle(sol.q[-1, 3:7], q_ref))
        assert np.abs(np.linalg.norm(sol.q[:, 3:7], axis=1) - 1).max() < 1e-9
    ratio = errors[0] / errors[1]
    assert 2 ** order * 0.7 < ratio < 2 ** order * 1.5, (errors, ratio)


@pytest.mark.parametrize("method, order", [("trapezoidal", 2), ("hermite-simpson", 4)])
def test_lie_group_step_has_the_order_of_the_method(method, order):
    """The base rotation step alone, for a prescribed body rate w(t): error against a fine RK4 integration."""
    w = lambda t: np.array([np.sin(3 * t) + 1.0, 2.0 * np.cos(2 * t), 1.5 * t])  # noqa: E731
    q0, T = quat([0.3, -1, 0.5], 0.7), 1.0

    def reference():
        rate = lambda t, q: 0.5 * fb.quaternion_multiply(q, np.concatenate([w(t), [0.0]]))  # noqa: E731
        q = rk4(rate, q0, T, steps=500)
        return q / np.linalg.norm(q)

    def step(N):
        q, h = q0.copy(), T / N
        for k in range(N):
            t = k * h
            theta = fb.rotation_increment(method, 1.0, w(t), None, w(t + h / 2), w(t + h), None, w(t + h), h)
            q = fb.quaternion_multiply(q, fb.quaternion_exp(theta))
        assert abs(np.linalg.norm(q) - 1) < 1e-12
        return q

    exact = reference()
    errors = [fb.quaternion_angle(step(N), exact) for N in (10, 20, 40)]
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all(ratios > 2 ** order * 0.8) and np.all(ratios < 2 ** order * 1.3), (errors, ratios)


def test_quaternion_exp_is_smooth_at_zero():
    for theta in ([0.0, 0.0, 0.0], [1e-5, 0, 0], [0.3, -0.2, 0.1], [2.0, 1.0, -1.0]):
        theta = np.array(theta)
        q = fb.quaternion_exp(theta)
        angle = np.linalg.norm(theta)
        expected = np.concatenate([np.sin(angle / 2) * theta / angle if angle else np.zeros(3), [np.cos(angle / 2)]])
        assert np.allclose(q, expected, atol=1e-15, rtol=1e-13)
    import casadi as cs
    x = cs.SX.sym("x", 3)
    J = cs.Function("J", [x], [cs.jacobian(fb.quaternion_exp(x), x)])
    assert np.allclose(np.asarray(J([0, 0, 0])), np.vstack([0.5 * np.eye(3), np.zeros((1, 3))]))


def test_forward_and_inverse_forms_reach_the_same_cost_in_free_flight():
    costs = [free_flight(8, form=form)[2] for form in ("inverse", "forward")]
    assert all(s.success for s in costs)
    assert np.abs(costs[0].q - costs[1].q).max() < 1e-8


# ------------------------------------------------------------------ contacts


@functools.lru_cache(maxsize=None)  # (solved once for the tests that read it)
def standing(kind="point", N=6, T=0.5, form="inverse"):
    model = body(com=[0.0, 0.0, 0.0])
    q0 = np.concatenate([[0.0, 0.0, 0.1], [0, 0, 0, 1]])
    prob = Problem(model, N=N, T=T).start(q0)
    prob.contact("foot", phases=[(0.0, T)], kind=kind, friction=0.5)
    prob.goal(frame="body", position=[0.0, 0.0, 0.1])
    prob.minimize_contact_forces(1e-3)
    return model, prob, prob.solve(form=form)


@pytest.mark.parametrize("kind", ["point", "surface"])
def test_a_body_standing_on_one_contact_is_carried_by_m_g(kind):
    model, prob, sol = standing(kind)
    assert sol.success, sol.message
    f = sol.contact_forces["foot"]
    assert f.shape == (prob.N + 1, 3 if kind == "point" else 6)
    weight = model.total_mass * G
    expected = np.zeros(f.shape[1])
    expected[2] = weight
    assert np.abs(f - expected).max() < 1e-6 * weight
    check = sol.verify()
    c = check.contact["foot"]
    assert c["cone_margin"] > 0.5 * weight - 1e-6 and c["normal_force_min"] > weight * (1 - 1e-6)
    assert c["slip"] < 1e-9 and c["penetration"] < 1e-9
    assert check.base_residual < 1e-8 and check.rnea_defect < 1e-8
    assert np.abs(sol.q - sol.q[0]).max() < 1e-9


def hop(form="inverse", method="hermite-simpson", N=20):
    """The hopper pushes off, flies and lands: contact in [0, 0.3] and [0.6, 1.0] s."""
    model = hopper()
    q0 = np.concatenate([[0.0, 0.0, 0.3], [0, 0, 0, 1], [0.0]])
    prob = Problem(model, N=N, T=1.0).start(q0)
    prob.contact("foot", phases=[(0.0, 0.3), (0.6, 1.0)], friction=0.8)
    prob.goal(frame="body", position=q0[:3])  # (a whole q would fix the foot's height twice: see diagnose)
    prob.minimize_effort(1.0)
    prob.minimize_contact_forces(1e-3)
    return model, prob, prob.solve(form=form, method=method)


def test_hopper_jumps_with_the_cone_and_no_slip():
    model, prob, sol = hop()
    assert sol.success, sol.message
    check = sol.verify()
    c = check.contact["foot"]
    assert check.rnea_defect < 1e-6 and check.base_residual < 1e-6
    assert c["cone_margin"] > -1e-6 and c["normal_force_min"] > -1e-6 and c["slip"] < 1e-7
    assert check.quaternion_norm_error < 1e-9
    assert check.boundary_error["start_q"] == 0.0 and check.boundary_error["start_v"] == 0.0  # (fixed, not relaxed)
    assert c["penetration"] < 1e-7
    f = sol.contact_forces["foot"]
    flight = (sol.t > 0.3 + 1e-9) & (sol.t < 0.6 - 1e-9)
    assert np.all(f[flight] == 0.0)  # no force in flight (fixed, not decided)
    assert sol.q[flight, 2].max() > 0.3 + 1e-3  # it leaves the ground
    # rest to rest, the impulse of the contact force balances gravity's: the vertical momentum is linear
    # in v here, so Simpson's rule over the points (the method's quadrature of a) makes it exact
    h = sol.T / sol.N
    fm = sol.contact_forces_mid["foot"][:, 2]
    impulse = h / 6 * np.sum(f[:-1, 2] + 4 * fm + f[1:, 2])
    assert impulse == pytest.approx(model.total_mass * G * sol.T, rel=1e-7)


def test_forward_and_inverse_forms_reach_the_same_cost_with_contacts():
    inverse = hop(form="inverse", N=12)[2]
    forward = hop(form="forward", N=12)[2]
    assert inverse.success and forward.success
    assert forward.cost == pytest.approx(inverse.cost, rel=1e-6)


@pytest.mark.parametrize("normal", [(0, 0, 1), (0.6, 0, 0.8), (1, 0, 0)])
def test_friction_pyramid_lies_between_the_cone_and_its_inscribed_cone(normal):
    from pyoptc.ocp.transcription import friction_pyramid

    mu, n = 0.7, np.array(normal, float)
    P = friction_pyramid(n, mu)
    f = np.random.default_rng(1).normal(size=(20000, 3))
    fn = f @ n
    ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
    inside = np.all(f @ P.T >= 0, axis=1)
    assert inside.any() and not inside.all()
    assert np.all(ft[inside] <= mu * fn[inside] * (1 + 1e-12))  # inscribed: in the pyramid => in the cone
    assert np.all(inside[ft <= mu * np.cos(np.pi / 8) * fn])  # ... and it holds the cone of mu cos(pi/8)


def test_track_is_refused_for_a_floating_base():
    _, _, sol = standing()
    with pytest.raises(ValueError, match="contact"):
        sol.track()


# ------------------------------------------------------------------ bad definitions


@pytest.fixture
def prob():
    return Problem(body(), N=10, T=1.0).start(np.concatenate([[0, 0, 0.1], [0, 0, 0, 1]]))


@pytest.mark.parametrize("kwargs, message", [
    (dict(frame="toe", phases=[(0, 1)]), "unknown frame"),
    (dict(frame="foot", phases=[(0, 0.6), (0.5, 1.0)]), "overlap"),
    (dict(frame="foot", phases=[(0, 0.5)], friction=0.0), "friction"),
    (dict(frame="foot", phases=[(0, 0.5)], friction=-1.0), "friction"),
    (dict(frame="foot", phases=[(0.5, 1.5)]), "outside the horizon"),
    (dict(frame="foot", phases=[(-0.1, 0.5)]), "outside the horizon"),
    (dict(frame="foot", phases=[(0.6, 0.5)]), "t0 <= t1"),
    (dict(frame="foot", phases=[]), "at least one phase"),
    (dict(frame="foot", phases=[(0, 1)], normal=[0, 0, 2]), "unit"),
    (dict(frame="foot", phases=[(0, 1)], normal=[0, 0, 0]), "unit"),
    (dict(frame="foot", phases=[(0, 1)], kind="line"), "kind"),
])
def test_bad_contacts_are_refused_naming_the_problem(prob, kwargs, message):
    with pytest.raises(ValueError, match=message):
        prob.contact(**kwargs)


def test_bad_floating_base_starts_are_refused(prob):
    with pytest.raises(ValueError, match="unit norm"):
        prob.start(np.concatenate([[0, 0, 0.1], [0, 0, 0, 2]]))
    with pytest.raises(ValueError, match="size 7"):
        prob.start(np.zeros(6))
    with pytest.raises(ValueError, match="fixed horizon"):
        Problem(body(), N=10, T=(0.5, 1.0)).contact("foot", phases=[(0, 0.5)])
    prob.contact("foot", phases=[(0, 0.5)])
    with pytest.raises(ValueError, match="already defined"):
        prob.contact("foot", phases=[(0.7, 0.9)])
    prob.minimize_contact_forces()
    short = Problem(body(), N=4, T=1.0).start(prob.q0).minimize_effort()
    short.contact("foot", phases=[(0.3, 0.35)])
    with pytest.raises(ValueError, match="holds no collocation point"):
        short.transcribe()
    prob.waypoint(0.33, frame="body", position=[0, 0, 0.2])
    with pytest.raises(ValueError, match="waypoint must fall on a knot"):
        prob.transcribe()


def test_costs_of_the_legged_problem_need_their_ingredients():
    fixed = pyoptc.ModelBuilder()
    fixed.add_link("rod", "base", joint="revolute", axis=[0, 1, 0], mass=1.0, com=[0, 0, 0.5],
                   inertia=np.eye(3) * 1e-2)
    with pytest.raises(ValueError, match="floating base"):
        Problem(fixed.build(), N=4, T=1.0).minimize_base_orientation(1.0)
    with pytest.raises(ValueError, match="contacts first"):
        Problem(body(), N=4, T=1.0).minimize_contact_forces(1.0)


def test_base_orientation_cost_is_the_integral_of_2_minus_2_cos_angle():
    """A tilted body standing on a flat foot cannot move: the cost term is T * (3 - trace R) = 2 T (1 - cos a)."""
    model, angle, T = body(com=[0.0, 0.0, 0.0]), 0.2, 0.5
    q0 = np.concatenate([[0.0, 0.0, 0.0], quat([1, 0, 0], angle)])
    q0[2] = -pyoptc.frame_pose(model, q0, "foot")[2, 3]
    prob = Problem(model, N=4, T=T).start(q0)
    prob.contact("foot", phases=[(0.0, T)], kind="surface", friction=1.0)
    prob.minimize_contact_forces(1e-3).minimize_base_orientation(1.0)
    sol = prob.solve()
    assert sol.success
    assert sol.cost_terms["base_orientation"] == pytest.approx(2 * T * (1 - np.cos(angle)), rel=1e-9)
    prob.minimize_base_orientation(1.0, orientation=quat([1, 0, 0], angle))  # the reference: the start
    assert prob.solve().cost_terms["base_orientation"] == pytest.approx(0.0, abs=1e-12)


def test_contacts_are_data_of_the_description(tmp_path):
    model = hopper()
    q0 = np.concatenate([[0.0, 0.0, 0.3], [0, 0, 0, 1], [0.0]])
    prob = Problem(model, N=10, T=1.0).start(q0)
    prob.contact("foot", phases=[(0.0, 0.3), (0.6, 1.0)], kind="surface", friction=0.6, normal=[0, 0, 1],
                 height=0.0)
    prob.minimize_contact_forces(0.1).minimize_base_orientation(2.0, quat([0, 0, 1], 0.3))
    d = prob.to_dict()
    again = Problem.from_dict(d)
    assert again.to_dict() == d
    assert again.contacts == prob.contacts
    assert np.allclose(again.base_reference, prob.base_reference)
    text = prob.describe()
    assert "contact foot (surface, mu = 0.6" in text and "[0, 0.3], [0.6, 1]" in text and "floating base" in text


def test_a_floating_base_model_locks_joints():
    b = pyoptc.ModelBuilder("body", mass=1.0, inertia=np.eye(3) * 1e-2)
    b.add_link("arm", "body", joint="revolute", axis=[1, 0, 0], mass=0.5, com=[0, 0.1, 0], inertia=np.eye(3) * 1e-3,
               lower=-1, upper=1)
    b.add_link("hand", "arm", joint="revolute", axis=[0, 0, 1], xyz=[0, 0.2, 0], mass=0.2, com=[0, 0.05, 0],
               inertia=np.eye(3) * 1e-3, lower=-2, upper=2)
    model = b.build(floating_base=True)
    prob = Problem(model, N=4, T=1.0, locked_joints={"arm_to_hand": 0.4})
    reduced = prob.reduced_model
    assert reduced.floating_base and reduced.nq == 8 and prob.joint_names == ["body_to_arm"]
    q = np.concatenate([[0.1, -0.2, 0.3], quat([1, 1, 0], 0.5), [0.3]])
    full = prob.full_configuration(q)
    assert np.array_equal(full[:8], q) and full[8] == 0.4
    v, a = np.linspace(-1, 1, 7), np.linspace(0.5, -0.5, 7)
    # the reduced model moves like the full one with the hand held at 0.4 (RNEA of the free coordinates)
    tau_full = pyoptc.rnea(model, full, np.r_[v, 0.0], np.r_[a, 0.0])
    assert np.allclose(pyoptc.rnea(reduced, q, v, a), tau_full[:7], rtol=1e-12, atol=1e-12)
    assert np.allclose(pyoptc.frame_pose(reduced, q, "hand"), pyoptc.frame_pose(model, full, "hand"), atol=1e-14)


def test_plot_shows_the_base_and_the_contact_forces(tmp_path):
    _, _, sol = standing()
    fig = sol.plot(tmp_path / "legged.png")
    assert (tmp_path / "legged.png").stat().st_size > 0
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert "base position [m]" in labels and any(label.startswith("contact force") for label in labels)


SOLO12_FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")


def solo12_squat(N: int):
    """Solo12 (example-robot-data) lowers its base by 3 cm in 1 s on its four feet: (pair, problem)."""
    from conftest import robot_pair

    pair = robot_pair("solo12")
    model = pair.model
    q0 = np.concatenate([[0, 0, 0.0], [0, 0, 0, 1], [0, 0.8, -1.6] * 2 + [0, -0.8, 1.6] * 2])
    q0[2] = -min(pyoptc.frame_pose(model, q0, f)[2, 3] for f in SOLO12_FEET)
    prob = Problem(model, N=N, T=1.0).start(q0)
    for foot in SOLO12_FEET:
        prob.contact(foot, phases=[(0.0, 1.0)], friction=0.7)
    prob.goal(frame="base_link", position=q0[:3] - [0, 0, 0.03], orientation=np.eye(3))
    prob.minimize_effort(1e-2).minimize_contact_forces(1e-4).minimize_acceleration(1e-3)
    return pair, prob


def test_solo12_squats_on_four_feet_checked_by_pinocchio():
    """Solo12 lowers its base by 3 cm on its four feet (N = 4): Pinocchio's RNEA with the planned foot
    forces (an independent library) gives the planned torques and 0 on the base."""
    import pinocchio as pin

    pair, prob = solo12_squat(4)
    model, feet = pair.model, SOLO12_FEET
    sol = prob.solve()
    assert sol.success, sol.message
    check = sol.verify()
    assert check.rnea_defect < 1e-8 and check.base_residual < 1e-8 and check.quaternion_norm_error < 1e-12
    for foot in feet:
        c = check.contact[foot]
        # held at the knots (Hermite-Simpson, DIRCON); at the midpoints to the integration error
        assert c["cone_margin"] > 0 and c["slip"] < 1e-5 and c["penetration"] < 1e-5
        p = pyoptc.frame_pose(model, sol.q, foot)[:, :3, 3]
        assert np.abs(p - p[0]).max() < 1e-9
    pts = sol.points()
    pm, data = pair.pin, pair.data
    for i in range(len(pts["t"])):
        qp = pair.q_to_pin(pts["q"][i])
        pin.forwardKinematics(pm, data, qp)
        pin.updateFramePlacements(pm, data)
        fext = [pin.Force.Zero() for _ in range(pm.njoints)]
        for foot in feet:
            frame = pm.frames[pm.getFrameId(foot)]
            f = pts["contact_forces"][foot][i]
            p = data.oMf[pm.getFrameId(foot)].translation
            world = pin.Force(f, np.cross(p, f))  # the force at p, as a spatial force about the world origin
            fext[frame.parentJoint] += data.oMi[frame.parentJoint].actInv(world)
        tau = pin.rnea(pm, data, qp, pair.v_to_pin(pts["v"][i]), pair.v_to_pin(pts["a"][i]), fext)
        assert np.abs(pair.v_from_pin(tau) - pts["tau"][i]).max() < 1e-8


def test_contact_forces_do_not_zigzag_between_knots_and_midpoints():
    """Hermite-Simpson with contacts is a consistent discretization: on a smooth motion (the Solo12 squat)
    the gap between a midpoint's value and the mean of its two knots', f_m - (f_k + f_k1) / 2 = -h^2 f'' / 8
    + O(h^3), shrinks about 4x when N doubles, for the total vertical contact force and the base's
    vertical acceleration. Holding the feet by their position at every collocation point instead
    (contact_constraints="points") leaves the odd/even mode a_k = alpha, a_m = -alpha / 2, which no position
    or velocity at the points sees: the gap stays ~0.14 N whatever N (0.6 % of the weight)."""
    gaps = []
    for N in (4, 8):
        sol = solo12_squat(N)[1].solve()
        assert sol.status == "Solve_Succeeded", sol.message
        fz = sum(f[:, 2] for f in sol.contact_forces.values())
        fz_mid = sum(f[:, 2] for f in sol.contact_forces_mid.values())
        az, az_mid = sol.a[:, 2], sol.a_mid[:, 2]
        gaps.append((np.abs(fz_mid - 0.5 * (fz[:-1] + fz[1:])).max(), np.abs(az_mid - 0.5 * (az[:-1] + az[1:])).max()))
    (f4, a4), (f8, a8) = gaps
    weight = pyoptc.rnea(sol.model, sol.q[0], np.zeros(sol.model.nv), np.zeros(sol.model.nv))[2]  # m g, base z row
    assert f4 < 1e-3 * weight
    assert f8 < f4 / 2.5 and a8 < a4 / 2.5


def test_constraint_jacobian_of_a_standing_robot_has_full_rank():
    """At the optimum of the Solo12 squat (N = 4), the Jacobian of the equality and active constraints
    with respect to the free variables has full row rank (LICQ, which IPOPT's Newton steps need): its
    row-normalized smallest singular value is far from round-off (position rows at every point instead
    give five below 1e-9 of the largest, 3e-12 the smallest, and IPOPT regularizes: 48 iterations
    instead of 10)."""
    import casadi as cs

    prob = solo12_squat(4)[1]
    transcription = prob.transcribe()
    args = transcription.arguments(prob)
    solver = transcription.solver()
    x = np.asarray(solver(**args)["x"]).ravel()
    assert solver.stats()["return_status"] == "Solve_Succeeded"
    nlp = transcription.nlp
    jacobian = cs.Function("J", [nlp["x"], nlp["p"]], [nlp["g"], cs.jacobian(nlp["g"], nlp["x"])])
    g, J = (np.asarray(cs.DM(m).full()) for m in jacobian(x, args["p"]))
    g = g.ravel()
    lbg, ubg, lbx, ubx = args["lbg"], args["ubg"], args["lbx"], args["ubx"]
    rows = (lbg == ubg) | (np.abs(g - lbg) < 1e-7) | (np.abs(g - ubg) < 1e-7)
    free = (lbx < ubx) & (x - lbx > 1e-8) & (ubx - x > 1e-8)
    A = J[np.ix_(rows, free)]
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    sigma = np.linalg.svd(A, compute_uv=False)
    assert A.shape[0] < A.shape[1] and sigma[-1] > 1e-6 * sigma[0]


def dependent_rows(prob, x=None, **options) -> int:
    """How many rows of the Jacobian of the equality constraints (and of the active inequalities when x is
    a solution) with respect to the free variables are linearly dependent (row-normalized, singular
    values below 1e-9 of the largest), at x (default: the initial guess)."""
    import casadi as cs

    transcription = prob.transcribe(**options)
    args = transcription.arguments(prob)
    at_guess = x is None
    x = args["x0"] if at_guess else x
    nlp = transcription.nlp
    g, J = (np.asarray(cs.DM(m).full()) for m in
            cs.Function("J", [nlp["x"], nlp["p"]], [nlp["g"], cs.jacobian(nlp["g"], nlp["x"])])(x, args["p"]))
    g = g.ravel()
    lbg, ubg, lbx, ubx = args["lbg"], args["ubg"], args["lbx"], args["ubx"]
    rows, free = lbg == ubg, lbx < ubx
    if not at_guess:
        rows |= (np.abs(g - lbg) < 1e-7) | (np.abs(g - ubg) < 1e-7)
        free &= (x - lbx > 1e-8) & (ubx - x > 1e-8)
    A = J[np.ix_(rows, free)]
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    sigma = np.linalg.svd(A, compute_uv=False)
    return int(np.sum(sigma < 1e-9 * sigma[0])) + max(0, A.shape[0] - A.shape[1])


@pytest.mark.parametrize("options", [{}, {"contact_constraints": "points"}, {"method": "trapezoidal"}],
                         ids=["knots", "points", "trapezoidal"])
@pytest.mark.parametrize("goal", ["frame", "q"])
def test_a_goal_at_rest_repeats_no_contact_row(goal, options):
    """The Solo12 squat (N = 4) ends at rest with its feet held to the end: the goal's velocity rows (and a
    whole goal configuration's rows) at the last knot must not repeat what the contacts' rows and the start
    already give there, or the constraint Jacobian loses rank (12 = 4 feet x 3 directions per repeated
    quantity, measured with every hold row kept: "points" and trapezoidal with a frame goal, and every
    scheme with a goal q). Checked at the initial guess, where the repetition is exact."""
    pair, prob = solo12_squat(4)
    if goal == "q":
        q_end = prob.q0.copy()
        q_end[2] -= 0.03
        prob.goal(q_end)  # (at rest: final_velocity="zero")
    assert dependent_rows(prob, **options) == 0


def test_points_contacts_ending_at_rest_keep_full_rank_at_the_solution():
    """The same at IPOPT's solution, with the feet held at every collocation point (contact_constraints=
    "points"): its equality and active rows are independent (with the hold rows of the last interval kept,
    five singular values below 1e-9 and 48 iterations instead of 12)."""
    prob = solo12_squat(4)[1]
    transcription = prob.transcribe(contact_constraints="points")
    solver = transcription.solver()
    x = np.asarray(solver(**transcription.arguments(prob))["x"]).ravel()
    assert solver.stats()["return_status"] == "Solve_Succeeded"
    assert dependent_rows(prob, x, contact_constraints="points") == 0
    sol = prob.solve(contact_constraints="points")
    assert sol.iterations < 30, sol.iterations
    # the feet: held at every point but in the last interval, where the goal's rest and the rows before
    # hold them to the integration error
    assert max(c["slip"] for c in sol.verify().contact.values()) < 1e-4


def test_talos_with_its_upper_body_locked_moves_like_the_full_model():
    """locked_joints on a floating base (Talos, example-robot-data): the reduced model's RNEA and sole
    poses are the full model's with the locked joints held (v = a = 0 there)."""
    from conftest import robot_pair
    from pyoptc.ocp.reduction import free_joint_mask

    model = robot_pair("talos").model
    lo, hi = model.lower_position_limit, model.upper_position_limit
    locked = {j: 0.5 * (lo[model.idx_q[k]] + hi[model.idx_q[k]])  # mid-range: not at 0 where R = I hides errors
              for k, j in enumerate(model.joint_names) if "leg" not in j}
    prob = Problem(model, N=4, T=1.0, locked_joints=locked)
    reduced = prob.reduced_model
    assert reduced.floating_base and reduced.nv == 18 and len(prob.joint_names) == 12
    rng = np.random.default_rng(0)
    q = np.concatenate([[0.1, 0.2, 1.0], quat([1, 2, 3], 0.4), 0.3 * rng.normal(size=12)])
    v, a = rng.normal(size=18), rng.normal(size=18)
    full, free = prob.full_configuration(q), free_joint_mask(model, locked)
    v_full, a_full = np.zeros(model.nv), np.zeros(model.nv)
    v_full[free], a_full[free] = v, a
    expected = pyoptc.rnea(model, full, v_full, a_full)[free]
    assert np.abs(pyoptc.rnea(reduced, q, v, a) - expected).max() < 1e-12 * np.abs(expected).max()
    for sole in ("left_sole_link", "right_sole_link"):
        assert np.abs(pyoptc.frame_pose(reduced, q, sole) - pyoptc.frame_pose(model, full, sole)).max() < 1e-14


def test_a_contact_at_the_start_off_its_plane_is_diagnosed():
    prob = Problem(body(), N=4, T=1.0).start(np.concatenate([[0, 0, 0.3], [0, 0, 0, 1]]))
    prob.contact("foot", phases=[(0.0, 0.5)])
    assert any("0.2 m above its plane" in hint for hint in prob.diagnose())
    prob.start(np.concatenate([[0, 0, 0.1], [0, 0, 0, 1]]))
    assert prob.diagnose() == []
    prob.contact("body", phases=[(0.6, 1.0)]).goal(prob.q0)
    assert any("over-determines" in hint for hint in prob.diagnose())


@pytest.mark.parametrize("method", ["trapezoidal", "hermite-simpson"])
def test_sampled_configuration_passes_through_the_collocation_points(method):
    """Solution.sample's Lie-group interpolation is the one the defects impose: it reaches q_{k+1} at the
    end of each interval (and q_mid at its middle), unit quaternions in between."""
    _, _, sol = free_flight(6, method=method)
    h = sol.T / sol.N
    ends = sol.sample(np.arange(1, sol.N + 1) * h * (1 - 1e-15)).q  # s -> 1 in each interval
    assert np.abs(ends - sol.q[1:]).max() < 1e-8
    if sol.q_mid is not None:
        assert np.abs(sol.sample(sol.t_mid).q - sol.q_mid).max() < 1e-8
    dense = sol.sample(np.linspace(0, sol.T, 97)).q
    assert np.abs(np.linalg.norm(dense[:, 3:7], axis=1) - 1).max() < 1e-12


def test_a_goal_quaternion_of_either_sign_is_the_same_rotation():
    """A whole goal q compares the quaternion by the vector part of quat_goal^-1 (x) quat: -quat is reached."""
    model = hopper()
    q0 = np.concatenate([[0.0, 0.0, 0.3], [0, 0, 0, 1], [0.0]])
    goal = q0.copy()
    goal[3:7] *= -1.0
    prob = Problem(model, N=8, T=1.0).start(q0)
    prob.contact("foot", phases=[(0.0, 0.3), (0.6, 1.0)], friction=0.8)
    prob.goal(goal).minimize_effort(1.0).minimize_contact_forces(1e-3)
    with pytest.warns(UserWarning, match="over-determines"):
        sol = prob.solve()
    assert sol.success
    assert np.abs(sol.q[-1, [0, 1, 2, 7]] - goal[[0, 1, 2, 7]]).max() < 1e-8
    assert fb.quaternion_angle(sol.q[-1, 3:7], goal[3:7]) < 1e-7
