"""How far a motion goes: end-effector path length and joint travel in the metrics, the
summary and --json; ``[planner] max_joint_travel`` bounds it (a whole-path constraint and a
final check); the short-homotopy rule prefers the straight motion when energies are close."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import deplan
from deplan.cli import main
from deplan.config.scenario_writer import write_scenario
from deplan.motion.metrics import end_effector_path, joint_travel, motion_metrics
from deplan.planning.homotopy import SHORT_TRAVEL_SHARE, shorter_rival
from deplan.planning.run import scenario_backend
from deplan.planning.whole_path import CUBIC_STRETCHES, PathProblem

# the paper arm by name, no obstacles, small budgets: a plan takes seconds
OPEN = {
    "robot": {"name": "arm3dof"},
    "start": {"q_deg": [-60.0, 30.0, 60.0]},
    "goal": {"position": [0.55, 0.35, 0.95]},
    "planner": {
        "seed": 2,
        "max_steps": 200,
        "de": {"population": 12, "generations": 15},
        "path": {"population": 16, "generations": 15, "restarts": 0},
    },
}
# the case, comparable: a UR5 reaching 0.48 m tool down past a box while a ball
# rolls across (the long way round swung the shoulder pan 156 deg, wrist 1 -251 deg)
SWING = {
    "robot": {"name": "ur5"},
    "start": {"q_deg": [0.0, -90.0, 90.0, -90.0, -90.0, 0.0]},
    "goal": {"position": [0.25, 0.48, 0.25], "rpy_deg": [180.0, 0.0, 0.0]},
    "obstacle": [
        {"shape": "box", "center": [0.42, 0.32, 0.12], "size": [0.12, 0.12, 0.24]},
        {"center": [0.45, 0.45, 0.40], "velocity": [-0.25, 0.0, 0.0], "radius": 0.08},
    ],
    "planner": {"seed": 1, "max_joint_travel": 3.0},
}


@pytest.fixture(scope="module")
def open_scenario():
    return deplan.Scenario.from_dict(OPEN)


def test_metrics_report_each_joints_travel_and_the_highest_point(open_scenario):
    robot = open_scenario.robot
    Q = np.array([[0.0, 0.2, 0.4], [0.3, 0.1, 0.4], [-0.2, 0.1, 0.9]])
    m = motion_metrics(robot.model, robot.ee_frame_id, Q, 0.1, open_scenario.goal)
    np.testing.assert_allclose(m.joint_travel_rad, [0.8, 0.1, 0.5])
    assert m.joint_travel_total_rad == pytest.approx(1.4)
    np.testing.assert_allclose(joint_travel(Q), [0.8, 0.1, 0.5])
    d = m.as_dict()
    assert d["joint_travel_total_rad"] == pytest.approx(1.4)
    assert d["joint_travel_rad"] == pytest.approx([0.8, 0.1, 0.5])
    heights = end_effector_path(robot.model, robot.ee_frame_id, Q)[:, 2]
    assert d["ee_max_height_m"] == pytest.approx(heights.max())
    assert m.ee_path_length_m > 0


def test_the_whole_path_search_counts_travel_beyond_the_bound_as_a_violation():
    scenario = deplan.Scenario.from_dict(SWING)
    backend = scenario_backend(scenario)
    problem = PathProblem.for_scenario(scenario, backend, scenario.start, 0)
    assert problem.max_joint_travel == 3.0
    end = scenario.start.copy()
    end[0] += math.radians(156.0)  # the long way round of the issue
    end[3] -= math.radians(251.0) / 2
    x = problem.encode(problem.line_knots(end), 0.5)
    bounded = problem.decode(x)
    problem.max_joint_travel = None
    free = problem.decode(x)
    travel = float(np.abs(np.diff(free.q, axis=0)).sum())
    assert travel > 3.0
    # the excess over the bound, relative to it, is added to whatever else it violates
    assert bounded.violation == pytest.approx(free.violation + (travel - 3.0) / 3.0, rel=1e-9)


def test_a_plan_keeps_within_max_joint_travel(open_scenario):
    free = deplan.plan(open_scenario)
    assert free.reached
    bound = 0.9 * free.metrics.joint_travel_total_rad
    bounded = deplan.plan(open_scenario.with_options(max_joint_travel=bound))
    if bounded.reached:
        assert bounded.metrics.joint_travel_total_rad <= bound + 1e-9
    else:
        assert "max_joint_travel" in bounded.message or "no valid motion" in bounded.message
    # a bound no motion can keep: the final check refuses the greedy plan, saying why
    tight = deplan.plan(open_scenario.with_options(method="greedy", max_joint_travel=0.05))
    assert tight.status == "not_reached"
    assert "more than max_joint_travel = 0.05 rad" in tight.message


def test_the_short_homotopy_rule_prefers_the_straight_motion(open_scenario):
    backend = scenario_backend(open_scenario)
    problem = PathProblem.for_scenario(open_scenario, backend, open_scenario.start, 0)
    problem.seeds(np.random.default_rng(0), None)
    end = problem.branches[0]
    detour = problem.decode(
        problem.encode(problem.line_knots(end, problem.q0 + [2.0, -0.6, 0.0]), 0.3), 40
    )
    straight = problem.decode(problem.encode(problem.cubic_knots(end), 0.25), 40)
    assert detour.feasible and straight.feasible
    travel = lambda d: float(np.abs(np.diff(d.q, axis=0)).sum())  # noqa: E731
    assert travel(straight) < SHORT_TRAVEL_SHARE * travel(detour)
    # the detour is the best found, and costs about as much or more: the rule swaps it
    chosen = shorter_rival(problem, detour, CUBIC_STRETCHES)
    assert chosen is not None and travel(chosen) <= travel(straight) + 1e-9
    assert chosen.energy <= detour.energy * 1.1
    # a straight best has no shorter rival
    assert shorter_rival(problem, straight, CUBIC_STRETCHES) is None


def test_json_and_summary_report_path_length_and_joint_travel(open_scenario, tmp_path, capsys):
    path = write_scenario(open_scenario, tmp_path / "s.toml")
    assert main(["plan", str(path), "--json", "-q"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["ee_path_length_m"] > 0 and len(doc["joint_travel_rad"]) == 3
    assert doc["joint_travel_total_rad"] == pytest.approx(sum(doc["joint_travel_rad"]))
    assert main(["plan", str(path)]) == 0
    out = capsys.readouterr().out
    assert "end-effector path" in out and "joint travel" in out
