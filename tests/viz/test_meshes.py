"""The meshes and obstacles in the viewer (pyoptc.viz.meshes, drawn by the page and the GIF): the Panda's page
(example-robot-data's meshes through package://) embeds one part per URDF visual, each mesh decimated within
the page's budget and keeping its bounding box; the world pose embedded for each part at each frame equals
Pinocchio's updateGeometryPlacements of the VISUAL GeometryModel of the same URDF; the obstacles are there; the
page draws them in headless Chromium without errors; a missing mesh is a warning naming the file and the link;
the GIF draws the meshes; a plan's avoided obstacles are drawn."""
from __future__ import annotations

import base64
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import pyoptc
from pyoptc import models as shipped
from pyoptc.geometry import Box, Capsule, Cylinder, HalfSpace, Mesh, Sphere, load_geometry
from pyoptc.geometry.urdf import GeometryObject, RobotGeometry
from pyoptc.viz import meshes
from pyoptc.viz.animation import skeleton, write_gif
from pyoptc.viz.html_viewer import PAGE_FACES, write_html
from robots import ROBOTS_DIR, urdf_path
from browser import chromium, needs_chromium, page_of

trimesh = pytest.importorskip("trimesh")
pin = pytest.importorskip("pinocchio")
PACKAGE_DIR = str(ROBOTS_DIR.parent.parent)
_BLOCK = trimesh.creation.box((0.2, 0.1, 0.3))
OBSTACLES = {"block": Mesh(vertices=_BLOCK.vertices, faces=_BLOCK.faces, position=(-0.5, 0.4, 0.15)),"wall": Box((0.1, 0.6, 0.5), position=(0.55, 0.0, 0.25)), "ball": Sphere(0.08, position=(0.0, 0.5, 0.4)),
             "post": Cylinder(0.05, 0.6, position=(-0.4, -0.3, 0.3)), "bar": Capsule(0.04, 0.3, position=(0.0, -0.5, 0.6)),
             "floor": HalfSpace((0.0, 0.0, 1.0), -0.01)}


def decoded(text: str, dtype: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(text), dtype=dtype)


def mesh_files(path: str) -> dict:
    """{link: [mesh file, ...]} of the URDF's <visual> meshes that exist (package:// under PACKAGE_DIR), read
    here with ElementTree, independently of pyoptc.geometry."""
    found = {}
    for link in ET.parse(path).getroot().iter("link"):
        for visual in link.findall("visual"):
            mesh = visual.find("geometry/mesh")
            name = mesh.get("filename").replace("package://", PACKAGE_DIR + "/")
            if Path(name).is_file():
                found.setdefault(link.get("name"), []).append(name)
    return found


@pytest.fixture(scope="module")
def panda_page(tmp_path_factory):
    path = urdf_path("panda")
    model = pyoptc.Model.from_urdf(path)
    rng = np.random.default_rng(3)
    lo, hi = np.asarray(model.lower_position_limit), np.asarray(model.upper_position_limit)
    q = lo + (hi - lo) * rng.uniform(0.1, 0.9, (5, model.nq))
    t = np.linspace(0.0, 1.0, 5)
    geometry = load_geometry(path, package_dirs=[PACKAGE_DIR])
    sk = skeleton(model, t, q, geometry=geometry, obstacles=OBSTACLES)
    page = write_html(sk, tmp_path_factory.mktemp("panda") / "panda.html", t, pyoptc.gravity(model, q),
                      model.joint_names, title="panda")
    return model, q, page, page_of(page), geometry, sk


