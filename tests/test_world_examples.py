"""The furnished examples (a UR5 on its table, a Panda reaching into a shelf) and the
``table`` / ``shelf`` scenario families: they plan, validate and render."""

from __future__ import annotations

import json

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


@pytest.mark.slow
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
    assert bool(keyed) == (scenario.name == "panda_shelf")  # only the shelf has one
    if not keyed:
        return
    forearm = keyed[0]
    assert forearm.shape == "capsule"
    keys = forearm.keyframes
    np.testing.assert_allclose(forearm.center_at(keys.t[-1] + 5.0), keys.center[-1])
    middle = (keys.t[0] + keys.t[1]) / 2
    np.testing.assert_allclose(forearm.center_at(middle), keys.center[:2].mean(axis=0))
    # the arm passes the forearm's stopping place with the safety margin
    assert plan.path_check.min_clearance >= scenario.options.cost.safety_margin / 2


def test_furnished_example_renders_its_furniture(furnished, tmp_path):
    """Every box is drawn where it is, turned as it is: obstacle colour at its centre or at
    one of its inset corners (the arm may hide some of them), on a render at t = 0."""
    from PIL import Image

    from deplan.viewer.screenshot import screenshot

    exe = chromium_or_skip()
    _, _, path = furnished
    html = offline.write_html(deplan.read_plan(path), tmp_path / "plan.html", autoplay=False)
    png = screenshot(html, tmp_path / "plan.png", width=W, height=H, chromium=exe)
    image = np.asarray(Image.open(png).convert("RGB"))
    _, scene, source = offline.record_plan(deplan.read_plan(path))
    obstacles = source.obstacles
    orange = hue_mask(image, PALETTE.obstacle)
    signs = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)], float)
    for j in np.flatnonzero(obstacles.kinds == BOX):
        half = obstacles.dims[j]
        points = [obstacles.centers[j]] + [
            obstacles.centers[j] + obstacles.rotations[j] @ (0.8 * half * s) for s in signs
        ]
        pixels = [project(scene.camera, p, W, H) for p in points]
        inside = [(x, y) for x, y in pixels if 2 <= x < W - 2 and 2 <= y < H - 2]
        assert inside, f"box {j} out of view"
        assert any(share(orange, x, y, 1) > 0.8 for x, y in inside), f"box {j} not drawn"
    # and no obstacle colour far from every obstacle: the floor's corner in front
    corner = project(scene.camera, np.array([-1.5, -1.5, 0.0]), W, H)
    if 2 <= corner[0] < W - 2 and 2 <= corner[1] < H - 2:
        assert share(orange, *corner, 2) < 0.2


@pytest.mark.parametrize("name", ["table", "shelf"])
@pytest.mark.slow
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


@pytest.mark.slow
def test_a_furnished_family_scenario_plans_and_validates(tmp_path):
    robot, backend = suites.suite_robot("arm3dof")
    fam = suites.family("table")
    scenario = fam.draw(robot, np.random.default_rng([7, 0]), PlannerOptions(backend=backend))
    plan = deplan.plan(scenario)
    assert plan.status == "reached", plan.message
    report = deplan.validate(plan.to_json(tmp_path / "plan.json"))
    assert report.valid, report.problems
