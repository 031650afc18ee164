"""Which contacts hold where on the shooting grid: the :class:`ContactSchedule` of a spec on N intervals.

Multiple shooting integrates interval k from knot k to knot k + 1 with the forces of the feet held over the
whole interval (both its knots in one of the contact's phases); a foot whose phase starts at knot k + 1 touches
down there (an impact, restitution 0). This module only reads a spec's contacts and times; it must not import
the problem, the transcription or the solution.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ContactSchedule:
    """The contacts of a spec on N uniform intervals of [0, T] (tuples of frame names, in the spec's order).

    active[k]: contacts in one of their phases at knot k (k = 0..N); held[k]: contacts held over interval k
    (k = 0..N-1; held[N]: those active at the last knot, whose forces the last knot's torque sets);
    touching[k]: contacts in contact at knot k + 1 (the velocity there is projected onto their J v = 0: the
    impact at a touchdown, else the removal of the integration's drift); touchdown[k]: contacts whose phase
    starts at knot k > 0 (their height is 0 there, an equality); swing[k]: contacts not active at knot k > 0
    (their height >= 0); kind: "point" or "surface" (one kind for all contacts)."""

    N: int
    frames: tuple
    kind: str
    active: tuple
    held: tuple
    touching: tuple
    touchdown: tuple
    swing: tuple

    @classmethod
    def of(cls, contacts, T: float, N: int) -> "ContactSchedule":
        """The schedule of ``contacts`` (pyoptc.ocp.spec.Contact) on N intervals of [0, T] (phase ends
        compared within 1e-9 T); ValueError for contacts of more than one kind."""
        kinds = {c.kind for c in contacts}
        if len(kinds) > 1:
            raise ValueError("multiple shooting holds contacts of one kind (all point or all surface), not a mix "
                             f"({', '.join(sorted(kinds))}); use method='hermite-simpson'")
        tol, t = 1e-9 * T, np.linspace(0.0, T, N + 1)
        frames = tuple(c.frame for c in contacts)
        on = np.array([[c.active(tk, tol) for c in contacts] for tk in t], dtype=bool).reshape(N + 1, len(contacts))
        over = np.array([[any(t0 - tol <= t[k] and t[k + 1] <= t1 + tol for t0, t1 in c.phases) for c in contacts]
                         for k in range(N)], dtype=bool).reshape(N, len(contacts))

        def names(mask):
            return tuple(f for f, m in zip(frames, mask) if m)

        starts = [np.zeros(len(contacts), bool)] + [on[k] & ~over[k - 1] for k in range(1, N + 1)]
        return cls(N=N, frames=frames, kind=kinds.pop() if kinds else "point",
                   active=tuple(names(on[k]) for k in range(N + 1)),
                   held=tuple(names(over[k]) for k in range(N)) + (names(on[N]),),
                   touching=tuple(names(on[k + 1]) for k in range(N)),
                   touchdown=tuple(names(starts[k]) for k in range(N + 1)),
                   swing=tuple(() if k == 0 else names(~on[k]) for k in range(N + 1)))

    @property
    def rows(self) -> int:
        """Force entries of one contact: 3 (point) or 6 (surface: force and torque)."""
        return 3 if self.kind == "point" else 6
