"""Joint-torque decomposition: which part of tau = rnea(q, v, a) does what, from the C++ core's gravity,
CRBA, Coriolis matrix and friction; it reads states and must not integrate, solve or import the OCP.

    tau = G(q) + M(q) a + C(q, v) v + friction(v) + armature a - sum_c J_c(q)^T f_c
          gravity  inertial  coriolis       friction       armature     contact

(coriolis includes the centrifugal terms; M here is the rigid-body mass matrix, the rotor inertia
being its own part; contact: the forces f_c (3,) or wrenches [f; torque] (6,) the environment exerts
at contact frames, world axes, through the frames' world-aligned Jacobians, as pyoptc.ocp's contact
plans have them.) The exoskeleton study of Rosen et al., "The Human Arm Kinematics and Dynamics
During Daily Activities - Toward a 7 DOF Upper Limb Powered Exoskeleton", ICAR 2005, splits the
joint torques of a human arm this way into a gravitational and an inertial + centrifugal + Coriolis
part and finds the first dominant; TorqueDecomposition.plot draws their figure.
"""
from __future__ import annotations

import csv
from typing import Optional

import numpy as np

from .._core import coriolis_matrix, crba, frame_jacobian, gravity, joint_friction_torque, rnea

PARTS = ("gravity", "inertial", "coriolis", "friction", "armature", "contact")


def dof_names(model) -> list[str]:
    """A label per velocity coordinate: the 6 base coordinates (floating base), then the joints."""
    base = ["base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz"] if model.floating_base else []
    names = base + list(model.joint_names)
    return names if len(names) == model.nv else [f"v{k}" for k in range(model.nv)]


class TorqueDecomposition:
    """Parts of the joint torque along a trajectory (or at one state).

    Attributes (each (N, nv), or (nv,) for one state) [N m | N]: gravity G(q), inertial M(q) a,
    coriolis C(q, v) v (centrifugal included), friction b v + c sign(v) (zero unless the model has
    joint_friction on), armature (rotor inertia) armature * a, contact -sum_c J_c^T f_c (zero without
    contact forces), total = rnea(q, v, a, fext of the contacts) (= the sum of the parts to round-off;
    a contact plan's tau, with a floating base's rows 0), and inertial_coriolis = inertial + coriolis. Also t (N,) [s] or None,
    q, v, a, and names (a label per velocity coordinate).
    """

    parts = PARTS

    def __init__(self, names, t, q, v, a, total, **parts):
        self.names = list(names)
        self.t = None if t is None else np.asarray(t, dtype=float)
        self.q, self.v, self.a, self.total = q, v, a, total
        for name in PARTS:
            setattr(self, name, parts[name])

    @property
    def inertial_coriolis(self) -> np.ndarray:
        """inertial + coriolis: the torque due to the motion (ICAR 2005's 'inertial, centrifugal and Coriolis')."""
        return self.inertial + self.coriolis

    def _series(self):
        return {name: np.atleast_2d(getattr(self, name)) for name in (*PARTS, "inertial_coriolis", "total")}

    def peaks(self) -> dict[str, np.ndarray]:
        """{part: (nv,) peak |torque| over the trajectory} for every part, inertial_coriolis and total."""
        return {k: np.max(np.abs(x), axis=0) for k, x in self._series().items()}

    def rms(self) -> dict[str, np.ndarray]:
        """{part: (nv,) root-mean-square torque over the samples} (uniformly weighted)."""
        return {k: np.sqrt(np.mean(x**2, axis=0)) for k, x in self._series().items()}

    def table(self) -> str:
        """Peak and RMS of each part per joint, as text (columns: parts; rows: joints)."""
        cols = ("total", "gravity", "inertial_coriolis", "inertial", "coriolis", "friction", "armature", "contact")
        peaks, rms = self.peaks(), self.rms()
        width = max(len(n) for n in self.names)
        lines = [f"{'peak | rms [N m]':<{width}}  " + "  ".join(f"{c:>21}" for c in cols)]
        for j, name in enumerate(self.names):
            lines.append(f"{name:<{width}}  " + "  ".join(f"{peaks[c][j]:9.3f} | {rms[c][j]:9.3f}" for c in cols))
        return "\n".join(lines)

    def to_csv(self, path) -> None:
        """One row per sample: t (if known), then total, each part and inertial_coriolis per joint
        (columns named 'part.joint')."""
        series = self._series()
        keys = ("total", *PARTS, "inertial_coriolis")
        header = (["t"] if self.t is not None else []) + [f"{k}.{n}" for k in keys for n in self.names]
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            for i in range(series["total"].shape[0]):
                row = [repr(float(self.t[i]))] if self.t is not None else []
                row += [repr(float(x)) for k in keys for x in series[k][i]]
                w.writerow(row)

    def plot(self, path=None, joints: Optional[list] = None, title: str = ""):
        """Figure: per joint (rows), left the time history of total, gravity and inertial +
        Coriolis torque; right box plots of every part (quartiles, whiskers at 1.5 IQR, outliers
        'x'). Saved to `path` if given (matplotlib object API, headless). Returns the Figure."""
        from matplotlib.figure import Figure

        idx = list(range(len(self.names))) if joints is None else [
            self.names.index(j) if isinstance(j, str) else int(j) for j in joints]
        series = self._series()
        t = self.t if self.t is not None else np.arange(series["total"].shape[0])
        fig = Figure(figsize=(11, 1.9 * len(idx) + 1), constrained_layout=True)
        axes = fig.subplots(len(idx), 2, squeeze=False, gridspec_kw={"width_ratios": [1.4, 1]})
        labels = ("total", "gravity", "inertial", "coriolis", "inertial_coriolis", "friction", "armature", "contact")
        for row, j in enumerate(idx):
            ax = axes[row, 0]
            ax.plot(t, series["total"][:, j], color="c", label="total")
            ax.plot(t, series["gravity"][:, j], color="k", label="gravity")
            ax.plot(t, series["inertial_coriolis"][:, j], color="m", label="inertial + Coriolis")
            ax.set_ylabel(f"{self.names[j]}\n[N m]")
            ax.grid(alpha=0.3)
            bx = axes[row, 1]
            bx.boxplot([series[k][:, j] for k in labels], whis=1.5, flierprops={"marker": "x"})
            bx.set_xticks(range(1, len(labels) + 1))
            bx.set_xticklabels(["total", "grav", "inert", "cor", "in+cor", "fric", "arm", "cont"], fontsize="small")
            bx.grid(alpha=0.3)
        axes[0, 0].legend(fontsize="small", loc="best")
        axes[-1, 0].set_xlabel("t [s]" if self.t is not None else "sample")
        if title:
            fig.suptitle(title)
        if path is not None:
            fig.savefig(path)
        return fig


