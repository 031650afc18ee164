"""The API reference: which modules it documents, and the pages it writes for them.

One list (:data:`MODULES`) names every public module of pyoptc with a one-line title; the
reference page of each (``docs/api/<module>.rst``, written when the docs build: not kept in git)
holds one autodoc entry per public name of that module, so that a name added to a module appears
without an edit here. A module's public names are its ``__all__``, else the names not starting
with ``_`` that are neither modules nor imported from the standard library or a third party.
The CLI's page is the ``--help`` of each subcommand. :func:`stub_signatures` reads the signatures
of the C++ core from its type stubs (``pyoptc/_core.pyi``), which conf.py shows instead of
pybind11's. This file only lists and writes; it must not change the package. ``tests/package/test_docs.py`` checks the list against the package.
"""
from __future__ import annotations

import importlib
import inspect
import subprocess
import sys
import types
from pathlib import Path

#: public module -> title of its reference page (the order of the index)
MODULES = {
    "pyoptc": "pyoptc: models, rigid-body algorithms, simulation (the C++ core)",
    "pyoptc.model": "pyoptc.model: loading, building and editing models",
    "pyoptc.model.mjcf": "pyoptc.model.mjcf (also pyoptc.mjcf): MJCF models through MuJoCo's compiler",
    "pyoptc.model.geometry_source": "pyoptc.model.geometry_source: a model's collision and visual geometry",
    "pyoptc.models": "pyoptc.models: the robots shipped with pyoptc",
    "pyoptc.sim": "pyoptc.sim: simulation",
    "pyoptc.control": "pyoptc.control: the controllers (C++)",
    "pyoptc.analysis": "pyoptc.analysis: torque decomposition, the C++ vs CasADi cross-check",
    "pyoptc.symbolic": "pyoptc.symbolic: the CasADi mirror of the core",
    "pyoptc.ocp": "pyoptc.ocp: trajectory optimization",
    "pyoptc.studies": "pyoptc.studies: many optimizations (serial, processes, Dask)",
    "pyoptc.geometry": "pyoptc.geometry: collision geometry, exact distances (coal), sphere covers",
    "pyoptc.viz.plots": "pyoptc.viz.plots: PNG plots",
    "pyoptc.viz.animation": "pyoptc.viz.animation: stick figures and GIFs",
    "pyoptc.viz.html_viewer": "pyoptc.viz.html_viewer: the self-contained HTML viewer",
    "pyoptc.viz.meshes": "pyoptc.viz.meshes: the robot's meshes and the obstacles as triangles to draw",
    "pyoptc.viz.contact_forces": "pyoptc.viz.contact_forces: contact forces drawn as arrows",
    "pyoptc.viz.progress": "pyoptc.viz.progress: IPOPT's progress on one line",
}
#: the command line: its page is the --help of each subcommand (pyoptc.cli.SUBCOMMANDS)
CLI_COMMANDS = ["info", "check", "plan", "verify", "simulate", "study", "demo"]


def public_names(module: types.ModuleType) -> list[str]:
    """The public names of `module`: its ``__all__``, else what it defines (the root package: what it
    re-exports from pyoptc's modules) and its UPPER_CASE constants."""
    if hasattr(module, "__all__"):
        return sorted(module.__all__)
    names = []
    for name, value in vars(module).items():
        if name.startswith("_") or isinstance(value, types.ModuleType):
            continue
        home = getattr(value, "__module__", None) or ""
        reexported = module.__name__ == "pyoptc" and home.startswith("pyoptc")  # (the root's re-exports)
        own = home == module.__name__ or home.startswith(module.__name__ + ".")  # (or from its submodules)
        if callable(value) and not own and not reexported:
            continue  # (imported: Path, dataclass, pyoptc's Model in a module that uses it)
        if not callable(value) and not name.isupper():
            continue  # (a module's constants are UPPER_CASE; other values are imports)
        names.append(name)
    return sorted(names)


def foreign_ancestors(cls: type) -> list[str]:
    """The names of the classes in ``cls``'s MRO defined outside pyoptc (object, ABC, Mapping, ...), or []
    when none of its ancestors is pyoptc's own: what autodoc's ``:inherited-members:`` is told to leave
    out, so that a method a class inherits from a pyoptc base or mixin (Problem.avoid) is on its page."""
    ancestors = cls.__mro__[1:]
    if not any((getattr(base, "__module__", "") or "").startswith("pyoptc") for base in ancestors):
        return []
    return [base.__name__ for base in ancestors if not (base.__module__ or "").startswith("pyoptc")]


