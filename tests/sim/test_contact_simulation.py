"""pyoptc.simulate with GroundContact: closed-form contact physics (free fall, resting, sliding, an incline,
bounces), energy and momentum, Solo12 standing, an arm pressing on a table, batches, and bad input."""

from __future__ import annotations

import pickle

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from oracles import robot_pair
from urdfs import MIMIC_SLIDERS
from pyoptc.control import PD, PDFeedforward, PDGravity

G = 9.81
DT = 1e-3
SOLO_FEET = ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]


def ball(mass=1.0, radius=0.1):
    inertia = 0.4 * mass * radius**2
    return pyoptc.Model.from_urdf(
        f'<robot name="ball"><link name="ball"><inertial><mass value="{mass}"/><inertia ixx="{inertia}" '
        f'iyy="{inertia}" izz="{inertia}" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>', floating_base=True)


def box(mass=2.0, size=(0.2, 0.2, 0.1)):
    """A free box (centre of mass at its centre) with frames c0..c3 at its bottom corners."""
    a, b, c = size
    moments = [mass / 12 * (b * b + c * c), mass / 12 * (a * a + c * c), mass / 12 * (a * a + b * b)]
    corners = "".join(f'<link name="c{i}"/><joint name="j{i}" type="fixed"><parent link="box"/><child link="c{i}"/>'
                      f'<origin xyz="{x} {y} {-c / 2}"/></joint>'
                      for i, (x, y) in enumerate([(a / 2, b / 2), (-a / 2, b / 2), (-a / 2, -b / 2), (a / 2, -b / 2)]))
    return pyoptc.Model.from_urdf(
        f'<robot name="box"><link name="box"><inertial><mass value="{mass}"/><inertia ixx="{moments[0]}" '
        f'iyy="{moments[1]}" izz="{moments[2]}" ixy="0" ixz="0" iyz="0"/></inertial></link>{corners}</robot>',
        floating_base=True)


CORNERS = ["c0", "c1", "c2", "c3"]


def at_height(z, v=None, quaternion=(0.0, 0.0, 0.0, 1.0)):
    q = np.array([0.0, 0.0, z, *quaternion])
    q[3:] /= np.linalg.norm(q[3:])
    return q, np.zeros(6) if v is None else np.asarray(v, dtype=float)


# --------------------------------------------------------------------------- closed forms


def test_free_fall_until_touchdown_at_sqrt_2h_over_g():
    r, h = 0.1, 0.8
    q0, v0 = at_height(r + h)
    sim = pyoptc.simulate(ball(radius=r), q0, v0, dt=DT, t_final=0.6, contacts=pyoptc.GroundContact(["ball"], radius=r))
    touch = int(np.argmax(sim.contact_active[:, 0]))
    assert abs(sim.t[touch] - np.sqrt(2 * h / G)) <= DT
    flight = sim.t < sim.t[touch]
    assert np.allclose(sim.q[flight, 2], r + h - 0.5 * G * sim.t[flight] ** 2, rtol=0, atol=1e-12)  # rk4 is exact here
    assert not sim.contact_forces[flight].any()
    assert sim.contact_active[touch:, 0].all()  # it lands and stays (restitution 0)


def test_a_ball_at_rest_on_its_radius_carries_m_g_without_sinking():
    m, r = 1.7, 0.05
    q0, v0 = at_height(r)
    sim = pyoptc.simulate(ball(m, r), q0, v0, dt=DT, t_final=1.0, contacts=pyoptc.GroundContact(["ball"], radius=r))
    np.testing.assert_allclose(sim.contact_forces[:, 0], np.tile([0.0, 0.0, m * G], (len(sim.t), 1)), rtol=1e-12,
                               atol=1e-12)
    assert np.abs(sim.q[:, 2] - r).max() < 1e-12
    assert sim.contact_active.all() and np.abs(sim.v).max() < 1e-12


def test_a_box_sliding_at_v0_stops_after_v0_squared_over_2_mu_g():
    m, mu, v0 = 2.0, 0.5, 2.0
    q0, _ = at_height(0.05)
    sim = pyoptc.simulate(box(m), q0, [v0, 0, 0, 0, 0, 0], dt=DT, t_final=0.6,
                          contacts=pyoptc.GroundContact(CORNERS, friction=mu))
    stop = int(np.argmax(sim.v[:, 0] <= 0.0))
    assert abs(sim.t[stop] - v0 / (mu * G)) <= DT
    assert abs(sim.q[-1, 0] - v0**2 / (2 * mu * G)) <= v0 * DT  # within one step of travel
    sliding = sim.t < sim.t[stop] - DT
    total = sim.contact_forces[sliding].sum(axis=1)  # (rows, 3): the ground's force on the box
    np.testing.assert_allclose(total, np.tile([-mu * m * G, 0.0, m * G], (sliding.sum(), 1)), rtol=1e-9, atol=1e-9)
    assert np.abs(sim.q[:, 2] - 0.05).max() < 1e-12 and np.abs(sim.v[-1]).max() < 1e-12