def test_the_panda_page_embeds_every_visual_mesh_decimated(panda_page):
    _, _, page, data, _, _ = panda_page
    files = mesh_files(urdf_path("panda"))
    robot = [p for p in data["parts"] if p["link"] is not None]
    assert sorted(p["link"] for p in robot) == sorted(link for link, names in files.items() for _ in names)
    assert sum(len(v) for v in files.values()) == 11
    assert len({p["mesh"] for p in robot}) == 10  # the finger's mesh drawn twice, sent once
    faces = sum(m["faces"] for m in data["meshes"])
    assert faces <= PAGE_FACES and page.stat().st_size < 5 * 2**20
    by_link = {p["link"]: p for p in robot}
    originals = {link: trimesh.load(names[0], force="mesh") for link, names in files.items()}
    assert sum(len(originals[p["link"]].faces) for p in robot) > PAGE_FACES  # (so the page had to decimate)
    kept = {link: data["meshes"][by_link[link]["mesh"]]["faces"] for link in files}
    assert all(kept[link] <= len(originals[link].faces) for link in files)
    assert sum(kept[link] < len(originals[link].faces) for link in files) >= 3
    for link, original in originals.items():
        V = decoded(data["meshes"][by_link[link]["mesh"]]["v"], "<f4").reshape(-1, 3)
        F = decoded(data["meshes"][by_link[link]["mesh"]]["f"], "<u4").reshape(-1, 3)
        assert F.max() < len(V)
        # the decimated mesh spans the same box as the file's (within 3 mm)
        assert np.abs(V.min(axis=0) - original.bounds[0]).max() < 3e-3, link
        assert np.abs(V.max(axis=0) - original.bounds[1]).max() < 3e-3, link


def test_embedded_poses_are_pinocchios_geometry_placements(panda_page):
    model, q, _, data, _, _ = panda_page
    path = urdf_path("panda")
    pm = pin.buildModelFromUrdf(path)
    geom = pin.buildGeomFromUrdf(pm, path, pin.GeometryType.VISUAL, package_dirs=[PACKAGE_DIR])
    pdata, gdata = pm.createData(), geom.createData()
    index = [model.joint_names.index(name) for name in list(pm.names)[1:]]
    parts = {(p["link"], int(p["name"].rsplit("/", 1)[1])): p for p in data["parts"] if p["link"] is not None}
    assert len(parts) == len(geom.geometryObjects) == 11
    seen = {}
    for k in range(len(q)):
        pin.updateGeometryPlacements(pm, pdata, geom, gdata, q[k, index])
        for g, placement in zip(geom.geometryObjects, gdata.oMg):
            link = pm.frames[g.parentFrame].name
            i = seen.setdefault((k, link), -1) + 1
            seen[(k, link)] = i
            part = parts[(link, i)]
            pose = decoded(part["poses"], "<f4").reshape(part["frames"], 3, 4)[k]
            assert np.allclose(pose[:, :3], placement.rotation, atol=2e-6), (link, k)
            assert np.allclose(pose[:, 3], placement.translation, atol=2e-6), (link, k)


def test_the_obstacles_are_in_the_page(panda_page):
    _, _, _, data, _, _ = panda_page
    fixed = {p["name"]: p for p in data["parts"] if p["link"] is None}
    assert sorted(fixed) == sorted(OBSTACLES) and all(p["frames"] == 1 for p in fixed.values())
    for name, shape in OBSTACLES.items():
        V = decoded(data["meshes"][fixed[name]["mesh"]]["v"], "<f4").reshape(-1, 3)
        pose = decoded(fixed[name]["poses"], "<f4").reshape(3, 4)
        world = V @ pose[:, :3].T + pose[:, 3]
        if isinstance(shape, HalfSpace):  # its plane: z = -0.01, as wide as the view
            assert np.allclose(world[:, 2], -0.01, atol=1e-6) and np.ptp(world[:, 0]) > 2 * data["half"]
        else:  # the shape's own extent about its position
            extent = {"wall": (0.05, 0.3, 0.25), "ball": (0.08,) * 3, "post": (0.05, 0.05, 0.3), "bar": (0.04, 0.04, 0.19),
                      "block": (0.1, 0.05, 0.15)}
            assert np.allclose(world.max(axis=0) - shape.position, extent[name], atol=1e-6), name
            assert np.allclose(shape.position - world.min(axis=0), extent[name], atol=1e-6), name


def test_primitives_are_closed_surfaces_of_their_size():
    for shape, radius in ((Sphere(0.3), 0.3), (Cylinder(0.2, 1.0), 0.2), (Capsule(0.1, 0.4), 0.1), (Box((1, 2, 3)), None)):
        V, F = meshes.triangles(shape)
        mesh = trimesh.Trimesh(V, F, process=False)
        assert mesh.is_watertight and mesh.is_winding_consistent, shape
        if radius is not None:
            assert np.abs(np.hypot(V[:, 0], V[:, 1])).max() == pytest.approx(radius, abs=1e-12)
        assert abs(mesh.volume) > 0


