"""The furnished examples (a UR5 on its table, a Panda reaching into a shelf) and the
``table`` / ``shelf`` scenario families: they plan, validate and render."""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from viewer_helpers import chromium_or_skip, hue_mask, project, share

import deplan
from conftest import EXAMPLES
from deplan import cli
from deplan.bench import suites
from deplan.config.planner_options import PlannerOptions
from deplan.viewer import offline
from deplan.viewer.palette import PALETTE
from deplan.world.shapes import BOX, CAPSULE

W, H = 1000, 700


@pytest.fixture(scope="module", params=["ur5_table.toml", "panda_shelf.toml"])
def furnished(request, tmp_path_factory):
    """``(scenario, plan, plan file)`` of a furnished example, default method."""
    scenario = deplan.load_scenario(EXAMPLES / request.param)
    plan = deplan.plan(scenario)
    path = plan.to_json(tmp_path_factory.mktemp("furnished") / "plan.json")
    return scenario, plan, path


def test_furnished_examples_reach_and_validate(furnished):
    scenario, plan, path = furnished
    assert scenario.world.floor
    kinds = scenario.obstacle_set.kinds
    assert (kinds == BOX).sum() >= 3
    assert plan.status == "reached", plan.message
    report = deplan.validate(path)
    assert report.valid, report.problems
    assert report.checks["collision_free"]
    assert all(not value > 1.0 for value in report.peak_fractions.values())
    doc = json.loads(path.read_text())
    assert doc["format"] == "deplan.plan/2"
    shapes = [o["shape"] for o in doc["obstacles"]]
    assert "box" in shapes and shapes[-1] == "plane" and doc["obstacles"][-1]["floor"]


def test_panda_shelf_forearm_follows_its_keyframes(furnished):
    scenario, plan, _ = furnished
    keyed = [o for o in scenario.obstacles if o.keyframes is not None]
    if not keyed:
        pytest.skip("this example has no keyframed obstacle")
    forearm = keyed[0]
    assert forearm.shape == "capsule"
    keys = forearm.keyframes
    np.testing.assert_allclose(forearm.center_at(keys.t[-1] + 5.0), keys.center[-1])
    middle = (keys.t[0] + keys.t[1]) / 2
    np.testing.assert_allclose(forearm.center_at(middle), keys.center[:2].mean(axis=0))
    # the arm passes the forearm's stopping place with the safety margin
    assert plan.path_check.min_clearance >= scenario.options.cost.safety_margin / 2


def test_furnished_example_renders_its_furniture(furnished, tmp_path):
    """Obstacle colour (or the arm, or the path, in front of it) at every static box's
    projected centre at t = 0, and none once the boxes are removed."""
    from PIL import Image

    from deplan.viewer.screenshot import screenshot

    exe = chromium_or_skip()
    _, _, path = furnished
    doc = json.loads(path.read_text())
    bare = dict(doc, obstacles=[o for o in doc["obstacles"] if o["shape"] != "box"])
    (tmp_path / "bare.json").write_text(json.dumps(bare))
    pages = {"with": path, "without": tmp_path / "bare.json"}

    def render(name: str) -> np.ndarray:
        html = offline.write_html(
            deplan.read_plan(pages[name]), tmp_path / f"{name}.html", autoplay=False
        )
        png = screenshot(html, tmp_path / f"{name}.png", width=W, height=H, chromium=exe)
        return np.asarray(Image.open(png).convert("RGB"))

    with ThreadPoolExecutor(max_workers=2) as pool:
        shots = dict(zip(pages, pool.map(render, pages)))
    _, scene, source = offline.record_plan(deplan.read_plan(path))
    obstacles = source.obstacles
    orange = hue_mask(shots["with"], PALETTE.obstacle)
    front = hue_mask(shots["with"], PALETTE.robot) | hue_mask(shots["with"], PALETTE.path)
    seen = 0
    for j in np.flatnonzero(obstacles.kinds == BOX):
        x, y = project(scene.camera, obstacles.centers[j], W, H)
        if not (0 <= x < W and 0 <= y < H):
            continue
        assert share(orange | front, x, y, 2) > 0.8, f"box {j} not drawn"
        seen += share(orange, x, y, 2) > 0.5
        assert share(hue_mask(shots["without"], PALETTE.obstacle), x, y, 2) < 0.5
    assert seen >= 2


@pytest.mark.parametrize("name", ["table", "shelf"])
def test_furnished_families_generate_valid_scenarios(name, tmp_path):
    """``deplan bench generate --families table,shelf``: floor, boxes and moving shapes;
    the scenario file reads back to the same obstacles."""
    code = cli.main(
        ["bench", "generate", str(tmp_path), "--robots", "ur5,arm3dof", "--families", name,
         "--count", "2", "--seed", "3"]
    )
    assert code == 0
    files = sorted(tmp_path.glob("*.toml"))
    assert len(files) == 4
    for path in files:
        scenario = deplan.load_scenario(path)
        kinds = scenario.obstacle_set.kinds
        assert scenario.world.floor
        assert (kinds == BOX).sum() >= 3 and (kinds == CAPSULE).sum() >= 1
        assert scenario.obstacle_set.max_speed > 0.0
        goal_z = scenario.goal[2]
        assert goal_z > scenario.world.floor_height + 0.05


def test_a_furnished_family_scenario_plans_and_validates(tmp_path):
    robot, backend = suites.suite_robot("arm3dof")
    fam = suites.family("table")
    scenario = fam.draw(robot, np.random.default_rng([7, 0]), PlannerOptions(backend=backend))
    plan = deplan.plan(scenario)
    assert plan.status == "reached", plan.message
    report = deplan.validate(plan.to_json(tmp_path / "plan.json"))
    assert report.valid, report.problems
