"""The UR5's viewer page draws every part of every link: its dark joint housings included.

meshcat 0.3.2 skipped the housings (a mesh of two materials merged with the blue cap's
mesh of the same file), so the caps floated.  Checked on the messages the page embeds,
and on a headless Chromium screenshot: where the UR5's meshes, rasterised here, put a
housing in front, the page must be dark grey (skipped without Chromium).
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import umsgpack
from viewer_helpers import (
    chromium_or_skip,
    drawn_by_meshcat,
    materials_of,
    mesh_triangles,
    project_points,
    robot_plan_document,
)

import deplan
from deplan.robot.loading import load_known
from deplan.viewer import offline
from deplan.viewer.screenshot import screenshot

pytest.importorskip("collada")  # pycollada (a trimesh dependency): an independent reader
# pycollada builds numpy.matrix objects, which numpy deprecates: not ours.
pytestmark = pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")

W, H = 1000, 700
#: The arm's pose (deg), examples/ur5.toml's start: housings of four links in sight.
POSE_DEG = [0.0, -90.0, 90.0, -90.0, -90.0, 0.0]
#: The UR5 meshes whose housing shares a mesh with a disc, in a file with other meshes.
HOUSINGS = ("shoulder.dae", "upperarm.dae", "wrist1.dae", "wrist2.dae")


@pytest.fixture(scope="module")
def ur5_plan(tmp_path_factory) -> Path:
    """A plan file of the UR5 holding still at :data:`POSE_DEG`, with no obstacles."""
    _, robot = load_known("ur5")
    q = np.radians(POSE_DEG).tolist()
    doc = robot_plan_document(robot, [q, q], [0.0, -0.5, 0.1])
    path = tmp_path_factory.mktemp("ur5") / "ur5.json"
    path.write_text(json.dumps(doc))
    return path


def test_every_material_of_every_ur5_link_is_sent_drawable(ur5_plan):
    """Per link, the .dae texts sent draw each primitive's material of its mesh file once."""
    window, scene, _ = offline.record_plan(deplan.read_plan(ur5_plan), autoplay=False)
    meshes = [
        (m["path"], m["object"]["object"]["data"])
        for m in map(umsgpack.unpackb, window.commands())
        if m["type"] == "set_object" and m["object"]["object"].get("type") == "_meshfile_object"
    ]
    objects = scene.geometry.geometryObjects
    assert len(objects) == 7 and not scene.shows_capsules
    for obj, node in zip(objects, scene._nodes):
        sent = [text for path, text in meshes if (path + "/").startswith(f"/meshcat/{node}/")]
        assert sent, f"nothing sent for {obj.name}"
        drawn = sum((drawn_by_meshcat(text) for text in sent), Counter())
        assert drawn == materials_of(obj.meshPath), f"{obj.name} ({Path(obj.meshPath).name})"


