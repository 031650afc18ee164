"""The largest constraint violations of a decision vector, in words ("goal position of tool0 missed by
2.05 m at t = T"), for the message of a failed solve.

It reads a transcription's named rows (``g_index``), its method (the time of a row) and the spec the
solve was for; it must not import the problem or the solution.
"""
from __future__ import annotations

import casadi as cs
import numpy as np

from .contacts import ROW_KINDS


def largest_violations(tr, spec, x: np.ndarray, args, limit: int = 3, tol: float = 1e-6) -> list[str]:
    """The largest constraint violations of decision vector x (a solver's last iterate, IPOPT's restoration
    phase included) of transcription ``tr`` solved for ``spec`` with ``args`` (its Arguments), grouped by
    kind (dynamics, defects, each boundary condition, each path constraint, bounds) and located in time,
    in words; at most ``limit`` kinds, those above ``tol``."""
    if not hasattr(tr, "_g_function"):
        tr._g_function = cs.Function("g", [tr.nlp["x"], tr.nlp["p"]], [tr.nlp["g"]])
    g = np.asarray(tr._g_function(x, args["p"]), dtype=float).ravel()
    excess = np.maximum(np.maximum(args["lbg"] - g, g - args["ubg"]), 0.0)
    T, names = float(x[tr.w_index["T"]][0, 0]), spec.v_names
    h = T / tr.N
    found = []  # (amount, text)

    def when(t):
        return "t = 0 (the start)" if t == 0 else "t = T" if abs(t - T) < 1e-12 * max(T, 1) else f"t = {t:.4g} s"

    for block in tr.g_index.names():
        rows = tr.g_index[block]
        amounts = excess[rows]
        if amounts.max(initial=0.0) <= tol:
            continue
        i, j = np.unravel_index(np.argmax(amounts), amounts.shape)
        amount = float(amounts[i, j])
        base, s = tr.method.split_name(block)
        t = (i + s) * h
        if base == "rnea":
            text = f"the dynamics tau = RNEA(q, v, a) by {amount:.3g} at {names[j]}, {when(t)}"
        elif base.startswith("defect_"):
            coordinates = spec.q_names if base == "defect_q" else names
            text = (f"the collocation defect of {base[len('defect_'):]} at {coordinates[j % len(coordinates)]} by "
                    f"{amount:.3g} in interval {i} (t = {i * h:.4g} to {(i + 1) * h:.4g} s)")
        elif base.split("_")[0] in ROW_KINDS:
            kind, c = base.split("_")
            text = f"the {kind} constraint of contact {tr.contacts[int(c)].frame} by {amount:.3g}"
        elif base.startswith("path_"):
            text = f"path constraint {base[len('path_'):]} violated by {amount:.3g} at {when(t)}"
        elif block == "between":
            text = f"a bound between the collocation points by {amount:.3g} in interval {i}"
        else:  # goal_* / waypoint_<k>_*
            fraction = 1.0 if block.startswith("goal") else tr.waypoints[int(block.split("_")[1])].fraction
            kind = block.rsplit("_", 1)[1] if not block.endswith("orientation_sign") else "orientation"
            what = block.split("_")[0] if block.startswith("goal") else "_".join(block.split("_")[:2])
            target = spec.goal if block.startswith("goal") else spec.waypoints[int(block.split("_")[1])]
            if kind == "position":
                miss = float(np.linalg.norm(g[rows[i]] - args["lbg"][rows[i]]))
                text = f"{what} position of {target.target.frame} missed by {miss:.3g} m at {when(fraction * T)}"
                amount = max(amount, miss)
            elif kind == "orientation":
                text = (f"{what} orientation of {target.target.frame} missed (residual {amount:.3g}) at "
                        f"{when(fraction * T)}")
            else:
                text = f"{what} {'velocity' if kind == 'v' else 'configuration'} missed by {amount:.3g} at " \
                       f"{(names if kind == 'v' else spec.q_names)[j]}, {when(fraction * T)}"
        found.append((amount, text))
    lbx, ubx = args["lbx"], args["ubx"]
    out_of_bounds = np.maximum(np.maximum(lbx - x, x - ubx), 0.0)
    if out_of_bounds.max(initial=0.0) > tol:
        found.append((float(out_of_bounds.max()), f"a variable bound by {out_of_bounds.max():.3g}"))
    found.sort(key=lambda item: -item[0])
    return [text for _, text in found[:limit]]
