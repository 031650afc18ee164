"""What the subcommands share: loading a robot, reading configurations and numbers from the
command line, printing (text or ``--json``), and the errors that become exit statuses. It turns
text into arguments and results into text; it must not build or change models itself (it calls
pyoptc.model).

Exit statuses: 0 success, 1 failure (the solve or a check did not succeed), 2 bad input (usage,
files, URDFs, names, sizes, numbers). ``UsageError`` and ``ValueError``/``OSError`` raised while a
subcommand reads its input become one line on stderr and status 2; ``Failure`` becomes status 1.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
import warnings
from pathlib import Path

import numpy as np


class UsageError(ValueError):
    """Bad input on the command line (exit status 2)."""


class Failure(RuntimeError):
    """The command ran but did not succeed (exit status 1)."""


# --------------------------------------------------------------------------- options every subcommand has


def common_options() -> argparse.ArgumentParser:
    """Parent parser of every subcommand: --quiet, --verbose, --debug (options after the subcommand)."""
    parent = argparse.ArgumentParser(add_help=False)
    group = parent.add_argument_group("output")
    group.add_argument("-q", "--quiet", action="store_true", help="print only errors (and --json output)")
    group.add_argument("-v", "--verbose", action="store_true", help="print more (IPOPT's full log for plan)")
    group.add_argument("--debug", action="store_true", help="show the Python traceback of an error")
    return parent


def json_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON object on stdout")


class Output:
    """Prints the story (unless --quiet or --json) and collects the --json summary."""

    def __init__(self, args):
        self.quiet = bool(getattr(args, "quiet", False))
        self.verbose = bool(getattr(args, "verbose", False)) and not self.quiet
        self.json = bool(getattr(args, "json", False))
        self.summary: dict = {}

    @property
    def chatty(self) -> bool:
        """Whether text (and progress) goes to the terminal."""
        return not (self.quiet or self.json)

    def say(self, *lines: str) -> None:
        if self.chatty:
            print(*lines, sep="\n", flush=True)

    def finish(self) -> None:
        if self.json:
            print(json.dumps(_jsonable(self.summary), indent=1))


def _jsonable(x, finite_only: bool = True):
    """x with numpy values as Python ones; a non-finite float as None (finite_only) or kept (for dumps)."""
    if isinstance(x, dict):
        return {str(k): _jsonable(v, finite_only) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v, finite_only) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist(), finite_only)
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) or not finite_only else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def write_json(path: Path, data: dict) -> None:
    """JSON file as Solution.to_json writes one (atomically; NaN and inf as the strings "nan", "inf",
    "-inf", so that the model state a plan carries, whose limits may be infinite, reads back)."""
    from ..ocp.serialization import dumps, write_text

    write_text(path, dumps(_jsonable(data, finite_only=False), "json"))


# --------------------------------------------------------------------------- robots


def read_urdf(path: str) -> str:
    """The URDF file's text (a regular file of at most 64 MiB), or UsageError saying what is wrong with the path."""
    from .._files import read_text

    p = Path(path)
    if not p.exists():
        raise UsageError(f"{path}: no such file (give the path of a URDF file)")
    if p.is_dir():
        raise UsageError(f"{path}: is a directory (give the path of a URDF file)")
    try:
        return read_text(p, "URDF")
    except ValueError as e:
        raise UsageError(f"{one_line(e)} (a URDF is an XML text file)") from None


def load_model(path: str, floating_base: bool = False):
    """(Model, URDF text) of a URDF file (its geometry's relative mesh names relative to the file's
    folder); bad files raise UsageError naming the file."""
    from .._core import Model
    from ..model.geometry_source import GeometrySource, attach

    xml = read_urdf(path)
    try:
        model = Model.from_urdf(xml, floating_base=floating_base)
    except ValueError as e:
        raise UsageError(f"{path}: {one_line(e)}") from None
    return attach(model, GeometrySource(xml, str(Path(path).resolve().parent))), xml


def model_source(path: str, xml: str, floating_base: bool = False, locked: dict | None = None) -> dict:
    """What a saved solution needs to rebuild its model: the URDF (path and text), the options."""
    return {"urdf_path": str(Path(path).resolve()), "urdf_sha1": hashlib.sha1(xml.encode()).hexdigest(),
            "urdf_xml": xml, "floating_base": bool(floating_base), "locked_joints": dict(locked or {})}