@pytest.mark.parametrize("degrees", [20.0, 35.0])
def test_a_box_on_an_incline_sticks_below_atan_mu_and_slides_above_at_g_sin_minus_mu_cos(degrees):
    """The plane tilted by theta about y (gravity turned instead: g = (g sin th, 0, -g cos th)); atan(0.6) = 31 deg."""
    m, mu, th = 2.0, 0.6, np.radians(degrees)
    model = box(m).copy_with(gravity=[G * np.sin(th), 0.0, -G * np.cos(th)])
    q0, v0 = at_height(0.05)
    sim = pyoptc.simulate(model, q0, v0, dt=DT, t_final=1.0, contacts=pyoptc.GroundContact(CORNERS, friction=mu))
    total = sim.contact_forces.sum(axis=1)
    if np.tan(th) < mu:  # sticks: friction carries m g sin th, the box stays put
        assert np.abs(sim.q[:, :3] - q0[:3]).max() < 1e-12
        np.testing.assert_allclose(total, np.tile([-m * G * np.sin(th), 0.0, m * G * np.cos(th)], (len(sim.t), 1)),
                                   rtol=1e-7, atol=1e-7)  # (the cone solver's tolerance: 1e-10 m/s, m 1e-10 / dt N)
    else:  # slides at g (sin th - mu cos th)
        acceleration = G * (np.sin(th) - mu * np.cos(th))
        np.testing.assert_allclose(sim.a[:, 0], acceleration, rtol=1e-7)
        assert abs(sim.q[-1, 0] - 0.5 * acceleration) <= acceleration * DT  # x(1 s), within a step
        np.testing.assert_allclose(total[:, 0], -mu * m * G * np.cos(th), rtol=1e-7)


def test_energy_never_increases_without_actuation_and_restitution():
    """Dropped, sliding and landing flat, a ball spinning and rolling: a step gains at most 1e-10 of the energy. A box and a cube dropped
    spinning, tumbling on a corner at 10 rad/s: a step gains at most 1e-6 of the energy (the contact point moves
    on the body between steps), friction and impacts take nearly all of it."""
    flat = [(box(), at_height(0.3, [1.5, -0.5, 0.0, 0.0, 0.0, 0.0]), CORNERS),
            (ball(radius=0.1), at_height(0.6, [1.0, 0.0, 0.0, 3.0, -2.0, 5.0]), ["ball"])]
    for model, (q0, v0), frames in flat:
        sim = pyoptc.simulate(model, q0, v0, dt=DT, t_final=1.5,
                              contacts=pyoptc.GroundContact(frames, radius=0.1 if frames == ["ball"] else 0.0, friction=0.6))
        assert sim.contact_active.any(axis=1).sum() > 500
        assert np.diff(sim.energy).max() <= 1e-10 * sim.energy[0]
    for model in (box(2.0, (0.3, 0.2, 0.1)), box(1.0, (0.2, 0.2, 0.2))):
        q0, v0 = at_height(0.5, [1.0, 0.3, 0.0, 3.0, -2.0, 5.0], quaternion=(0.1, 0.2, 0.05, 1.0))
        sim = pyoptc.simulate(model, q0, v0, dt=DT, t_final=2.0, contacts=pyoptc.GroundContact(CORNERS, friction=0.6))
        assert sim.contact_active.any(axis=1).sum() > 500  # it did land, tumble and slide
        assert np.diff(sim.energy).max() <= 1e-6 * sim.energy[0]
        assert sim.energy[-1] < 0.1 * sim.energy[0]  # friction and impacts took it
        assert np.abs(sim.v[-1]).max() < 1e-6  # at rest at the end


def spatial_momentum(model, q, v):
    """[linear; angular about the world origin] of a floating-base model, from M(q) v (the base rows: the whole
    system's momentum in base axes at the base origin)."""
    h = pyoptc.crba(model, q) @ v
    R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    linear = R @ h[:3]
    return np.concatenate([linear, R @ h[3:6] + np.cross(q[:3], linear)])


