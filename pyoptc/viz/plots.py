"""The pictures the commands write: torque decomposition and tracking plots (PNG, matplotlib's
object API, headless), and the animation of a motion as GIF + HTML page. It draws what it is given
(the decomposition is pyoptc.analysis'); it must not solve or simulate."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis.torques import torque_decomposition


def decompose(model, q, v, a, contact_forces=None) -> dict[str, np.ndarray]:
    """tau = M(q) a + C(q, v) v + g(q) (+ friction, + armature a, - J^T f) split into its terms by
    pyoptc.torque_decomposition, each (K, nv) [N m | N] for states (K, n): "inertial", "coriolis"
    (centrifugal included), "gravity", and "friction" / "armature" / "contact" when the model or the
    plan has them (contact_forces: {frame: (K, 3 | 6)}, world axes)."""
    parts = torque_decomposition(model, np.atleast_2d(q), np.atleast_2d(v), np.atleast_2d(a),
                                 contact_forces=contact_forces)
    out = {name: np.atleast_2d(getattr(parts, name)) for name in ("inertial", "coriolis", "gravity")}
    out.update((name, np.atleast_2d(getattr(parts, name))) for name in ("friction", "armature", "contact")
               if np.any(getattr(parts, name)))
    return out


def _figure(rows: int, cols: int, width: float = 10.0, height_per_row: float = 1.6):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, max(3.0, height_per_row * rows)), constrained_layout=True)
    return fig, np.atleast_2d(fig.subplots(rows, cols, sharex=True, squeeze=False))


def plot_decomposition(t, parts: dict, total, joint_names, path, effort_limit=None, title: str = "",
                       units=None) -> Path:
    """One panel per joint: each term of ``parts`` and their sum ``total`` (K, n) against t (K,) [s] in
    ``units`` (n,) ("N m" | "N", default "N m"); dashed: the effort limits. Returns the path."""
    units = ["N m"] * len(joint_names) if units is None else units
    n = len(joint_names)
    cols = 2 if n > 3 else 1
    rows = -(-n // cols)
    fig, axes = _figure(rows, cols)
    for j, name in enumerate(joint_names):
        ax = axes.flat[j]
        for k, (term, value) in enumerate(parts.items()):
            ax.plot(t, value[:, j], lw=1.0, color=f"C{k}", label=term)
        ax.plot(t, total[:, j], lw=1.6, color="k", label="total")
        if effort_limit is not None and np.isfinite(effort_limit[j]) and effort_limit[j] > 0:
            lim = effort_limit[j]
            if lim < 3 * np.abs(total[:, j]).max():
                for value in (lim, -lim):
                    ax.axhline(value, color="gray", ls="--", lw=0.7)
        ax.set_ylabel(f"{name} [{units[j]}]", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=6, ncol=4)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.suptitle(title or "torque decomposition: tau = M(q) a + C(q, v) v + g(q)", fontsize=9)
    fig.savefig(path, dpi=100)
    return Path(path)


def plot_tracking(t, q, q_ref, tau, joint_names, path, effort_limit=None, title: str = "") -> Path:
    """Three panels against t [s]: q (solid) over q_ref (dotted), the error q - q_ref, and tau with its limits."""
    fig, axes = _figure(3, 1, height_per_row=2.4)
    for j, name in enumerate(joint_names):
        c = f"C{j % 10}"
        axes[0, 0].plot(t, q[:, j], color=c, lw=1.2, label=name)
        axes[0, 0].plot(t, q_ref[:, j], color=c, lw=1.0, ls=":")
        axes[1, 0].plot(t, q[:, j] - q_ref[:, j], color=c, lw=1.0)
        axes[2, 0].plot(t, tau[:, j], color=c, lw=1.0)
        if effort_limit is not None and np.isfinite(effort_limit[j]) and 0 < effort_limit[j] < 3 * np.abs(tau).max():
            axes[2, 0].axhline(effort_limit[j], color=c, ls="--", lw=0.6, alpha=0.6)
            axes[2, 0].axhline(-effort_limit[j], color=c, ls="--", lw=0.6, alpha=0.6)
    axes[0, 0].set_ylabel("q [rad | m] (dotted: plan)")
    axes[1, 0].set_ylabel("q - q_plan [rad | m]")
    axes[2, 0].set_ylabel("tau [N m | N]")
    axes[2, 0].set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=6, ncol=min(4, len(joint_names)))
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=9)
    fig.savefig(path, dpi=100)
    return Path(path)


def write_animation(model, t, q, torque_t, torque, joint_names, out: Path, stem: str, *, effector=None,
                    goal=None, title: str = "", frames: int = 30, size: int = 400, progress: bool = False,
                    effort_limit=None, units=None, geometry=None, obstacles=None,
                    meshes: bool | None = None) -> tuple[Path, Path]:
    """The motion q (K, model.nq) at t (K,) as ``<stem>.gif`` and ``<stem>.html`` in ``out``, the page
    with the torques (M, n) of the joints ``joint_names`` (n,) at torque_t (M,), in ``units`` (n,) ("N m" |
    "N"), against ``effort_limit`` (n,) (None: no limit drawn). Draw with the full model (locked joints
    as the fixed joints they are: pyoptc.model.locking.full_configuration), with the meshes of ``geometry``
    and the ``obstacles`` (pyoptc.viz.animation.skeleton). Returns (gif, html)."""
    from .animation import skeleton, write_gif
    from .html_viewer import write_html

    sk = skeleton(model, t, q, effector=effector, goal=goal, geometry=geometry, obstacles=obstacles, meshes=meshes)
    gif = write_gif(sk, out / f"{stem}.gif", frames=frames, size=size, title=title, progress=progress)
    page = write_html(sk, out / f"{stem}.html", torque_t, torque, joint_names, effort_limit=effort_limit, title=title,
                      units=units)
    return gif, page
