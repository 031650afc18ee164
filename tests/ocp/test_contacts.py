"""Contacts: bodies carried by their contacts, the friction pyramid, the two holding schemes and the rank
of their constraint Jacobians, Solo12 checked by Pinocchio, bad contacts refused."""
from __future__ import annotations

import functools

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import IpoptSolver, Problem

from small_problems import SOLO12_FEET, body, G, hopper, quat, solo12_squat
from small_problems import hop as hop_problem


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
    prob = hop_problem(model, N)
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


def test_too_few_intervals_are_flagged_with_a_floating_base_and_contacts():
    """The collocation-error warning reads a floating base's position and the joints too (it skipped
    floating-base and contact plans: a Mini Cheetah jump had an error of 7.3 and no warning): the hop with
    N = 10 does not resolve its leg's motion, with N = 20 it does (and the base's orientation, which does not
    move, raises no false alarm)."""
    coarse, fine = hop(N=10)[2], hop(N=20)[2]
    assert coarse.success and fine.success
    text = [w for w in coarse.warnings if "collocation error" in w]
    assert text and "body_to_leg" in text[0] and "raise N" in text[0]
    assert not [w for w in fine.warnings if "collocation error" in w]


def test_forward_and_inverse_forms_reach_the_same_cost_with_contacts():
    inverse = hop(form="inverse", N=12)[2]
    forward = hop(form="forward", N=12)[2]
    assert inverse.success and forward.success
    assert forward.cost == pytest.approx(inverse.cost, rel=1e-6)


@pytest.mark.parametrize("normal", [(0, 0, 1), (0.6, 0, 0.8), (1, 0, 0)])
def test_friction_pyramid_lies_between_the_cone_and_its_inscribed_cone(normal):
    from pyoptc.ocp.contacts import friction_pyramid

    mu, n = 0.7, np.array(normal, float)
    P = friction_pyramid(n, mu)
    f = np.random.default_rng(1).normal(size=(20000, 3))
    fn = f @ n
    ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
    inside = np.all(f @ P.T >= 0, axis=1)
    assert inside.any() and not inside.all()
    assert np.all(ft[inside] <= mu * fn[inside] * (1 + 1e-12))  # inscribed: in the pyramid => in the cone
    assert np.all(inside[ft <= mu * np.cos(np.pi / 8) * fn])  # ... and it holds the cone of mu cos(pi/8)


def test_track_executes_a_contact_plan_in_the_contact_simulator():
    """(what it measures: tests/ocp/test_contact_tracking.py)"""
    _, _, sol = standing()
    run = sol.track()
    assert run.contact_active.all() and np.abs(run.deviations.base_position).max() < 1e-9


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


def test_plot_shows_the_base_and_the_contact_forces(tmp_path):
    _, _, sol = standing()
    fig = sol.plot(tmp_path / "legged.png")
    assert (tmp_path / "legged.png").stat().st_size > 0
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert "base position [m]" in labels and any(label.startswith("contact force") for label in labels)




def test_solo12_squats_on_four_feet_checked_by_pinocchio():
    """Solo12 lowers its base by 3 cm on its four feet (N = 4): Pinocchio's RNEA with the planned foot
    forces (an independent library) gives the planned torques and 0 on the base."""
    from held_frames import pin_rnea_with_forces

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
    for i in range(len(pts["t"])):
        tau = pin_rnea_with_forces(pair, pts["q"][i], pts["v"][i], pts["a"][i],
                                   {foot: pts["contact_forces"][foot][i] for foot in feet})
        assert np.abs(tau - pts["tau"][i]).max() < 1e-8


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
    args = transcription.arguments(prob.spec())
    x, stats = IpoptSolver().solve(transcription, args)  # (the solver seam: the decision vector itself)
    assert stats.status == "Solve_Succeeded"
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
    args = transcription.arguments(prob.spec())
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


