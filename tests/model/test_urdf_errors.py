"""Bad URDFs: every problem raises ``pyoptc.URDFError`` (a ``ValueError``) whose message names it, never
a crash (README's contract); non-physical inertias are refused and repaired; huge files, deep
nesting, huge numbers and the fuzzers' non-finite findings are refused quickly and clearly.

Every check asserts the exception *type* and a message fragment, matched with ``messages.all_of``.
Names of links / joints in the bad URDFs are chosen so that they do not themselves contain the
keywords looked for (no "mass", "axis", "nan", "root", ... inside names). Cases that could make
the core recurse or loop forever (kinematic cycles) run in a fresh interpreter
(``_run_isolated``) so that a segfault / stack overflow / hang shows up as a failing test instead
of killing the whole suite.
"""
from __future__ import annotations

import signal
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import numpy as np
import pytest

import pyoptc
from messages import CYCLE_RE, DUP_RE, MISSING_RE, NAN_RE, SIZE_RE, ZERO_AXIS_RE, all_of, word
from robots import ROBOTS_DIR
from urdfs import GOOD_XML, chain_xml, good_parts, joint, link, robot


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


def test_urdf_error_is_value_error():
    assert issubclass(pyoptc.URDFError, ValueError)


def test_reference_urdf_loads():
    """The bad cases below differ from this valid URDF by one defect only."""
    m = pyoptc.Model.from_urdf(GOOD_XML)
    assert m.nq == 2 and m.nv == 2
    assert sorted(m.joint_names) == ["elbow_joint", "shoulder_joint"]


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


@pytest.mark.parametrize("robot, link", [("tiago_description/robots/tiago.urdf", "base_antenna_left_link"),
                                         ("romeo_description/urdf/romeo_laas_small.urdf", "body")])
def test_nonphysical_inertia_refused_then_repaired(robot, link):
    path = str(ROBOTS_DIR / robot)
    with pytest.raises(pyoptc.URDFError, match=rf"link '{link}': inertia is not positive semi-definite.*"
                                               r"Model.from_urdf\(\.\.\., repair_inertia=True\)"):
        pyoptc.Model.from_urdf(path)
    with pytest.warns(UserWarning) as record:
        m = pyoptc.Model.from_urdf(path, repair_inertia=True)
    assert any(str(w.message).startswith(f"link '{link}': inertia repaired") for w in record)
    repaired = [w for w in m.warnings if "inertia repaired" in w]
    names = [w.split("'")[1] for w in repaired]
    assert link in names and len(names) == len(set(names))  # one warning per link
    q = np.zeros(m.nq)
    M = pyoptc.crba(m, q)
    assert np.all(np.isfinite(M)) and np.linalg.eigvalsh(M).min() >= -1e-12 * np.abs(M).max()  # PSD


def physical(I, tol=1e-12):
    l = np.linalg.eigvalsh(I)
    return l[0] >= -tol and l[0] + l[1] >= l[2] - tol


@pytest.mark.parametrize("inertia", [
    [[0.0735, 0.0157, -0.0166], [0.0157, 0.0568, 0.0191], [-0.0166, 0.0191, -0.0008]],  # negative moment
    [[1e-8, 5e-8, 0], [5e-8, 1e-8, 0], [0, 0, 9e-8]],  # products larger than the moments (antenna)
    [[0.001, 0, 0], [0, 0.001, 0], [0, 0, 0.01]],  # triangle inequality only (pr2 sensor mount)
])
def test_repaired_inertia_is_the_nearest_physical_one(inertia):
    I = np.array(inertia)
    with pytest.warns(UserWarning, match="inertia repaired"):
        m = pyoptc.ModelBuilder("base", mass=1.0, inertia=I, repair_inertia=True).build()
    mass, h, R = m.root_inertia
    assert mass == 1.0 and np.all(h == 0)
    assert physical(R) and np.allclose(R, R.T, rtol=0, atol=1e-15)
    distance = np.linalg.norm(R - I)
    assert distance <= np.linalg.norm(I) * 0.5  # close to the original
    # No physical inertia is closer: random ones near I (random axes, and I's own axes).
    rng = np.random.default_rng(0)
    _, V = np.linalg.eigh(I)
    for k in range(3000):
        d = rng.exponential(np.abs(np.linalg.eigvalsh(I)).max(), 3) * rng.integers(0, 2, 3)  # faces too
        lam = np.array([d[1] + d[2], d[0] + d[2], d[0] + d[1]])
        Q = V if k % 2 else np.linalg.qr(rng.normal(size=(3, 3)))[0]
        X = Q @ np.diag(lam) @ Q.T
        assert np.linalg.norm(X - I) >= distance - 1e-15
    # Without repair_inertia: an error (negative moment) or a warning (triangle only), never silent.
    if np.linalg.eigvalsh(I).min() < 0:
        with pytest.raises(pyoptc.URDFError, match="repair_inertia=True"):
            pyoptc.ModelBuilder("base", mass=1.0, inertia=I).build()
    else:
        with pytest.warns(UserWarning, match="triangle inequality"):
            pyoptc.ModelBuilder("base", mass=1.0, inertia=I).build()


