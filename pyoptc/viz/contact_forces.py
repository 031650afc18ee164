"""Contact forces as arrows on the stick figure (:class:`ContactArrows`): where each contact frame is and the
force the ground exerts on the robot there, for a plan (:func:`plan_arrows`) or an executed run
(:func:`run_arrows`), and a Skeleton carrying them and its ground at the contacts' height
(:func:`with_contact_forces`), which pyoptc.viz.animation's GIF and pyoptc.viz.html_viewer's page draw.
It computes positions with pyoptc.frame_pose and nothing else: it must not simulate or solve.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .._core import frame_pose

#: The largest force is drawn this fraction of the view's half-width long (all arrows to the same scale).
LONGEST_ARROW = 0.4


@dataclass(frozen=True)
class ContactArrows:
    """frames (C,); at (K, C, 3): the frames' world positions [m]; force (K, C, 3): the force on the robot
    [N], world axes (0 where a contact does not push), at the skeleton's K times."""

    frames: list
    at: np.ndarray
    force: np.ndarray

    def tips(self, half: float) -> np.ndarray:
        """(K, C, 3) arrow tips [m]: the largest force LONGEST_ARROW * half long (half: the view's half-width)."""
        largest = float(np.linalg.norm(self.force, axis=-1).max(initial=0.0))
        scale = 0.0 if largest == 0.0 else LONGEST_ARROW * half / largest
        return self.at + scale * self.force

    @property
    def largest(self) -> float:
        """|f| of the longest arrow [N]."""
        return float(np.linalg.norm(self.force, axis=-1).max(initial=0.0))


def arrows(model, q, frames, force) -> ContactArrows:
    """Arrows at the contact frames of configurations q (K, nq) for forces (K, C, 3) [N] (world)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    at = np.stack([frame_pose(model, q, f)[:, :3, 3] for f in frames], axis=1) if frames else np.zeros((len(q), 0, 3))
    return ContactArrows(list(frames), at, np.asarray(force, dtype=float).reshape(len(q), len(frames), 3))


def plan_arrows(sol, model, t) -> ContactArrows:
    """The planned contact forces (their force part: a surface contact's torque is not drawn) at times t (K,) [s]
    of a Solution, on ``model`` (the one the plan was solved on); 0 outside each contact's phases."""
    t = np.asarray(t, dtype=float)
    s = sol.sample(t)
    frames = [c.frame for c in sol.contacts]
    tol = 1e-9 * sol.T  # (the interpolation between a phase's last knot and the next one is not a force: 0)
    force = np.stack([np.asarray(s.contact_forces[c.frame])[:, :3] * np.array([c.active(x, tol) for x in t])[:, None]
                      for c in sol.contacts], axis=1)
    return arrows(model, s.q, frames, force)


def run_arrows(model, run, frames, index) -> ContactArrows:
    """The contact forces of a simulation with contacts (pyoptc.SimulationResult; frames: its GroundContact's) at
    its knots ``index``."""
    return arrows(model, run.q[index], frames, run.contact_forces[index])


def with_contact_forces(sk, forces: ContactArrows, ground: float):
    """The Skeleton with the arrows and the ground at height ``ground`` [m] (or lower, if a point goes below)."""
    return dataclasses.replace(sk, forces=forces, ground=min(ground, float(sk.points[..., 2].min())))
