"""pyoptc.symbolic (the CasADi mirror) against the C++ core, on SX, MX and numbers.

Every algorithm, on example-robot-data URDFs (fixed: UR5, Panda; floating: Solo12, Talos) and
on programmatic models (ModelBuilder: prismatic joints, odd axes, trees, floating base), relative
error <= 1e-9; Euler-Lagrange (AD of the Lagrangian) against RNEA; bad input.
"""

from __future__ import annotations

import importlib.metadata
import os
import tempfile
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path

import casadi as cs
import numpy as np
import pytest

import pyoptc
import pyoptc.symbolic as ps

RTOL = 1e-9
DATA = Path(__file__).resolve().parents[1] / "data"


# --------------------------------------------------------------------------- helpers


def robots_dir() -> Path:
    dist = importlib.metadata.distribution("example-robot-data")
    return Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))


URDFS = {  # name: (path relative to robots_dir, floating base)
    "ur5": ("ur_description/urdf/ur5_robot.urdf", False),
    "panda": ("panda_description/urdf/panda.urdf", False),  # 7 revolute + 2 prismatic fingers (a tree)
    "solo12": ("solo_description/robots/solo12.urdf", True),
    "talos": ("talos_data/robots/talos_reduced.urdf", True),
}


def close(got, expected, what="", rtol=RTOL):
    """||got - expected|| <= rtol max(1, ||expected||) (Frobenius for matrices)."""
    got, expected = np.asarray(got, dtype=float), np.asarray(expected, dtype=float)
    assert got.shape == expected.shape, f"{what}: shape {got.shape} != {expected.shape}"
    err = np.linalg.norm(got - expected)
    scale = max(1.0, np.linalg.norm(expected))
    assert err <= rtol * scale, f"{what}: ||got - expected|| = {err:.3e} > {rtol:.0e} * {scale:.3e}"


def random_state(model, rng):
    """q (joint limits respected, non-unit base quaternion: both sides normalize), v, a."""
    q = pyoptc.random_configuration(model, rng, unit_quaternion=False)
    return q, rng.normal(size=model.nv), rng.normal(size=model.nv)


@lru_cache(maxsize=None)
def urdf_model(name):
    path, floating = URDFS[name]
    return pyoptc.Model.from_urdf(str(robots_dir() / path), floating_base=floating)


def panda_7dof_path() -> str:
    """The Panda URDF without its finger links and joints (7 revolute joints)."""
    tree = ET.parse(robots_dir() / URDFS["panda"][0])
    for element in list(tree.getroot()):
        if "finger" in element.get("name", ""):
            tree.getroot().remove(element)
    path = os.path.join(tempfile.mkdtemp(prefix="pyoptc_test_"), "panda_7dof.urdf")
    tree.write(path)
    return path


def two_link_arm(mass2=1.0, floating=False):
    """Planar 2R arm (Craig's example, joints about z, links along x)."""
    b = pyoptc.ModelBuilder("base")
    b.add_link("link1", parent="base", joint="revolute", axis=[0, 0, 1], mass=2.0, com=[0.5, 0, 0],
               inertia=np.diag([0.01, 0.17, 0.17]))
    b.add_link("link2", parent="link1", joint="revolute", axis=[0, 0, 1], xyz=[1.0, 0, 0], mass=mass2,
               com=[0.4, 0, 0], inertia=np.diag([0.005, 0.06, 0.06]))
    b.add_link("tip", parent="link2", xyz=[0.8, 0, 0])
    return b.build(floating_base=floating)


