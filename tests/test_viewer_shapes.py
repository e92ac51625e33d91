"""Obstacles of every shape in the viewer and the figures: a box, a capsule, a cylinder, a
plane, a keyframed sphere and the floor, added to a real plan of ``examples/static.toml``.

The scene holds one object per obstacle, of its meshcat geometry, dimensions and rotation;
the animation places the keyframed sphere exactly on its motion (at its key times too);
its route runs through its keys; the warning colours and the clearance figure measure
every shape (checked against Coal); the browser draws the box and the capsule where they
are (skipped without Chromium).
"""

from __future__ import annotations

import json
import math
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from test_viewer_html import animation_of, decoded_commands, track_keys
from viewer_helpers import EXAMPLES, chromium_or_skip, hue_mask, project, share

import deplan
from deplan import cli
from deplan.backends import make_backend
from deplan.collision.clearance import interpolate_path
from deplan.io.plan_view import plan_source
from deplan.plots import clearance_series
from deplan.viewer import offline
from deplan.viewer.palette import PALETTE
from deplan.viewer.shapes import PLANE_SIZE, PLANE_THICKNESS, Y_TO_Z
from deplan.world import shapes
from deplan.world.shapes import rpy_matrix

# (the box's long edge and the capsule's axis across the camera's view, which looks from +x)
R_BOX = rpy_matrix(0.0, 0.0, math.radians(110.0))
R_CAPSULE = rpy_matrix(math.radians(70.0), 0.0, math.radians(10.0))
R_CYLINDER = rpy_matrix(math.radians(90.0), 0.0, 0.0)
#: the keyframed sphere's key times (s): two within the motion (not on a frame), one after
KEY_T = [0.0, 1.2345, 2.7182, 9.0]
KEY_CENTERS = [[0.3, -0.7, 1.1], [0.0, -0.8, 1.25], [-0.3, -0.6, 1.1], [-0.3, -0.1, 1.3]]
#: the new obstacles, after the plan's own two spheres (indices 0 and 1)
BOX, CAPSULE, CYLINDER, PLANE, KEYED = 2, 3, 4, 5, 6
NEW_OBSTACLES = [
    {
        "shape": "box",
        "center": [0.45, -0.45, 0.25],
        "size": [0.36, 0.16, 0.22],
        "rotation": R_BOX.tolist(),
        "velocity": [0.0, 0.0, 0.0],
    },
    {
        "shape": "capsule",
        "center": [-0.45, -0.4, 0.35],
        "radius": 0.07,
        "length": 0.3,
        "rotation": R_CAPSULE.tolist(),
        "velocity": [0.02, 0.0, 0.0],
    },
    {
        "shape": "cylinder",
        "center": [0.0, 0.75, 0.3],
        "radius": 0.08,
        "length": 0.25,
        "rotation": R_CYLINDER.tolist(),
    },
    # a wall beside the scene (the solid y >= 1.2), off the camera's line to the box and
    # the capsule, so that its translucent orange does not tint them
    {"shape": "plane", "center": [0.0, 1.2, 0.5], "normal": [0.0, -1.0, 0.0]},
    {
        "shape": "sphere",
        "center": KEY_CENTERS[0],
        "radius": 0.06,
        "keyframes": {"t": KEY_T, "center": KEY_CENTERS},
    },
    {"shape": "plane", "center": [0.0, 0.0, -0.02], "normal": [0.0, 0.0, 1.0], "floor": True},
]


def _write(doc: dict, path: Path, obstacles: list[dict]) -> Path:
    path.write_text(json.dumps({**doc, "format": "deplan.plan/2", "obstacles": obstacles}))
    return path


@pytest.fixture(scope="module")
def static_doc(tmp_path_factory) -> dict:
    """A real plan of ``examples/static.toml`` (its two spheres), as its JSON document: the
    paper's greedy loop, whose motion keeps the probes below in view of one camera."""
    path = tmp_path_factory.mktemp("shapes") / "static.json"
    scenario = deplan.load_scenario(EXAMPLES / "static.toml").with_options(method="greedy")
    deplan.plan(scenario).to_json(path)
    return json.loads(path.read_text())


