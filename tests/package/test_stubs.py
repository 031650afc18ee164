"""pyoptc/_core.pyi describes the extension that is built: same public functions and classes,
same methods and properties."""
import ast
from pathlib import Path

import pyoptc._core as core

STUB = Path(__file__).resolve().parents[2] / "pyoptc" / "_core.pyi"


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        if isinstance(node, ast.AnnAssign) and node.target.id != "__all__":  # constants
            top.add(node.target.id)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
    return top, members


def test_stub_lists_every_public_name():
    top, members = stub_names()
    public = {n for n in dir(core) if not n.startswith("__")}
    assert public == top
    for cls in ("Model", "ModelBuilder", "JointController"):
        names = {n for n in vars(getattr(core, cls)) if not n.startswith("_")} - {"from_dh", "from_mjcf"}  # (pyoptc.model.dh, .mjcf)
        assert names == {n for n in members[cls] if not n.startswith("_")}, cls
