"""The robots the tests and the benchmarks run on: where example-robot-data's URDF files are, one
table naming them, the test URDFs of tests/data, and the 7-DOF Panda (fingers fixed) as URDF text.
The one place both read (tests import it directly, benchmarks after putting tests/ on sys.path); it
needs neither pyoptc nor Pinocchio, so a benchmark run in another environment (crocoddyl's,
MuJoCo's) can use it too. It only locates files and writes URDF text: it must not load a model or
hold expected values.
"""
from __future__ import annotations

import importlib.metadata
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

#: URDF files written for the tests (odd but valid robots, geometry defects, fuzz findings)
DATA = Path(__file__).resolve().parent / "data"


def robots_dir() -> Path:
    """Folder ``robots/`` of the installed example-robot-data (a cmeel wheel, no Python module; older
    releases ship a Python module, used when it is there)."""
    try:
        import example_robot_data

        return Path(example_robot_data.getModelPath("ur_description/urdf/ur5_robot.urdf")) / "robots"
    except ImportError:
        dist = importlib.metadata.distribution("example-robot-data")
        return Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))


ROBOTS_DIR = robots_dir()

#: name: (URDF path relative to ROBOTS_DIR, floating base)
URDFS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", False),  # 6-dof arm, fixed "world" root link
    "panda": ("panda_description/urdf/panda.urdf", False),  # 7-dof arm + 2 prismatic fingers
    "talos_reduced": ("talos_data/robots/talos_reduced.urdf", True),  # humanoid, nv 38, tree
    "talos_full": ("talos_data/robots/talos_full_v2.urdf", True),  # humanoid, nv 50
    "solo12": ("solo_description/robots/solo12.urdf", True),  # quadruped, nv 18
    "kinova": ("kinova_description/robots/kinova.urdf", False),  # continuous joints
    "baxter": ("baxter_description/urdf/baxter.urdf", False),  # two-arm tree, prismatic grippers
    "tiago_pro": ("tiago_pro_description/robots/tiago_pro.urdf", False),  # tree, prismatic + continuous
    "romeo": ("romeo_description/urdf/romeo_small.urdf", True),  # humanoid, nv 37
    "icub": ("icub_description/robots/icub.urdf", True),  # humanoid, nv 38, axes off the coordinate axes
    "allegro": ("allegro_hand_description/urdf/allegro_right_hand.urdf", False),  # inertias off the triangle
}

#: The robots every cross-library test runs on (their test ids): name -> key of URDFS.
TEST_ROBOTS = {"ur5": "ur5", "panda": "panda", "talos": "talos_reduced", "solo12": "solo12", "kinova": "kinova",
               "baxter": "baxter", "tiago_pro": "tiago_pro"}
# (allegro hand, tiago: some link inertias violate the triangle inequality; they load with a UserWarning.)


def urdf_path(name: str) -> str:
    """Path of robot ``name`` (a key of URDFS or TEST_ROBOTS); AssertionError if the file is missing."""
    path = ROBOTS_DIR / URDFS[TEST_ROBOTS.get(name, name)][0]
    assert path.is_file(), path
    return str(path)


def find_urdf(file_name: str) -> str:
    """Path of the first file called ``file_name`` under ROBOTS_DIR (e.g. "allegro_right_hand.urdf")."""
    return str(next(ROBOTS_DIR.rglob(file_name)))


def floating_base(name: str) -> bool:
    """Whether robot ``name`` (as in :func:`urdf_path`) is loaded with a floating base."""
    return URDFS[TEST_ROBOTS.get(name, name)][1]


def panda_urdf(fix_fingers: bool = True, mass_scale: float = 1.0, strip_geometry: bool = False) -> str:
    """The Panda URDF as text: its two prismatic finger joints made fixed (a 7-DOF arm), every
    link's mass and inertia tensor multiplied by mass_scale (a wrong model for mismatch tests), its
    visual and collision elements removed (MuJoCo would load the meshes)."""
    root = ET.parse(urdf_path("panda")).getroot()
    if strip_geometry:
        for link in root.findall("link"):
            for tag in ("visual", "collision"):
                for e in link.findall(tag):
                    link.remove(e)
    if fix_fingers:
        for joint in root.findall("joint"):
            if joint.get("type") == "prismatic":
                joint.set("type", "fixed")
                for tag in ("limit", "mimic", "dynamics", "axis"):
                    for e in joint.findall(tag):
                        joint.remove(e)
    if mass_scale != 1.0:
        for inertial in root.iter("inertial"):
            mass = inertial.find("mass")
            mass.set("value", repr(float(mass.get("value")) * mass_scale))
            inertia = inertial.find("inertia")
            for key in inertia.attrib:
                inertia.set(key, repr(float(inertia.get(key)) * mass_scale))
    return ET.tostring(root, encoding="unicode")


def panda7_xml(mass_scale: float = 1.0) -> str:
    """The 7-DOF Panda (fingers fixed) as URDF text, masses and inertias x mass_scale."""
    return panda_urdf(fix_fingers=True, mass_scale=mass_scale)


Q_PANDA = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])  # a comfortable posture of panda7_xml's arm
