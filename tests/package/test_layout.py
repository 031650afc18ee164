"""The package's layout, read from its source: every module opens with a paragraph that says what it
is and what it must not do, no module is longer than 600 lines, no module imports the package
``__init__`` (an upward arrow: each imports the module that defines a name), and the imports
between pyoptc's modules form no circle. Read with ``ast``; nothing is imported or run. (tests/ocp's
test_pipeline checks pyoptc/ocp's own rules on top: its one-way arrows and no branch on the
discretization outside its methods.)
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

import pyoptc

PACKAGE = Path(pyoptc.__file__).resolve().parent
MODULES = sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)
MAX_LINES = 600


def name_of(path: Path) -> str:
    parts = ("pyoptc",) + path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def is_package(path: Path) -> bool:
    return path.name == "__init__.py"


def imports(path: Path) -> list[tuple[str, list[str], int]]:
    """(module imported, names imported from it, line) for every import of ``path`` (also inside
    functions), relative imports resolved."""
    here = name_of(path)
    package = here if is_package(path) else here.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out += [(alias.name, [], node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            out.append((module, [alias.name for alias in node.names], node.lineno))
    return out


def submodules(module: str) -> set[str]:
    """The modules and packages of package ``module`` (and the compiled ``_core`` of the root)."""
    folder = PACKAGE.joinpath(*module.split(".")[1:])
    if not folder.is_dir():
        return set()
    found = {p.stem for p in folder.glob("*.py")} | {p.name for p in folder.iterdir() if (p / "__init__.py").is_file()}
    return found | ({"_core"} if module == "pyoptc" else set())


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_module_opens_with_what_it_is_and_must_not_do(path):
    doc = ast.get_docstring(ast.parse(path.read_text()))
    assert doc, f"{path.name}: no opening docstring"
    text = " ".join(doc.lower().split())
    assert any(w in text for w in ("must not", "must hold no", "never")), (
        f"{path.relative_to(PACKAGE)}: the opening comment does not say what the module must not do:\n{doc[:400]}")


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_module_is_at_most_600_lines(path):
    n = len(path.read_text().splitlines())
    assert n <= MAX_LINES, f"{path.relative_to(PACKAGE)}: {n} lines (split it by concept)"


def test_no_module_imports_the_package_init():
    """``from .. import X`` of pyoptc's root (or ``from pyoptc import X``) for a name that is not a
    submodule depends on the package __init__: import X from the module that defines it."""
    upward = []
    for path in MODULES:
        if path == PACKAGE / "__init__.py":
            continue
        for module, names, line in imports(path):
            if module == "pyoptc":
                upward += [f"{path.relative_to(PACKAGE)}:{line}: from pyoptc import {n}" for n in names
                           if n not in submodules("pyoptc")] or ([] if names else [f"{path.relative_to(PACKAGE)}:{line}: import pyoptc"])
    assert not upward, "\n".join(upward)


def test_imports_between_modules_form_no_circle():
    """Depth-first search over module -> modules it imports (pyoptc's own, at any depth of the file);
    importing a package counts as importing its __init__."""
    known = {name_of(p): p for p in MODULES}
    graph = {}
    for name, path in known.items():
        targets = set()
        for module, names, _ in imports(path):
            if not module or not module.startswith("pyoptc"):
                continue
            for target in [f"{module}.{n}" for n in names if f"{module}.{n}" in known] or [module]:
                while target not in known and "." in target:
                    target = target.rpartition(".")[0]
                if target in known and target != name and not name.startswith(target + "."):
                    targets.add(target)  # (a module importing its own package's __init__ is the package's business)
        graph[name] = targets
    state, stack, circles = {}, [], []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == "open":
                circles.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node)
    assert not circles, "import circles:\n" + "\n".join(" -> ".join(c) for c in circles)
