"""Bad-input tests for pyoptc (and valid-but-odd URDFs that must load).

Contract (README): every bad input raises ``ValueError`` (URDF problems raise
``pyoptc.URDFError``, a subclass) whose message names the problem; never a crash.

Every check asserts the exception *type* and a message fragment.  Messages are matched
with ``all_of(...)``: a case-insensitive regex made of look-aheads, so that each listed
fragment must appear somewhere in the message, in any order.  Names of links / joints
in the bad URDFs are chosen so that they do not themselves contain the keywords looked
for (no "mass", "axis", "nan", "root", ... inside names).

Cases that could make the core recurse or loop forever (kinematic cycles) run in a
fresh interpreter (``_run_isolated``) so that a segfault / stack overflow / hang shows
up as a failing test instead of killing the whole suite.
"""

import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import numpy as np
import pytest

import pyoptc

try:  # independent oracle for the valid-but-odd URDFs
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None

needs_pin = pytest.mark.skipif(pin is None, reason="pinocchio not installed")

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------
def all_of(*fragments):
    """Case-insensitive regex: every fragment (itself a regex) occurs somewhere."""
    return "(?is)" + "".join(f"(?=.*(?:{f}))" for f in fragments)


def word(name):
    """Regex for an identifier appearing as a whole word (e.g. argument 'q')."""
    return rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])"


NAN_RE = r"nan|finite|not a number|float|double|malformed|numeric"
DUP_RE = r"duplicate|unique|already|more than once|twice|multiple|repeated|exists"
MISSING_RE = r"not found|missing|unknown|undefined|does not exist|doesn't exist|no such|no link|not defined"
ZERO_AXIS_RE = r"zero|0 0 0|norm|degenerate|null|length|magnitude"
SIZE_RE = r"size|length|shape|expect|element|entries"
# a kinematic loop / a link with two parent joints (a bare "unknown parent" is not enough:
# it misnames the problem, the parent exists)
CYCLE_RE = (r"cycle|loop|ancestor|two parent|multiple parent|more than one parent|"
            r"several parent|parents|second parent|already has a parent")


def inertial(mass=1.0, ixx=0.01, iyy=0.01, izz=0.01, ixy=0.0, ixz=0.0, iyz=0.0,
             xyz="0 0 0", rpy="0 0 0"):
    return (f'<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/>'
            f'</inertial>')


def link(name, massless=False, **kw):
    if massless:
        return f'<link name="{name}"/>'
    return f'<link name="{name}">{inertial(**kw)}</link>'


def joint(name, parent, child, jtype="revolute", axis="0 0 1", xyz="0 0 0.1",
          rpy="0 0 0", lower=-1.0, upper=1.0, extra=""):
    lim = ""
    if jtype in ("revolute", "prismatic"):
        lim = f'<limit lower="{lower}" upper="{upper}" effort="10" velocity="2"/>'
    ax = f'<axis xyz="{axis}"/>' if axis is not None and jtype != "fixed" else ""
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/>{ax}{lim}{extra}</joint>')


def robot(*parts, name="bad_robot"):
    return '<?xml version="1.0"?>\n<robot name="%s">\n%s\n</robot>\n' % (name, "\n".join(parts))


def good_parts():
    """A valid 2-joint chain; bad cases alter one thing of it."""
    return [
        link("base"),
        link("upper_arm", xyz="0.1 0 0"),
        joint("shoulder_joint", "base", "upper_arm"),
        link("fore_arm", xyz="0.1 0 0"),
        joint("elbow_joint", "upper_arm", "fore_arm", axis="0 1 0", xyz="0.2 0 0"),
    ]


GOOD_XML = robot(*good_parts())


_ISOLATED_SCRIPT = textwrap.dedent(
    r"""
    import re, sys
    try:
        import resource
        lim = 4 * 1024 ** 3
        resource.setrlimit(resource.RLIMIT_AS, (lim, lim))
    except Exception:
        pass
    import pyoptc
    pattern = sys.argv[1]
    xml = sys.stdin.read()
    try:
        pyoptc.Model.from_urdf(xml)
    except pyoptc.URDFError as e:
        if re.search(pattern, str(e)):
            print("OK")
            sys.exit(0)
        print("WRONG MESSAGE: URDFError(%r) does not match %r" % (str(e), pattern))
        sys.exit(3)
    except BaseException as e:
        print("WRONG TYPE: %s(%r), expected pyoptc.URDFError" % (type(e).__name__, str(e)))
        sys.exit(4)
    print("NO EXCEPTION: the URDF was accepted")
    sys.exit(5)
    """
)


def _run_isolated(xml, pattern, timeout=30):
    """Load `xml` in a fresh interpreter; fail (not crash) on segfault / hang."""
    try:
        proc = subprocess.run(
            [sys.executable, "-c", _ISOLATED_SCRIPT, pattern],
            # from a temporary folder: with the repository root as cwd, `import pyoptc` would find
            # the (unbuilt) source tree instead of the installed package
            input=xml, capture_output=True, text=True, timeout=timeout, cwd=tempfile.gettempdir(),
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"from_urdf hung (> {timeout} s) instead of raising URDFError")
    if proc.returncode < 0:
        try:
            sig = signal.Signals(-proc.returncode).name
        except ValueError:
            sig = str(-proc.returncode)
        pytest.fail(f"interpreter crashed with {sig} instead of raising URDFError\n"
                    f"stderr tail: {proc.stderr[-2000:]}")
    if proc.returncode != 0:
        pytest.fail(f"{proc.stdout.strip()}\nstderr tail: {proc.stderr[-2000:]}")