def test_decimation_keeps_the_box_within_the_budget():
    original = trimesh.load(mesh_files(urdf_path("panda"))["panda_link1"][0], force="mesh")
    V, F = meshes.merged(original.vertices, original.faces)
    for decimate in (meshes.decimate, meshes.cluster):
        Vd, Fd = decimate(V, F, 2000)
        assert 100 < len(Fd) <= 2000 and Fd.max() < len(Vd)
        assert np.abs(Vd.min(axis=0) - V.min(axis=0)).max() < 5e-3, decimate
        assert np.abs(Vd.max(axis=0) - V.max(axis=0)).max() < 5e-3, decimate
    assert meshes.allot([10, 5000, 100000], 3000) == [10, 1495, 1495]


@needs_chromium
def test_the_panda_page_draws_its_meshes_in_chromium(panda_page, tmp_path):
    model, _, _, _, _, sk = panda_page  # (a lighter page of the same scene: the browser's time is the test's)
    page = write_html(sk, tmp_path / "light.html", [0.0, 1.0], np.zeros((2, model.nv)), model.joint_names,
                      max_faces=20_000)
    done = chromium(tmp_path, page.as_uri() + "?t=0.5", "--dump-dom")
    assert done.returncode == 0, done.stderr[-2000:]
    dom = done.stdout
    assert 'data-ready="yes"' in dom and 'data-errors="yes"' not in dom and '<div id="errors"></div>' in dom, dom[-2000:]
    assert 'data-solids="17"' in dom  # 11 visuals and 6 obstacles drawn
    bare = chromium(tmp_path, page.as_uri() + "?t=0.5", "--disable-webgl", "--dump-dom").stdout  # (no WebGL)
    assert 'data-ready="yes"' in bare and 'data-errors="yes"' not in bare and 'data-solids="' not in bare
    assert "WebGL is not available here" in bare
    png = tmp_path / "meshes.png"
    assert chromium(tmp_path, page.as_uri() + "?t=0.5", f"--screenshot={png}").returncode == 0
    shot = np.asarray(Image.open(png).convert("RGB"), dtype=float)[40:560, 10:540]  # the 3-D view
    grey = (np.ptp(shot, axis=-1) < 8) & (shot.mean(axis=-1) < 200) & (shot.mean(axis=-1) > 60)
    assert grey.mean() > 0.01  # the Panda's grey links, shaded (the stick figure is blue, the page white)
    red = shot[..., 0] > shot[..., 1] + 40
    assert red.mean() > 0.01  # the obstacles


def test_a_missing_mesh_is_a_warning_naming_it_and_the_page_builds(tmp_path):
    stl = tmp_path / "cube.stl"
    trimesh.creation.box((0.1, 0.1, 0.1)).export(stl)
    text = shipped.path("two_link_arm")
    urdf = open(text).read()
    urdf = urdf.replace('<link name="upper_arm">', '<link name="upper_arm"><visual><geometry><mesh filename="cube.stl"/>'
                        '</geometry></visual>')
    urdf = urdf.replace('<link name="forearm">', '<link name="forearm"><visual><geometry><mesh filename="gone.stl"/>'
                        '</geometry></visual>')
    (tmp_path / "arm.urdf").write_text(urdf)
    model = pyoptc.Model.from_urdf(str(tmp_path / "arm.urdf"))
    with pytest.warns(UserWarning, match=r"forearm.*gone\.stl"):
        geometry = load_geometry(str(tmp_path / "arm.urdf"))
    q = np.array([[0.0, 0.0], [0.5, 0.3]])
    data = page_of(write_html(skeleton(model, [0.0, 1.0], q, geometry=geometry), tmp_path / "arm.html",
                              [0.0, 1.0], np.zeros((2, 2)), model.joint_names))
    assert [p["link"] for p in data["parts"]] == ["upper_arm"]
    bare = pyoptc.Model.from_urdf(shipped.path("two_link_arm"))  # (no <visual>)
    with pytest.warns(UserWarning, match="no visual geometry"):
        assert skeleton(bare, [0.0, 1.0], q, meshes=True).parts == ()
    assert skeleton(model, [0.0, 1.0], q, geometry=geometry, meshes=False).parts == ()
    with pytest.raises(TypeError, match="expected a pyoptc.geometry RobotGeometry"):
        skeleton(model, [0.0, 1.0], q, geometry="arm.urdf")
    with pytest.raises(TypeError, match="obstacle 0.*expected a pyoptc.geometry shape"):
        skeleton(model, [0.0, 1.0], q, obstacles=[(0.5, 0.0, 0.2)])
    other = RobotGeometry(visual=(GeometryObject("hand/visual/0", "hand", Sphere(0.1)),))
    with pytest.warns(UserWarning, match=r"\['hand'\] are not frames"):
        assert skeleton(model, [0.0, 1.0], q, geometry=other).parts == ()