def test_momentum_is_conserved_in_flight():
    """Solo12 tumbling in zero gravity, its feet in contact slots with the ground far below: the spatial momentum
    is constant (rk4 steps the flight)."""
    model = robot_pair("solo12").model.copy_with(gravity=[0.0, 0.0, 0.0])
    rng = np.random.default_rng(3)
    q0, v0 = pyoptc.random_configuration(model, rng), rng.normal(size=model.nv)
    q0[2] = 1.0
    sim = pyoptc.simulate(model, q0, v0, dt=DT, t_final=1.0,
                          contacts=pyoptc.GroundContact(SOLO_FEET, radius=0.02, height=-10.0))
    h0 = spatial_momentum(model, q0, v0)
    drift = max(np.abs(spatial_momentum(model, q, v) - h0).max() for q, v in zip(sim.q[::50], sim.v[::50]))
    assert drift < 1e-9 * np.abs(h0).max()


@pytest.mark.parametrize("e", [0.5, 0.8])
def test_restitution_e_bounces_back_to_e_squared_of_the_height(e):
    r, h = 0.1, 1.0
    q0, v0 = at_height(r + h)
    sim = pyoptc.simulate(ball(radius=r), q0, v0, dt=DT, t_final=1.3,
                          contacts=pyoptc.GroundContact(["ball"], radius=r, restitution=e))
    first = int(np.argmax(sim.contact_active[:, 0]))
    apex = sim.q[first:, 2].max() - r
    assert abs(apex - e**2 * h) < 1e-3 * h


# --------------------------------------------------------------------------- robots


def solo_standing():
    """Solo12's SRDF standing pose, the base lowered until the feet touch the ground."""
    model = robot_pair("solo12").model
    q = np.zeros(model.nq)
    q[6] = 1.0
    pose = {"HAA": 0.1, "HFE": 0.8, "KFE": -1.6}
    for leg in ("FL", "FR", "HL", "HR"):
        for joint, angle in pose.items():
            sign = (-1.0 if leg[1] == "R" else 1.0) if joint == "HAA" else (1.0 if leg[0] == "F" else -1.0)
            q[model.idx_q[model.joint_names.index(f"{leg}_{joint}")]] = sign * angle
    q[2] -= min(pyoptc.frame_pose(model, q, f)[2, 3] for f in SOLO_FEET)
    return model, q


def standing_torques(model, q):
    """tau with tau_base = 0 holding q at rest on the four feet: the minimum-norm foot forces carrying the base
    rows of g(q) (Pinocchio's frame Jacobians), then the joints' torques."""
    pair = robot_pair("solo12")
    qp = pair.q_to_pin(q)
    pin.computeJointJacobians(pair.pin, pair.data, qp)
    pin.updateFramePlacements(pair.pin, pair.data)
    J = pair.v_from_pin(np.vstack([pin.getFrameJacobian(pair.pin, pair.data, pair.frame_id(f), pin.LOCAL_WORLD_ALIGNED)[:3]
                                   for f in SOLO_FEET]), axes=(1,))
    g = pyoptc.gravity(model, q)
    forces = np.linalg.lstsq(J[:, :6].T, g[:6], rcond=None)[0]
    tau = g - J.T @ forces
    assert np.abs(tau[:6]).max() < 1e-9
    return tau, forces


def test_solo12_stands_for_2_s_under_joint_pd_on_its_four_feet():
    model, q0 = solo_standing()
    tau, _ = standing_torques(model, q0)
    feet = pyoptc.GroundContact(SOLO_FEET, friction=0.8)
    runs = {"pd + standing torques": PDFeedforward(model, q0, tau, kp=5.0, kd=0.2), "pd": PD(model, q0, kp=50.0, kd=1.0)}
    for name, controller in runs.items():
        sim = pyoptc.simulate(model, q0, dt=DT, t_final=2.0, controller=controller, contacts=feet)
        z = sim.q[:, 2]
        settled = sim.t >= 0.5
        assert np.ptp(z[settled]) < 1e-3, name  # steady to < 1 mm (and far below: 1e-9)
        assert np.ptp(z[settled]) < 1e-9, name
        if name.startswith("pd +"):
            assert np.abs(z - q0[2]).max() < 1e-3, name  # with the standing torques it does not even sag
        np.testing.assert_allclose(sim.contact_forces[:, :, 2].sum(axis=1)[settled], model.total_mass * G, rtol=1e-9)
        assert sim.contact_active.all(), name
        assert np.abs(sim.tau[:, :6]).max() == 0.0, name  # joint PD drives the joints only
        for f in SOLO_FEET:  # no foot slips
            start, end = pyoptc.frame_pose(model, q0, f)[:3, 3], pyoptc.frame_pose(model, sim.q[-1], f)[:3, 3]
            assert np.abs(end[:2] - start[:2]).max() < 1e-6, (name, f)


