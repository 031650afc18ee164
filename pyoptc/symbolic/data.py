"""Per-call workspace of the symbolic recursions (twin of cpp/include/pyoptc/data.hpp): buffers only,
filled by the passes; it must not compute anything itself.

The lists hold spatial objects of :mod:`pyoptc.symbolic.spatial`; one Data per graph build.
"""

from __future__ import annotations


class Data:
    """Xup (parent body -> body i), X0 (world -> body i); v, a, c (body velocity, acceleration,
    velocity-product acceleration); f, pA (body force, articulated bias force); IC (composite
    inertia), IA (articulated inertia); per dof U = IA S and u = tau - S^T pA; per body Dinv."""

    def __init__(self, model):
        nb, nv = model.n_bodies(), model.nv
        self.Xup = [None] * nb
        self.X0 = [None] * nb
        self.v = [None] * nb
        self.a = [None] * nb
        self.c = [None] * nb
        self.f = [None] * nb
        self.pA = [None] * nb
        self.IC = [None] * nb
        self.IA = [None] * nb
        self.Dinv = [None] * nb
        self.pivot_ratio = [None] * nb  # aba: smallest pivot of D / rigid-body inertia, per joint
        self.U = [None] * nv
        self.u = [None] * nv
