"""Fuzz the mesh reader with atheris (see tests/fuzz/README.md): trimesh's STL, OBJ, PLY, OFF, glTF and GLB
loaders and pycollada's DAE, as pyoptc reads a mesh a URDF names (pyoptc.geometry.Mesh.from_file). Not part of
the test suite.

An input is one byte choosing the format (pyoptc.geometry.mesh_files.MESH_FORMATS) and the file's bytes, written
to a fresh folder as ``part.<format>``; a glTF's mutated buffer names resolve in that folder, which also holds a
small ``part.bin``. What counts as a failure (libFuzzer writes the input to tests/fuzz/crashes/): a crash, an input
running > 10 s or above 4 GB, any exception but ValueError, or a Mesh whose vertices are not finite or whose faces
do not index them.
"""
import os
import sys
import tempfile
import warnings

import atheris

with atheris.instrument_imports(include=["pyoptc", "trimesh", "collada"]):  # the parsers' coverage guides it
    import collada  # noqa: F401
    import numpy as np
    import trimesh  # noqa: F401
    from pyoptc.geometry.mesh_files import MESH_FORMATS
    from pyoptc.geometry.shapes import Mesh

FOLDER = tempfile.mkdtemp(prefix="fuzz-meshes-")
with open(os.path.join(FOLDER, "part.bin"), "wb") as f:
    f.write(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes())


def check(kind: str, data: bytes):
    path = os.path.join(FOLDER, f"part.{kind}")
    with open(path, "wb") as f:
        f.write(data)
    try:
        mesh = Mesh.from_file(path)
    except ValueError:
        return
    finally:
        os.unlink(path)
    V, F = mesh.vertices, mesh.faces
    if not (np.all(np.isfinite(V)) and F.min() >= 0 and F.max() < len(V)):
        raise AssertionError(f"a {kind} mesh with bad arrays was accepted")


def TestOneInput(data):
    if not data:
        return
    kind = MESH_FORMATS[data[0] % len(MESH_FORMATS)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check(kind, data[1:])


def main():
    atheris.instrument_func(check)
    atheris.Setup(sys.argv, TestOneInput)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