@pytest.mark.parametrize("goal", ["frame", "q"])
def test_a_goal_at_rest_repeats_no_implied_contact_row(goal):
    """The Solo12 squat (N = 4, the feet held at the knots) ends at rest with its feet held to the end: the
    rows the goal gives at the last knot exactly again are dropped (the rest row: J v_N = 0 follows from
    v_N = 0; the hold of the last knot when a whole goal configuration gives the feet's positions there,
    which Problem.spec() checks are where the contacts hold them), so the constraint Jacobian keeps full
    rank. Checked at the initial guess. (With every point held, "points" or trapezoidal, a goal velocity
    implies the last holds only for a frame linear in q: they are kept, see the next test.)"""
    pair, prob = solo12_squat(4)
    if goal == "q":
        prob.goal(prob.q0.copy())  # standing still: the feet where they are (at rest: final_velocity="zero")
    assert dependent_rows(prob) == 0


def test_a_jump_with_a_touchdown_repeats_no_contact_row():
    """Solo12 jumps (N = 6): four feet held from t = 0 to 1/3 s, flight, a touchdown at 2/3 s held to the last
    knot, the base's goal at rest. The touchdown's rows (the height and J v = 0 at its knot), the holds from
    knot to knot, the rests and accelerations at the knots, and the goal's rows at the last knot are
    independent at the initial guess: no equality row repeats another (the Solo12 jump of bench_legged,
    N = 59, and the Talos squat measured the same at N = 10: full row rank at the guess and at the optimum)."""
    prob = solo12_squat(6, phases=[(0.0, 1 / 3), (2 / 3, 1.0)], advance=(0.1, 0.0, 0.0))[1]
    tr = prob.transcribe()
    assert all(f"touchdown_{c}" in tr.g_index and f"hold_{c}" in tr.g_index for c in range(4))
    assert dependent_rows(prob) == 0


@pytest.mark.parametrize("options", [{"contact_constraints": "points"}, {"method": "trapezoidal"}],
                         ids=["points", "trapezoidal"])
def test_feet_held_at_every_point_stay_put_to_the_last_knot(options):
    """With every point held (trapezoidal, "points") and a goal at rest, the feet stay exactly where they are
    to the last knot: the hold of the last interval is not dropped (the goal's v_N = 0 implies it only for a
    frame linear in q: dropped, the feet of a trapezoidal Solo12 jump ended 18-25 um below the ground and
    20-50 um from where they touched down, and verify() now fails such a plan). The rows are nearly
    dependent instead (IPOPT regularizes: 48 iterations at N = 4 instead of 12)."""
    prob = solo12_squat(4)[1]
    sol = prob.solve(**options)
    assert sol.success and sol.status == "Solve_Succeeded", sol.message
    check = sol.verify()
    assert check.passed, check.failures
    for foot in SOLO12_FEET:
        c = check.contact[foot]
        assert c["slip"] < 1e-9 and c["height"] < 1e-9 and c["penetration"] < 1e-9


def test_a_goal_the_held_feet_cannot_reach_is_refused_before_the_solve():
    """A whole goal configuration 4 cm higher than the start while the four feet are held from t = 0 to T: the
    held feet cannot get there (before, the hold of the last knot was dropped and IPOPT reported success with
    the feet 4 cm above the ground at the end). Problem.spec() refuses it naming the frame and the gap."""
    prob = solo12_squat(4)[1]
    q_end = prob.q0.copy()
    q_end[2] += 0.04
    prob.goal(q_end)
    assert any("0.04 m from where its contact holds it since t = 0" in h for h in prob.diagnose())
    with pytest.raises(ValueError, match="FL_FOOT 0.04 m from where its contact holds it since t = 0"):
        prob.solve()
    prob.goal(frame="FL_FOOT", position=pyoptc.frame_pose(prob.model, prob.q0, "FL_FOOT")[:3, 3] + [0.01, 0, 0])
    with pytest.raises(ValueError, match="target of FL_FOOT puts FL_FOOT 0.01 m from where"):
        prob.spec()


def test_a_contact_at_the_start_off_its_plane_is_diagnosed():
    prob = Problem(body(), N=4, T=1.0).start(np.concatenate([[0, 0, 0.3], [0, 0, 0, 1]]))
    prob.contact("foot", phases=[(0.0, 0.5)])
    assert any("0.2 m above its plane" in hint for hint in prob.diagnose())
    prob.start(np.concatenate([[0, 0, 0.1], [0, 0, 0, 1]]))
    assert prob.diagnose() == []
    prob.contact("body", phases=[(0.6, 1.0)]).goal(prob.q0)
    assert any("over-determines" in hint for hint in prob.diagnose())