def test_a_fixed_base_arm_presses_down_on_a_table():
    """UR5 whose PD reference puts the tool 5 cm into a table: it ends at rest on it, in static equilibrium
    g(q) - tau = J^T f (Pinocchio's g and J), the force pushing up and inside the cone."""
    pair = robot_pair("ur5")
    model = pair.model
    q_touch = np.array([0.0, -1.2, 1.6, -1.9, -1.57, 0.0])
    table = pyoptc.frame_pose(model, q_touch, "tool0")[2, 3]
    J = pyoptc.frame_jacobian(model, q_touch, "tool0")[:3]
    q_ref = q_touch + np.linalg.lstsq(J, [0.0, 0.0, -0.05], rcond=None)[0]
    mu = 0.5
    sim = pyoptc.simulate(model, q_touch, dt=DT, t_final=1.5, controller=PDGravity(model, q_ref, kp=200.0, kd=20.0),
                          contacts=pyoptc.GroundContact(["tool0"], friction=mu, height=table))
    q, tau, f = sim.q[-1], sim.tau[-1], sim.contact_forces[-1, 0]
    assert np.abs(sim.v[-1]).max() < 1e-6 and sim.contact_active[-1, 0]
    assert abs(pyoptc.frame_pose(model, q, "tool0")[2, 3] - table) < 1e-9  # on the table, not in it
    qp = pair.q_to_pin(q)
    pin.computeJointJacobians(pair.pin, pair.data, qp)
    pin.updateFramePlacements(pair.pin, pair.data)
    J_pin = pair.v_from_pin(pin.getFrameJacobian(pair.pin, pair.data, pair.frame_id("tool0"), pin.LOCAL_WORLD_ALIGNED)[:3],
                            axes=(1,))
    g_pin = pair.v_from_pin(pin.computeGeneralizedGravity(pair.pin, pair.data, qp))
    np.testing.assert_allclose(g_pin - tau, J_pin.T @ f, rtol=1e-6, atol=1e-6 * np.abs(g_pin).max())
    assert f[2] > 10.0 and np.hypot(f[0], f[1]) <= mu * f[2] * (1 + 1e-9)


# --------------------------------------------------------------------------- the machinery


def test_steps_without_contact_are_the_free_simulators_bit_for_bit():
    model, q0 = solo_standing()
    q0 = q0.copy()
    q0[2] += 1.0
    v0 = np.random.default_rng(1).normal(size=model.nv)
    far = pyoptc.GroundContact(SOLO_FEET, height=-100.0)
    for method in ("rk4", "semi_implicit_euler", "euler"):
        free = pyoptc.simulate(model, q0, v0, dt=DT, steps=300, method=method)
        with_contacts = pyoptc.simulate(model, q0, v0, dt=DT, steps=300, method=method, contacts=far)
        assert np.array_equal(free.q, with_contacts.q) and np.array_equal(free.a, with_contacts.a), method
        assert not with_contacts.contact_active.any() and not with_contacts.contact_forces.any()
    assert free.contact_forces is None and free.contact_active is None


def test_batches_with_contacts_equal_single_rollouts_on_any_threads():
    model, q0 = solo_standing()
    Q0 = np.tile(q0, (3, 1))
    Q0[:, 2] += [0.0, 0.05, 0.1]  # standing, and two drops
    tau, _ = standing_torques(model, q0)
    feet = pyoptc.GroundContact(SOLO_FEET, friction=0.7)
    controller = PDFeedforward(model, q0, tau, kp=5.0, kd=0.2)
    batch = pyoptc.simulate_batch(model, Q0, dt=DT, steps=400, controller=controller, contacts=feet, threads=2)
    assert batch.contact_forces.shape == (3, 401, 4, 3) and batch.contact_active.shape == (3, 401, 4)
    one_thread = pyoptc.simulate_batch(model, Q0, dt=DT, steps=400, controller=controller, contacts=feet, threads=1)
    assert np.array_equal(batch.q, one_thread.q) and np.array_equal(batch.contact_forces, one_thread.contact_forces)
    for b in range(3):
        single = pyoptc.simulate(model, Q0[b], dt=DT, steps=400, controller=controller, contacts=feet)
        assert np.array_equal(batch.q[b], single.q) and np.array_equal(batch.contact_forces[b], single.contact_forces)
        assert np.array_equal(batch.contact_active[b], single.contact_active)
    assert not batch.contact_active[1, 0].any() and batch.contact_active[1, -1].all()  # the drops land