def _front_triangles(points: np.ndarray, tri: np.ndarray, inv_depth: np.ndarray) -> np.ndarray:
    """Index of the nearest triangle covering each pixel point ``(Q, 2)``, or -1.

    ``tri`` ``(T, 3, 2)``: the triangles in pixels; ``inv_depth`` ``(T, 3)``: one over the
    depth of their corners, which is linear across a projected triangle.
    """
    lo, hi = tri.min(axis=1), tri.max(axis=1)
    out = np.full(len(points), -1)
    for s in range(0, len(points), 64):
        p = points[s : s + 64]
        box = (p[:, None] >= lo[None]).all(axis=2) & (p[:, None] <= hi[None]).all(axis=2)
        qi, ti = np.nonzero(box)
        a, e1, e2 = tri[ti, 0], tri[ti, 1] - tri[ti, 0], tri[ti, 2] - tri[ti, 0]
        d = p[qi] - a
        den = e1[:, 0] * e2[:, 1] - e2[:, 0] * e1[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            l1 = (d[:, 0] * e2[:, 1] - e2[:, 0] * d[:, 1]) / den
            l2 = (e1[:, 0] * d[:, 1] - d[:, 0] * e1[:, 1]) / den
        ok = (l1 >= 0) & (l2 >= 0) & (l1 + l2 <= 1) & (den != 0)
        w = (1 - l1 - l2) * inv_depth[ti, 0] + l1 * inv_depth[ti, 1] + l2 * inv_depth[ti, 2]
        qi, ti, w = qi[ok], ti[ok], w[ok]
        if len(qi):
            order = np.lexsort((-w, qi))  # per pixel, the nearest (largest 1/depth) first
            qi, ti = qi[order], ti[order]
            first = np.r_[True, qi[1:] != qi[:-1]]
            out[s + qi[first]] = ti[first]
    return out


def _robot_triangles(scene, q: np.ndarray):
    """The robot's visible (camera-facing) triangles in pixels ``(T, 3, 2)``, one over their
    corners' depths ``(T, 3)``, the mesh file of each and whether its material is dark."""
    tris, files, dark = [], [], []
    for obj, T in zip(scene.geometry.geometryObjects, scene._robot_placements(q)):
        local, colors = mesh_triangles(obj.meshPath)
        M = T @ np.diag([*obj.meshScale, 1.0])
        tris.append(local @ M[:3, :3].T + M[:3, 3])
        files += [Path(obj.meshPath).name] * len(local)
        dark.append(colors.max(axis=1) < 0.2)
    projected = project_points(scene.camera, np.concatenate(tris), W, H)
    xy, depth = projected[..., :2], projected[..., 2]
    e1, e2 = xy[:, 1] - xy[:, 0], xy[:, 2] - xy[:, 0]
    front = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] < 0  # counter-clockwise, y up
    return xy[front], 1.0 / depth[front], np.array(files)[front], np.concatenate(dark)[front]


def test_browser_draws_the_ur5_joint_housings(ur5_plan, tmp_path):
    """Pixels well inside a housing of the shoulder, upper arm and wrists, where no other
    part is in front, are dark grey in the page (they showed what lies behind)."""
    from PIL import Image

    exe = chromium_or_skip()
    plan = deplan.read_plan(ur5_plan)
    html = offline.write_html(plan, tmp_path / "ur5.html", autoplay=False)
    png = screenshot(html, tmp_path / "ur5.png", width=W, height=H, chromium=exe)
    image = np.asarray(Image.open(png).convert("RGB")).astype(float) / 255.0
    _, scene, source = offline.record_plan(plan, autoplay=False)
    xy, inv_depth, files, dark = _robot_triangles(scene, source.q[0])
    housing = dark & np.isin(files, HOUSINGS)
    centres = np.unique(np.floor(xy[housing].mean(axis=1)).astype(int), axis=0)
    centres = centres[(centres >= 4).all(axis=1) & (centres < [W - 4, H - 4]).all(axis=1)]
    centres = centres[:: max(1, len(centres) // 400)]
    offsets = np.array([[0, 0], [-3, -3], [3, -3], [-3, 3], [3, 3]])
    queries = (centres[:, None] + offsets[None]).reshape(-1, 2) + 0.5  # pixel centres
    hit = _front_triangles(queries, xy, inv_depth).reshape(len(centres), len(offsets))
    on_housing = (hit >= 0) & housing[hit]
    # points whose pixel and four neighbours 3 px away all show the same housing
    same = (files[hit] == files[hit[:, :1]]).all(axis=1)
    inside = on_housing.all(axis=1) & same
    pixel = image[centres[inside, 1], centres[inside, 0]]
    grey_dark = (pixel.max(axis=1) < 0.23) & (np.ptp(pixel, axis=1) < 0.06)
    seen = files[hit[inside, 0]]
    checked = {name: int((seen == name).sum()) for name in HOUSINGS}
    assert sum(n >= 15 for n in checked.values()) >= 3, checked
    for name in HOUSINGS:
        if checked[name] >= 15:
            share = float(grey_dark[seen == name].mean())
            assert share > 0.9, f"{name}: {share:.0%} of {checked[name]} housing pixels dark"
