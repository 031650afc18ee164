"""Reading a mesh file as data: the triangles of an STL, OBJ, DAE, PLY, OFF, glTF or GLB file, in bounded memory.

A mesh file may come from someone else (a URDF's meshes, a received model state or plan), and some formats
name other files: a glTF its binary buffers and images, an OBJ its materials and textures, a DAE its images.
:func:`read_mesh` reads the file itself as a regular file of at most :data:`MAX_MESH_BYTES` (devices, FIFOs
and folders refused), and gives trimesh a resolver for the files it names that reads only regular files in
the mesh's folder (trimesh's own rule: no ``..`` out of it, no link out of it), with the file and all of
them together within the same :data:`MAX_MESH_BYTES`, and never lists a folder. Materials are not loaded
(only the triangles are used, and images are where decompression bombs live), and archive formats (zip,
3MF, ZAE) are refused: their compressed members are not bounded by the archive's size. This module reads
files; it must not build shapes (:mod:`pyoptc.geometry.shapes` does).
"""
from __future__ import annotations

import functools
import io
import os
from pathlib import Path

import numpy as np

#: Files larger than this are refused, and so are meshes whose files together are larger (a mesh is data:
#: reading it takes bounded memory).
MAX_MESH_BYTES = 256 * 2**20
#: The formats read (by the file's suffix, any case): those of robot description files.
MESH_FORMATS = ("stl", "obj", "dae", "ply", "off", "glb", "gltf")


def read_bounded(path: Path, budget: list, what: str) -> bytes:
    """The bytes of the regular file ``path``, charged to ``budget`` ([bytes left], shared by a mesh's files);
    ValueError if it is not a regular file or does not fit."""
    if not path.is_file():
        raise ValueError(f"{what}: not found or not a regular file")
    if path.stat().st_size > budget[0]:
        raise ValueError(f"{what}: the mesh and the files it names are larger than {MAX_MESH_BYTES} bytes "
                         "(pyoptc.geometry.mesh_files.MAX_MESH_BYTES)")
    with open(path, "rb") as f:  # read at most what is left, whatever the file grew to since stat
        data = f.read(budget[0] + 1)
    if len(data) > budget[0]:
        raise ValueError(f"{what}: the mesh and the files it names are larger than {MAX_MESH_BYTES} bytes "
                         "(pyoptc.geometry.mesh_files.MAX_MESH_BYTES)")
    budget[0] -= len(data)
    return data


@functools.cache
def _resolver_class():
    """trimesh's FilePathResolver with reads through :func:`read_bounded` and no folder listing."""
    from trimesh.resolvers import FilePathResolver

    class BoundedResolver(FilePathResolver):
        def __init__(self, source, budget: list):
            super().__init__(source)
            self.budget = budget

        def namespaced(self, namespace: str):
            return BoundedResolver(os.path.join(self.parent, namespace), self.budget)

        def keys(self):  # trimesh lists a folder to guess names: never (a folder may be huge)
            return iter(())

        def get(self, name: str) -> bytes:
            path = self.absolute(name)  # ValueError if it leaves the mesh's folder (.., links)
            return read_bounded(path, self.budget, f"file {name!r} named by the mesh {self.file_name!r}")

    return BoundedResolver


def read_mesh(path) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (n, 3), faces (m, 3)) of a mesh file through trimesh (a scene is flattened with its
    transforms). ValueError if the file is missing, not a regular file, not of a format in
    :data:`MESH_FORMATS`, larger than :data:`MAX_MESH_BYTES` with the files it names, malformed or without
    triangles."""
    import trimesh

    p = Path(os.fspath(path))
    kind = p.suffix.lower().lstrip(".")
    if kind not in MESH_FORMATS:
        raise ValueError(f"mesh file {str(p)!r}: the format {kind or '(no suffix)'!r} is not read; "
                         f"convert it to one of {', '.join(MESH_FORMATS)}")
    budget = [MAX_MESH_BYTES]
    data = read_bounded(p, budget, f"mesh file {str(p)!r}")
    try:
        mesh = trimesh.load(io.BytesIO(data), file_type=kind, resolver=_resolver_class()(str(p), budget),
                            force="mesh", process=False, skip_materials=True)
    except Exception as e:  # trimesh raises many kinds on a malformed file
        raise ValueError(f"mesh file {str(p)!r}: trimesh could not read it ({type(e).__name__}: {e})") from None
    if not hasattr(mesh, "faces") or len(mesh.faces) == 0:
        raise ValueError(f"mesh file {str(p)!r}: holds no triangles")
    return np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64)