def test_record_every_keeps_the_rows_of_the_full_run():
    q0, v0 = at_height(0.3, [0.5, 0, 0, 0, 0, 0])
    contacts = pyoptc.GroundContact(CORNERS, friction=0.3)
    full = pyoptc.simulate(box(), q0, v0, dt=DT, steps=500, contacts=contacts)
    every = pyoptc.simulate(box(), q0, v0, dt=DT, steps=500, contacts=contacts, record_every=7)
    rows = np.minimum(np.arange(len(every.t)) * 7, 500)
    assert np.array_equal(every.contact_forces, full.contact_forces[rows])
    assert np.array_equal(every.contact_active, full.contact_active[rows])


def test_ground_contact_is_immutable_data_that_pickles():
    g = pyoptc.GroundContact(SOLO_FEET, radius=0.02, friction=0.7, restitution=0.1, height=-0.3)
    h = pickle.loads(pickle.dumps(g))
    assert (h.frames, h.radius, h.friction, h.restitution, h.height) == (SOLO_FEET, 0.02, 0.7, 0.1, -0.3)
    assert "GroundContact(['FL_FOOT'" in repr(h)
    with pytest.raises(AttributeError):
        g.friction = 0.1


# --------------------------------------------------------------------------- bad input


def test_bad_ground_contacts_are_refused_by_name():
    cases = [
        (lambda: pyoptc.GroundContact([]), "no frames"),
        (lambda: pyoptc.GroundContact(["a", "a"]), "'a' is listed twice"),
        (lambda: pyoptc.GroundContact(["a"], radius=-0.01), "radius must be a finite number >= 0"),
        (lambda: pyoptc.GroundContact(["a"], radius=np.nan), "radius"),
        (lambda: pyoptc.GroundContact(["a"], friction=-0.2), "friction must be a finite coefficient >= 0"),
        (lambda: pyoptc.GroundContact(["a"], friction=np.inf), "friction"),
        (lambda: pyoptc.GroundContact(["a"], restitution=1.2), r"restitution must be in \[0, 1\]"),
        (lambda: pyoptc.GroundContact(["a"], height=np.nan), "height must be a finite number"),
        (lambda: pyoptc.GroundContact([1, 2]), "frame names"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()


def test_bad_simulations_with_contacts_are_refused_by_name():
    model, q0 = solo_standing()
    feet = pyoptc.GroundContact(SOLO_FEET)
    below = q0.copy()
    below[2] -= 0.012
    cases = [
        (lambda: pyoptc.simulate(model, below, steps=3, contacts=feet), "'FL_FOOT' starts 0.012 m"),
        (lambda: pyoptc.simulate(model, q0, steps=3, contacts=pyoptc.GroundContact(["FL_FOOT", "paw"])),
         "unknown frame 'paw'"),
        (lambda: pyoptc.simulate(model, q0, steps=3, contacts=feet, method="dopri5"), "dopri5.*cannot be used"),
        (lambda: pyoptc.simulate(model, q0, steps=3, contacts=feet, sensitivities=True), "sensitivities"),
        (lambda: pyoptc.simulate(model, q0, steps=3, contacts="ground"), "GroundContact"),
        (lambda: pyoptc.simulate_batch(model, np.tile(below, (2, 1)), steps=3, contacts=feet), "rollout 0.*FL_FOOT"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=f"(?s){message}"):
            call()
    ur5 = robot_pair("ur5").model
    with pytest.raises(ValueError, match="'world' is fixed to the world"):
        pyoptc.simulate(ur5, np.zeros(6), steps=3, contacts=pyoptc.GroundContact(["world"], height=-1.0))


def test_contacts_on_a_model_with_mimic_joints_are_refused_by_name():
    """(the mimic coordinate map is not applied to contact Jacobians yet: a clear error, not a wrong number)"""
    model = pyoptc.Model.from_urdf(MIMIC_SLIDERS, mimic=True, floating_base=True)
    q0 = np.r_[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, np.zeros(model.nq - 7)]
    with pytest.raises(ValueError, match="mimic joints are not supported"):
        pyoptc.simulate(model, q0, dt=DT, steps=2, contacts=pyoptc.GroundContact(["a", "b"]))
    with pytest.raises(ValueError, match="mimic joints are not supported"):
        pyoptc.constrained_dynamics(model, q0, np.zeros(model.nv), np.zeros(model.nv), ["a"])
