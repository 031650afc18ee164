"""pytest fixtures shared by every test folder: ``pair`` (each robot of robots.TEST_ROBOTS with its
Pinocchio twin, see oracles.py), ``rng`` (a seeded generator), and three models several folders
use (``arm``: the shipped two-link arm; ``panda``: example-robot-data's Panda with its fingers;
``tree_model``: tests/data/odd_tree.urdf). The helpers live in plain modules beside this file
(robots.py: the URDF files; oracles.py: Pinocchio pairs, the manifold in numpy, assert_close;
craig.py: Craig's two-link arm; urdfs.py: URDF text; messages.py: error-message patterns;
isolation.py: code in a fresh interpreter; small_problems.py: small OCPs), imported by name
(pyproject's pythonpath); the names re-exported here keep ``from conftest import ...`` working.
No test logic here.
"""

from __future__ import annotations

import numpy as np
import pytest

import pyoptc
import pyoptc.models
from oracles import Pair, assert_close, build_pin_model, make_pair, robot_pair, urdf_link_masses  # noqa: F401
from robots import DATA, ROBOTS_DIR, TEST_ROBOTS, URDFS, urdf_path  # noqa: F401

ROBOTS = {name: URDFS[key] for name, key in TEST_ROBOTS.items()}  # name: (URDF path in ROBOTS_DIR, floating base)


@pytest.fixture(params=list(TEST_ROBOTS))
def pair(request) -> Pair:
    return robot_pair(request.param)


@pytest.fixture
def rng():
    return np.random.default_rng(20240611)


@pytest.fixture(scope="module")
def arm():
    return pyoptc.Model.from_urdf(pyoptc.models.path("two_link_arm"))


@pytest.fixture(scope="module")
def panda():
    return pyoptc.Model.from_urdf(urdf_path("panda"))


@pytest.fixture(scope="module")
def tree_model():
    return pyoptc.Model.from_urdf(str(DATA / "odd_tree.urdf"))