def test_the_gif_draws_the_meshes(panda_page, tmp_path):
    model, q, _, _, geometry, _ = panda_page
    t = np.linspace(0.0, 1.0, len(q))
    frames = {}
    for name, sk in (("meshes", skeleton(model, t, q, geometry=geometry, obstacles=OBSTACLES)),
                     ("stick", skeleton(model, t, q, meshes=False))):
        gif = Image.open(write_gif(sk, tmp_path / f"{name}.gif", frames=2, size=200))
        assert gif.n_frames == 2 and gif.size == (200, 200)
        frames[name] = np.asarray(gif.convert("RGB"), dtype=float)
    assert np.abs(frames["meshes"] - frames["stick"]).mean() > 2
    red = frames["meshes"][..., 0] > frames["meshes"][..., 1] + 40
    assert red.mean() > 0.005  # the obstacles


def test_a_plans_obstacles_and_collision_geometry_are_drawn(tmp_path):
    from pyoptc.ocp import Problem

    model = pyoptc.Model.from_urdf(shipped.path("two_link_arm"))
    arm = RobotGeometry(collision=(GeometryObject("forearm/collision/0", "forearm",
                                                  Capsule(0.05, 0.7, position=(0.4, 0.0, 0.0),
                                                          rotation=[[0, 0, 1], [0, 1, 0], [-1, 0, 0]])),))
    ball = Sphere(0.15, position=(0.0, 0.0, 2.2))
    prob = Problem(model, N=8, T=1.5).start([-np.pi / 2, 0.0]).goal([np.pi / 2, 0.0]).minimize_effort()
    sol = prob.avoid({"ball": ball}, margin=0.02, geometry=arm).solve()
    assert sol.success, sol.message
    data = page_of(sol.to_html(tmp_path / "plan.html"))
    assert [(p["name"], p["link"]) for p in data["parts"]] == [("forearm/collision/0", "forearm"), ("ball", None)]
    gif = Image.open(sol.animate(tmp_path / "plan.gif", frames=2, size=160))
    assert gif.n_frames == 2
    assert [p["name"] for p in page_of(sol.to_html(tmp_path / "bare.html", meshes=False))["parts"]] == ["ball"]
    more = page_of(sol.to_html(tmp_path / "more.html", obstacles={"ball": Box((0.1, 0.1, 0.1))}))["parts"]
    assert [p["name"] for p in more] == ["forearm/collision/0", "ball", "ball"]  # the plan's, then the given ones


