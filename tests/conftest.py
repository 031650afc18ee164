"""Shared helpers: example-robot-data URDFs, the matching Pinocchio model, state mapping.

Pinocchio is the independent oracle. Both libraries load the same URDF; states are
mapped between them by joint NAME (never by position), because

- pyoptc has one angle coordinate per continuous joint, Pinocchio has (cos, sin);
- the joint order of the two libraries need not agree.

The floating base uses the same convention in both (q[0:7] = [x, y, z, qx, qy, qz, qw],
v[0:6] = [linear, angular] in the base frame), so it is copied as is.
"""

from __future__ import annotations

import importlib.metadata
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pyoptc


# --------------------------------------------------------------------------- URDFs


def _robots_dir() -> Path:
    """Folder `robots/` of the installed example-robot-data (a cmeel wheel, no Python module)."""
    try:  # older releases ship a Python module
        import example_robot_data

        return Path(example_robot_data.getModelPath("ur_description/urdf/ur5_robot.urdf")) / "robots"
    except ImportError:
        dist = importlib.metadata.distribution("example-robot-data")
        return Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))


ROBOTS_DIR = _robots_dir()

# name: (URDF path relative to ROBOTS_DIR, floating base)
ROBOTS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", False),  # 6-dof arm, fixed "world" root link
    "panda": ("panda_description/urdf/panda.urdf", False),  # 7-dof arm + 2 prismatic fingers
    "talos": ("talos_data/robots/talos_reduced.urdf", True),  # humanoid, floating base, tree
    "solo12": ("solo_description/robots/solo12.urdf", True),  # quadruped, floating base
    "kinova": ("kinova_description/robots/kinova.urdf", False),  # continuous joints
    "baxter": ("baxter_description/urdf/baxter.urdf", False),  # two-arm tree, prismatic grippers
    "tiago_pro": ("tiago_pro_description/robots/tiago_pro.urdf", False),  # tree, prismatic + continuous
}
# (allegro hand, tiago: some link inertias violate the triangle inequality; they load with a UserWarning.)


def urdf_path(name: str) -> str:
    path = ROBOTS_DIR / ROBOTS[name][0]
    assert path.is_file(), path
    return str(path)


def urdf_link_masses(path: str) -> dict[str, float]:
    """Mass of every URDF link, read directly from the XML (0 where no <inertial>)."""
    masses = {}
    for link in ET.parse(path).getroot().findall("link"):
        mass = link.find("inertial/mass")
        masses[link.get("name")] = 0.0 if mass is None else float(mass.get("value"))
    return masses


# --------------------------------------------------------------------------- comparison