@pytest.fixture(scope="module")
def shapes_path(static_doc, tmp_path_factory) -> Path:
    """The plan with a box, a capsule, a cylinder, a plane, a keyframed sphere and the floor
    added after its own spheres (its path check still holds for those)."""
    path = tmp_path_factory.mktemp("shapes") / "shapes.json"
    return _write(static_doc, path, static_doc["obstacles"][:2] + NEW_OBSTACLES)


@pytest.fixture(scope="module")
def recorded(shapes_path):
    """``(commands, scene, source, plan file)`` of the plan's offline page."""
    plan_file = deplan.read_plan(shapes_path)
    _, scene, source = offline.record_plan(plan_file)
    return decoded_commands(offline.plan_html(plan_file)), scene, source, plan_file


def _objects(commands: list[dict]) -> dict[str, dict]:
    """path -> the geometry (with the material's opacity) of each ``set_object``."""
    out = {}
    for c in commands:
        if c["type"] == "set_object":
            obj = c["object"]
            geometry = dict(obj["geometries"][0]) if obj.get("geometries") else {}
            geometry["opacity"] = obj["materials"][0].get("opacity", 1.0)
            out[c["path"]] = geometry
    return out


def _points(geometry: dict) -> np.ndarray:
    """The vertices ``(V, 3)`` of a buffer geometry (meshcat packs them as a msgpack
    extension holding float32s)."""
    array = geometry["data"]["attributes"]["position"]["array"]
    data = array.data if hasattr(array, "data") else np.asarray(array, dtype=np.float32).tobytes()
    return np.frombuffer(data, dtype=np.float32).reshape(-1, 3).astype(float)


def _transforms(commands: list[dict]) -> dict[str, np.ndarray]:
    """path -> the 4x4 transform of each ``set_transform`` (meshcat's are column-major)."""
    return {
        c["path"]: np.array(c["matrix"], dtype=float).reshape(4, 4).T
        for c in commands
        if c["type"] == "set_transform"
    }


def test_plan_reads_back_every_shape(recorded):
    *_, plan_file = recorded
    world = plan_file.world_obstacles
    assert plan_file.obstacles.shape_names == (
        "sphere", "sphere", "box", "capsule", "cylinder", "plane", "sphere",
    )  # fmt: skip
    assert world.is_floor.tolist() == [False] * 7 + [True]


def test_scene_holds_each_shape_with_its_geometry_and_rotation(recorded):
    commands, scene, _, plan_file = recorded
    obstacles = plan_file.obstacles
    objects, transforms = _objects(commands), _transforms(commands)
    root = "/meshcat/deplan/obstacles"
    # one node per obstacle (the floor is not one), each drawn twice: normal and warning
    drawn = {p.split("/")[4] for p in objects if p.startswith(root + "/")}
    assert drawn == {str(j) for j in range(len(obstacles))}
    for j in range(len(obstacles)):
        assert {p for p in objects if p.startswith(f"{root}/{j}/")} == {
            f"{root}/{j}/normal",
            f"{root}/{j}/warning",
        }
        # the node: the obstacle's centre at t = 0 and its rotation (world from local)
        placement = transforms[f"{root}/{j}"]
        np.testing.assert_allclose(placement[:3, :3], obstacles.rotations[j], atol=1e-12)
        np.testing.assert_allclose(placement[:3, 3], obstacles.centers[j], atol=1e-12)
    np.testing.assert_allclose(obstacles.rotations[BOX], R_BOX, atol=1e-12)
    np.testing.assert_allclose(obstacles.rotations[CAPSULE], R_CAPSULE, atol=1e-12)
    np.testing.assert_allclose(obstacles.rotations[PLANE][:, 2], [0.0, -1.0, 0.0])
    for name in ("normal", "warning"):
        sphere = objects[f"{root}/0/{name}"]
        assert sphere["type"] == "SphereGeometry" and sphere["radius"] == pytest.approx(0.1)
        box = objects[f"{root}/{BOX}/{name}"]
        assert box["type"] == "BoxGeometry"
        assert [box["width"], box["height"], box["depth"]] == pytest.approx([0.36, 0.16, 0.22])
        # the capsule: one mesh along its local z, the cylinder and both caps
        capsule = objects[f"{root}/{CAPSULE}/{name}"]
        assert capsule["type"] == "BufferGeometry"
        vertices = _points(capsule)
        np.testing.assert_allclose(vertices.min(axis=0), [-0.07, -0.07, -0.22], atol=1e-6)
        np.testing.assert_allclose(vertices.max(axis=0), [0.07, 0.07, 0.22], atol=1e-6)
        # the cylinder: meshcat's (along its y) turned onto the obstacle's local z
        cylinder = objects[f"{root}/{CYLINDER}/{name}"]
        assert cylinder["type"] == "CylinderGeometry"
        assert cylinder["height"] == pytest.approx(0.25)
        assert cylinder["radiusTop"] == cylinder["radiusBottom"] == pytest.approx(0.08)
        turn = transforms[f"{root}/{CYLINDER}/{name}"]
        np.testing.assert_allclose(turn, Y_TO_Z, atol=1e-12)
        np.testing.assert_allclose(turn[:3, :3] @ [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], atol=1e-12)
        # the plane: a translucent square slab on the solid side, centred near the scene
        plane = objects[f"{root}/{PLANE}/{name}"]
        assert plane["type"] == "BoxGeometry" and plane["opacity"] < 1.0
        assert [plane["width"], plane["height"], plane["depth"]] == pytest.approx(
            [PLANE_SIZE, PLANE_SIZE, PLANE_THICKNESS]
        )
        slab = transforms[f"{root}/{PLANE}/{name}"]
        assert slab[2, 3] == pytest.approx(-PLANE_THICKNESS / 2)  # below the plane, in the solid
        world_centre = obstacles.centers[PLANE] + obstacles.rotations[PLANE] @ slab[:3, 3]
        assert world_centre[1] == pytest.approx(1.2 + PLANE_THICKNESS / 2)  # at y >= 1.2
        in_plane = world_centre - scene.camera.target
        assert np.hypot(in_plane[0], in_plane[2]) < 1e-9  # the square's centre faces the scene


