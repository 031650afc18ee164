"""Compiled NLP blocks: each kind of piece compiled to C once, cached on disk, loaded by hash.

A collocation NLP is a few kinds of pieces (:mod:`pyoptc.ocp.nlp`), each one small function
F(z, p, c) mapped over points or intervals. The compiled unit is the kind, not the NLP: F, the
nonzeros of dF/dz and those of the Hessian of lam^T F are generated as C by CasADi, compiled by
the system compiler and loaded with ``casadi.external``; the MX assembly maps them over the
instances as it maps the SX functions. A library is named by a hash of F itself (its
serialization, which holds the robot's numbers and the block's formula), the CasADi version and
the compiler flags — never of the instance count, the indices or the constants, which the
assembly supplies — so a new N, horizon, start, goal or weight loads the same code, and only a
new robot or a new kind of block compiles.

A composite piece (:class:`pyoptc.ocp.nlp.Composite`: the defects of an interval in the forward
form, D(z, a_k, a_m, a_k1) of the accelerations a_j = ABA(z_j) at its points) is compiled as its
two functions, the outer D and the inner ABA at one point, whose derivatives the assembly combines
by the chain rule (:func:`pyoptc.ocp.nlp.chain_rule`): ABA's derivatives are then libraries of
their own, one per robot, instead of three copies inside the defects' (Panda, Hermite-Simpson,
-O1, compiler CPU time: the defects' first-order and Hessian libraries with ABA inlined, 2.5 and
3.2 MB of C, 11.8 s and 16.5 s; ABA's at one point, 0.5 and 1.0 MB, 4.4 s and 11.9 s; the
defects' own 0.3 s).

Two libraries per kind, the first-order one (F, its Jacobian) and the Hessian one, compiled in
parallel processes (one per core), the largest first. Why not one library per NLP or per robot:
a C file is compiled by one process, and the Hessian of the dynamics dominates (compiler CPU
time, Panda, inverse form, -O1: the RNEA Hessian 4.8 s, its first-order library 1.4 s, the six
other libraries 0.9 s together; in one library they take the sum, 7.1 s, on 2 cores about the
largest, 4.8 s); a shared library would also be compiled again whenever a block is added (a
waypoint, a path constraint), and ``hessian="limited-memory"`` could not reuse the first-order
code of "exact". Loading costs about 1 ms per function (dlopen and symbol lookup; 35 ms for the
whole Panda NLP, hashing included).

Libraries are generated and compiled in a private folder inside the cache and renamed into
place with ``os.replace`` (atomic on one file system): another process never loads a
half-written file, and two processes compiling the same block write identical files. A library is
loaded only if the cache vouches for it (pyoptc.ocp.library_cache: a folder of this user's only, a
manifest of keyed hashes of what this user compiled, no symbolic link followed); any other file
under a library's name is compiled again into a fresh file, with a warning, never loaded. This
module imports only :mod:`pyoptc.ocp.nlp` and the cache; it must not import the problem, the
transcription or the solution.
"""
from __future__ import annotations

import hashlib
import os
import platform
import shlex
import shutil
import subprocess
import tempfile
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import casadi as cs

from .._files import read_bytes
from .library_cache import digest, private_folder, read_manifest, record, user_key, vouched
from .nlp import Derivatives, piece_derivatives

#: Compiler flags: -O1 compiles the large generated expressions several times faster than -O2/-O3
#: for a few percent of evaluation speed.
COMPILE_FLAGS = ("-O1", "-fPIC", "-shared")
#: Bump when the layout of a library changes (its functions, their names or outputs).
LAYOUT = 1
PREFIX = "pyoptc_block_"
PARTS = ("first-order", "hessian")


def default_cache_dir() -> Path:
    """$PYOPTC_CACHE, or ~/.cache/pyoptc/ocp."""
    return Path(os.environ.get("PYOPTC_CACHE") or Path.home() / ".cache/pyoptc/ocp")


def compiler_command() -> list[str]:
    """The C compiler as a command: $CC (split like a shell word list, e.g. "ccache gcc"), cc or gcc;
    RuntimeError if there is none."""
    if os.environ.get("CC"):
        return shlex.split(os.environ["CC"])
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        raise RuntimeError("compile=True needs a C compiler: set $CC or install cc/gcc")
    return [compiler]


def block_keys(function: cs.Function, parts=PARTS) -> dict[str, str]:
    """{part: the hash naming its library} of a piece function, parts "first-order" and/or "hessian"."""
    # (serialized under one name: equal formulas share a library whatever the piece is called)
    text = _renamed("piece", function).serialize()
    return {part: hashlib.sha1((repr((LAYOUT, part, cs.__version__, COMPILE_FLAGS, platform.machine()))
                                + text).encode()).hexdigest()[:24] for part in parts}


def _library(cache_dir: Path, key: str) -> Path:
    return cache_dir / f"{PREFIX}{key}.so"


def _symbols(key: str) -> dict[str, str]:
    """C names of a library's functions (unique per library, so no two loaded libraries clash)."""
    base = "pyoptc_" + key
    return {name: f"{base}_{name}" for name in ("f", "jac", "jac_sparsity", "hess", "hess_sparsity")}


def _renamed(name: str, function: cs.Function) -> cs.Function:
    """An SX function under another name (the C symbol it is generated as)."""
    args = function.sx_in()
    return cs.Function(name, args, function.call(args))