def shipped_source(name: str, locked: dict | None = None) -> dict:
    """The same for a model shipped with pyoptc (pyoptc.models.load(name), e.g. "human_arm")."""
    return {"shipped": name, "locked_joints": dict(locked or {})}


#: How a plan file may give its model: URDF text, a model state (Model.to_state()), a shipped model's name.
MODEL_SOURCES = ("urdf_xml", "model_state", "shipped")
_MODEL_OPTIONS = ("urdf_path", "urdf_sha1", "floating_base", "locked_joints")  # (not read)


def model_from_source(source: dict, mass_scale: float = 1.0):
    """(full model, reduced model) from a plan file's model entry (:func:`model_source`,
    :func:`shipped_source`, or ``{"model_state": Model.to_state()}``), with ``locked_joints``;
    ``mass_scale`` multiplies every link's mass and inertia (:func:`pyoptc.model.scale_masses`: a model
    error). A plan file is data: it never names a function to call or a module to import; anything
    but the three sources is a ValueError, and each goes through Model.from_urdf's, from_state's and
    lock_joints' checks."""
    from .._core import Model
    from ..model.locking import lock_joints
    from ..model.rebuild import scale_masses
    from ..models import load

    if not isinstance(source, dict):
        raise ValueError(f"the plan's model must be a mapping, got {type(source).__name__}")
    given = [k for k in MODEL_SOURCES if k in source]
    unknown = sorted(str(k) for k in source if k not in MODEL_SOURCES + _MODEL_OPTIONS)
    if len(given) != 1 or unknown:
        extra = " (a 'factory', a function to call, is refused: a file is data)" if "factory" in source else ""
        raise ValueError(f"the plan's model must give one of {', '.join(MODEL_SOURCES)} (and {', '.join(_MODEL_OPTIONS)}), "
                         f"got {sorted(map(str, source))}{extra}")
    if "urdf_xml" in source:
        if not isinstance(source["urdf_xml"], str) or "<robot" not in source["urdf_xml"]:
            raise ValueError("the plan's model: urdf_xml must be the URDF's XML text")
        floating = source.get("floating_base", False)
        if not isinstance(floating, bool):
            raise ValueError(f"the plan's model: floating_base must be true or false, got {floating!r}")
        model = Model.from_urdf(source["urdf_xml"], floating_base=floating)
    elif "model_state" in source:
        model = Model.from_state(source["model_state"])
    else:
        model = load(source["shipped"])
    if mass_scale != 1.0:
        model = scale_masses(model, mass_scale)
    locked = source.get("locked_joints") or {}
    if not isinstance(locked, dict):
        raise ValueError("the plan's model: locked_joints must be a mapping {joint: position}")
    return model, lock_joints(model, locked)


def mesh_options(parser: argparse.ArgumentParser) -> None:
    """--no-meshes and --package-dir, for the commands that draw the robot (GIF and HTML page)."""
    parser.add_argument("--no-meshes", action="store_true",
                        help="draw the stick figure only, not the URDF's visual meshes")
    parser.add_argument("--package-dir", action="append", metavar="DIR", default=[],
                        help="folder to find the meshes' package://NAME/... in (repeatable; then $ROS_PACKAGE_PATH)")


def visual_geometry(args, urdf):
    """The URDF's geometry to draw (a path or text: pyoptc.geometry.load_geometry with --package-dir), None with
    --no-meshes or --no-animation or no URDF. A mesh it cannot find or read is a warning naming the file and the link;
    without trimesh, a warning and the stick figure."""
    if urdf is None or getattr(args, "no_meshes", False) or getattr(args, "no_animation", False):
        return None
    from ..geometry import load_geometry

    try:
        with warnings.catch_warnings(record=True) as caught:  # (the collision elements' are not drawn: not said)
            warnings.simplefilter("always")
            geometry = load_geometry(urdf, package_dirs=args.package_dir)
        shown = [w for w in caught if "<visual>" in str(w.message) or not issubclass(w.category, UserWarning)]
        for w in shown:
            warnings.warn(w.message, w.category, stacklevel=2)
        if shown and "package://" in "".join(str(w.message) for w in shown):
            warnings.warn("to draw the meshes of package:// names, give --package-dir DIR (the folder holding the "
                          "package's folder)", UserWarning, stacklevel=2)
        return geometry
    except ImportError as e:
        warnings.warn(f"the meshes are not drawn: {e} (pip install trimesh pycollada)", UserWarning, stacklevel=2)
    except ValueError as e:
        warnings.warn(f"the meshes are not drawn: {one_line(e)}", UserWarning, stacklevel=2)
    return None


