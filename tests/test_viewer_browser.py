"""The offline page rendered by headless Chromium: obstacles, robot, goal and warnings drawn
where they are (skipped without Chromium)."""

from __future__ import annotations

import colorsys
import json
import math
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from viewer_helpers import plan_path_fixture  # noqa: F401 (fixture)

import deplan
from deplan.collision.clearance import interpolate_path
from deplan.viewer import offline
from deplan.viewer.palette import PALETTE
from deplan.viewer.screenshot import find_chromium, screenshot


def _rewrite(path: Path, out: Path, **changes) -> Path:
    doc = json.loads(path.read_text())
    doc.update(changes)
    out.write_text(json.dumps(doc))
    return out


def _chromium() -> str:
    exe = find_chromium()
    if exe is None:
        pytest.skip(
            "no chromium on PATH: .ci/run installs Debian's chromium package "
            "(apt-get install -y chromium); it could not be installed here"
        )
    return exe


def _hue_mask(image: np.ndarray, rgb: tuple[float, float, float], tol_deg: float = 12.0):
    """Pixels of about the hue of ``rgb`` (any shade), saturated enough not to be grey."""
    target = colorsys.rgb_to_hsv(*rgb)[0] * 360.0
    x = image.astype(float) / 255.0
    mx, mn = x.max(axis=2), x.min(axis=2)
    chroma = mx - mn
    r, g, b = x[..., 0], x[..., 1], x[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.where(
            mx == r,
            ((g - b) / chroma) % 6,
            np.where(mx == g, (b - r) / chroma + 2, (r - g) / chroma + 4),
        )
    hue = 60.0 * np.nan_to_num(h)
    diff = np.abs((hue - target + 180.0) % 360.0 - 180.0)
    return (diff <= tol_deg) & (chroma > 0.25 * mx) & (mx > 0.15)


def _project(camera, point, width: int, height: int) -> tuple[float, float]:
    forward = camera.target - camera.position
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, camera.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    v = np.asarray(point) - camera.position
    depth = v @ forward
    scale = math.tan(math.radians(camera.fov_deg) / 2)
    return (
        (1 + (v @ right) / (depth * scale * width / height)) / 2 * width,
        (1 - (v @ up) / (depth * scale)) / 2 * height,
    )


def _share(mask: np.ndarray, x: float, y: float, r: int) -> float:
    ys, xs = np.ogrid[: mask.shape[0], : mask.shape[1]]
    disc = (xs - x) ** 2 + (ys - y) ** 2 <= r * r
    return float(mask[disc].mean())


W, H = 1000, 700


@pytest.fixture(scope="module")
def rendered(plan_path, tmp_path_factory):
    """Screenshots of the paper plan: at its start, without obstacles, at the closest
    approach and at the end of the animation."""
    from PIL import Image

    exe = _chromium()
    folder = tmp_path_factory.mktemp("shots")
    empty = _rewrite(plan_path, folder / "empty.json", obstacles=[])
    t_min = deplan.read_plan(plan_path).document["collision_check"]["time_of_min_s"]
    jobs = {
        "start": (plan_path, {"autoplay": False}),
        "empty": (empty, {"autoplay": False}),
        "end": (plan_path, {"at_time": float(deplan.read_plan(plan_path).t[-1])}),
        "closest": (plan_path, {"at_time": t_min}),
    }
    shots, cameras = {}, {}

    def render(name: str) -> Path:
        source, options = jobs[name]
        html = offline.write_html(deplan.read_plan(source), folder / f"{name}.html", **options)
        return screenshot(html, folder / f"{name}.png", width=W, height=H, chromium=exe)

    with ThreadPoolExecutor(max_workers=2) as pool:  # chromium runs in child processes
        pngs = dict(zip(jobs, pool.map(render, jobs)))
    for name, png in pngs.items():
        shots[name] = np.asarray(Image.open(png).convert("RGB"))
        cameras[name] = offline.record_plan(deplan.read_plan(jobs[name][0]))[1].camera
    _, scene, source = offline.record_plan(deplan.read_plan(plan_path))
    return shots, cameras, scene, source


def test_browser_draws_obstacles_and_robot_where_they_are(rendered):
    shots, _, scene, source = rendered
    image = shots["start"]
    assert image.shape == (H, W, 3)
    orange = _hue_mask(image, PALETTE.obstacle)
    blue = _hue_mask(image, PALETTE.robot)
    for centre, radius in zip(source.obstacles.at(0.0)[0], source.obstacles.radii):
        x, y = _project(scene.camera, centre, W, H)
        r_px = abs(_project(scene.camera, centre + radius * 0.5 * np.array([0, 0, 1]), W, H)[1] - y)
        assert _share(orange, x, y, max(3, int(r_px))) > 0.8, f"no obstacle at {x:.0f},{y:.0f}"
    column = np.array([0.0, 0.0, 0.45])  # the paper arm's column at the start
    x, y = _project(scene.camera, column, W, H)
    assert _share(blue, x, y, 4) > 0.8, f"no robot at {x:.0f},{y:.0f}"
    goal_x, goal_y = _project(scene.camera, source.goal, W, H)
    assert _share(_hue_mask(image, PALETTE.goal), goal_x, goal_y, 3) > 0.5


def test_browser_scene_without_obstacles_differs(rendered):
    shots, cameras, scene, source = rendered
    orange_with = _hue_mask(shots["start"], PALETTE.obstacle)
    orange_without = _hue_mask(shots["empty"], PALETTE.obstacle)
    assert orange_with.mean() > 0.01
    assert orange_without.mean() < 0.001
    x, y = _project(cameras["empty"], np.array([0.0, 0.0, 0.45]), W, H)
    assert _share(_hue_mask(shots["empty"], PALETTE.robot), x, y, 4) > 0.8
    assert np.abs(shots["start"].astype(int) - shots["empty"].astype(int)).sum() > 0


def test_browser_animation_ends_at_the_goal(rendered):
    """At the end of the animation the arm is at the goal and the obstacles have moved on.

    (Seeking, as meshcat's time slider does: a page that plays by itself keeps headless
    Chromium rendering, and its virtual clock then sometimes stalls.)
    """
    shots, _, scene, source = rendered
    image = shots["end"]
    end = source.t[-1]
    orange = _hue_mask(image, PALETTE.obstacle)
    red = _hue_mask(image, PALETTE.warning)
    close = scene.obstacle_clearance(source.q[-1:], np.array([end]))[0] < source.margin
    for j, centre in enumerate(source.obstacles.at(end)[0]):
        x, y = _project(scene.camera, centre, W, H)
        mask = red if close[j] else orange
        assert _share(mask, x, y, 4) > 0.8, f"obstacle {j} not at its final place"
    # The end effector sits at the goal: robot colour right next to the green marker.
    tip = source.ee()[-1]
    link = scene._robot_placements(source.q[-1])[2][:3, 3]  # last link's centre
    near_tip = tip + 0.1 * (link - tip) / np.linalg.norm(link - tip)
    x, y = _project(scene.camera, near_tip, W, H)
    assert _share(_hue_mask(image, PALETTE.robot), x, y, 3) > 0.5
    start_x, start_y = _project(scene.camera, source.ee()[0], W, H)
    assert _share(_hue_mask(image, PALETTE.robot), start_x, start_y, 3) < 0.5


def test_browser_shows_the_warning_colour_within_the_margin(rendered):
    """Paused at the closest approach, the obstacle the arm skims is drawn in warning red."""
    shots, _, scene, source = rendered
    image = shots["closest"]
    t_min = source.document["collision_check"]["time_of_min_s"]
    q = interpolate_path(source.t, source.q, np.array([t_min]))
    within = scene.obstacle_clearance(q, np.array([t_min]))[0] < source.margin
    assert within.any()
    red = _hue_mask(image, PALETTE.warning)
    orange = _hue_mask(image, PALETTE.obstacle)
    for j, centre in enumerate(source.obstacles.at(t_min)[0]):
        x, y = _project(scene.camera, centre, W, H)
        assert _share(red if within[j] else orange, x, y, 4) > 0.8, f"obstacle {j}"
    assert _hue_mask(shots["start"], PALETTE.warning).mean() < 0.001  # none at the start
