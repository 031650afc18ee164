"""Code run in a fresh Python interpreter, for the tests whose failure could be a crash (a segfault,
a stack overflow, a limit on memory or threads): the crash then fails one test instead of killing
the suite. The interpreter starts in a temporary folder, so that ``import pyoptc`` finds the
installed package and not a source tree. Only runs code: it must not hold test logic.
"""
from __future__ import annotations

import subprocess
import sys
import tempfile
import textwrap


def run_python(code: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run ``code`` (dedented) in a fresh interpreter; the completed process (a crash shows as a
    negative return code)."""
    return subprocess.run([sys.executable, "-"], input=textwrap.dedent(code), capture_output=True, text=True,
                          timeout=timeout, cwd=tempfile.gettempdir())  # (on stdin: no limit on its length)


def run_isolated(script: str, timeout: float = 120) -> str:
    """Run ``script`` like :func:`run_python`; its stdout, after failing the test on a crash or a
    non-zero exit."""
    proc = run_python(script, timeout)
    assert proc.returncode == 0, f"exit {proc.returncode}\nstdout: {proc.stdout[-2000:]}\nstderr: {proc.stderr[-2000:]}"
    return proc.stdout
