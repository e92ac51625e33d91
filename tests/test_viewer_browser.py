"""The offline page rendered by headless Chromium: obstacles, robot, goal and warnings drawn
where they are (skipped without Chromium)."""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from viewer_helpers import chromium_or_skip, hue_mask, plan_path_fixture, project, share  # noqa: F401

import deplan
from deplan.collision.clearance import interpolate_path
from deplan.viewer import offline
from deplan.viewer.palette import PALETTE
from deplan.viewer.screenshot import screenshot


def _rewrite(path: Path, out: Path, **changes) -> Path:
    doc = json.loads(path.read_text())
    doc.update(changes)
    out.write_text(json.dumps(doc))
    return out


W, H = 1000, 700


@pytest.fixture(scope="module")
def rendered(plan_path, tmp_path_factory):
    """Screenshots of the paper plan: at its start, without obstacles, at the closest
    approach and at the end of the animation."""
    from PIL import Image

    exe = chromium_or_skip()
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
    orange = hue_mask(image, PALETTE.obstacle)
    blue = hue_mask(image, PALETTE.robot)
    for centre, radius in zip(source.obstacles.at(0.0)[0], source.obstacles.radii):
        x, y = project(scene.camera, centre, W, H)
        r_px = abs(project(scene.camera, centre + radius * 0.5 * np.array([0, 0, 1]), W, H)[1] - y)
        assert share(orange, x, y, max(3, int(r_px))) > 0.8, f"no obstacle at {x:.0f},{y:.0f}"
    column = np.array([0.0, 0.0, 0.45])  # the paper arm's column at the start
    x, y = project(scene.camera, column, W, H)
    assert share(blue, x, y, 4) > 0.8, f"no robot at {x:.0f},{y:.0f}"
    goal_x, goal_y = project(scene.camera, source.goal, W, H)
    assert share(hue_mask(image, PALETTE.goal), goal_x, goal_y, 3) > 0.5


def test_browser_scene_without_obstacles_differs(rendered):
    shots, cameras, scene, source = rendered
    orange_with = hue_mask(shots["start"], PALETTE.obstacle)
    orange_without = hue_mask(shots["empty"], PALETTE.obstacle)
    assert orange_with.mean() > 0.01
    assert orange_without.mean() < 0.001
    x, y = project(cameras["empty"], np.array([0.0, 0.0, 0.45]), W, H)
    assert share(hue_mask(shots["empty"], PALETTE.robot), x, y, 4) > 0.8
    assert np.abs(shots["start"].astype(int) - shots["empty"].astype(int)).sum() > 0


def test_browser_animation_ends_at_the_goal(rendered):
    """At the end of the animation the arm is at the goal and the obstacles have moved on.

    (Seeking, as meshcat's time slider does: a page that plays by itself keeps headless
    Chromium rendering, and its virtual clock then sometimes stalls.)
    """
    shots, _, scene, source = rendered
    image = shots["end"]
    end = source.t[-1]
    orange = hue_mask(image, PALETTE.obstacle)
    red = hue_mask(image, PALETTE.warning)
    # what may stand in front of an obstacle: the arm, the goal marker, the path line
    front = hue_mask(image, PALETTE.robot) | hue_mask(image, PALETTE.path)
    front |= hue_mask(image, PALETTE.goal)
    close = scene.obstacle_clearance(source.q[-1:], np.array([end]))[0] < source.margin
    for j, centre in enumerate(source.obstacles.at(end)[0]):
        x, y = project(scene.camera, centre, W, H)
        mask = red if close[j] else orange
        assert share(mask, x, y, 4) > 0.5, f"obstacle {j} not at its final place"
        assert share(mask | front, x, y, 4) > 0.8, f"obstacle {j} not at its final place"
    # The end effector sits at the goal: robot colour right next to the green marker.
    tip = source.ee()[-1]
    link = scene._robot_placements(source.q[-1])[2][:3, 3]  # last link's centre
    near_tip = tip + 0.1 * (link - tip) / np.linalg.norm(link - tip)
    x, y = project(scene.camera, near_tip, W, H)
    assert share(hue_mask(image, PALETTE.robot), x, y, 3) > 0.5
    start_x, start_y = project(scene.camera, source.ee()[0], W, H)
    assert share(hue_mask(image, PALETTE.robot), start_x, start_y, 3) < 0.5


def test_browser_shows_the_warning_colour_within_the_margin(rendered):
    """Paused at the closest approach, the obstacle the arm skims is drawn in warning red."""
    shots, _, scene, source = rendered
    image = shots["closest"]
    t_min = source.document["collision_check"]["time_of_min_s"]
    q = interpolate_path(source.t, source.q, np.array([t_min]))
    within = scene.obstacle_clearance(q, np.array([t_min]))[0] < source.margin
    assert within.any()
    red = hue_mask(image, PALETTE.warning)
    orange = hue_mask(image, PALETTE.obstacle)
    for j, centre in enumerate(source.obstacles.at(t_min)[0]):
        x, y = project(scene.camera, centre, W, H)
        assert share(red if within[j] else orange, x, y, 4) > 0.8, f"obstacle {j}"
    assert hue_mask(shots["start"], PALETTE.warning).mean() < 0.001  # none at the start