def _entry(module: str, name: str, value, indexed: bool) -> str:
    extra = "" if indexed else "   :no-index:\n"  # (an object re-exported by an earlier page: one index entry)
    if inspect.isclass(value):
        foreign = foreign_ancestors(value)
        if foreign:
            extra += f"   :inherited-members: {', '.join(foreign)}\n"
        return f".. autoclass:: {module}.{name}\n   :members:\n   :undoc-members:\n{extra}"
    if callable(value):
        return f".. autofunction:: {module}.{name}\n{extra}"
    return f".. autodata:: {module}.{name}\n   :no-value:\n{extra}"


def module_page(module: str, title: str, seen: set | None = None) -> str:
    """The reST page of `module`: its docstring (plain text, shown as written), then one entry per
    public name; `seen` holds the ids of the objects earlier pages documented (indexed there)."""
    seen = set() if seen is None else seen
    mod = importlib.import_module(module)
    lines = [title, "=" * len(title), "", f".. module:: {module}", ""]
    if mod.__doc__:
        text = inspect.cleandoc(mod.__doc__).splitlines()
        lines += ["::", ""] + ["   " + line if line else "" for line in text] + [""]
    for name in public_names(mod):
        value = getattr(mod, name)
        if inspect.ismodule(value):
            continue  # (a submodule in __all__, e.g. pyoptc.sim.control: its own page)
        indexed = not (callable(value) and id(value) in seen)
        seen.add(id(value))
        lines.append(_entry(module, name, value, indexed))
    return "\n".join(lines) + "\n"


def cli_page(python: str = sys.executable) -> str:
    """The command line's page: ``pyoptc --help`` and each subcommand's, as the program prints them."""
    title = "pyoptc: the command line"
    lines = [title, "=" * len(title), ""]
    for args in [[]] + [[c] for c in CLI_COMMANDS]:
        text = subprocess.run([python, "-m", "pyoptc", *args, "--help"], capture_output=True, text=True,
                              check=True).stdout
        head = " ".join(["pyoptc", *args, "--help"])
        lines += [f"``{head}``", "-" * (len(head) + 4), "", ".. code-block:: text", ""]
        lines += ["   " + line if line else "" for line in text.splitlines()] + [""]
    return "\n".join(lines) + "\n"


def write_pages(out: Path) -> list[str]:
    """Write the reference pages into `out` (the index, one page per module, the CLI's); their names."""
    out.mkdir(parents=True, exist_ok=True)
    pages, seen = [], set()
    for module, title in MODULES.items():
        (out / f"{module}.rst").write_text(module_page(module, title, seen))
        pages.append(module)
    (out / "cli.rst").write_text(cli_page())
    pages.append("cli")
    title = "API reference"
    index = [title, "=" * len(title), "", "Every public module, generated from the docstrings.", "",
             ".. toctree::", "   :maxdepth: 1", ""] + [f"   {p}" for p in pages]
    (out / "index.rst").write_text("\n".join(index) + "\n")
    return pages


def stub_signatures(stub: Path) -> dict[str, tuple[str, str | None]]:
    """{"rnea": ("(model: Model, q: ArrayLike, ...)", "NDArray[float64]"), "Model.from_urdf": ...}:
    the signatures of the functions and methods of a type-stub file, as autodoc shows them (without
    ``self``; ``numpy.typing.`` and ``numpy.`` shortened)."""
    import ast

    def short(text: str) -> str:
        return text.replace("numpy.typing.", "").replace("numpy.", "").replace("typing.", "")

    def signature(node: ast.FunctionDef) -> tuple[str, str | None]:
        args = node.args
        if args.args and args.args[0].arg in ("self", "cls"):
            args.args = args.args[1:]
        for arg in [*args.posonlyargs, *args.args, *args.kwonlyargs]:
            arg.type_comment = None
        text = short(ast.unparse(args))
        return f"({text})", short(ast.unparse(node.returns)) if node.returns is not None else None

    out = {}
    tree = ast.parse(stub.read_text())
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and not any(
                isinstance(d, ast.Name) and d.id == "overload" or
                isinstance(d, ast.Attribute) and d.attr == "overload" for d in node.decorator_list):
            out[node.name] = signature(node)
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and not item.name.startswith("_") and not any(
                        isinstance(d, ast.Attribute) and d.attr in ("overload", "setter") or
                        isinstance(d, ast.Name) and d.id in ("overload", "property") for d in item.decorator_list):
                    out[f"{node.name}.{item.name}"] = signature(item)
    return out