def odd_tree(floating=False):
    """A tree with prismatic joints, unnormalized and negative axes, rpy offsets, full inertias."""
    full = np.array([[0.03, 0.002, -0.001], [0.002, 0.025, 0.0015], [-0.001, 0.0015, 0.02]])
    b = pyoptc.ModelBuilder("torso", mass=5.0, com=[0, 0, 0.2], inertia=np.diag([0.2, 0.2, 0.1]))
    b.add_link("slider", parent="torso", joint="prismatic", axis=[0, 0, 1], xyz=[0.1, 0, 0.3], mass=1.5,
               com=[0, 0.05, 0], inertia=full)
    b.add_link("arm_l", parent="slider", joint="revolute", axis=[1, 1, 0], xyz=[0, 0.2, 0], rpy=[0.3, -0.2, 0.5],
               mass=1.0, com=[0.2, 0, 0.01], inertia=full * 0.5)
    b.add_link("hand_l", parent="arm_l", joint="prismatic", axis=[0.2, -1, 0.4], xyz=[0.4, 0, 0], mass=0.4,
               com=[0.02, 0, 0], inertia=full * 0.1)
    b.add_link("tool_l", parent="hand_l", xyz=[0.05, 0.01, 0], rpy=[0, 0.2, 0])  # fixed frame
    b.add_link("arm_r", parent="torso", joint="continuous", axis=[0, -1, 0], xyz=[0, -0.2, 0.5],
               rpy=[np.pi / 2, 0, 0], mass=1.1, com=[0.1, 0, -0.02], inertia=full * 0.6)
    b.add_link("fore_r", parent="arm_r", joint="revolute", axis=[0, 0, -1], xyz=[0.3, 0, 0], mass=0.7,
               com=[0.15, 0.01, 0], inertia=full * 0.3)
    b.add_link("head", parent="torso", joint="revolute", axis=[0.3, 0.1, 0.9], xyz=[0, 0, 0.7], mass=0.9,
               com=[0, 0, 0.08], inertia=full * 0.2)
    return b.build(floating_base=floating)


PROGRAMMATIC = {
    "two_link_arm": lambda: two_link_arm(),
    "builder_tree": lambda: odd_tree(),
    "builder_tree_floating": lambda: odd_tree(floating=True),
}


@lru_cache(maxsize=None)
def model_named(name):
    if name in URDFS:
        return urdf_model(name)
    if name in PROGRAMMATIC:
        return PROGRAMMATIC[name]()
    return pyoptc.Model.from_urdf(str(DATA / f"{name}.urdf"))


def frames_of(model, limit=3):
    """A few frames: the last ones (tips) and the root."""
    names = list(model.frame_names)
    return sorted(set(names[-limit:] + names[:1]))


# --------------------------------------------------------------------------- every algorithm, numbers


def check_all_numeric(model, rng, samples=2):
    fns = ps.functions(model)
    frames = frames_of(model)
    for _ in range(samples):
        q, v, a = random_state(model, rng)
        tau = rng.normal(size=model.nv)
        fext = {frames[-1]: rng.normal(size=6), frames[0]: rng.normal(size=6)}
        close(ps.rnea(model, q, v, a), pyoptc.rnea(model, q, v, a), "rnea")
        close(ps.rnea(model, q, v, a, fext), pyoptc.rnea(model, q, v, a, fext), "rnea fext")
        close(ps.aba(model, q, v, tau), pyoptc.aba(model, q, v, tau), "aba")
        close(ps.aba(model, q, v, tau, fext), pyoptc.aba(model, q, v, tau, fext), "aba fext")
        close(ps.crba(model, q), pyoptc.crba(model, q), "crba")
        close(ps.gravity(model, q), pyoptc.gravity(model, q), "gravity")
        close(ps.nonlinear_effects(model, q, v), pyoptc.nonlinear_effects(model, q, v), "nonlinear_effects")
        for f in frames:
            close(ps.frame_pose(model, q, f), pyoptc.frame_pose(model, q, f), f"frame_pose {f}")
            for ref in ("world_aligned", "local", "world"):
                close(ps.frame_jacobian(model, q, f, ref), pyoptc.frame_jacobian(model, q, f, ref),
                      f"frame_jacobian {f} {ref}")
        close(ps.frame_jacobian(model, q, frames[-1]), pyoptc.frame_jacobian(model, q, frames[-1]), "default ref")
        close(ps.kinetic_energy(model, q, v), pyoptc.kinetic_energy(model, q, v), "kinetic_energy")
        close(ps.potential_energy(model, q), pyoptc.potential_energy(model, q), "potential_energy")
        close(ps.center_of_mass(model, q), pyoptc.center_of_mass(model, q), "center_of_mass")
        # the Functions object directly (DM out)
        close(np.array(fns.rnea(q, v, a)).ravel(), pyoptc.rnea(model, q, v, a), "fns.rnea")


@pytest.mark.parametrize("name", ["ur5", "panda", "solo12", "two_link_arm", "builder_tree", "builder_tree_floating",
                                  "odd_prismatic", "odd_continuous", "odd_axis_unnormalized", "odd_inertial_rpy",
                                  "odd_world_root", "odd_tree", "odd_massless_fixed", "odd_mimic"])