def expect_urdf_error(xml, pattern, isolated=False):
    if isolated:
        _run_isolated(xml, pattern)
        return
    with pytest.raises(pyoptc.URDFError, match=pattern):
        pyoptc.Model.from_urdf(xml)


# --------------------------------------------------------------------------------------
# sanity of the helpers / exception class
# --------------------------------------------------------------------------------------
def test_urdf_error_is_value_error():
    assert issubclass(pyoptc.URDFError, ValueError)


def test_reference_urdf_loads():
    """The bad cases below differ from this valid URDF by one defect only."""
    m = pyoptc.Model.from_urdf(GOOD_XML)
    assert m.nq == 2 and m.nv == 2
    assert sorted(m.joint_names) == ["elbow_joint", "shoulder_joint"]


# --------------------------------------------------------------------------------------
# malformed / non-physical URDFs
# --------------------------------------------------------------------------------------
def _replace_link(parts, name, new):
    return [new if p.startswith(f'<link name="{name}"') else p for p in parts]


def _replace_joint(parts, name, new):
    return [new if p.startswith(f'<joint name="{name}"') else p for p in parts]


def _bad_cases():
    g = good_parts
    cases = []

    def add(case_id, xml, pattern, isolated=False):
        cases.append(pytest.param(xml, pattern, isolated, id=case_id))

    # ---- not XML / not a robot
    add("not_xml_plain_text", "this is definitely not xml, just words",
        r"(?i)xml|pars|malformed|not found|no such file|does not exist|cannot open|could not open|unable to open")
    add("not_xml_broken_tags", "<robot name='r'><link name='a'></robot",
        r"(?i)xml|pars|malformed|tag|syntax")
    add("not_xml_garbage_bytes", "<<<>>>&&&;;; <robot <link",
        r"(?i)xml|pars|malformed|tag|syntax")
    add("empty_string", "", r"(?i)empty|xml|pars|no robot")
    add("whitespace_only", "   \n\t  \n", r"(?i)empty|xml|pars|no robot")
    add("xml_but_not_robot",
        '<?xml version="1.0"?><html><body><p>hello</p></body></html>', r"(?i)robot")
    add("robot_without_links", '<?xml version="1.0"?><robot name="r"/>',
        r"(?i)link|empty|root")

    # ---- topology
    p = g()
    p[-1] = joint("elbow_joint", "upper_arm", "ghost_child", axis="0 1 0")
    add("joint_missing_child_link", robot(*p), all_of("ghost_child", MISSING_RE))

    p = g()
    p[-1] = joint("elbow_joint", "phantom_parent", "fore_arm", axis="0 1 0")
    add("joint_missing_parent_link", robot(*p), all_of("phantom_parent", MISSING_RE))

    cyc = [link("base"), link("link_b"), link("link_c"),
           joint("j_ab", "base", "link_b"), joint("j_bc", "link_b", "link_c"),
           joint("j_cb", "link_c", "link_b")]
    add("cycle_link_is_own_ancestor", robot(*cyc),
        all_of(CYCLE_RE, r"link_b|link_c|j_cb|j_bc"), isolated=True)

    two = [link("base"), link("arm_a"), link("shared_child"),
           joint("j_base_a", "base", "arm_a"),
           joint("j_base_shared", "base", "shared_child"),
           joint("j_a_shared", "arm_a", "shared_child")]
    add("link_with_two_parent_joints", robot(*two),
        all_of(CYCLE_RE, "shared_child"), isolated=True)

    pure = [link("loop_a"), link("loop_b"),
            joint("j_loop_ab", "loop_a", "loop_b"), joint("j_loop_ba", "loop_b", "loop_a")]
    add("pure_cycle_without_root", robot(*pure),
        r"(?i)root|cycle|loop|parent", isolated=True)

    several = [link("alpha_base"), link("alpha_child"),
               joint("alpha_joint", "alpha_base", "alpha_child"),
               link("beta_base"), link("beta_child"),
               joint("beta_joint", "beta_base", "beta_child")]
    add("several_root_links", robot(*several),
        all_of(r"root", r"alpha_base|beta_base"))

    # ---- non-physical inertial data
    add("negative_mass", robot(*_replace_link(g(), "upper_arm", link("upper_arm", mass=-1.5))),
        all_of("mass", r"negative|>= ?0|non-?negative|positive|-1\.5", "upper_arm"))
    add("negative_mass_on_root", robot(*_replace_link(g(), "base", link("base", mass=-2.0))),
        all_of("mass", r"negative|>= ?0|non-?negative|positive|-2", word("base")))
    inertia_re = r"positive|definite|negative|eigen|invalid|physical"
    add("inertia_negative_ixx",
        robot(*_replace_link(g(), "fore_arm", link("fore_arm", ixx=-0.01))),
        all_of("inertia", inertia_re, "fore_arm"))
    add("inertia_indefinite_offdiagonal",
        robot(*_replace_link(g(), "fore_arm",
                             link("fore_arm", ixx=0.01, iyy=0.01, izz=0.01, ixy=0.02))),
        all_of("inertia", inertia_re, "fore_arm"))
    # ---- NaN / inf written in the file
    p = g()
    p[2] = joint("shoulder_joint", "base", "upper_arm", xyz="nan 0 0.1")
    add("nan_joint_origin_xyz", robot(*p), all_of(NAN_RE, "shoulder_joint"))
    p = g()
    p[2] = joint("shoulder_joint", "base", "upper_arm", rpy="0 nan 0")
    add("nan_joint_origin_rpy", robot(*p), all_of(NAN_RE, "shoulder_joint"))
    add("nan_mass", robot(*_replace_link(g(), "upper_arm", link("upper_arm", mass="nan"))),
        all_of(NAN_RE, "upper_arm"))
    add("inf_mass", robot(*_replace_link(g(), "upper_arm", link("upper_arm", mass="inf"))),
        all_of(r"inf|finite|float|double|malformed|numeric", "upper_arm"))
    add("nan_inertia_ixx", robot(*_replace_link(g(), "fore_arm", link("fore_arm", ixx="nan"))),
        all_of(NAN_RE, "fore_arm"))
    add("nan_inertia_iyz", robot(*_replace_link(g(), "fore_arm", link("fore_arm", iyz="NaN"))),
        all_of(NAN_RE, "fore_arm"))
    add("nan_inertial_origin",
        robot(*_replace_link(g(), "fore_arm", link("fore_arm", xyz="0.1 nan 0"))),
        all_of(NAN_RE, "fore_arm"))
    p = g()
    p[-1] = joint("elbow_joint", "upper_arm", "fore_arm", axis="0 nan 1", xyz="0.2 0 0")
    add("nan_joint_axis", robot(*p), all_of(NAN_RE, "elbow_joint"))

    # ---- joints
    p = g()
    p[2] = joint("shoulder_joint", "base", "upper_arm", axis="0 0 0")
    add("zero_axis_revolute", robot(*p), all_of("axis", ZERO_AXIS_RE, "shoulder_joint"))
    p = g()
    p[-1] = joint("elbow_joint", "upper_arm", "fore_arm", jtype="prismatic", axis="0 0 0")
    add("zero_axis_prismatic", robot(*p), all_of("axis", ZERO_AXIS_RE, "elbow_joint"))
    p = g()
    p[-1] = joint("elbow_joint", "upper_arm", "fore_arm", jtype="continuous", axis="0 0 0")
    add("zero_axis_continuous", robot(*p), all_of("axis", ZERO_AXIS_RE, "elbow_joint"))

    p = g() + [link("upper_arm", mass=2.0)]
    add("duplicate_link_name", robot(*p), all_of(DUP_RE, "upper_arm"))
    p = g() + [link("wrist_link"), joint("shoulder_joint", "fore_arm", "wrist_link")]
    add("duplicate_joint_name", robot(*p), all_of(DUP_RE, "shoulder_joint"))

    p = g()
    p[-1] = joint("elbow_joint", "upper_arm", "fore_arm", jtype="planar", axis="0 0 1")
    add("planar_joint_in_tree", robot(*p), all_of("planar", "elbow_joint"))
    p = g()
    p[-1] = joint("elbow_joint", "upper_arm", "fore_arm", jtype="floating", axis=None)
    add("floating_joint_in_tree", robot(*p), all_of("floating", "elbow_joint"))
    p = g()
    p[2] = joint("shoulder_joint", "base", "upper_arm", jtype="floating", axis=None)
    add("floating_joint_at_root", robot(*p), all_of("floating", "shoulder_joint"))
    p = g()
    p[-1] = joint("elbow_joint", "upper_arm", "fore_arm", jtype="spherical")
    add("unknown_joint_type", robot(*p), all_of(r"spherical|type", "elbow_joint"))

    p = g()
    p[-1] = joint("elbow_joint", "upper_arm", "fore_arm", lower=1.0, upper=-1.0)
    add("limit_lower_greater_than_upper", robot(*p),
        all_of(r"limit|lower|upper", "elbow_joint"))
    p = g()
    p[2] = joint("shoulder_joint", "base", "upper_arm", jtype="prismatic", lower=0.5, upper=0.2)
    add("prismatic_limit_lower_greater_than_upper", robot(*p),
        all_of(r"limit|lower|upper", "shoulder_joint"))
    return cases


