"""Small trajectory-optimization problems shared by the tests (fast to solve), and the check every OCP
solution passes (check_verified)."""
from __future__ import annotations

import numpy as np

import pyoptc
from pyoptc.ocp import Problem, Solution


def arm(mass: float = 1.0, joints: int = 2, friction: bool = False) -> pyoptc.Model:
    """A planar arm of `joints` revolute joints about y (links 0.3 m, point masses at their ends), gravity -z."""
    b = pyoptc.ModelBuilder("base")
    parent = "base"
    for j in range(joints):
        b.add_link(f"link{j}", parent, joint="revolute", axis=[0, 1, 0], xyz=[0, 0, 0.3 if j else 0.0],
                   mass=mass, com=[0, 0, 0.3], inertia=np.diag([1e-3, 1e-3, 1e-3]), lower=-3, upper=3,
                   velocity=20, effort=50, damping=0.05, friction=0.1)
        parent = f"link{j}"
    b.add_link("tip", parent, xyz=[0, 0, 0.3])
    model = b.build()
    if friction:
        model = model.copy_with(joint_friction=True, coulomb_smoothing=0.05, armature=0.01)
    return model


def reach(goal: float = 1.0, mass: float = 1.0, N: int = 10, T: float = 1.0) -> Problem:
    """Two-joint arm from rest at 0 to rest at (goal, -goal / 2) [rad] with minimum effort."""
    prob = Problem(arm(mass), N=N, T=T)
    return prob.start([0.0, 0.0]).goal([goal, -0.5 * goal]).minimize_effort()


def hopper(leg_effort=200.0):
    """A floating body (1 kg) on a prismatic leg (0.2 kg) ending in a 'foot' frame: the smallest robot that can push."""
    b = pyoptc.ModelBuilder("body", mass=1.0, com=[0, 0, 0], inertia=np.diag([0.01, 0.01, 0.01]))
    b.add_link("leg", "body", joint="prismatic", axis=[0, 0, -1], mass=0.2, com=[0, 0, 0],
               inertia=np.diag([1e-3, 1e-3, 1e-3]), lower=-0.1, upper=0.2, effort=leg_effort, velocity=10.0)
    b.add_link("foot", "leg", joint="fixed", xyz=[0.0, 0.0, -0.3])
    return b.build(floating_base=True, gravity=[0.0, 0.0, -9.81])


# --------------------------------------------------------------------------- of the OCP tests (tests/ocp)

METHODS = ("trapezoidal", "hermite-simpson")
FORMS = ("forward", "inverse")
MASS, DISTANCE, HORIZON = 2.0, 1.5, 2.0
NLP_TOLERANCE = 1e-8  # IPOPT tol and constr_viol_tol used by default


def double_integrator(effort=np.inf, lower=-5.0, upper=5.0) -> pyoptc.Model:
    """Prismatic joint along x carrying a point mass; gravity along -z (orthogonal, no effect)."""
    b = pyoptc.ModelBuilder()
    b.add_link("slider", parent="base", joint="prismatic", axis=np.array([1.0, 0, 0]), mass=MASS,
               com=np.zeros(3), inertia=np.zeros((3, 3)), lower=lower, upper=upper, effort=effort, velocity=10.0)
    return b.build(gravity=np.array([0, 0, -9.81]))


def pendulum(effort=np.inf, limit=10.0, mass=1.0, length=0.5) -> pyoptc.Model:
    """Point mass at distance `length` below a revolute joint about y; gravity -z."""
    b = pyoptc.ModelBuilder()
    b.add_link("rod", parent="base", joint="revolute", axis=np.array([0.0, 1, 0]), mass=mass,
               com=np.array([0, 0, -length]), inertia=np.zeros((3, 3)), lower=-limit, upper=limit,
               effort=effort, velocity=100.0)
    return b.build(gravity=np.array([0, 0, -9.81]))


