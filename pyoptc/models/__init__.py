"""Robot models shipped with pyoptc: the URDF files in this folder (``path(name)``, ``available()``)
and the human arm built by code (``human_arm``); ``load(name)`` builds any of them by name, the
way a file may name a model (a name looked up here, never a function the file chooses). Package data
and their locator: it must not read files outside this folder."""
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

#: The shipped models built by code (with their default parameters), by name.
BUILT = {"human_arm": human_arm}


def names() -> list[str]:
    """Every name :func:`load` knows: the URDF files and the models built by code."""
    return sorted(set(available()) | set(BUILT))


def load(name: str):
    """The shipped model ``name`` (a Model; see names()), or ValueError naming the known ones."""
    from .._core import Model

    if not isinstance(name, str) or name not in names():
        raise ValueError(f"unknown shipped model {name!r}; shipped models: {', '.join(names())}")
    return BUILT[name]() if name in BUILT else Model.from_urdf(path(name))
