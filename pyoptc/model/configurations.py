"""Random robot configurations within the joint limits, for tests, cross-checks and sampling-based
users (not to be confused with ``Solution.sample``, the interpolation of a plan). It draws numbers
only: it must not evaluate dynamics or change the model."""
from __future__ import annotations

from typing import Optional

import numpy as np

from .._core import Model


def random_configuration(model: Model, rng: Optional[np.random.Generator] = None,
                         unit_quaternion: bool = True) -> np.ndarray:
    """q (nq,): each joint uniform within its finite limits (else in [-pi, pi]); a floating
    base gets a normal random position and a random orientation, a spherical joint a random
    orientation (uniform on the rotations). unit_quaternion=False scales each quaternion by a
    random factor in [0.5, 2] (every algorithm normalizes it)."""
    rng = np.random.default_rng() if rng is None else rng
    lo, hi = np.asarray(model.lower_position_limit), np.asarray(model.upper_position_limit)
    q = rng.uniform(-np.pi, np.pi, model.nq)
    bounded = np.isfinite(lo) & np.isfinite(hi) & (hi > lo)
    q[bounded] = rng.uniform(lo[bounded], hi[bounded])
    if model.floating_base:
        q[0:3] = rng.normal(size=3)
    for k in model.quaternion_indices:
        quat = rng.normal(size=4)
        q[k: k + 4] = quat / np.linalg.norm(quat) * (1.0 if unit_quaternion else rng.uniform(0.5, 2.0))
    return q
