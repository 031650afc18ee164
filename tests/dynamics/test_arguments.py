"""Bad arguments of the algorithms: wrong lengths (nq vs nv on a floating base), empty, 3-D,
non-numeric and non-finite inputs, batches with a bad row or the wrong number of rows or columns,
unknown frames, bad external wrenches: each a ValueError whose message names the argument, and the
module usable after many errors in a row.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pyoptc
import pyoptc.symbolic as ps
from messages import MISSING_RE, SIZE_RE, all_of, word
from oracles import assert_close
from robots import DATA


FRAME = "carriage"  # a link of odd_prismatic.urdf


@pytest.fixture(scope="module")
def fixed_model():
    return pyoptc.Model.from_urdf(str(DATA / "odd_prismatic.urdf"))


@pytest.fixture(scope="module")
def float_model():
    return pyoptc.Model.from_urdf(str(DATA / "odd_prismatic.urdf"), floating_base=True)


def _good_args(model):
    q = np.zeros(model.nq)
    if model.floating_base:
        q[6] = 1.0  # unit quaternion qw
    return {"q": q, "v": np.full(model.nv, 0.1), "a": np.full(model.nv, 0.2),
            "tau": np.full(model.nv, 0.3)}


# function name -> (callable(model, args), argument names it takes, batched?)
CALLS = {
    "rnea": (lambda m, x: pyoptc.rnea(m, x["q"], x["v"], x["a"]), ("q", "v", "a"), True),
    "aba": (lambda m, x: pyoptc.aba(m, x["q"], x["v"], x["tau"]), ("q", "v", "tau"), True),
    "crba": (lambda m, x: pyoptc.crba(m, x["q"]), ("q",), True),
    "gravity": (lambda m, x: pyoptc.gravity(m, x["q"]), ("q",), True),
    "nonlinear_effects": (lambda m, x: pyoptc.nonlinear_effects(m, x["q"], x["v"]), ("q", "v"), True),
    "frame_pose": (lambda m, x: pyoptc.frame_pose(m, x["q"], FRAME), ("q",), False),
    "frame_jacobian": (lambda m, x: pyoptc.frame_jacobian(m, x["q"], FRAME), ("q",), False),
    "kinetic_energy": (lambda m, x: pyoptc.kinetic_energy(m, x["q"], x["v"]), ("q", "v"), False),
    "potential_energy": (lambda m, x: pyoptc.potential_energy(m, x["q"]), ("q",), False),
    "center_of_mass": (lambda m, x: pyoptc.center_of_mass(m, x["q"]), ("q",), False),
}


FUNC_ARG = [(f, a) for f, (_, args, _) in CALLS.items() for a in args]


FUNC_ARG_IDS = [f"{f}-{a}" for f, a in FUNC_ARG]


BATCHED = [f for f, (_, _, b) in CALLS.items() if b]


def _expected_len(model, arg):
    return model.nq if arg == "q" else model.nv


def test_good_args_work(fixed_model, float_model):
    """The calls used below succeed with correct inputs (so failures are about the bad arg)."""
    for m in (fixed_model, float_model):
        for name, (fn, _, _) in CALLS.items():
            fn(m, _good_args(m))


@pytest.mark.parametrize("func, arg", FUNC_ARG, ids=FUNC_ARG_IDS)
@pytest.mark.parametrize("delta", [-1, 2], ids=["short", "long"])
def test_wrong_length(fixed_model, func, arg, delta):
    m = fixed_model
    n = _expected_len(m, arg)
    x = _good_args(m)
    x[arg] = np.zeros(n + delta)
    with pytest.raises(ValueError, match=all_of(word(arg), rf"\b{n}\b", SIZE_RE)):
        CALLS[func][0](m, x)


@pytest.mark.parametrize("func, arg", FUNC_ARG, ids=FUNC_ARG_IDS)
def test_wrong_length_floating_base_nq_vs_nv(float_model, func, arg):
    """Floating base: nq = nv + 1. Passing an nv-vector as q (or nq as v) must fail."""
    m = float_model
    assert m.nq == m.nv + 1
    x = _good_args(m)
    n = _expected_len(m, arg)
    x[arg] = np.zeros(m.nv if arg == "q" else m.nq)
    with pytest.raises(ValueError, match=all_of(word(arg), rf"\b{n}\b", SIZE_RE)):
        CALLS[func][0](m, x)


@pytest.mark.parametrize("func, arg", FUNC_ARG, ids=FUNC_ARG_IDS)
def test_empty_array_for_nonempty_model(fixed_model, func, arg):
    x = _good_args(fixed_model)
    x[arg] = np.zeros(0)
    n = _expected_len(fixed_model, arg)
    with pytest.raises(ValueError, match=all_of(word(arg), rf"\b{n}\b")):
        CALLS[func][0](fixed_model, x)


@pytest.mark.parametrize("func, arg", FUNC_ARG, ids=FUNC_ARG_IDS)
def test_three_dimensional_input(fixed_model, func, arg):
    x = _good_args(fixed_model)
    x[arg] = np.zeros((2, 2, _expected_len(fixed_model, arg)))
    with pytest.raises(ValueError, match=all_of(word(arg), r"dim|shape|1-?d|2-?d|rank")):
        CALLS[func][0](fixed_model, x)


NON_NUMERIC = {
    "string": "abc",
    "list_of_strings": ["a", "b", "c"],
    "mixed_list": [0.0, "x", 1.0],
}


@pytest.mark.parametrize("func, arg", FUNC_ARG, ids=FUNC_ARG_IDS)
@pytest.mark.parametrize("kind", list(NON_NUMERIC))
def test_non_numeric_input(fixed_model, func, arg, kind):
    x = _good_args(fixed_model)
    x[arg] = NON_NUMERIC[kind]
    with pytest.raises(ValueError, match=r"(?i)float|numeric|number|convert|string|\bstr\b"):
        CALLS[func][0](fixed_model, x)


@pytest.mark.parametrize("func, arg", FUNC_ARG, ids=FUNC_ARG_IDS)
@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")],
                         ids=["nan", "inf", "-inf"])
def test_non_finite_input(fixed_model, func, arg, bad):
    x = _good_args(fixed_model)
    arr = x[arg].copy()
    arr[1] = bad
    x[arg] = arr
    with pytest.raises(ValueError, match=all_of(word(arg), r"nan|inf|finite")):
        CALLS[func][0](fixed_model, x)


@pytest.mark.parametrize("func", BATCHED)
def test_non_finite_in_one_row_of_a_batch(fixed_model, func):
    m = fixed_model
    _, args, _ = CALLS[func]
    x = {k: np.tile(v, (6, 1)) for k, v in _good_args(m).items()}
    arg = args[-1]
    x[arg] = x[arg].copy()
    x[arg][4, 0] = np.nan
    with pytest.raises(ValueError, match=all_of(word(arg), r"nan|finite")):
        CALLS[func][0](m, x)


@pytest.mark.parametrize("func", [f for f in BATCHED if len(CALLS[f][1]) > 1])
def test_batch_row_count_mismatch(fixed_model, func):
    m = fixed_model
    _, args, _ = CALLS[func]
    x = {k: np.tile(v, (5, 1)) for k, v in _good_args(m).items()}
    x[args[1]] = np.tile(_good_args(m)[args[1]], (4, 1))
    with pytest.raises(ValueError,
                       match=r"(?i)row|batch|same|match|inconsistent|number of (states|samples)|\bN\b"):
        CALLS[func][0](m, x)


@pytest.mark.parametrize("func, arg", [(f, a) for f, a in FUNC_ARG if f in BATCHED],
                         ids=[i for (f, a), i in zip(FUNC_ARG, FUNC_ARG_IDS) if f in BATCHED])
def test_batch_wrong_column_count(fixed_model, func, arg):
    m = fixed_model
    x = {k: np.tile(v, (4, 1)) for k, v in _good_args(m).items()}
    n = _expected_len(m, arg)
    x[arg] = np.zeros((4, n + 1))
    with pytest.raises(ValueError, match=all_of(word(arg), rf"\b{n}\b")):
        CALLS[func][0](m, x)


GHOST = "ghost_frame_zz"


GHOST_RE = all_of(GHOST, r"unknown|not found|no such|does not exist|doesn't exist|invalid|no frame|no link")


def test_unknown_frame_pose(fixed_model):
    with pytest.raises(ValueError, match=GHOST_RE):
        pyoptc.frame_pose(fixed_model, np.zeros(fixed_model.nq), GHOST)


def test_unknown_frame_jacobian(fixed_model):
    with pytest.raises(ValueError, match=GHOST_RE):
        pyoptc.frame_jacobian(fixed_model, np.zeros(fixed_model.nq), GHOST)


def test_unknown_frame_mass(fixed_model):
    with pytest.raises(ValueError, match=GHOST_RE):
        fixed_model.frame_mass(GHOST)


def test_joint_name_is_not_a_frame_name(fixed_model):
    """'slider' is a joint, not a link, in odd_prismatic.urdf."""
    assert "slider" not in fixed_model.frame_names
    with pytest.raises(ValueError, match=all_of("slider", MISSING_RE + "|invalid|no frame")):
        pyoptc.frame_pose(fixed_model, np.zeros(fixed_model.nq), "slider")


def test_frame_name_case_sensitive(fixed_model):
    with pytest.raises(ValueError, match="CARRIAGE"):
        pyoptc.frame_pose(fixed_model, np.zeros(fixed_model.nq), "CARRIAGE")


@pytest.mark.parametrize("func", ["rnea", "aba"])
def test_unknown_frame_in_fext(fixed_model, func):
    m = fixed_model
    x = _good_args(m)
    fext = {"carriage": np.zeros(6), GHOST: np.ones(6)}
    with pytest.raises(ValueError, match=GHOST_RE):
        if func == "rnea":
            pyoptc.rnea(m, x["q"], x["v"], x["a"], fext=fext)
        else:
            pyoptc.aba(m, x["q"], x["v"], x["tau"], fext=fext)


@pytest.mark.parametrize("func", ["rnea", "aba"])
@pytest.mark.parametrize("size", [0, 3, 5, 7, 12])
def test_fext_wrong_wrench_size(fixed_model, func, size):
    m = fixed_model
    x = _good_args(m)
    fext = {"pendulum": np.ones(size)}
    with pytest.raises(ValueError, match=all_of(r"\b6\b", r"wrench|fext|size|length|shape")):
        if func == "rnea":
            pyoptc.rnea(m, x["q"], x["v"], x["a"], fext=fext)
        else:
            pyoptc.aba(m, x["q"], x["v"], x["tau"], fext=fext)


@pytest.mark.parametrize("func", ["rnea", "aba"])
def test_fext_non_finite(fixed_model, func):
    m = fixed_model
    x = _good_args(m)
    fext = {"pendulum": np.array([0.0, 0.0, np.nan, 0.0, 0.0, 0.0])}
    with pytest.raises(ValueError, match=r"(?i)nan|finite"):
        if func == "rnea":
            pyoptc.rnea(m, x["q"], x["v"], x["a"], fext=fext)
        else:
            pyoptc.aba(m, x["q"], x["v"], x["tau"], fext=fext)


def test_fext_2d_wrench(fixed_model):
    x = _good_args(fixed_model)
    with pytest.raises(ValueError, match=all_of(r"\b6\b|dim|shape")):
        pyoptc.rnea(fixed_model, x["q"], x["v"], x["a"], fext={"pendulum": np.zeros((6, 2))})


def test_unclear_errors_are_clear():
    """hardening/unclear_errors.py (the C++ entry points)."""
    path = pyoptc.models.path("two_link_arm")
    xml = Path(path).read_text()
    m = pyoptc.Model.from_urdf(path)
    assert pyoptc.Model.from_urdf(xml.encode()).nv == 2  # bytes XML
    assert pyoptc.Model.from_urdf(str(path).encode()).nv == 2  # bytes path
    assert pyoptc.Model.from_urdf(Path(path)).nv == 2
    with pytest.raises(ValueError, match="path_or_xml must be a file path or the URDF XML text"):
        pyoptc.Model.from_urdf(3)
    assert np.all(m.copy_with(damping=np.float32(1.0)).damping == 1.0)  # numpy scalar
    z = np.zeros(2)
    with pytest.raises(ValueError, match="q must be real numbers, got complex numbers"):
        pyoptc.rnea(m, np.array([0.3 + 1j, 0]), z, z)
    with pytest.raises(ValueError, match="tau must be real numbers, got complex"):
        pyoptc.aba(m, z, z, [1j, 0])
    with pytest.raises(ValueError, match="q must be real numbers, got datetimes"):
        pyoptc.rnea(m, np.array(["2020-01-01", "2020-01-02"], "datetime64[D]"), z, z)
    with pytest.raises(ValueError, match="got a single number"):
        pyoptc.rnea(m, np.float64(0.3), z, z)
    with pytest.raises(ValueError, match="could not convert"):
        pyoptc.rnea(m, [object(), 1], z, z)


@pytest.mark.parametrize("name", ["q", "v", "a"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nonfinite_inputs_rejected_with_the_argument_name(name, bad):
    m = pyoptc.Model.from_urdf(pyoptc.models.path("two_link_arm"))
    args = {"q": np.zeros(2), "v": np.zeros(2), "a": np.zeros(2)}
    args[name][1] = bad
    with pytest.raises(ValueError, match=rf"{name} contains a non-finite value .* at {name}\[1\]"):
        pyoptc.rnea(m, args["q"], args["v"], args["a"])


def test_nonfinite_inputs_of_other_entry_points_name_the_argument():
    m = pyoptc.Model.from_urdf(pyoptc.models.path("two_link_arm"))
    z = np.zeros(2)
    with pytest.raises(ValueError, match=r"tau contains a non-finite value \(inf at tau\[0\]\)"):
        pyoptc.aba(m, z, z, [np.inf, 0])
    frame = m.frame_names[-1]
    with pytest.raises(ValueError, match=rf"fext\['{frame}'\] contains a non-finite value"):
        pyoptc.rnea(m, z, z, z, {frame: [0, 0, np.nan, 0, 0, 0]})
    with pytest.raises(ValueError, match=r"q contains a non-finite value \(nan at q\[1, 0\]\)"):
        pyoptc.crba(m, np.array([[0, 0], [np.nan, 0]], ">f8"))
    with pytest.raises(ValueError, match="com contains a non-finite value"):
        pyoptc.ModelBuilder().add_link("l", parent="base", com=[0, np.nan, 0])
    with pytest.raises(ValueError, match="gravity contains a non-finite value"):
        m.copy_with(gravity=[0, 0, np.nan])


@pytest.mark.parametrize("scale", [1e200, 1e300, 3.0, 1e154, 1e-11])
def test_floating_base_quaternion_of_any_length(scale):
    """hardening/floating_base_huge_quaternion.py: entries > 1e154 were taken as the identity.
    Non-normalized quaternions are normalized (documented in the README); a norm below 1e-12
    counts as zero (an error)."""
    m = pyoptc.ModelBuilder(mass=1.0, inertia=np.eye(3)).build(floating_base=True)
    quat = np.array([0.3, -0.5, 0.1, 0.8])
    unit = np.r_[0.1, 0.2, 0.3, quat / np.linalg.norm(quat)]
    scaled = np.r_[0.1, 0.2, 0.3, quat * scale]
    with pytest.raises(ValueError, match=r"base quaternion q\[3:7\] = \[qx, qy, qz, qw\] is zero"):
        pyoptc.frame_pose(m, np.r_[unit[:3], quat * 1e-13], "base")
    expected = pyoptc.frame_pose(m, unit, "base")
    assert_close(pyoptc.frame_pose(m, scaled, "base"), expected, rtol=1e-14)
    assert_close(ps.frame_pose(m, scaled, "base"), expected, rtol=1e-14, what="CasADi twin")
    x = [0.1, 0.2, 0.3] + list(scaled[3:])
    with pytest.raises(ValueError, match="quaternion"):
        pyoptc.frame_pose(m, [0, 0, 0, 0, 0, 0, 0.0], "base")
    v = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.5])
    assert_close(pyoptc.aba(m, x, v, np.zeros(6)), pyoptc.aba(m, unit, v, np.zeros(6)), rtol=1e-13)


def test_many_errors_in_a_row_leave_the_module_usable(tree_model):
    m = tree_model
    for _ in range(500):
        with pytest.raises(ValueError):
            pyoptc.rnea(m, np.zeros(1), np.zeros(m.nv), np.zeros(m.nv))
        with pytest.raises(pyoptc.URDFError):
            pyoptc.Model.from_urdf("<robot name='x'><link name='a'></robot")
    assert np.all(np.isfinite(pyoptc.rnea(m, np.zeros(m.nq), np.zeros(m.nv), np.zeros(m.nv))))