def assert_close(a, b, rtol=1e-9, what=""):
    """Strict norm-wise check ||a - b|| <= rtol * max(1, ||b||) (Frobenius norm for matrices).

    `b` is the reference (oracle / closed form)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    assert a.shape == b.shape, f"{what}: shape {a.shape} != expected {b.shape}"
    assert np.all(np.isfinite(a)), f"{what}: non-finite values in result"
    err = np.linalg.norm(a - b)
    scale = max(1.0, np.linalg.norm(b))
    if err > rtol * scale:
        diff = np.abs(a - b)
        idx = np.unravel_index(np.argmax(diff), diff.shape)
        raise AssertionError(
            f"{what}: ||a-b|| = {err:.3e} > {rtol:.1e} * {scale:.3e} "
            f"(relative {err / scale:.3e}); worst entry {idx}: got {a[idx]!r}, expected {b[idx]!r}"
        )


# --------------------------------------------------------------------------- model pair


@dataclass
class Pair:
    """A pyoptc model and the Pinocchio model of the same URDF, with index maps by joint name.

    qmap: (pyoptc idx_q, pin idx_q, pin nq) per joint;  perm[i] = pin v-index of pyoptc v-index i.
    """

    name: str
    path: str
    model: "pyoptc.Model"
    pin: "pin.Model"
    data: "pin.Data"
    qmap: list
    perm: np.ndarray

    @property
    def floating(self) -> bool:
        return self.model.floating_base

    # ---- the mapping: pyoptc -> Pinocchio (q, and anything indexed like v), and back
    def q_to_pin(self, q):
        qp = pin.neutral(self.pin)
        for iq, jq, nq in self.qmap:
            if nq == 2:  # continuous joint: one angle -> (cos, sin)
                qp[jq : jq + 2] = np.cos(q[iq]), np.sin(q[iq])
            else:  # revolute / prismatic (nq 1), free flyer (nq 7)
                qp[jq : jq + nq] = q[iq : iq + nq]
        return qp

    def v_to_pin(self, x):
        out = np.empty(self.pin.nv)
        out[self.perm] = x
        return out

    def v_from_pin(self, x, axes=(0,)):
        """Reorder the v-indexed axes of a Pinocchio array (vector, M, J columns) into pyoptc order."""
        x = np.asarray(x)
        for ax in axes:
            x = np.take(x, self.perm, axis=ax)
        return x

    # ---- frames
    def frame_id(self, link: str) -> int:
        fid = self.pin.getFrameId(link, pin.BODY)
        assert fid < len(self.pin.frames), f"{link} is not a Pinocchio body frame"
        return fid

    def link_names(self) -> list[str]:
        return [f.name for f in self.pin.frames if f.type == pin.BODY]

    def fext_to_pin(self, wrenches: dict) -> list:
        """pyoptc fext {link: [f; tau] in the link frame at its origin} -> Pinocchio per-joint forces."""
        fext = [pin.Force.Zero() for _ in range(self.pin.njoints)]
        for link, w in wrenches.items():
            frame = self.pin.frames[self.frame_id(link)]
            fext[frame.parentJoint] += frame.placement.act(pin.Force(np.asarray(w)))
        return fext

    # ---- random states (seeded rng given by the caller)
    def random_q(self, rng):
        return pyoptc.random_configuration(self.model, rng)

    def random_state(self, rng):
        nv = self.model.nv
        return self.random_q(rng), rng.normal(size=nv), rng.normal(size=nv)


def build_pin_model(path: str, floating: bool):
    """Pinocchio model of a URDF (mimic tags ignored, as in pyoptc)."""
    if floating:
        return pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    return pin.buildModelFromUrdf(path)


def make_pair(path: str, floating: bool, name: str = "") -> Pair:
    model = pyoptc.Model.from_urdf(path, floating_base=floating)
    pm = build_pin_model(path, floating)
    assert model.nv == pm.nv, f"{name}: nv {model.nv} != Pinocchio {pm.nv}"

    qmap, perm = [], np.full(model.nv, -1)

    def add(iq, iv, jid):
        nq, nv, jq, jv = pm.nqs[jid], pm.nvs[jid], pm.idx_qs[jid], pm.idx_vs[jid]
        qmap.append((iq, jq, nq))
        perm[iv : iv + nv] = np.arange(jv, jv + nv)

    if floating:  # the free flyer is not in joint_names: q[0:7], v[0:6], Pinocchio joint 1
        add(0, 0, 1)
    for k, jname in enumerate(model.joint_names):
        assert pm.existJointName(jname), f"{name}: pyoptc joint {jname!r} unknown to Pinocchio"
        add(model.idx_q[k], model.idx_v[k], pm.getJointId(jname))
    assert np.all(perm >= 0) and len(set(perm)) == model.nv, f"{name}: incomplete v map {perm}"
    return Pair(name, path, model, pm, pm.createData(), qmap, perm)


@lru_cache(maxsize=None)
def robot_pair(name: str) -> Pair:
    path, floating = ROBOTS[name]
    return make_pair(urdf_path(name), floating, name)


@pytest.fixture(params=list(ROBOTS))
def pair(request) -> Pair:
    return robot_pair(request.param)


@pytest.fixture
def rng():
    return np.random.default_rng(20240611)