def test_the_floor_is_the_floor_grid_at_its_height(recorded):
    commands, scene, *_ = recorded
    assert scene.floor_height == pytest.approx(-0.02)
    floors = [c for c in commands if c["type"] == "set_object" and "floor" in c["path"]]
    assert [c["path"] for c in floors] == ["/meshcat/deplan/floor"]  # one floor, no slab
    grid = _points(floors[0]["object"]["geometries"][0])
    assert np.allclose(grid[:, 2], -0.02)


def _keys(animation: dict, path_end: str, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and values of one track."""
    keys = track_keys(animation, path_end, name)
    fps = next(a["clip"]["fps"] for a in animation["animations"] if a["path"].endswith(path_end))
    return np.array([k["time"] for k in keys]) / fps, np.array([k["value"] for k in keys])


def test_keyframed_sphere_is_animated_exactly(recorded):
    commands, _, source, plan_file = recorded
    obstacles = plan_file.obstacles
    animation = animation_of(commands)
    times, positions = _keys(animation, f"/obstacles/{KEYED}", ".position")
    assert np.all(np.diff(times) > 0)
    end = source.t[-1]
    assert times[0] == 0.0 and times[-1] == pytest.approx(end, abs=1e-9)
    # at every key (frames and key times): where the obstacle is then
    np.testing.assert_allclose(positions, obstacles.at(times)[:, KEYED], atol=1e-12)
    # at its key times within the motion: exactly its keyframe positions
    for key_t, key_center in zip(KEY_T[1:3], KEY_CENTERS[1:3]):
        (at,) = np.flatnonzero(np.abs(times - key_t) < 1e-12)
        np.testing.assert_allclose(positions[at], key_center, atol=1e-12)
    # which no frame hits: the frames are the other obstacles' keys
    frame_times, _ = _keys(animation, "/obstacles/0", ".position")
    assert np.abs(frame_times[:, None] - np.array(KEY_T[1:3])).min() > 1e-4
    assert len(times) == len(frame_times) + 2
    # and meshcat's linear interpolation between the keys is the motion, everywhere
    dense = np.linspace(0.0, end, 5001)
    shown = np.stack([np.interp(dense, times, positions[:, i]) for i in range(3)], axis=1)
    np.testing.assert_allclose(shown, obstacles.at(dense)[:, KEYED], atol=1e-12)
    # (as it is not without the keys at the key times: 1.2345 s falls between frames)
    coarse = np.stack([np.interp(dense, frame_times, positions[np.isin(times, frame_times), i])
                       for i in range(3)], axis=1)  # fmt: skip
    assert np.abs(coarse - obstacles.at(dense)[:, KEYED]).max() > 1e-4
    # the moving capsule too, and its rotation is held
    times, positions = _keys(animation, f"/obstacles/{CAPSULE}", ".position")
    np.testing.assert_allclose(positions, obstacles.at(times)[:, CAPSULE], atol=1e-12)
    _, quaternions = _keys(animation, f"/obstacles/{CAPSULE}", ".quaternion")
    assert np.ptp(quaternions, axis=0).max() < 1e-12


def test_routes_follow_the_keyframes(recorded):
    commands, _, source, plan_file = recorded
    obstacles = plan_file.obstacles
    objects = _objects(commands)
    routes = {p.rsplit("/", 1)[1] for p in objects if "/obstacle_paths/" in p}
    assert routes == {str(CAPSULE), str(KEYED)}  # the moving ones only
    line = objects[f"/meshcat/deplan/obstacle_paths/{KEYED}"]
    points = _points(line)
    expected = obstacles.at(np.array([0.0, *KEY_T[1:3], source.t[-1]]))[:, KEYED]
    np.testing.assert_allclose(points, expected, atol=1e-6)  # float32
    line = objects[f"/meshcat/deplan/obstacle_paths/{CAPSULE}"]
    points = _points(line)
    np.testing.assert_allclose(
        points, obstacles.at(np.array([0.0, source.t[-1]]))[:, CAPSULE], atol=1e-6
    )


def _coal_clearances(robot, segments, obstacles, centres) -> np.ndarray:
    """Coal's signed distance (m) between each capsule ``(A, B)`` and each obstacle."""
    import coal

    def transform(rotation, centre):
        return coal.Transform3s(np.asarray(rotation, float), np.asarray(centre, float))

    A, B = segments
    out = np.empty((len(A), len(obstacles)))
    for c, (a, b) in enumerate(zip(A, B)):
        axis = b - a
        length = float(np.linalg.norm(axis))
        link = coal.Capsule(robot.capsules[c].radius, length)
        place = transform(shapes.normal_matrix(axis / length), (a + b) / 2)
        for j in range(len(obstacles)):
            kind, dims, rot = int(obstacles.kinds[j]), obstacles.dims[j], obstacles.rotations[j]
            where = transform(rot, centres[j])
            if kind == shapes.SPHERE:
                shape = coal.Sphere(dims[0])
            elif kind == shapes.BOX:
                shape = coal.Box(*(2.0 * dims))
            elif kind == shapes.CAPSULE:
                shape = coal.Capsule(dims[0], 2.0 * dims[1])
            elif kind == shapes.CYLINDER:
                shape = coal.Cylinder(dims[0], 2.0 * dims[1])
            else:
                normal = rot[:, 2]
                shape = coal.Halfspace(normal, float(normal @ centres[j]))
                where = transform(np.eye(3), np.zeros(3))
            request, result = coal.DistanceRequest(), coal.DistanceResult()
            request.gjk_tolerance = 1e-9
            out[c, j] = coal.distance(link, place, shape, where, request, result)
    return out


def test_clearances_of_every_shape_match_coal(recorded):
    """The warning colours' clearances, and the clearance figure's, are Coal's distances."""
    _, scene, source, plan_file = recorded
    obstacles = plan_file.obstacles
    robot = source.robot()
    times = np.linspace(0.0, source.t[-1], 7)
    Q = interpolate_path(source.t, source.q, times)
    backend = make_backend("pinocchio", robot, np.zeros(0))
    A, B = backend.segments(Q[:, None, :])
    ours = scene.obstacle_clearance(Q, times)
    assert ours.shape == (len(times), len(obstacles) + 1)  # the floor's column last
    for s, time in enumerate(times):
        centres = obstacles.at(time)[0]
        coal_ = _coal_clearances(robot, (A[s, 0], B[s, 0]), obstacles, centres).min(axis=0)
        np.testing.assert_allclose(ours[s, : len(obstacles)], coal_, atol=1e-6)
    series = clearance_series(source, samples_per_step=2)
    assert series["obstacles"].shape[1] == len(obstacles)  # the floor is not measured
    assert series["labels"][BOX] == "obstacle 3 (box)"
    ours = scene.obstacle_clearance(interpolate_path(source.t, source.q, series["t"]), series["t"])
    np.testing.assert_allclose(series["obstacles"], ours[:, : len(obstacles)], atol=1e-12)


def test_warning_colour_for_every_shape(shapes_path):
    """With a margin wider than the scene every obstacle warns from the start (its warning
    shown, its normal colour hidden), the floor never; with a margin of 0 none does."""
    plan_file = deplan.read_plan(shapes_path)
    for margin, warned in ((10.0, True), (0.0, False)):
        animation = animation_of(decoded_commands(offline.plan_html(plan_file, margin=margin)))
        for j in range(len(plan_file.obstacles)):
            _, warning = _keys(animation, f"/obstacles/{j}/warning", ".visible")
            _, normal = _keys(animation, f"/obstacles/{j}/normal", ".visible")
            assert warning.tolist() == [warned, warned], j
            assert normal.tolist() == [not warned, not warned], j
        paths = {a["path"] for a in animation["animations"]}
        assert f"/meshcat/deplan/obstacles/{len(plan_file.obstacles)}" not in paths


def test_plots_run_on_every_shape(shapes_path, static_doc, tmp_path):
    assert cli.main(["plot", str(shapes_path), str(tmp_path / "figures")]) == 0
    written = sorted(p.name for p in (tmp_path / "figures").iterdir())
    assert written == sorted(
        [
            "fig5_convergence.png",
            "fig6_goal_distance.png",
            "joints.png",
            "clearance.png",
            "energy.png",
        ]
    )
    # The plan's own path check measured its two spheres (and the arm itself): the figure's
    # curves to those agree with it (sampled 20 times a step, the check 2 mm apart).
    series = clearance_series(plan_source(deplan.read_plan(shapes_path)))
    check = static_doc["collision_check"]
    lowest = min(series["obstacles"][:, :2].min(), series["self"].min())
    assert lowest == pytest.approx(check["min_clearance_m"], abs=2e-3)


W, H = 1000, 700


def test_browser_draws_the_box_and_the_capsule_where_they_are(shapes_path, tmp_path):
    """Opaque orange at the box's and the capsule's projected centres and along their long
    axes; not there once they are removed (the wall's translucent orange is elsewhere)."""
    from PIL import Image

    from deplan.viewer.screenshot import screenshot

    exe = chromium_or_skip()
    doc = json.loads(shapes_path.read_text())
    without = [o for j, o in enumerate(doc["obstacles"]) if j not in (BOX, CAPSULE)]
    pages = {"with": shapes_path, "without": _write(doc, tmp_path / "without.json", without)}

    def render(name: str) -> np.ndarray:
        html = offline.write_html(
            deplan.read_plan(pages[name]), tmp_path / f"{name}.html", autoplay=False
        )
        png = screenshot(html, tmp_path / f"{name}.png", width=W, height=H, chromium=exe)
        return np.asarray(Image.open(png).convert("RGB"))

    with ThreadPoolExecutor(max_workers=2) as pool:
        shots = dict(zip(pages, pool.map(render, pages)))
    _, scene, source = offline.record_plan(deplan.read_plan(shapes_path))
    obstacles = source.obstacles
    # the box along its long edge (local x), the capsule along its axis (local z)
    probes = {
        BOX: [obstacles.rotations[BOX][:, 0] * s * 0.14 for s in (-1, 0, 1)],
        CAPSULE: [obstacles.rotations[CAPSULE][:, 2] * s * 0.15 for s in (-1, 0, 1)],
    }
    for j, offsets in probes.items():
        for offset in offsets:
            x, y = project(scene.camera, obstacles.centers[j] + offset, W, H)
            assert share(hue_mask(shots["with"], PALETTE.obstacle), x, y, 3) > 0.8, (j, offset)
            assert share(hue_mask(shots["without"], PALETTE.obstacle), x, y, 3) < 0.2, (j, offset)
    # beyond the box's end along its long edge, and across the capsule: not them
    for j, point in (
        (BOX, obstacles.centers[BOX] + obstacles.rotations[BOX][:, 0] * 0.30),
        (CAPSULE, obstacles.centers[CAPSULE] + obstacles.rotations[CAPSULE][:, 1] * 0.16),
    ):
        x, y = project(scene.camera, point, W, H)
        assert share(hue_mask(shots["with"], PALETTE.obstacle), x, y, 2) < 0.2, j
