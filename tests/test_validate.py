"""The independent validator: continuous collisions, limits, goal."""

from __future__ import annotations

import json

import numpy as np
import pytest

from deplan.io.plan_file import read_plan, write_plan_json
from deplan.validate import validate_plan


@pytest.fixture
def paper_doc(paper_plan, tmp_path):
    return json.loads(write_plan_json(paper_plan, tmp_path / "plan.json").read_text())


def write(doc, tmp_path, name="edited.json"):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return read_plan(path)


def sweep_doc(doc, obstacle_centre, radius):
    """Two waypoints: the horizontal arm yaws from -0.5 to +0.5 rad in 1 s past a sphere."""
    doc = dict(doc)
    doc.pop("trajectory", None)  # hand-made waypoints: checked joints-linear between them
    doc.pop("metrics", None)  # the plan's energies were of its own waypoints
    q0, q1 = [-0.5, np.pi / 2, 0.0], [0.5, np.pi / 2, 0.0]
    doc.update(
        dt=1.0,
        t=[0.0, 1.0],
        q=[q0, q1],
        start=q0,
        goal_tolerance=10.0,
        obstacles=[{"center": obstacle_centre, "radius": radius, "velocity": [0.0, 0.0, 0.0]}],
    )
    return doc


def test_a_plan_stating_a_wrong_energy_is_invalid(paper_doc, tmp_path):
    doc = json.loads(json.dumps(paper_doc))
    doc["metrics"]["energy_electrical_J"] *= 0.9
    report = validate_plan(write(doc, tmp_path))
    assert not report.valid and not report.checks["energy"]
    assert "energy_electrical_J" in report.problems[0]


def test_a_real_plan_is_valid(paper_plan, paper_doc, tmp_path):
    report = validate_plan(write(paper_doc, tmp_path))
    assert report.valid, report.problems
    assert all(report.checks.values())
    # the planner's own check sampled every 2 mm; this one every 5 mm of motion
    assert report.min_clearance_m == pytest.approx(paper_plan.path_check.min_clearance, abs=5e-3)
    assert report.metrics.energy.energy > 0
    assert report.metrics.goal_error_m == pytest.approx(paper_plan.goal_error, abs=1e-9)


def test_collision_between_waypoints_is_found(paper_doc, tmp_path):
    plan = write(sweep_doc(paper_doc, [0.0, 0.6, 0.66], 0.05), tmp_path)
    robot = plan.load_robot()
    from deplan.backends import make_backend

    backend = make_backend("pinocchio", robot, plan.obstacles.radii)
    at_waypoints = backend.min_clearance(plan.q[:, None], plan.obstacles.at(plan.t))
    assert np.all(at_waypoints > 0.1), "a waypoint-only check sees nothing"
    report = validate_plan(plan)
    assert not report.valid and not report.checks["collision_free"]
    assert len(report.collisions) == 1
    hit = report.collisions[0]
    assert 0.3 < hit.start_s < 0.5 < hit.end_s < 0.7
    assert any("obstacle 1" in pair for pair in hit.pairs)
    assert report.min_clearance_m < 0


def test_a_graze_passes(paper_doc, tmp_path):
    # the upper arm passes 5 mm from the sphere: inside the planner's margin, yet no collision
    plan = write(sweep_doc(paper_doc, [0.0, 0.3, 0.66 + 0.115], 0.05), tmp_path)
    report = validate_plan(plan)
    assert report.valid, report.problems
    assert report.min_clearance_m == pytest.approx(0.005, abs=1e-3)
    assert report.min_clearance_time_s == pytest.approx(0.5, abs=0.02)


def test_self_collision_is_found(paper_doc, tmp_path):
    doc = dict(paper_doc)
    folded = [0.0, np.radians(110), np.radians(135)]
    doc.update(
        dt=1.0,
        t=[0.0, 1.0],
        q=[[0.0, np.radians(110), np.radians(80)], folded],
        start=[0.0, np.radians(110), np.radians(80)],
        obstacles=[],
        goal_tolerance=10.0,
    )
    doc.pop("trajectory", None)  # hand-made waypoints: checked joints-linear between them
    doc.pop("metrics", None)  # the plan's energies were of its own waypoints
    report = validate_plan(write(doc, tmp_path))
    assert not report.checks["collision_free"]
    assert "(self)" in report.collisions[0].pairs[0]


def test_limit_velocity_start_and_goal_problems(paper_doc, tmp_path):
    doc = dict(paper_doc)
    q = [row[:] for row in doc["q"]]
    q[3][0] = 3.0  # beyond +160 degrees, and a jump
    doc.update(q=q, start=[0.0, 0.0, 0.0], goal=[0.0, 0.0, 2.0])
    report = validate_plan(write(doc, tmp_path))
    assert not report.valid
    text = " ".join(report.problems)
    assert "not the start" in text
    assert "waypoint 3: joint 'joint1' = 3.000000 rad is outside" in text
    assert "rad/s, above its limit" in text
    assert "exceeds the tolerance" in text
