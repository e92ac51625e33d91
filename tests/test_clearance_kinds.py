"""One clearance, everywhere the same: the planner's and the validator's obstacle, floor and
self clearances (``deplan.world.clearance_kinds``) agree on the UR5 examples, and every output
names them the same way."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

import deplan
from deplan.validate import validate

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: the validator samples every 5 mm of motion, the planner every 2 mm: a sampled minimum
#: is within the coarser spacing of the true one, so the two agree within it
TOLERANCE = 0.005  # m


@pytest.fixture(scope="module", params=["ur5.toml", "ur5_table.toml"])
def ur5_plan(request):
    scenario = deplan.load_scenario(EXAMPLES / request.param)
    return deplan.plan(scenario.with_options(method="greedy", max_steps=3))


def test_planner_and_validator_clearances_agree_on_ur5(ur5_plan):
    """The same motion (the waypoints, joints linear between them) measured by the planner
    and by the validator gives the same three clearances; the floor's figure leaves the
    upper arm's resting end out in both (before, the validator said 1.5 mm)."""
    check = ur5_plan.path_check
    linear = dataclasses.replace(ur5_plan, trajectory=None, time_scale=1.0, motion_check=None)
    report = validate(linear)
    assert ur5_plan.floor_resting_ends  # the UR5's upper arm rests on its shoulder axis
    for kind, mine, theirs in (
        ("obstacle", check.obstacle_clearance, report.obstacle_clearance_m),
        ("floor", check.floor_clearance, report.floor_clearance_m),
        ("self", check.self_clearance, report.self_clearance_m),
    ):
        assert math.isfinite(mine) and math.isfinite(theirs), kind
        assert abs(mine - theirs) <= TOLERANCE, (kind, mine, theirs)
    assert report.floor_clearance_m > 0.1
    assert "resting_ends" in report.checks and report.checks["resting_ends"]
    least = min(check.obstacle_clearance, check.floor_clearance, check.self_clearance)
    assert check.min_clearance == pytest.approx(least, abs=1e-12)
    assert report.min_clearance_m == pytest.approx(
        min(report.obstacle_clearance_m, report.floor_clearance_m, report.self_clearance_m)
    )


def test_a_false_resting_end_is_a_problem(ur5_plan, tmp_path):
    """A plan that claims a capsule end rests when it can reach the floor is refused, and
    that capsule is measured whole."""
    path = ur5_plan.to_json(tmp_path / "plan.json")
    doc = json.loads(path.read_text())
    floor = next(o for o in doc["obstacles"] if o.get("floor"))
    names = [c["frame"] for c in doc["capsules"]]
    forearm = next(i for i, n in enumerate(names) if "forearm" in n)
    floor["resting_ends"].append([forearm, "b"])
    path.write_text(json.dumps(doc))
    report = validate(path)
    assert report.checks["resting_ends"] is False
    assert any("resting_ends lists end b" in p for p in report.problems)


def test_outputs_name_the_clearances_the_same(ur5_plan, tmp_path):
    """The plan file's checks, the plan's message and the JSON keys use the same names."""
    doc = json.loads(ur5_plan.to_json(tmp_path / "plan.json").read_text())
    block = doc["collision_check"]
    check = ur5_plan.path_check
    assert block["obstacle_clearance_m"] == pytest.approx(check.obstacle_clearance)
    assert block["floor_clearance_m"] == pytest.approx(check.floor_clearance)
    assert block["self_clearance_m"] == pytest.approx(check.self_clearance)
    text = check.describe()
    assert text.startswith("obstacle clearance ") and ", floor clearance " in text
    assert np.isclose(float(text.split()[2]), check.obstacle_clearance * 1000, atol=0.06)
