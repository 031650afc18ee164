"""Contact forces drawn on the stick figure (pyoptc.viz.contact_forces): the arrows start at the contact
frames (frame_pose) and point along the planned force, to one scale (the longest LONGEST_ARROW of the view's
half-width), none in flight; the GIF draws them (green pixels that the figure without forces has not), the
page carries them and runs in headless Chromium without errors; the ground is at the contacts' height."""
from __future__ import annotations

import functools
import json
import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import pyoptc
from pyoptc.viz.animation import plan_skeleton, solution_skeleton, write_gif
from pyoptc.viz.contact_forces import LONGEST_ARROW, with_contact_forces

from small_problems import hop as hop_problem, hopper

import browser as viewer  # (headless Chromium: CHROMIUM, chromium())


@functools.lru_cache(maxsize=None)
def hop():
    model = hopper()
    return model, hop_problem(model).solve()


def page_data(path):
    text = path.read_text()
    return json.loads(re.search(r'<script id="data" type="application/json">(.*?)</script>', text, re.S).group(1))


def test_arrows_start_at_the_feet_along_the_planned_forces_to_one_scale(tmp_path):
    model, sol = hop()
    data = page_data(sol.to_html(tmp_path / "hop.html"))
    t = np.asarray(data["t"])
    at, tip = np.asarray(data["forces"]["at"]), np.asarray(data["forces"]["tip"])
    s = sol.sample(t)
    np.testing.assert_allclose(at[:, 0], pyoptc.frame_pose(model, s.q, "foot")[:, :3, 3], atol=1e-5)
    flight = (t > 0.3 + 1e-9) & (t < 0.6 - 1e-9)
    f = np.where(flight[:, None], 0.0, s.contact_forces["foot"])  # (zero in flight: not interpolated there)
    largest = np.linalg.norm(f, axis=1).max()
    assert data["forces"]["largest"] == pytest.approx(largest)
    np.testing.assert_allclose(tip[:, 0] - at[:, 0], LONGEST_ARROW * data["half"] / largest * f, atol=2e-5)
    assert flight.any() and np.abs(tip[flight] - at[flight]).max() < 1e-12
    assert data["ground"] == pytest.approx(0.0, abs=1e-9)  # (the feet on it, to round-off)


def test_the_gif_draws_the_arrows_and_the_ground_is_at_the_contacts_height(tmp_path):
    model, sol = hop()
    bare = solution_skeleton(sol)
    drawn = plan_skeleton(sol, bare)
    assert bare.forces is None and drawn.forces.frames == ["foot"]
    green = []
    for name, sk in (("bare", bare), ("forces", drawn)):
        gif = write_gif(sk, tmp_path / f"{name}.gif", frames=2)
        rgb = np.asarray(Image.open(gif).convert("RGB"), dtype=int)  # the first frame: standing, pushing
        green.append(int(np.count_nonzero((rgb[..., 1] > 120) & (rgb[..., 0] < 90) & (rgb[..., 2] < 90))))
    assert green[0] == 0 and green[1] > 20
    lower = with_contact_forces(bare, drawn.forces, ground=-0.05)
    assert lower.ground == -0.05 and with_contact_forces(bare, drawn.forces, ground=0.5).ground == pytest.approx(
        bare.points[..., 2].min())  # never above the lowest point


@viewer.needs_chromium
def test_the_page_with_forces_runs_in_chromium_without_errors(tmp_path):
    _, sol = hop()
    path = sol.to_html(tmp_path / "hop.html")
    done = viewer.chromium(tmp_path, path.as_uri() + "?t=0.1", "--dump-dom")
    assert done.returncode == 0, done.stderr[-2000:]
    assert 'data-ready="yes"' in done.stdout and 'data-errors="yes"' not in done.stdout