@pytest.mark.parametrize("xml, pattern, isolated", _bad_cases())
def test_bad_urdf_raises_urdf_error(xml, pattern, isolated):
    expect_urdf_error(xml, pattern, isolated=isolated)


def test_nonexistent_file_path():
    path = "/nonexistent_dir_pyoptc/definitely_missing_robot.urdf"
    with pytest.raises(pyoptc.URDFError,
                       match=all_of("definitely_missing_robot",
                                    r"not found|no such|does not exist|cannot open|"
                                    r"could not open|unable to open|failed to open|cannot read")):
        pyoptc.Model.from_urdf(path)


def test_bad_urdf_from_file_path(tmp_path):
    """Same checks apply when the URDF comes from a file."""
    f = tmp_path / "negative_mass.urdf"
    f.write_text(robot(*_replace_link(good_parts(), "fore_arm", link("fore_arm", mass=-3.0))))
    with pytest.raises(pyoptc.URDFError, match=all_of("mass", "fore_arm")):
        pyoptc.Model.from_urdf(str(f))


def test_directory_instead_of_file(tmp_path):
    with pytest.raises(pyoptc.URDFError):
        pyoptc.Model.from_urdf(str(tmp_path))


def test_bad_urdf_error_also_with_floating_base():
    p = good_parts()
    p[-1] = joint("elbow_joint", "upper_arm", "fore_arm", jtype="planar")
    with pytest.raises(pyoptc.URDFError, match=all_of("planar", "elbow_joint")):
        pyoptc.Model.from_urdf(robot(*p), floating_base=True)


