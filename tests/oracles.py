"""The independent references the tests compare pyoptc with: Pinocchio on the same URDF (a model
pair with the state maps between the two libraries, by joint NAME, never by position), the
configuration manifold written out in numpy (q (+) d and its inverse), and the one strict norm-wise
comparison every test uses. Shared by the tests and the benchmarks; nothing here may compute a
value with pyoptc that a test then expects (pyoptc only loads the model and draws random states).

Why by name: pyoptc has one angle coordinate per continuous joint, Pinocchio has (cos, sin), and
the joint order of the two libraries need not agree. The floating base uses the same convention in
both (q[0:7] = [x, y, z, qx, qy, qz, qw], v[0:6] = [linear, angular] in the base frame), so it is
copied as is.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pinocchio as pin

import pyoptc
from robots import floating_base, urdf_path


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


def relative_error(x, y) -> float:
    """||x - y|| / ||y|| (y the reference; tiny ||y|| guarded)."""
    return np.linalg.norm(np.asarray(x) - np.asarray(y)) / max(np.linalg.norm(y), 1e-300)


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

    @property
    def pin_order(self) -> np.ndarray:
        """(nv,) the pyoptc v-index of each Pinocchio v-index: x[pin_order] is x in Pinocchio's order."""
        return np.argsort(self.perm)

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
    """The pair of the URDF file at ``path``."""
    return pair_of(pyoptc.Model.from_urdf(path, floating_base=floating), build_pin_model(path, floating), name, path)


def pair_of(model, pm, name: str = "", path: str = "") -> Pair:
    """The pair of a pyoptc model and a Pinocchio model of the same robot (e.g. both from one URDF text)."""
    floating = model.floating_base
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
    """The pair of robot ``name`` (robots.TEST_ROBOTS or robots.URDFS), built once per process."""
    return make_pair(urdf_path(name), floating_base(name), name)


# --------------------------------------------------------------------------- the manifold, in numpy


def quaternion_product(a, b):
    """[x y z w] quaternions."""
    av, aw, bv, bw = a[:3], a[3], b[:3], b[3]
    return np.append(aw * bv + bw * av + np.cross(av, bv), aw * bw - av @ bv)


def rotation(Q):
    x, y, z, w = Q / np.linalg.norm(Q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _orientations(model):
    """(kind, idx_q, idx_v, q index of the quaternion, v index of the rotation rows) of each body."""
    for kind, iq, iv in zip(model.body_joint_types, model.body_idx_q, model.body_idx_v):
        k, kv = {"free_flyer": (iq + 3, iv + 3), "spherical": (iq, iv)}.get(kind, (None, None))
        yield kind, iq, iv, k, kv


def oplus(model, q, d):
    """q (+) d: joints q_k + d_k; a free flyer p + R d_lin, Q (x) exp(d_ang / 2); a ball joint Q (x) exp(d / 2)
    (the coordinates of the model's tree for a model with mimic joints are not handled here)."""
    out = np.array(q, dtype=float)
    for kind, iq, iv, k, kv in _orientations(model):
        if k is None:
            out[iq] += d[iv]
            continue
        Q, w = q[k: k + 4], d[kv: kv + 3]
        angle = np.linalg.norm(w)
        half = np.append(np.sinc(angle / (2 * np.pi)) * w / 2, np.cos(angle / 2))  # sin(a/2) w/a, cos(a/2)
        if kind == "free_flyer":
            out[iq: iq + 3] += rotation(Q) @ d[iv: iv + 3]
        out[k: k + 4] = quaternion_product(Q, half)
    return out


def ominus(model, q1, q0):
    """Tangent coordinates of q1 about q0 (a chart whose derivative at q0 inverts that of oplus):
    joints q1 - q0; a free flyer R0^T (p1 - p0) and the rotation vector of R0^T R1; a ball joint the latter."""
    d = np.zeros(model.nv)
    for kind, iq, iv, k, kv in _orientations(model):
        if k is None:
            d[iv] = q1[iq] - q0[iq]
            continue
        Q0, Q1 = q0[k: k + 4], q1[k: k + 4]
        rel = quaternion_product(np.append(-Q0[:3], Q0[3]), Q1) / (np.linalg.norm(Q0) * np.linalg.norm(Q1))
        if rel[3] < 0:
            rel = -rel
        s = np.linalg.norm(rel[:3])
        if kind == "free_flyer":
            d[iv: iv + 3] = rotation(Q0).T @ (q1[iq: iq + 3] - q0[iq: iq + 3])
        d[kv: kv + 3] = 2 * np.arctan2(s, rel[3]) * rel[:3] / s if s > 0 else 2 * rel[:3]
    return d
