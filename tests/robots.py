"""The robots the tests and the benchmarks run on: where example-robot-data's URDF files are, and
one table naming them. The one place both read (tests import it directly, benchmarks after putting
tests/ on sys.path); it needs neither pyoptc nor Pinocchio, so a benchmark run in another
environment (crocoddyl's, MuJoCo's) can use it too. It only locates files: it must not load a
model or hold expected values.
"""
from __future__ import annotations

import importlib.metadata
from pathlib import Path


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


def floating_base(name: str) -> bool:
    """Whether robot ``name`` (as in :func:`urdf_path`) is loaded with a floating base."""
    return URDFS[TEST_ROBOTS.get(name, name)][1]