@pytest.mark.parametrize("gravity, pattern", [
    ([0.0, -9.81], all_of("gravity", r"\b3\b|" + SIZE_RE)),
    ([0.0, 0.0, -9.81, 0.0], all_of("gravity", r"\b3\b|" + SIZE_RE)),
    ([0.0, 0.0, float("nan")], all_of("gravity", NAN_RE)),
    ([0.0, float("inf"), 0.0], all_of("gravity", r"inf|finite")),
], ids=["len2", "len4", "nan", "inf"])
def test_bad_gravity_argument(gravity, pattern):
    with pytest.raises(ValueError, match=pattern):
        pyoptc.Model.from_urdf(GOOD_XML, gravity=gravity)


# --------------------------------------------------------------------------------------
# array inputs
# --------------------------------------------------------------------------------------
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


# ---- frames and external wrenches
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


# --------------------------------------------------------------------------------------
# ModelBuilder misuse
# --------------------------------------------------------------------------------------
def _add(b, name, parent="base", joint="revolute", axis=(0.0, 0.0, 1.0), origin=None,
         mass=1.0, com=(0.1, 0.0, 0.0), inertia=None):
    b.add_link(name, parent=parent, joint=joint, axis=np.asarray(axis, dtype=float)
               if not isinstance(axis, np.ndarray) else axis,
               origin=np.eye(4) if origin is None else origin, mass=mass,
               com=np.asarray(com, dtype=float),
               inertia=np.diag([0.01, 0.01, 0.01]) if inertia is None else inertia)


def _expect_builder_error(pattern, *adds):
    """Each element of adds: kwargs for _add. The error may come at add_link or build."""
    b = pyoptc.ModelBuilder()
    with pytest.raises(ValueError, match=pattern):
        for kw in adds:
            _add(b, **kw)
        b.build()


def test_builder_reference_works():
    b = pyoptc.ModelBuilder()
    _add(b, "kappa_link")
    _add(b, "sigma_link", parent="kappa_link", joint="prismatic", axis=(1.0, 0.0, 0.0))
    _add(b, "omega_link", parent="sigma_link", joint="fixed")
    _add(b, "rod_link", parent="base", inertia=np.diag([0.0, 0.1, 0.1]))  # README example: a rod
    m = b.build(floating_base=False, gravity=[0, 0, -9.81])
    assert m.nq == 3 and m.nv == 3
    for name in ("kappa_link", "sigma_link", "omega_link", "rod_link"):
        assert name in m.frame_names


def test_builder_unknown_parent():
    _expect_builder_error(all_of("nowhere_link", MISSING_RE),
                          dict(name="kappa_link", parent="nowhere_link"))


def test_builder_duplicate_name():
    _expect_builder_error(all_of("kappa_link", DUP_RE),
                          dict(name="kappa_link"), dict(name="kappa_link", parent="base"))


def test_builder_duplicate_of_root_name():
    _expect_builder_error(all_of(word("base"), DUP_RE), dict(name="base"))


@pytest.mark.parametrize("jtype", ["revolve", "spherical", "REVOLUTE?", ""])
def test_builder_bad_joint_type(jtype):
    frag = re.escape(jtype) if jtype else r"''|\"\"|empty"
    _expect_builder_error(all_of(r"type|joint", frag), dict(name="kappa_link", joint=jtype))


@pytest.mark.parametrize("jtype", ["planar", "floating"])
def test_builder_rejects_planar_and_floating(jtype):
    _expect_builder_error(all_of(jtype), dict(name="kappa_link", joint=jtype))


def test_builder_negative_mass():
    _expect_builder_error(all_of("mass", r"negative|>= ?0|non-?negative|positive|-2", "kappa_link"),
                          dict(name="kappa_link", mass=-2.0))


@pytest.mark.parametrize("mass", [float("nan"), float("inf")], ids=["nan", "inf"])
def test_builder_non_finite_mass(mass):
    _expect_builder_error(all_of("mass", r"nan|inf|finite"), dict(name="kappa_link", mass=mass))


@pytest.mark.parametrize("inertia", [
    np.diag([-0.01, 0.01, 0.01]),
    np.array([[0.01, 0.02, 0.0], [0.02, 0.01, 0.0], [0.0, 0.0, 0.01]]),
], ids=["negative_ixx", "indefinite_offdiag"])
def test_builder_non_physical_inertia(inertia):
    _expect_builder_error(all_of("inertia", "kappa_link"),
                          dict(name="kappa_link", inertia=inertia))


