"""Fixtures of the simulation tests: ``panda7`` (the Panda with its fingers fixed, 7 joints) and
``solo`` (Solo12 on a floating base). No test logic here.
"""
import pytest

import pyoptc
from robots import panda7_xml, urdf_path


@pytest.fixture(scope="module")
def panda7():
    m = pyoptc.Model.from_urdf(panda7_xml())
    assert m.nv == 7 and m.joint_names == [f"panda_joint{i}" for i in range(1, 8)]
    return m


@pytest.fixture(scope="module")
def solo():
    return pyoptc.Model.from_urdf(urdf_path("solo12"), floating_base=True)