def test_every_algorithm_matches_cpp(name):
    check_all_numeric(model_named(name), np.random.default_rng(1))


def test_talos_floating_matches_cpp():
    """A floating humanoid tree (38 dof), every algorithm at one state."""
    check_all_numeric(urdf_model("talos"), np.random.default_rng(2), samples=1)


@pytest.mark.parametrize("smoothing", [0.0, 0.05])
def test_friction_and_armature_match_cpp(smoothing):
    """Joint friction (viscous + Coulomb, exact sign or tanh-smoothed) and rotor inertias."""
    base = model_named("builder_tree")
    model = base.copy_with(damping=np.linspace(0.1, 0.6, base.nv), friction=np.linspace(0.3, 0.05, base.nv),
                           armature=np.linspace(0.01, 0.2, base.nv), joint_friction=True,
                           coulomb_smoothing=smoothing)
    rng = np.random.default_rng(6)
    check_all_numeric(model, rng, samples=2)
    q, v, a = random_state(model, rng)
    close(ps.euler_lagrange(model, q, v, a), pyoptc.rnea(model, q, v, a), "Euler-Lagrange + friction vs rnea")
    assert pyoptc.crosscheck(model, samples=2).passed


def test_quaternion_is_normalized_like_cpp():
    model, rng = urdf_model("solo12"), np.random.default_rng(3)
    q, v, a = random_state(model, rng)
    q_unit = q.copy()
    q_unit[3:7] /= np.linalg.norm(q[3:7])
    close(ps.rnea(model, q * np.r_[np.ones(3), 3.0 * np.ones(4), np.ones(model.nq - 7)], v, a),
          pyoptc.rnea(model, q_unit, v, a), "scaled quaternion")


# --------------------------------------------------------------------------- SX and MX inputs


def symbolic_inputs(kind, model):
    return [kind.sym(n, size) for n, size in (("q", model.nq), ("v", model.nv), ("a", model.nv))]


@pytest.mark.parametrize("kind", [cs.SX, cs.MX], ids=["SX", "MX"])
@pytest.mark.parametrize("name", ["ur5", "panda", "solo12", "talos", "builder_tree_floating"])
def test_symbolic_inputs_match_cpp(kind, name):
    """Plain functions on SX / MX symbols give SX / MX expressions equal to C++ once evaluated."""
    model, rng = model_named(name), np.random.default_rng(4)
    q, v, a = symbolic_inputs(kind, model)
    frame = model.frame_names[-1]
    fext = {frame: kind.sym("w", 6)}
    outputs = {
        "rnea": ps.rnea(model, q, v, a),
        "rnea_fext": ps.rnea(model, q, v, a, fext),
        "aba": ps.aba(model, q, v, a),
        "crba": ps.crba(model, q),
        "gravity": ps.gravity(model, q),
        "nonlinear_effects": ps.nonlinear_effects(model, q, v),
        "frame_pose": ps.frame_pose(model, q, frame),
        "frame_jacobian": ps.frame_jacobian(model, q, frame, "local"),
        "kinetic_energy": ps.kinetic_energy(model, q, v),
        "potential_energy": ps.potential_energy(model, q),
        "center_of_mass": ps.center_of_mass(model, q),
    }
    for key, out in outputs.items():
        assert isinstance(out, kind), f"{key}: {type(out)} is not {kind.__name__}"
    f = cs.Function("f", [q, v, a, fext[frame]], list(outputs.values()))
    qn, vn, an = random_state(model, rng)
    wn = rng.normal(size=6)
    got = dict(zip(outputs, (np.array(x) for x in f(qn, vn, an, wn))))
    expected = {
        "rnea": pyoptc.rnea(model, qn, vn, an),
        "rnea_fext": pyoptc.rnea(model, qn, vn, an, {frame: wn}),
        "aba": pyoptc.aba(model, qn, vn, an),
        "crba": pyoptc.crba(model, qn),
        "gravity": pyoptc.gravity(model, qn),
        "nonlinear_effects": pyoptc.nonlinear_effects(model, qn, vn),
        "frame_pose": pyoptc.frame_pose(model, qn, frame),
        "frame_jacobian": pyoptc.frame_jacobian(model, qn, frame, "local"),
        "kinetic_energy": pyoptc.kinetic_energy(model, qn, vn),
        "potential_energy": pyoptc.potential_energy(model, qn),
        "center_of_mass": pyoptc.center_of_mass(model, qn),
    }
    for key in outputs:
        close(got[key].reshape(np.shape(expected[key])), expected[key], f"{kind.__name__} {key}")


