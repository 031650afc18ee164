"""Robot models shipped with pyoptc: the URDF files in this folder (``path(name)``, ``available()``)
and the human arm built by code (``human_arm``). Package data and their locator: it must not
read files outside this folder."""
from __future__ import annotations

from pathlib import Path

_HERE = Path(__file__).resolve().parent


def available() -> list[str]:
    """Names of the shipped models."""
    return sorted(p.stem for p in _HERE.glob("*.urdf"))


def path(name: str) -> str:
    """Path of the shipped URDF `name` (see available())."""
    p = _HERE / f"{name}.urdf"
    if not p.is_file():
        raise ValueError(f"unknown shipped model {name!r}; available: {', '.join(available())}")
    return str(p)


from .human_arm import human_arm  # noqa: E402,F401  (a model built in code, not a file)