def source_urdf(source: dict):
    """The URDF a plan file's model came from, to read its meshes: the file at ``urdf_path`` when it still holds
    the same text, else the text itself (relative mesh names then unresolved); None for a model
    given otherwise."""
    xml = source.get("urdf_xml") if isinstance(source, dict) else None
    if not isinstance(xml, str):
        return None
    from .._files import read_text

    path = source.get("urdf_path")
    if isinstance(path, str) and Path(path).is_file():
        try:
            if read_text(Path(path), "URDF") == xml:  # (a regular file of bounded size)
                return path
        except (OSError, ValueError):
            pass
    return xml


# --------------------------------------------------------------------------- numbers and configurations


def one_line(error) -> str:
    """An exception's message on one line."""
    return " ".join(str(error).split()) or type(error).__name__


def number(text: str, what: str) -> float:
    """A finite float from the command line, or UsageError naming ``what``."""
    try:
        value = float(text)
    except ValueError:
        raise UsageError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise UsageError(f"{what}: {text!r} is not a finite number")
    return value


def neutral_configuration(model) -> np.ndarray:
    """q = 0 moved into the joint limits (the nearest limit, or the middle of a range excluding 0)."""
    lo, hi = np.asarray(model.lower_position_limit), np.asarray(model.upper_position_limit)
    q = np.clip(np.zeros(model.nq), lo, hi)
    return np.where(np.isfinite(q), q, 0.0)


def configuration(words: list[str], model, what: str, rng) -> np.ndarray:
    """A configuration (model.nq,) from the command line:

    ``neutral`` (see :func:`neutral_configuration`), ``random`` (uniform within the limits),
    ``NAME=VALUE,...`` (neutral with these joints set; commas or spaces between pairs), or
    nq numbers [rad | m] in ``model.joint_names`` order."""
    from ..model.configurations import random_configuration

    names = list(model.joint_names)
    if len(words) == 1 and words[0] == "neutral":
        return neutral_configuration(model)
    if len(words) == 1 and words[0] == "random":
        return random_configuration(model, rng)
    if any("=" in w for w in words):
        q = neutral_configuration(model)
        for pair in (p for w in words for p in w.split(",") if p):
            name, sep, value = pair.partition("=")
            if not sep:
                raise UsageError(f"{what}: {pair!r} is not NAME=VALUE (mixing numbers and NAME=VALUE is not allowed)")
            if name not in names:
                raise UsageError(f"{what}: unknown joint {name!r}; joints: {', '.join(names)}")
            q[model.idx_q[names.index(name)]] = number(value, f"{what} {name}")
        return q
    values = [number(w, what) for w in (p for w in words for p in w.split(",") if p)]
    if len(values) != model.nq:
        raise UsageError(f"{what}: expected {model.nq} values (joints {', '.join(names)}), got {len(values)}; "
                         "or give neutral, random or NAME=VALUE,...")
    return np.array(values)


def locked_joints(items: list[str] | None, model) -> dict[str, float]:
    """{joint: value} from --lock JOINT=VALUE options (unknown joints raise UsageError)."""
    names = list(model.joint_names)
    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep:
            raise UsageError(f"--lock: {item!r} is not JOINT=VALUE")
        if name not in names:
            raise UsageError(f"--lock: unknown joint {name!r}; joints: {', '.join(names)}")
        out[name] = number(value, f"--lock {name}")
    return out


def out_dir(path: str) -> Path:
    """The output directory (created); UsageError if it cannot be."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"--out {path}: cannot create the directory ({e.strerror})") from None
    return p


def is_terminal() -> bool:
    return sys.stdout.isatty()


def finish(out, summary: dict, files: dict, finite: bool) -> None:
    """The end of a simulation's report: say which files were written, emit the summary (with their paths);
    Failure if the run diverged."""
    if files:
        out.say("wrote " + ", ".join(str(p) for p in files.values()))
    summary["files"] = {k: str(v) for k, v in files.items()}
    out.summary = summary
    out.finish()
    if not finite:
        raise Failure("the simulation diverged (non-finite state): try a smaller --dt or lower gains")
