"""Mesh files are data (README, "Files from other people"; pyoptc.geometry.mesh_files): a mesh a URDF names is
read in bounded memory, and so is every file it names in turn (a glTF's buffers, an OBJ's materials), only
inside its folder; archives are refused. Each test hands read_mesh (or a URDF's geometry) a crafted file and
checks that it fails fast with a message naming the cause, or reads the same triangles as trimesh itself.
"""
from __future__ import annotations

import json
import os
import time
import zipfile

import numpy as np
import pytest
import trimesh

from pyoptc.geometry import load_geometry
from pyoptc.geometry.mesh_files import MAX_MESH_BYTES, MESH_FORMATS, read_mesh

BOX = trimesh.creation.box(extents=(0.1, 0.2, 0.3))


def gltf_with_buffer(folder, uri: str, length: int):
    """A .gltf whose triangle's three vertices come from the buffer file ``uri`` of ``length`` bytes."""
    doc = {"asset": {"version": "2.0"}, "buffers": [{"uri": uri, "byteLength": length}],
           "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                          "max": [1, 1, 0], "min": [0, 0, 0]}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}],
           "scenes": [{"nodes": [0]}], "scene": 0}
    path = folder / "part.gltf"
    path.write_text(json.dumps(doc))
    return path


def quick_refusal(path, *words):
    started = time.perf_counter()
    with pytest.raises(ValueError) as error:
        read_mesh(path)
    assert time.perf_counter() - started < 20
    for word in words:
        assert word in str(error.value), str(error.value)
    return str(error.value)


@pytest.mark.parametrize("kind", ["stl", "obj", "ply", "off", "glb"])
def test_each_format_reads_the_triangles_trimesh_reads(tmp_path, kind):
    path = tmp_path / f"box.{kind}"
    BOX.export(path)
    vertices, faces = read_mesh(path)
    reference = trimesh.load(path, force="mesh", process=False)
    np.testing.assert_array_equal(vertices, reference.vertices)
    np.testing.assert_array_equal(faces, reference.faces)
    assert len(faces) == 12 and np.ptp(vertices, axis=0) == pytest.approx([0.1, 0.2, 0.3])


def test_a_gltf_reads_its_buffer_from_its_folder(tmp_path):
    triangle = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    (tmp_path / "part.bin").write_bytes(triangle.tobytes())
    vertices, faces = read_mesh(gltf_with_buffer(tmp_path, "part.bin", 36))
    np.testing.assert_array_equal(vertices, triangle)
    assert faces.tolist() == [[0, 1, 2]]