def _sparsity_carrier(name: str, sparsity: cs.Sparsity) -> cs.Function:
    """A function of no input whose output has ``sparsity``: the library records a pattern this way,
    so loading it needs no differentiation."""
    return cs.Function(name, [], [cs.SX(sparsity)])


def _generate(function: cs.Function, part: str, key: str, folder: str) -> str:
    """Write the C source of one library into ``folder``; returns its path."""
    names = _symbols(key)
    blocks = piece_derivatives(function, hessian=part == "hessian")
    generator = cs.CodeGenerator(f"{PREFIX}{key}.c", {"with_header": False})
    if part == "first-order":
        generator.add(_renamed(names["f"], blocks.function))
        generator.add(_renamed(names["jac"], blocks.jacobian))
        generator.add(_sparsity_carrier(names["jac_sparsity"], blocks.jacobian_sparsity))
    else:
        generator.add(_renamed(names["hess"], blocks.hessian))
        generator.add(_sparsity_carrier(names["hess_sparsity"], blocks.hessian_sparsity))
    return generator.generate(folder + os.sep)


def _compile(compiler: list[str], source: str, target: Path, label: str) -> None:
    try:
        run = subprocess.run([*compiler, *COMPILE_FLAGS, "-o", str(target), source, "-lm"],
                             capture_output=True, text=True)
    except OSError as exc:  # $CC names no program
        raise RuntimeError(f"compile=True: cannot run the C compiler {compiler[0]!r} ({exc}); "
                           "set $CC to a C compiler") from None
    if run.returncode != 0:
        raise RuntimeError(f"compiling the NLP block {label} failed ({' '.join(compiler)}): {run.stderr[-2000:]}")


def compiled_blocks(functions: dict[str, cs.Function], cache_dir: str | os.PathLike | None = None,
                    hessian: bool = True) -> tuple[dict[str, Derivatives], float]:
    """Compiled :class:`pyoptc.ocp.nlp.Derivatives` of piece functions, from the cache or compiled now.

    functions: {name: a piece function (z, p, c) -> out}, e.g. :meth:`pyoptc.ocp.nlp.BlockNLP.units`;
    equal functions share libraries. hessian: also the Hessian libraries. cache_dir: default
    :func:`default_cache_dir`.
    Returns ({name: Derivatives of external functions}, seconds spent differentiating,
    generating and compiling — 0.0 when every library was in the cache)."""
    cache = private_folder(cache_dir if cache_dir is not None else default_cache_dir())
    parts, by_function = PARTS if hessian else PARTS[:1], {}  # (a function shared by pieces is hashed once)
    for function in functions.values():
        if id(function) not in by_function:
            by_function[id(function)] = block_keys(function, parts)
    keys = {name: by_function[id(function)] for name, function in functions.items()}
    user, manifest = user_key(), read_manifest(cache)
    missing: dict[str, tuple[str, cs.Function, str]] = {}  # key -> (part, function, piece name)
    for name, function in functions.items():
        for part, key in keys[name].items():
            if key in missing:
                continue
            why = vouched(cache, _library(cache, key).name, manifest, user)
            if why is not None:
                if why != "missing":
                    warnings.warn(f"compiled NLP block {_library(cache, key)}: {why}; compiling it again into a fresh "
                                  "file (it is not loaded)", UserWarning, stacklevel=3)
                missing[key] = (part, function, name)
    seconds = 0.0
    if missing:
        started = time.perf_counter()
        compiler = compiler_command()
        digests = {}
        with tempfile.TemporaryDirectory(dir=cache, prefix=".build-") as tmp:
            jobs = [(_generate(function, part, key, tmp), key, f"{name} ({part})")
                    for key, (part, function, name) in missing.items()]
            jobs.sort(key=lambda job: -os.path.getsize(job[0]))  # the largest first: the others fill in

            def build(job):
                source, key, label = job
                partial = Path(tmp) / _library(cache, key).name
                _compile(compiler, source, partial, label)
                digests[partial.name] = digest(user, read_bytes(partial, "library", 1 << 30, follow_symlinks=False))
                os.replace(partial, _library(cache, key))  # (a new file: whatever had the name is not written into)

            try:
                with ThreadPoolExecutor(max_workers=min(len(jobs), os.cpu_count() or 1)) as pool:
                    for done in [pool.submit(build, job) for job in jobs]:
                        done.result()  # (raises the first failure)
            finally:
                if digests:
                    record(cache, digests)  # (those compiled, even when another failed)
        seconds = time.perf_counter() - started
    loaded = {}  # (pieces with equal functions share the loaded functions)
    for name in functions:
        libraries = tuple(keys[name].values())
        if libraries not in loaded:
            loaded[libraries] = _load(cache, keys[name])
    return {name: loaded[tuple(keys[name].values())] for name in functions}, seconds


def _load(cache: Path, keys: dict[str, str]) -> Derivatives:
    """The Derivatives in the libraries of one piece (keys: {part: key})."""
    first = _symbols(keys["first-order"])
    path = str(_library(cache, keys["first-order"]))
    out = dict(function=cs.external(first["f"], path), jacobian=cs.external(first["jac"], path),
               jacobian_sparsity=cs.external(first["jac_sparsity"], path).sparsity_out(0))
    if "hessian" in keys:
        second, path = _symbols(keys["hessian"]), str(_library(cache, keys["hessian"]))
        out.update(hessian=cs.external(second["hess"], path),
                   hessian_sparsity=cs.external(second["hess_sparsity"], path).sparsity_out(0))
    return Derivatives(**out)
