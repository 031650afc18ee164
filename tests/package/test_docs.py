"""The documentation's source against the package, fast (the site's build, scripts/build_docs.sh,
is not part of the test run: it executes the tutorials). Every public module is in the API
reference's list (docs/reference.py), every public name has its own docstring, the array functions
of the core state sizes and units, every page is in the index, and the README's links resolve."""
import importlib
import importlib.util
import inspect
import pkgutil
import re
import sys
from pathlib import Path

import pyoptc

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"


def _reference():
    spec = importlib.util.spec_from_file_location("docs_reference", DOCS / "reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


reference = _reference()


def _public_modules() -> set[str]:
    """pyoptc's public modules as a user imports them: each subpackage (its submodules when it
    re-exports nothing, as pyoptc.viz), and the modules the package re-exports (pyoptc.control)."""
    found = {"pyoptc"}
    for info in pkgutil.iter_modules(pyoptc.__path__):
        if info.name.startswith("_") or info.name in ("cli", "__main__"):
            continue
        name = f"pyoptc.{info.name}"
        module = importlib.import_module(name)
        if info.ispkg and not reference.public_names(module):
            found |= {f"{name}.{sub.name}" for sub in pkgutil.iter_modules(module.__path__)
                      if not sub.name.startswith("_")}
        else:
            found.add(name)
    for name, value in vars(pyoptc).items():
        if not name.startswith("_") and inspect.ismodule(value) and value.__name__.startswith("pyoptc."):
            if value.__name__ != f"pyoptc.{name}":  # (an alias: pyoptc.control is pyoptc.sim.control)
                found.add(f"pyoptc.{name}" if f"pyoptc.{name}" in sys.modules else value.__name__)
    return found


def test_every_public_module_is_in_the_reference():
    modules = _public_modules()
    assert {"pyoptc.ocp", "pyoptc.symbolic", "pyoptc.viz.plots", "pyoptc.control"} <= modules  # (the walk works)
    missing = sorted(modules - set(reference.MODULES))
    assert not missing, f"public modules missing from docs/reference.py's MODULES: {missing}"
    gone = sorted(m for m in reference.MODULES if importlib.util.find_spec(m) is None and not hasattr(
        pyoptc, m.split(".")[-1]))
    assert not gone, f"docs/reference.py lists modules that do not exist: {gone}"


def test_every_cli_subcommand_is_in_the_reference():
    from pyoptc.cli import SUBCOMMANDS

    assert set(SUBCOMMANDS) == set(reference.CLI_COMMANDS)


def _own_doc(value) -> str:
    doc = inspect.getdoc(value) or ""
    if inspect.isclass(value) and doc == (inspect.getdoc(type) or ""):
        return ""
    return doc.strip()


def _public_items():
    for module_name in reference.MODULES:
        module = importlib.import_module(module_name)
        for name in reference.public_names(module):
            yield module_name, name, getattr(module, name)


def test_every_public_name_has_a_docstring():
    undocumented = []
    for module_name, name, value in _public_items():
        if not (inspect.isclass(value) or callable(value)):
            continue  # (constants: documented in their module's docstring)
        if not _own_doc(value):
            undocumented.append(f"{module_name}.{name}")
        if inspect.isclass(value):
            own_classes = [c for c in value.__mro__ if (c.__module__ or "").startswith("pyoptc")]
            members = {attr: m for c in reversed(own_classes) for attr, m in vars(c).items()}  # (what its page shows)
            for attr, member in members.items():
                if attr.startswith("_") or not (inspect.isfunction(member) or isinstance(member, property)):
                    continue
                if not (inspect.getdoc(getattr(value, attr)) or "").strip():  # (or the base class's)
                    undocumented.append(f"{module_name}.{name}.{attr}")
    assert not undocumented, f"public names without a docstring: {undocumented}"


# the argument names of arrays whose sizes a docstring must state
_ARRAYS = {"q", "v", "a", "tau", "q0", "v0", "dq"}
_SIZE = re.compile(r"\((?:N, |B, )?(?:nq|nv|\d+|N)\b[^)]*\)")  # (nv,), (N, nq), (6, nv), (4, 4), ...
_UNIT = re.compile(r"\[[^\]]*\b(?:N m|N|m|kg|s|rad|J|rad/s|m/s|1/s)\b[^\]]*\]")


def test_the_cores_array_functions_state_sizes_and_units():
    checked, missing = 0, []
    for name in reference.public_names(pyoptc):
        value = getattr(pyoptc, name)
        if not callable(value) or inspect.isclass(value):
            continue
        doc = _own_doc(value)
        first = doc.splitlines()[0] if doc else ""
        args = set(re.findall(r"\b(\w+):", first)) if first.startswith(name + "(") else set()
        if not args:
            try:
                args = set(inspect.signature(value).parameters)
            except (TypeError, ValueError):
                args = set()
        if not args & _ARRAYS:
            continue
        checked += 1
        scalar = first.rstrip().endswith(("-> float", "-> int"))  # (an energy [J]: no size to state)
        if not scalar and not _SIZE.search(doc):
            missing.append(f"{name}: no size such as (nv,)")
        if not _UNIT.search(doc) and "dimensionless" not in doc:
            missing.append(f"{name}: no unit such as [N m]")
    assert checked >= 20, checked  # (rnea, aba, crba, ... are found)
    assert not missing, missing


def test_every_page_is_in_the_index_and_every_tutorial_has_a_title():
    index = (DOCS / "index.md").read_text()
    pages = [p.relative_to(DOCS).with_suffix("").as_posix() for p in DOCS.rglob("*.md")
             if "generated" not in p.parts and p.name != "index.md"]
    assert pages
    missing = [p for p in pages if not re.search(rf"^{re.escape(p)}$", index, re.M)]
    assert not missing, f"docs pages not in docs/index.md's toctrees: {missing}"
    tutorials = sorted((DOCS / "tutorials").glob("*.py"))
    assert len(tutorials) >= 3
    for path in tutorials:
        doc = (path.read_text().split('"""') + ["", ""])[1].strip().splitlines()
        assert len(doc) >= 2 and set(doc[1]) == {"="}, f"{path.name}: opens without a title (sphinx-gallery)"


def test_the_readme_links_resolve():
    readme = (ROOT / "README.md").read_text()
    links = re.findall(r"\]\(((?!https?:)[^)#]+)\)", readme)
    assert any(link.startswith("docs/") for link in links)
    broken = [link for link in links if not (ROOT / link).exists()]
    assert not broken, f"README links to missing files: {broken}"


def test_the_reference_pages_are_written(tmp_path):
    """docs/reference.py writes one page per module with an entry per public name, and the CLI's help."""
    pages = reference.write_pages(tmp_path)
    assert set(pages) == set(reference.MODULES) | {"cli"}
    rnea = (tmp_path / "pyoptc.rst").read_text()
    assert ".. autofunction:: pyoptc.rnea" in rnea and ".. autoclass:: pyoptc.Model" in rnea
    assert ".. autoclass:: pyoptc.ocp.Problem" in (tmp_path / "pyoptc.ocp.rst").read_text()
    cli = (tmp_path / "cli.rst").read_text()
    assert all(f"pyoptc {c} --help" in cli for c in reference.CLI_COMMANDS)



def test_a_class_page_shows_what_it_inherits_from_pyoptc_bases(tmp_path):
    """Problem.avoid lives in a mixin (pyoptc.ocp.collision.CollisionAvoidance): the class's entry documents
    the members inherited from pyoptc's own classes and none of those of object, ABC or Mapping."""
    from pyoptc.ocp import IpoptSolver, Problem
    from pyoptc.ocp.solver import Stats

    assert reference.foreign_ancestors(Problem) == ["object"]
    assert reference.foreign_ancestors(IpoptSolver) == ["ABC", "object"]
    assert reference.foreign_ancestors(Stats) == []  # (a Mapping: its get/keys/items stay off the page)
    reference.write_pages(tmp_path)
    page = (tmp_path / "pyoptc.ocp.rst").read_text()
    entry = page.split(".. autoclass:: pyoptc.ocp.Problem\n", 1)[1].split(".. ", 1)[0]
    assert ":inherited-members: object" in entry
    assert {"avoid", "avoid_self_collision"} <= set(dir(Problem)) - set(vars(Problem))