def test_builder_non_symmetric_inertia():
    inertia = np.array([[0.01, 0.005, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]])
    _expect_builder_error(all_of("inertia", r"symmetric"), dict(name="kappa_link", inertia=inertia))


def test_builder_nan_inertia():
    inertia = np.diag([0.01, np.nan, 0.01])
    _expect_builder_error(all_of("inertia", r"nan|finite"), dict(name="kappa_link", inertia=inertia))


@pytest.mark.parametrize("jtype", ["revolute", "continuous", "prismatic"])
def test_builder_zero_axis(jtype):
    _expect_builder_error(all_of("axis", ZERO_AXIS_RE, "kappa_link"),
                          dict(name="kappa_link", joint=jtype, axis=(0.0, 0.0, 0.0)))


def test_builder_nan_axis():
    _expect_builder_error(all_of("axis", r"nan|finite"),
                          dict(name="kappa_link", axis=(0.0, np.nan, 1.0)))


@pytest.mark.parametrize("kw, what, n", [
    (dict(axis=np.array([0.0, 1.0])), "axis", 3),
    (dict(com=np.array([0.0, 1.0])), "com", 3),
    (dict(inertia=np.eye(2) * 0.01), "inertia", 3),
    (dict(origin=np.eye(3)), "origin", 4),
], ids=["axis_len2", "com_len2", "inertia_2x2", "origin_3x3"])
def test_builder_wrong_shapes(kw, what, n):
    _expect_builder_error(all_of(what, rf"\b{n}\b|" + SIZE_RE), dict(name="kappa_link", **kw))


def test_builder_nan_origin():
    T = np.eye(4)
    T[0, 3] = np.nan
    _expect_builder_error(all_of("origin", r"nan|finite"), dict(name="kappa_link", origin=T))


@pytest.mark.parametrize("which", ["scaled_rotation", "bad_last_row"])
def test_builder_origin_not_rigid_transform(which):
    T = np.eye(4)
    if which == "scaled_rotation":
        T[:3, :3] *= 2.0
    else:
        T[3, :] = [0.1, 0.0, 0.0, 1.0]
    _expect_builder_error(
        all_of("origin", r"rotation|orthogonal|orthonormal|rigid|transform|SO\(3\)|homogeneous|last row"),
        dict(name="kappa_link", origin=T))


def test_builder_bad_gravity():
    b = pyoptc.ModelBuilder()
    _add(b, "kappa_link")
    with pytest.raises(ValueError, match=all_of("gravity")):
        b.build(gravity=[0.0, -9.81])


def test_builder_usable_after_rejected_link():
    """A rejected add_link must not leave a half-added link behind."""
    b = pyoptc.ModelBuilder()
    _add(b, "kappa_link")
    with pytest.raises(ValueError):
        _add(b, "bad_link", parent="kappa_link", mass=-1.0)
    with pytest.raises(ValueError):
        _add(b, "bad_link2", parent="nowhere_link")
    _add(b, "sigma_link", parent="kappa_link")
    m = b.build()
    assert m.nq == 2
    assert "bad_link" not in m.frame_names and "bad_link2" not in m.frame_names
    # the name of a rejected link is free again
    b2 = pyoptc.ModelBuilder()
    with pytest.raises(ValueError):
        _add(b2, "retry_link", mass=-1.0)
    _add(b2, "retry_link")
    assert b2.build().nq == 1


# --------------------------------------------------------------------------------------
# valid-but-odd URDFs (tests/data/odd_*.urdf): they must load and give right numbers
# --------------------------------------------------------------------------------------
def _load(name, **kw):
    return pyoptc.Model.from_urdf(str(DATA / name), **kw)


def _xml(name):
    return (DATA / name).read_text()


class PinMap:
    """Maps pyoptc coordinates onto a Pinocchio model of the same URDF (joints by name)."""

    def __init__(self, model, pmodel):
        assert pmodel.nv == model.nv
        assert len(model.joint_names) == pmodel.njoints - 1
        self.pm = pmodel
        self.perm = np.empty(model.nv, dtype=int)  # pin v index -> pyoptc v index
        self.qmap = []
        for k, name in enumerate(model.joint_names):
            jid = pmodel.getJointId(name)
            assert jid < pmodel.njoints, f"joint {name} unknown to pinocchio"
            j = pmodel.joints[jid]
            assert j.nv == 1
            self.perm[j.idx_v] = int(model.idx_v[k])
            self.qmap.append((j.idx_q, j.nq, int(model.idx_q[k])))

    def q(self, q):
        qp = np.zeros(self.pm.nq)
        for iq, nq, k in self.qmap:
            if nq == 1:
                qp[iq] = q[k]
            else:  # pinocchio continuous joint: (cos, sin)
                qp[iq], qp[iq + 1] = math.cos(q[k]), math.sin(q[k])
        return qp

    def v(self, v):
        return np.asarray(v)[self.perm]


def _sym(M):
    return np.triu(M) + np.triu(M, 1).T