def test_error_message_of_a_file_with_thousands_of_errors_is_bounded():
    xml = chain_xml(3000).replace('<mass value="1.0"/>', '<mass value="nan"/>')
    with pytest.raises(pyoptc.URDFError, match=r"mass \[nan\].*\.\.\. \(\d+ more\)$") as e:
        pyoptc.Model.from_urdf(xml)
    assert len(str(e.value)) < 2000


def test_deep_nesting_refused_quickly():
    """hardening/urdf_deep_nesting_slow.py: 16000 levels took 44 s before the refusal."""
    n = 16000
    xml = '<robot name="r"><link name="base">' + "<visual>" * n + "</visual>" * n + "</link></robot>"
    with pytest.raises(pyoptc.URDFError, match="nested deeper than 100 levels"):  # (the scan before parsing)
        pyoptc.Model.from_urdf(xml)
    # Depth in comments, CDATA and attribute values does not count; ordinary nesting loads.
    ok = ('<robot name="r"><!-- <a><b><c> --><link name="base"><inertial><mass value="1"/>'
          '<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
          '<gazebo><plugin name="p"><x a="&lt;y&gt; <z>"><![CDATA[<<<<]]></x></plugin></gazebo></robot>')
    assert pyoptc.Model.from_urdf(ok).total_mass == 1.0


FUZZ_NONFINITE = sorted(Path("/work/shared/repro/hardening/fuzz-nonfinite").glob("*.urdf"))


def test_huge_values_refused_naming_the_link():
    """hardening/urdf_huge_values_load_nonfinite.py: a merged inertia overflowing to inf."""
    xml = """<robot name="r"><link name="base"/>
    <joint name="j" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
    <link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
    <joint name="f" type="fixed"><parent link="a"/><child link="b"/><origin xyz="XYZ 0 0"/></joint>
    <link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
    </robot>"""
    with pytest.raises(pyoptc.URDFError, match=r"joint 'f': origin \[1e\+200, 0, 0\] is beyond 1e50 m"):
        pyoptc.Model.from_urdf(xml.replace("XYZ", "1e200"))
    m = pyoptc.Model.from_urdf(xml.replace("XYZ", "1e40"))  # large but finite dynamics
    assert np.all(np.isfinite(pyoptc.rnea(m, [0.1], [1.0], [1.0])))
    b = pyoptc.ModelBuilder()
    with pytest.raises(pyoptc.URDFError, match="link 'x': mass 1e\\+300 kg"):
        b.add_link("x", parent="base", mass=1e300)


@pytest.mark.skipif(not FUZZ_NONFINITE, reason="fuzz-nonfinite reproducers not present")
@pytest.mark.parametrize("path", FUZZ_NONFINITE, ids=lambda p: p.name)
def test_fuzz_nonfinite_refused_or_finite(path):
    try:
        m = pyoptc.Model.from_urdf(str(path))
    except pyoptc.URDFError as e:  # (beyond 1e50, or a mass or moment of inertia below 1e-50 that is not 0)
        assert ("1e50" in str(e) or "below 1e-50" in str(e)) and ("link '" in str(e) or "joint '" in str(e))
        return
    q = np.zeros(m.nq)
    assert np.all(np.isfinite(pyoptc.rnea(m, q, np.ones(m.nv), np.ones(m.nv))))