def test_an_obj_with_a_material_reads_its_triangles_without_loading_the_texture(tmp_path):
    BOX.export(tmp_path / "plain.obj")
    (tmp_path / "skin.mtl").write_text("newmtl skin\nmap_Kd skin.png\n")
    (tmp_path / "skin.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"not an image" * 10)  # broken: never decoded
    text = (tmp_path / "plain.obj").read_text()
    (tmp_path / "dressed.obj").write_text("mtllib skin.mtl\nusemtl skin\n" + text)
    vertices, faces = read_mesh(tmp_path / "dressed.obj")
    plain = read_mesh(tmp_path / "plain.obj")
    np.testing.assert_array_equal(vertices, plain[0])
    np.testing.assert_array_equal(faces, plain[1])


def test_a_buffer_larger_than_the_bound_is_refused_before_it_is_read(tmp_path):
    with open(tmp_path / "huge.bin", "wb") as f:  # sparse: no disk used
        f.truncate(MAX_MESH_BYTES + 1)
    quick_refusal(gltf_with_buffer(tmp_path, "huge.bin", MAX_MESH_BYTES + 1), "huge.bin", str(MAX_MESH_BYTES))


def test_the_bound_is_shared_by_the_mesh_and_the_files_it_names(tmp_path, monkeypatch):
    import pyoptc.geometry.mesh_files as mesh_files

    triangle = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes()
    (tmp_path / "part.bin").write_bytes(triangle + bytes(4000))
    path = gltf_with_buffer(tmp_path, "part.bin", 36)
    monkeypatch.setattr(mesh_files, "MAX_MESH_BYTES", path.stat().st_size + 4036)
    assert len(read_mesh(path)[1]) == 1  # exactly fits
    monkeypatch.setattr(mesh_files, "MAX_MESH_BYTES", path.stat().st_size + 4035)
    quick_refusal(path, "part.bin", "larger than")


@pytest.mark.parametrize("uri", ["../outside.bin", "/dev/zero", "link.bin", "fifo.bin", "folder.bin", "missing.bin"])
def test_a_buffer_outside_the_folder_a_device_or_a_fifo_is_refused(tmp_path, uri):
    inner = tmp_path / "mesh"
    inner.mkdir()
    (tmp_path / "outside.bin").write_bytes(bytes(36))
    os.symlink("/dev/zero", inner / "link.bin")
    os.mkfifo(inner / "fifo.bin")  # reading it would block forever
    (inner / "folder.bin").mkdir()
    message = quick_refusal(gltf_with_buffer(inner, uri, 36), "part.gltf")
    assert "escapes" in message or "not a regular file" in message or "not found" in message, message


@pytest.mark.parametrize("name", ["bomb.zip", "bomb.3mf", "bomb.zae"])
def test_archives_are_refused_by_name_without_decompressing(tmp_path, name):
    path = tmp_path / name
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:  # 64 MiB of zeros in a ~64 KiB archive
        z.writestr("part.stl", bytes(64 * 2**20))
    assert path.stat().st_size < 2**20
    message = quick_refusal(path, "not read", ", ".join(MESH_FORMATS))
    assert name.rsplit(".", 1)[1] in message


def test_the_mesh_itself_must_be_a_bounded_regular_file(tmp_path):
    os.mkfifo(tmp_path / "pipe.stl")
    quick_refusal(tmp_path / "pipe.stl", "not a regular file")
    with open(tmp_path / "huge.stl", "wb") as f:
        f.truncate(MAX_MESH_BYTES + 1)
    quick_refusal(tmp_path / "huge.stl", "larger than")


def test_a_dae_with_an_entity_expansion_is_a_clear_error(tmp_path):
    entities = ['<!ENTITY e0 "ha">'] + [f'<!ENTITY e{i} "{f"&e{i - 1};" * 10}">' for i in range(1, 10)]
    (tmp_path / "laughs.dae").write_text(
        '<?xml version="1.0"?>\n<!DOCTYPE c [' + "\n".join(entities) + ']>\n'
        '<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1"><asset><contributor>'
        '<author>&e9;</author></contributor></asset></COLLADA>')
    quick_refusal(tmp_path / "laughs.dae", "could not read it")


def test_a_urdf_naming_a_hostile_mesh_loads_without_it_and_says_why(tmp_path):
    with open(tmp_path / "huge.bin", "wb") as f:
        f.truncate(MAX_MESH_BYTES + 1)
    gltf_with_buffer(tmp_path, "huge.bin", MAX_MESH_BYTES + 1)
    with zipfile.ZipFile(tmp_path / "arm.zip", "w") as z:
        z.writestr("arm.stl", b"solid")
    (tmp_path / "robot.urdf").write_text(
        '<robot name="r"><link name="base"><collision><geometry><mesh filename="part.gltf"/></geometry></collision>'
        '<collision><geometry><mesh filename="arm.zip"/></geometry></collision>'
        '<collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link></robot>')
    with pytest.warns(UserWarning) as caught:
        geometry = load_geometry(tmp_path / "robot.urdf")
    words = " ".join(str(w.message) for w in caught)
    assert "larger than" in words and "'zip' is not read" in words, words
    assert [type(g.shape).__name__ for g in geometry.collision] == ["Box"]