def test_functions_are_sx_and_callable_with_mx():
    model = urdf_model("ur5")
    fns = ps.functions(model)
    assert ps.functions(model) is fns  # cached per model
    assert fns.rnea.is_a("SXFunction") and fns.aba.is_a("SXFunction")
    assert fns.rnea.name_in() == ["q", "v", "a"] and fns.rnea.name_out() == ["tau"]
    assert fns.aba.name_in() == ["q", "v", "tau"] and fns.aba.name_out() == ["a"]
    assert fns.crba.size_out(0) == (6, 6)
    assert fns.frame_pose("tool0").size_out(0) == (4, 4)
    assert fns.frame_jacobian("tool0").size_out(0) == (6, 6)
    q = cs.MX.sym("q", 6)
    assert isinstance(fns.gravity(q), cs.MX)
    # an MX graph through the SX function, differentiated: the gradient is finite and matches SX
    qn = np.linspace(-1, 1, 6)
    J_mx = cs.Function("J", [q], [cs.jacobian(fns.gravity(q), q)])(qn)
    qs = cs.SX.sym("q", 6)
    J_sx = cs.Function("J", [qs], [cs.jacobian(fns.gravity(qs), qs)])(qn)
    close(np.array(J_mx), np.array(J_sx), "jacobian of gravity, MX vs SX")


def test_forward_dynamics_integrates_in_an_mx_graph():
    """aba inside an MX integrator step (as the collocation uses it) equals the C++ result."""
    model = two_link_arm()
    fns = ps.functions(model)
    x, u = cs.MX.sym("x", 4), cs.MX.sym("u", 2)
    step = cs.Function("step", [x, u], [x + 0.01 * cs.vertcat(x[2:], fns.aba(x[:2], x[2:], u))])
    xn, un = np.array([0.3, -0.2, 0.5, 0.1]), np.array([1.0, -0.5])
    expected = xn + 0.01 * np.r_[xn[2:], pyoptc.aba(model, xn[:2], xn[2:], un)]
    close(np.array(step(xn, un)).ravel(), expected, "integrator step")


# --------------------------------------------------------------------------- Euler-Lagrange


@pytest.mark.parametrize("which", ["two_link_arm", "panda_7dof", "builder_tree"])
def test_euler_lagrange_equals_rnea(which):
    model = pyoptc.Model.from_urdf(panda_7dof_path()) if which == "panda_7dof" else model_named(which)
    if which == "panda_7dof":
        assert model.nv == 7
    rng = np.random.default_rng(5)
    for _ in range(3):
        q, v, a = random_state(model, rng)
        close(ps.euler_lagrange(model, q, v, a), pyoptc.rnea(model, q, v, a), f"{which}: Euler-Lagrange vs rnea")


def test_euler_lagrange_on_symbols_is_an_sx_graph():
    model = two_link_arm()
    q, v, a = symbolic_inputs(cs.SX, model)
    tau = ps.euler_lagrange(model, q, v, a)
    assert isinstance(tau, cs.SX) and tau.shape == (2, 1)


def test_euler_lagrange_rejects_floating_base():
    model = model_named("builder_tree_floating")
    with pytest.raises(ValueError, match="with a floating base or a spherical joint qdot != v"):
        ps.euler_lagrange(model, *random_state(model, np.random.default_rng(0)))


# --------------------------------------------------------------------------- graph structure


def test_coordinate_axes_place_sin_cos_directly():
    """A joint about z after an identity Xtree: the placement has c, s entries and exact 0 / 1."""
    from pyoptc.symbolic.joint import joint_placement
    from pyoptc.symbolic.model import SymbolicModel

    m = SymbolicModel(two_link_arm())
    q = [cs.SX.sym("q0"), cs.SX.sym("q1")]
    X = joint_placement(m, 0, q)
    assert X.E[2] == (0.0, 0.0, 1.0) and X.E[0][2] == 0.0 and X.r == (0.0, 0.0, 0.0)
    assert str(X.E[0][0]) == "cos(q0)" and str(X.E[0][1]) == "sin(q0)"