def torque_decomposition(model, q, v=None, a=None, contact_forces=None) -> TorqueDecomposition:
    """Split tau = rnea(model, q, v, a) - sum_c J_c^T f_c into gravity, inertial, coriolis, friction, armature
    and contact parts.

    q (nq,), v (nv,), a (nv,) for one state, or (N, nq), (N, nv), (N, nv) for N states; or pass a
    trajectory as `q` alone: any object with t, q, v, a (an OCP Solution, a SimulationResult), whose
    ``contact_forces`` are used when it has them. contact_forces: {frame: (3,) or (6,) per state, i.e.
    (N, 3 | 6)} the force (or wrench [f; torque] about the frame origin) the environment exerts at each
    contact frame, world axes [N, N m] (a Solution's contact_forces). Returns a TorqueDecomposition
    ((nv,) or (N, nv) per part) [N m | N].
    """
    t = None
    if v is None and a is None and all(hasattr(q, x) for x in ("t", "q", "v", "a")):
        if contact_forces is None and isinstance(getattr(q, "contact_forces", None), dict):
            contact_forces = q.contact_forces
        t, q, v, a = q.t, q.q, q.v, q.a
    if v is None or a is None:
        raise ValueError("torque_decomposition needs q, v and a (or a trajectory with t, q, v, a, such as an OCP "
                         "Solution or a SimulationResult)")
    q, v, a = (np.asarray(x, dtype=float) for x in (q, v, a))
    if q.ndim > 2 or v.ndim > 2 or a.ndim > 2:
        raise ValueError(f"torque_decomposition: q, v, a must be 1-D or 2-D (N states), got shapes {q.shape}, "
                         f"{v.shape}, {a.shape} (for a batch of simulations, decompose each one)")
    single = q.ndim == v.ndim == a.ndim == 1
    if not single and (q.ndim != 2 or v.ndim != 2 or a.ndim != 2):
        raise ValueError(f"torque_decomposition: q, v, a must all be 1-D or all 2-D, got shapes {q.shape}, {v.shape}, {a.shape}")
    Q, V, A = (np.atleast_2d(x) for x in (q, v, a))
    total = rnea(model, Q, V, A)  # also validates sizes and finiteness
    arm = np.asarray(model.armature)
    parts = {
        "gravity": gravity(model, Q),
        "inertial": np.einsum("nij,nj->ni", crba(model, Q), A) - arm * A,
        "coriolis": np.einsum("nij,nj->ni", coriolis_matrix(model, Q, V), V),
        "friction": joint_friction_torque(model, V),
        "armature": arm * A,
        "contact": contact_torques(model, Q, contact_forces or {}),
    }
    total = total + parts["contact"]
    if single:
        total = total[0]
        parts = {k: x[0] for k, x in parts.items()}
        Q, V, A = q, v, a
    if t is not None and np.ndim(t) != 1:
        t = None
    return TorqueDecomposition(dof_names(model), t, Q, V, A, total, **parts)


def contact_torques(model, Q, forces: dict) -> np.ndarray:
    """(N, nv): -sum_c J_c(q)^T f_c for states Q (N, nq) and forces {frame: (N, 3 | 6)} (or (3 | 6,) for one
    state), world axes, J_c the frame's world-aligned Jacobian (its origin's velocity and the angular
    velocity); ValueError naming a bad frame or size."""
    out = np.zeros((len(Q), model.nv))
    for frame, f in forces.items():
        if not isinstance(frame, str) or not model.has_frame(frame):
            raise ValueError(f"torque_decomposition: unknown contact frame {frame!r}")
        f = np.atleast_2d(np.asarray(f, dtype=float))
        if f.shape not in ((len(Q), 3), (len(Q), 6)) or not np.all(np.isfinite(f)):
            raise ValueError(f"torque_decomposition: the contact forces of {frame} must be finite, ({len(Q)}, 3) or "
                             f"({len(Q)}, 6) (one force or wrench per state), got shape {f.shape}")
        J = frame_jacobian(model, Q, frame)  # (N, 6, nv), world-aligned
        out -= np.einsum("nri,nr->ni", J[:, :f.shape[1]], f)
    return out