def assert_matches_pinocchio(model, xml, frames=(), n_states=3, seed=0, tol=1e-9):
    pm = pin.buildModelFromXML(xml)
    pd = pm.createData()
    mp = PinMap(model, pm)
    rng = np.random.default_rng(seed)
    for _ in range(n_states):
        q = rng.uniform(-1.0, 1.0, model.nq)
        v = rng.uniform(-1.0, 1.0, model.nv)
        a = rng.uniform(-1.0, 1.0, model.nv)
        qp, vp, ap = mp.q(q), mp.v(v), mp.v(a)
        tau = np.asarray(pyoptc.rnea(model, q, v, a))
        tau_p = pin.rnea(pm, pd, qp, vp, ap).copy()
        np.testing.assert_allclose(tau[mp.perm], tau_p, rtol=tol, atol=tol, err_msg="rnea")
        acc = np.asarray(pyoptc.aba(model, q, v, tau))
        np.testing.assert_allclose(acc, a, rtol=1e-7, atol=1e-7, err_msg="aba(rnea(a)) != a")
        acc_p = pin.aba(pm, pd, qp, vp, tau_p).copy()
        np.testing.assert_allclose(acc[mp.perm], acc_p, rtol=1e-7, atol=1e-7, err_msg="aba")
        M = np.asarray(pyoptc.crba(model, q))
        M_p = _sym(pin.crba(pm, pd, qp).copy())
        np.testing.assert_allclose(M[np.ix_(mp.perm, mp.perm)], M_p, rtol=tol, atol=tol,
                                   err_msg="crba")
        np.testing.assert_allclose(M, M.T, atol=1e-12)
        ke = pyoptc.kinetic_energy(model, q, v)
        np.testing.assert_allclose(ke, pin.computeKineticEnergy(pm, pd, qp, vp), rtol=tol, atol=tol)
        pin.forwardKinematics(pm, pd, qp)
        pin.updateFramePlacements(pm, pd)
        pin.computeJointJacobians(pm, pd, qp)
        for f in frames:
            fid = pm.getFrameId(f, pin.FrameType.BODY)
            assert fid < len(pm.frames), f
            T = np.asarray(pyoptc.frame_pose(model, q, f))
            np.testing.assert_allclose(T, pd.oMf[fid].homogeneous, atol=1e-10, err_msg=f"pose {f}")
            J = np.asarray(pyoptc.frame_jacobian(model, q, f))
            J_p = pin.getFrameJacobian(pm, pd, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            np.testing.assert_allclose(J[:, mp.perm], J_p, atol=1e-10, err_msg=f"jacobian {f}")
        # centre of mass of all bodies including the fixed root link (pinocchio's
        # centerOfMass leaves out the universe body, so sum it up by hand)
        mtot, mc = 0.0, np.zeros(3)
        for i in range(pm.njoints):
            Y = pm.inertias[i]
            mtot += Y.mass
            mc += Y.mass * pd.oMi[i].act(Y.lever)
        np.testing.assert_allclose(pyoptc.center_of_mass(model, q), mc / mtot, atol=1e-10)
        np.testing.assert_allclose(model.total_mass, mtot, rtol=1e-12)
    return pm, mp


def test_odd_single_link_no_joints():
    m = _load("odd_single_link.urdf")
    assert m.nq == 0 and m.nv == 0
    assert list(m.joint_names) == []
    assert "only_link" in m.frame_names
    e = np.zeros(0)
    tau = pyoptc.rnea(m, e, e, e)
    assert isinstance(tau, np.ndarray) and tau.shape == (0,)
    assert pyoptc.aba(m, e, e, e).shape == (0,)
    assert np.asarray(pyoptc.crba(m, e)).shape == (0, 0)
    assert pyoptc.gravity(m, e).shape == (0,)
    assert pyoptc.nonlinear_effects(m, e, e).shape == (0,)
    np.testing.assert_allclose(pyoptc.frame_pose(m, e, "only_link"), np.eye(4), atol=1e-15)
    assert np.asarray(pyoptc.frame_jacobian(m, e, "only_link")).shape == (6, 0)
    assert m.total_mass == pytest.approx(2.5)
    assert m.frame_mass("only_link") == pytest.approx(2.5)
    np.testing.assert_allclose(pyoptc.center_of_mass(m, e), [0.1, 0.2, 0.3], atol=1e-14)
    assert pyoptc.kinetic_energy(m, e, e) == pytest.approx(0.0, abs=1e-15)
    assert pyoptc.potential_energy(m, e) == pytest.approx(2.5 * 9.81 * 0.3, rel=1e-12)
    # batched with zero columns
    Z = np.zeros((4, 0))
    assert np.asarray(pyoptc.rnea(m, Z, Z, Z)).shape == (4, 0)
    assert np.asarray(pyoptc.crba(m, Z)).shape == (4, 0, 0)
    # wrong size is still an error for an empty model
    with pytest.raises(ValueError, match=all_of(word("q"), r"\b0\b")):
        pyoptc.rnea(m, np.zeros(1), e, e)


def test_odd_single_link_floating_base():
    m = _load("odd_single_link.urdf", floating_base=True)
    assert m.nq == 7 and m.nv == 6
    q = np.array([0, 0, 0, 0, 0, 0, 1.0])
    g = pyoptc.gravity(m, q)
    # holding a free body: the base wrench is m*g upwards (plus the moment of the COM offset)
    assert g[2] == pytest.approx(2.5 * 9.81, rel=1e-10)


@needs_pin
def test_odd_massless_links_on_fixed_joints():
    m = _load("odd_massless_fixed.urdf")
    assert m.nq == 2 and m.nv == 2
    assert sorted(m.joint_names) == ["elbow", "shoulder"]
    for f in ("base_link", "mount", "arm", "tool_frame", "sensor", "forearm", "tip"):
        assert f in m.frame_names, f
    for f in ("mount", "tool_frame", "sensor", "tip"):
        assert m.frame_mass(f) == 0.0
    assert m.frame_mass("arm") == pytest.approx(1.2)
    assert m.total_mass == pytest.approx(5.0)
    assert_matches_pinocchio(m, _xml("odd_massless_fixed.urdf"),
                             frames=("mount", "tool_frame", "sensor", "tip", "forearm"))


@needs_pin
def test_odd_inertial_origin_with_rpy():
    m = _load("odd_inertial_rpy.urdf")
    assert m.nq == 3
    assert_matches_pinocchio(m, _xml("odd_inertial_rpy.urdf"), frames=("link3",))


@needs_pin
def test_odd_unnormalized_axis_is_normalized():
    xml = _xml("odd_axis_unnormalized.urdf")
    xml_n = (xml.replace('xyz="0 0 2"', 'xyz="0 0 1"')
                .replace('xyz="0 3 4"', 'xyz="0 0.6 0.8"')
                .replace('xyz="2 0 0"', 'xyz="1 0 0"'))
    assert xml_n.count('xyz="0 0 1"') == 1 and 'xyz="2 0 0"' not in xml_n
    m = pyoptc.Model.from_urdf(xml)
    mn = pyoptc.Model.from_urdf(xml_n)
    assert list(m.joint_names) == list(mn.joint_names)
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, v, a = (rng.uniform(-1, 1, 3) for _ in range(3))
        np.testing.assert_allclose(pyoptc.rnea(m, q, v, a), pyoptc.rnea(mn, q, v, a), atol=1e-12)
        np.testing.assert_allclose(pyoptc.crba(m, q), pyoptc.crba(mn, q), atol=1e-12)
        np.testing.assert_allclose(pyoptc.frame_pose(m, q, "link3"),
                                   pyoptc.frame_pose(mn, q, "link3"), atol=1e-12)
        np.testing.assert_allclose(pyoptc.frame_jacobian(m, q, "link3"),
                                   pyoptc.frame_jacobian(mn, q, "link3"), atol=1e-12)
    assert_matches_pinocchio(m, xml_n, frames=("link2", "link3"))


@needs_pin
def test_odd_continuous_joint():
    m = _load("odd_continuous.urdf")
    assert m.nq == 3 and m.nv == 3  # one angle per continuous joint (pinocchio has cos/sin)
    k = list(m.joint_names).index("wheel_joint")
    iq = int(m.idx_q[k])
    assert m.lower_position_limit[iq] == -np.inf
    assert m.upper_position_limit[iq] == np.inf
    j = list(m.joint_names).index("arm_joint")
    assert m.lower_position_limit[int(m.idx_q[j])] == pytest.approx(-1.5)
    q = np.array([0.3, -0.2, 1.1])
    v = np.array([0.5, 0.1, -0.4])
    a = np.array([0.2, -0.3, 0.7])
    q2 = q.copy()
    q2[iq] += 2 * math.pi
    np.testing.assert_allclose(pyoptc.rnea(m, q2, v, a), pyoptc.rnea(m, q, v, a), atol=1e-10)
    assert_matches_pinocchio(m, _xml("odd_continuous.urdf"), frames=("wheel", "spinner"))


@needs_pin
def test_odd_prismatic_joint():
    m = _load("odd_prismatic.urdf")
    assert m.nq == 3
    k = list(m.joint_names).index("slider")
    iq, iv = int(m.idx_q[k]), int(m.idx_v[k])
    assert m.lower_position_limit[iq] == pytest.approx(-0.5)
    assert m.upper_position_limit[iq] == pytest.approx(0.5)
    assert m.effort_limit[iv] == pytest.approx(200.0)
    assert m.velocity_limit[iv] == pytest.approx(1.5)
    rng = np.random.default_rng(7)
    for _ in range(3):
        # a vertical slider holds the weight of everything above it, in any configuration
        q = rng.uniform(-0.4, 0.4, 3)
        assert pyoptc.gravity(m, q)[iv] == pytest.approx((2.0 + 0.5 + 0.2) * 9.81, rel=1e-10)
    # moving the slider translates the frames above it vertically, one to one
    q0 = np.zeros(3)
    q1 = q0.copy()
    q1[iq] = 0.25
    d = pyoptc.frame_pose(m, q1, "slider2_link")[:3, 3] - pyoptc.frame_pose(m, q0, "slider2_link")[:3, 3]
    np.testing.assert_allclose(d, [0, 0, 0.25], atol=1e-12)
    assert_matches_pinocchio(m, _xml("odd_prismatic.urdf"),
                             frames=("carriage", "pendulum", "slider2_link"))


@needs_pin
def test_odd_tree_with_rpy_origins():
    m = _load("odd_tree.urdf")
    assert m.nq == 6 and m.nv == 6
    assert sorted(m.joint_names) == sorted(
        ["neck", "l_shoulder", "l_elbow", "r_shoulder", "r_elbow", "r_wrist"])
    pm, mp = assert_matches_pinocchio(m, _xml("odd_tree.urdf"),
                                      frames=("head", "l_lower", "l_hand", "r_lower", "r_hand"))
    # branches are independent in the mass matrix
    M = pyoptc.crba(m, np.full(6, 0.3))
    names = list(m.joint_names)
    iv = {n: int(m.idx_v[names.index(n)]) for n in names}
    for a_ in ("l_shoulder", "l_elbow"):
        for b_ in ("r_shoulder", "r_elbow", "r_wrist", "neck"):
            assert M[iv[a_], iv[b_]] == 0.0


@needs_pin
def test_odd_tree_external_wrenches_match_pinocchio():
    """fext {link: wrench in the link frame} == pinocchio fext in the joint frame."""
    xml = _xml("odd_tree.urdf")
    m = pyoptc.Model.from_urdf(xml)
    pm = pin.buildModelFromXML(xml)
    pd = pm.createData()
    mp = PinMap(m, pm)
    rng = np.random.default_rng(11)
    q, v, a = (rng.uniform(-1, 1, 6) for _ in range(3))
    w_lower = np.array([1.0, -2.0, 0.5, 0.1, 0.3, -0.2])
    w_head = np.array([0.0, 3.0, -1.0, 0.2, 0.0, 0.4])
    w_hand = np.array([-1.5, 0.5, 2.0, -0.3, 0.1, 0.05])
    fext = {"l_lower": w_lower, "head": w_head, "l_hand": w_hand}
    tau = np.asarray(pyoptc.rnea(m, q, v, a, fext=fext))
    fp = [pin.Force.Zero() for _ in range(pm.njoints)]
    fp[pm.getJointId("l_elbow")] += pin.Force(w_lower)
    fp[pm.getJointId("neck")] += pin.Force(w_head)
    fr = pm.frames[pm.getFrameId("l_hand", pin.FrameType.BODY)]
    fp[fr.parentJoint] += fr.placement.act(pin.Force(w_hand))
    tau_p = pin.rnea(pm, pd, mp.q(q), mp.v(v), mp.v(a), fp).copy()
    np.testing.assert_allclose(tau[mp.perm], tau_p, atol=1e-9)
    acc = pyoptc.aba(m, q, v, tau, fext=fext)
    np.testing.assert_allclose(acc, a, atol=1e-8)


@needs_pin
def test_odd_world_root_link():
    m = _load("odd_world_root.urdf")
    assert m.nq == 2 and m.nv == 2
    assert "world" in m.frame_names and "base_link" in m.frame_names
    assert m.frame_mass("world") == 0.0
    T = np.asarray(pyoptc.frame_pose(m, np.zeros(2), "base_link"))
    c, s = math.cos(0.7), math.sin(0.7)
    expect = np.array([[c, -s, 0, 0.5], [s, c, 0, -0.2], [0, 0, 1, 1.0], [0, 0, 0, 1]])
    np.testing.assert_allclose(T, expect, atol=1e-12)
    np.testing.assert_allclose(pyoptc.frame_pose(m, np.zeros(2), "world"), np.eye(4), atol=1e-15)
    assert m.total_mass == pytest.approx(6.6)
    assert_matches_pinocchio(m, _xml("odd_world_root.urdf"), frames=("base_link", "link1", "link2"))


@needs_pin
def test_odd_mimic_joints_are_independent():
    m = _load("odd_mimic.urdf")
    assert m.nq == 2 and m.nv == 2
    assert sorted(m.joint_names) == ["finger_left_joint", "finger_right_joint"]
    names = list(m.joint_names)
    kr = int(m.idx_q[names.index("finger_right_joint")])
    q = np.array([0.3, 0.3])
    q2 = q.copy()
    q2[kr] = -0.5  # not what the mimic relation would impose: must be honoured as given
    p1 = pyoptc.frame_pose(m, q, "finger_right")
    p2 = pyoptc.frame_pose(m, q2, "finger_right")
    assert not np.allclose(p1, p2)
    assert_matches_pinocchio(m, _xml("odd_mimic.urdf"), frames=("finger_left", "finger_right"))


TRIANGLE_URDF = """<robot name="tri"><link name="base"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="odd_body"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<link name="odd_body"><inertial><mass value="1"/>
<inertia ixx="0.3" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>"""


def test_triangle_inequality_warns_and_loads():
    """Principal moments violating I1 + I2 >= I3 (common in CAD exports, e.g. the Allegro hand)
    load with a UserWarning naming the link; the dynamics stay well posed (M > 0)."""
    with pytest.warns(UserWarning, match=r"(?i)odd_body.*triangle inequality"):
        model = pyoptc.Model.from_urdf(TRIANGLE_URDF)
    assert any("odd_body" in w for w in model.warnings)
    assert pyoptc.crba(model, [0.2])[0, 0] == pytest.approx(0.1)  # izz about the axis


def test_builder_triangle_inequality_warns():
    b = pyoptc.ModelBuilder()
    b.add_link("kappa_link", "base", joint="revolute", mass=1.0, inertia=np.diag([0.3, 0.1, 0.1]))
    with pytest.warns(UserWarning, match=r"(?i)kappa_link.*triangle"):
        b.build()