def test_zero_velocity_terms_vanish_from_gravity():
    """gravity(q) is rnea with numeric zeros: its graph has no velocity inputs and is much smaller."""
    fns = ps.functions(urdf_model("ur5"))
    assert fns.gravity.n_instructions() < fns.rnea.n_instructions() / 2


# --------------------------------------------------------------------------- bad input


def test_wrong_sizes_raise_value_error_naming_the_argument():
    model = urdf_model("ur5")
    q, v, a = np.zeros(6), np.zeros(6), np.zeros(6)
    with pytest.raises(ValueError, match=r"q has shape \(5, 1\), expected \(6, 1\)"):
        ps.rnea(model, cs.SX.sym("q", 5), v, a)
    with pytest.raises(ValueError, match=r"v has shape \(7, 1\)"):
        ps.rnea(model, q, cs.MX.sym("v", 7), a)
    with pytest.raises(ValueError, match=r"tau has shape \(3,\), expected \(6,\)"):
        ps.aba(model, q, v, np.zeros(3))
    with pytest.raises(ValueError, match=r"q has shape \(2, 3\)"):
        ps.crba(model, cs.SX.sym("q", 2, 3))
    with pytest.raises(ValueError, match=r"fext\['tool0'\] has shape \(3,\), expected \(6,\)"):
        ps.rnea(model, q, v, a, {"tool0": np.zeros(3)})
    with pytest.raises(ValueError, match="non-finite"):
        ps.gravity(model, np.full(6, np.nan))
    with pytest.raises(ValueError, match="array of 6 numbers"):
        ps.gravity(model, "abc")


def test_unknown_frames_and_references_raise_value_error():
    model = urdf_model("ur5")
    q = np.zeros(6)
    with pytest.raises(ValueError, match="unknown frame 'no_such_link'"):
        ps.frame_pose(model, q, "no_such_link")
    with pytest.raises(ValueError, match="unknown frame 'hand'"):
        ps.functions(model).frame_jacobian("hand")
    with pytest.raises(ValueError, match="unknown frame 'gripper'"):
        ps.rnea(model, q, q, q, {"gripper": np.zeros(6)})
    with pytest.raises(ValueError, match="unknown reference 'global'"):
        ps.frame_jacobian(model, q, "tool0", "global")
    with pytest.raises(ValueError, match="fext must be a dict"):
        ps.rnea(model, q, q, q, [np.zeros(6)])


def test_massless_subtree_raises_like_cpp():
    b = pyoptc.ModelBuilder("base")
    b.add_link("ghost", parent="base", joint="revolute", axis=[0, 0, 1])  # no mass, no inertia
    model = b.build()
    with pytest.raises(ValueError, match="singular mass matrix at joint 'base_to_ghost'"):
        pyoptc.aba(model, np.zeros(1), np.zeros(1), np.zeros(1))
    with pytest.raises(ValueError, match="singular mass matrix at joint 'base_to_ghost'"):
        ps.aba(model, np.zeros(1), np.zeros(1), np.zeros(1))


# --------------------------------------------------------------------------- numbers into the symbolic aba


def test_symbolic_aba_on_numbers_refuses_a_singular_mass_matrix_and_complex_input():
    """The plain CasADi function on numbers raises what the C++ aba raises (the same pivot rule)."""
    import pyoptc.symbolic as ps

    b = pyoptc.ModelBuilder()  # a massless floating root whose only child spins about one axis
    b.add_link("arm", parent="base", joint="revolute", axis=[0, 0, 1], mass=1.0, com=[0.3, 0, 0],
               inertia=np.diag([0.01, 0.01, 0.01]))
    m = b.build(floating_base=True)
    q = np.r_[0.0, 0, 0, 0, 0, 0, 1, 0.2]
    zero = np.zeros(m.nv)
    with pytest.raises(ValueError, match="singular mass matrix at joint") as cpp:
        pyoptc.aba(m, q, zero, zero)
    with pytest.raises(ValueError, match="singular mass matrix at joint") as sym:
        ps.aba(m, q, zero, zero)
    assert str(sym.value) == str(cpp.value)
    with pytest.raises(ValueError, match="complex"):
        ps.rnea(m, q.astype(complex) + 1j, zero, zero)
