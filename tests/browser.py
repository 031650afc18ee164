"""Headless Chromium for the tests of the HTML pages (tests/viz): where it is (CHROMIUM), the skip mark
when it is missing (needs_chromium), a run of a page (chromium()) and the data a page embeds (page_of).
It only runs the browser and reads files: it must not hold expected values."""
from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

CHROMIUM = next((p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if p), None)
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="headless Chromium is not installed (bash run.sh test installs Debian's "
    "'chromium' with apt-get; it could not here)")


def chromium(tmp_path: Path, url: str, *args: str) -> subprocess.CompletedProcess:
    """Chromium run headless on ``url`` with ``args`` (--dump-dom, --screenshot=PNG) in a 1040 x 640 window."""
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--mute-audio",
           "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1040,640",
           "--virtual-time-budget=2000", "--enable-logging=stderr", "--v=0", *args, url]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def page_of(path) -> dict:
    """The data a page of pyoptc.viz.html_viewer embeds."""
    return json.loads(re.search(r'<script id="data" type="application/json">(.*?)</script>', Path(path).read_text(),
                                re.S).group(1))