def test_the_command_line_draws_the_urdfs_meshes(tmp_path, capsys):
    """pyoptc plan (and pyoptc simulate, from the solution file's URDF) draw the visual meshes, package://
    names found through --package-dir; --no-meshes draws the stick figure."""
    from pyoptc.cli import main

    (tmp_path / "arm_pkg" / "meshes").mkdir(parents=True)
    trimesh.creation.box((0.2, 0.1, 0.1)).export(tmp_path / "arm_pkg" / "meshes" / "forearm.stl")
    urdf = open(shipped.path("two_link_arm")).read()
    urdf = urdf.replace('<link name="upper_arm">', '<link name="upper_arm"><visual><origin xyz="0.5 0 0"/><geometry>'
                        '<box size="1 0.05 0.05"/></geometry><material name="blue"><color rgba="0 0 1 1"/></material>'
                        '</visual>')
    urdf = urdf.replace('<link name="forearm">', '<link name="forearm"><visual><geometry><mesh filename='
                        '"package://arm_pkg/meshes/forearm.stl"/></geometry></visual>')
    (tmp_path / "arm.urdf").write_text(urdf)
    plan = ["plan", str(tmp_path / "arm.urdf"), "--goal", "shoulder=0.5", "-N", "4", "--frames", "2", "-q"]
    assert main(plan + ["--out", str(tmp_path / "a"), "--package-dir", str(tmp_path)]) == 0
    data = page_of(tmp_path / "a" / "motion.html")
    assert [(p["link"], p["color"]) for p in data["parts"]] == [("upper_arm", [0, 0, 1, 1]),
                                                                ("forearm", list(meshes.DEFAULT_COLOR))]
    assert main(plan + ["--out", str(tmp_path / "b"), "--no-meshes"]) == 0
    assert page_of(tmp_path / "b" / "motion.html")["parts"] == []
    capsys.readouterr()
    assert main(plan[:-1] + ["--out", str(tmp_path / "c")]) == 0  # (no --package-dir, not --quiet)
    assert re.search(r"pyoptc: warning: .*forearm.*arm_pkg/meshes/forearm\.stl", capsys.readouterr().err)
    assert [p["link"] for p in page_of(tmp_path / "c" / "motion.html")["parts"]] == ["upper_arm"]
    assert main(["simulate", str(tmp_path / "a" / "solution.json"), "--frames", "2", "-q",
                 "--package-dir", str(tmp_path)]) == 0
    run = next((tmp_path / "a").glob("simulation_*.html"))
    assert [p["link"] for p in page_of(run)["parts"]] == ["upper_arm", "forearm"]


@needs_chromium
def test_webgl_draws_where_the_page_projects(tmp_path):
    """The WebGL layer and the 2-D overlay share one view: a sphere obstacle is drawn centred where the
    page's orthographic view (azimuth -0.9, elevation 0.35 rad at first, scale 520 px / (3.6 half)) puts
    its centre, within 1.5 px."""
    model = pyoptc.Model.from_urdf(shipped.path("two_link_arm"))
    q = np.array([[0.0, 0.0], [0.6, -0.4]])
    centre_of_ball = np.array([0.9, -0.6, 0.5])
    sk = skeleton(model, [0.0, 1.0], q, meshes=False, obstacles=[Sphere(0.12, position=centre_of_ball)])
    page = write_html(sk, tmp_path / "ball.html", [0.0, 1.0], np.zeros((2, 2)), model.joint_names)
    data = page_of(page)
    png = tmp_path / "ball.png"
    assert chromium(tmp_path, page.as_uri() + "?t=0", f"--screenshot={png}").returncode == 0
    shot = np.asarray(Image.open(png).convert("RGB"), dtype=float)
    border = np.all(shot == 204, axis=-1)  # the view's 1 px #ccc frame, 522 px wide
    top = np.flatnonzero(border.sum(axis=1) > 500)[0]
    left = np.flatnonzero(border.sum(axis=0) > 500)[0]
    view = shot[top:top + 522, left:left + 522]
    r, g = view[..., 0], view[..., 1]
    rows, cols = np.nonzero((r - g > 20) & (g > 110))  # the translucent red ball (not the red x axis)
    rows, cols = rows + top, cols + left
    az, el, half = -0.9, 0.35, data["half"]
    x, y, z = centre_of_ball - np.asarray(data["centre"])
    xr, yr = np.cos(az) * x - np.sin(az) * y, np.sin(az) * x + np.cos(az) * y
    up = np.sin(el) * yr + np.cos(el) * z
    s = 0.5 * 520 / (1.8 * half)
    expected = (left + 1 + 260 + s * xr, top + 1 + 260 - s * up)  # (pixel centres: +0.5 either way)
    assert len(rows) > 200
    assert abs(np.median(cols) + 0.5 - expected[0]) < 1.5 and abs(np.median(rows) + 0.5 - expected[1]) < 1.5