def check_verified(sol: Solution, tolerance: float = NLP_TOLERANCE) -> None:
    """The C++ core agrees with the solution: dynamics, bounds and boundary conditions (and verify()'s own
    verdict, with its tolerances scaled to the robot)."""
    ver = sol.verify(substeps=4)
    assert ver.passed, ver.failures
    assert ver.rnea_defect < tolerance, f"C++ RNEA defect {ver.rnea_defect:.2e}"
    for what, excess in ver.bound_violation.items():
        assert excess < 1e-6, f"{what} bound exceeded by {excess:.2e}"
    for what, error in ver.boundary_error.items():
        assert error < 1e-7, f"{what} error {error:.2e}"


def pendulum_solution(N, method, form="forward"):
    prob = Problem(pendulum(), N=N, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    sol = prob.solve(method=method, form=form)
    assert sol.success, sol.message
    return sol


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


L1, L2 = 0.7, 0.45


def planar_arm(shoulder=np.inf):
    b = pyoptc.ModelBuilder()
    z = [0.0, 0.0, 1.0]
    b.add_link("link1", parent="base", joint="revolute", axis=z, mass=2.3, com=[L1, 0, 0], joint_name="shoulder",
               lower=-4, upper=4, effort=shoulder, velocity=10.0)
    b.add_link("link2", parent="link1", joint="revolute", axis=z, xyz=[L1, 0, 0], mass=1.1, com=[L2, 0, 0],
               joint_name="elbow", lower=-4, upper=4, velocity=10.0)
    b.add_link("tip", parent="link2", xyz=[L2, 0, 0])
    return b.build(gravity=[0, -9.81, 0])


def slider(effort=np.inf):
    b = pyoptc.ModelBuilder()
    b.add_link("slider", parent="base", joint="prismatic", axis=[1.0, 0, 0], mass=2.0, lower=-5, upper=5,
               effort=effort, velocity=10.0)
    return b.build()


def rest_to_rest(N=10, **kw):
    return Problem(slider(**kw), N=N, T=2.0).start([0.0]).goal([1.5]).minimize_effort()


def hop(model, N: int = 20) -> Problem:
    """A one-legged hop (the hopper's, or a model like it with a 'foot' frame 0.3 m below a 'body' on a prismatic
    leg): stance [0, 0.3] s, flight, stance [0.6, 1.0] s, back where it started; effort and forces minimized."""
    q0 = np.concatenate([[0.0, 0.0, 0.3], [0, 0, 0, 1], [0.0]])
    prob = Problem(model, N=N, T=1.0).start(q0)
    prob.contact("foot", phases=[(0.0, 0.3), (0.6, 1.0)], friction=0.8)
    prob.goal(frame="body", position=q0[:3])  # (a whole q would fix the foot's height twice: see diagnose)
    prob.minimize_effort(1.0)
    prob.minimize_contact_forces(1e-3)
    return prob


SOLO12_FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")


def solo12_squat(N: int, phases=((0.0, 1.0),), advance=(0.0, 0.0, -0.03)):
    """Solo12 (example-robot-data) lowers its base by 3 cm in 1 s on its four feet: (pair, problem); or moves it
    by ``advance`` [m] with the feet down during ``phases`` [s]."""
    from oracles import robot_pair

    pair = robot_pair("solo12")
    model = pair.model
    q0 = np.concatenate([[0, 0, 0.0], [0, 0, 0, 1], [0, 0.8, -1.6] * 2 + [0, -0.8, 1.6] * 2])
    q0[2] = -min(pyoptc.frame_pose(model, q0, f)[2, 3] for f in SOLO12_FEET)
    prob = Problem(model, N=N, T=1.0).start(q0)
    for foot in SOLO12_FEET:
        prob.contact(foot, phases=list(phases), friction=0.7)
    prob.goal(frame="base_link", position=q0[:3] + advance, orientation=np.eye(3))
    prob.minimize_effort(1e-2).minimize_contact_forces(1e-4).minimize_acceleration(1e-3)
    return pair, prob
