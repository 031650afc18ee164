"""A Solution as a figure: q, v and tau against time with the bounds, and with a floating base or
contacts the base position and the contact forces against their friction cone.

matplotlib's object API only (no pyplot: works headless). It reads a Solution; it must not import the
problem or the transcription.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np


def plot(sol, path: str | Path | None = None, samples: int = 400):
    """Figure with q, v and tau (rows) against time: interpolated curves, collocation points
    and the finite bounds (dashed); with a floating base also the base position (x, y, z) and with
    contacts each contact's normal force f_n with the tangential |f_t| against mu f_n (the cone's
    edge, dashed). Saved to ``path`` if given. Uses matplotlib's object API (no pyplot, works
    headless). Returns the matplotlib Figure."""
    from matplotlib.figure import Figure

    extra = int(sol.floating_base) + int(bool(sol.contacts))
    fig = Figure(figsize=(9, 8 + 2.5 * extra), constrained_layout=True)
    axes = fig.subplots(3 + extra, 1, sharex=True)
    dense = sol.sample(np.linspace(0.0, sol.T, samples))
    pts = sol.points()
    bounds = sol.bounds
    rows = (("q", "position [rad | m]", None if bounds is None else (bounds.q_min, bounds.q_max)),
            ("v", "velocity [rad/s | m/s]", None if bounds is None else (-bounds.v_max, bounds.v_max)),
            ("tau", "effort [N m | N]", None if bounds is None else (-bounds.tau_max, bounds.tau_max)))
    colors = [f"C{j % 10}" for j in range(len(sol.joint_names))]
    offset = {"q": 7, "v": 6, "tau": 6} if sol.floating_base else {"q": 0, "v": 0, "tau": 0}
    for ax, (name, label, limits) in zip(axes, rows):
        for j, joint in enumerate(sol.joint_names):
            c = j + offset[name]  # (the joints' columns, after a floating base's)
            ax.plot(dense.t, getattr(dense, name)[:, c], color=colors[j], lw=1.2, label=joint)
            ax.plot(pts["t"], pts[name][:, c], ".", color=colors[j], ms=3)
            if limits is not None:
                for value in (limits[0][c], limits[1][c]):
                    if np.isfinite(value):
                        ax.axhline(value, color=colors[j], ls="--", lw=0.7, alpha=0.6)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    row = 3
    if sol.floating_base:
        ax = axes[row]
        for c, axis in enumerate("xyz"):
            ax.plot(dense.t, dense.q[:, c], color=f"C{c}", lw=1.2, label=f"base {axis}")
            ax.plot(pts["t"], pts["q"][:, c], ".", color=f"C{c}", ms=3)
        ax.set_ylabel("base position [m]")
        ax.legend(fontsize=7, loc="best")
        ax.grid(alpha=0.3)
        row += 1
    if sol.contacts:
        ax = axes[row]
        for i, contact in enumerate(sol.contacts):
            f = pts["contact_forces"][contact.frame][:, :3]
            n = np.asarray(contact.normal)
            fn = f @ n
            ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
            color = f"C{i % 10}"
            ax.plot(pts["t"], fn, "-", color=color, lw=1.2, label=f"{contact.frame} f_n")
            ax.plot(pts["t"], ft, ":", color=color, lw=1.2, label=f"{contact.frame} |f_t|")
            ax.plot(pts["t"], contact.friction * fn, "--", color=color, lw=0.7, alpha=0.6)
        ax.set_ylabel("contact force [N]\n(dashed: mu f_n)")
        ax.legend(fontsize=7, ncol=min(4, 2 * len(sol.contacts)), loc="best")
        ax.grid(alpha=0.3)
    if sol.joint_names:
        axes[0].legend(fontsize=7, ncol=min(4, len(sol.joint_names)), loc="best")
    axes[0].set_title(f"{sol.method}, {sol.form} dynamics, N = {sol.N}: {sol.status}, "
                      f"cost {sol.cost:.4g}", fontsize=9)
    axes[-1].set_xlabel("t [s]")
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
