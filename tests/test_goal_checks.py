"""Goals that cannot be reached are refused before planning (planning/goal_checks.py): a
position goal inside an obstacle for the whole horizon, a joint goal whose configuration
collides with an obstacle, the floor or itself; a goal covered for a while is planned."""

from __future__ import annotations

import logging

import numpy as np
import pytest

import deplan
from conftest import EXAMPLES
from deplan.cli import main
from deplan.planning import goal_checks

STATIC = (
    (EXAMPLES / "static.toml")
    .read_text()
    .replace("../urdf/", str(EXAMPLES.parent) + "/urdf/")
    .replace('backend = "analytic"', 'backend = "kernel"')
)
GOAL = "position = [0.45, 0.55, 0.75]"
BOX_ON_GOAL = """
[[obstacle]]
shape = "box"
center = [0.45, 0.55, 0.80]
size = [0.30, 0.30, 0.30]
"""


def _ball_on_goal(velocity: str) -> str:
    """A ball of radius 0.10 m centred on the goal at t = 0, moving at ``velocity`` (m/s)."""
    return f"\n[[obstacle]]\ncenter = [0.45, 0.55, 0.75]\nvelocity = {velocity}\nradius = 0.10\n"


def _scenario(tmp_path, text: str, name: str = "s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path, deplan.load_scenario(path)


def test_a_goal_inside_a_static_box_is_refused_at_once_naming_it(tmp_path):
    _, scenario = _scenario(tmp_path, STATIC + BOX_ON_GOAL)
    plan = deplan.plan(scenario)
    assert plan.status == "goal_unreachable" and plan.steps == 0
    assert "inside obstacle 3 (box) for the whole planning horizon" in plan.message
    assert "\n" not in plan.message
    # the IK reachability search never ran: only the pre-check's work
    assert plan.evaluations == 0


def test_the_cli_exits_2_with_one_line_naming_the_obstacle(tmp_path, capsys):
    path, _ = _scenario(tmp_path, STATIC + BOX_ON_GOAL)
    code = main(["plan", str(path), "-q"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and "obstacle 3 (box)" in err, err


def test_a_ball_passing_over_the_goal_is_planned_with_a_warning_when_it_clears(tmp_path, caplog):
    _, scenario = _scenario(tmp_path, STATIC + _ball_on_goal("[0.0, 0.0, 0.5]"))
    with caplog.at_level(logging.WARNING, logger="deplan.planning.goal_checks"):
        assert goal_checks.position_goal_problem(scenario) is None
    # the ball leaves the goal at 0.5 m/s: its surface passes it 0.10 m on, at t = 0.20 s
    text = caplog.text
    assert "inside obstacle 3 (sphere) from t = 0.00 s to 0.20 s, clear after" in text, text


def test_a_ball_covering_the_goal_all_along_is_refused(tmp_path):
    # it moves, but slowly: 0.001 m/s over the 20 s horizon keeps the goal inside it
    _, scenario = _scenario(tmp_path, STATIC + _ball_on_goal("[0.001, 0.0, 0.0]"))
    reason = goal_checks.position_goal_problem(scenario)
    assert reason is not None and "obstacle 3 (sphere) for the whole planning horizon" in reason
    assert "0 to 20 s" in reason


def test_a_goal_within_the_safety_margin_is_planned_with_a_warning(tmp_path, caplog):
    near = BOX_ON_GOAL.replace("0.80]", "0.92]")  # the box's bottom 0.02 m above the goal
    _, scenario = _scenario(tmp_path, STATIC + near)
    with caplog.at_level(logging.WARNING, logger="deplan.planning.goal_checks"):
        assert goal_checks.position_goal_problem(scenario) is None
    assert "within the safety margin" in caplog.text and "obstacle 3 (box)" in caplog.text


def _joint_goal(text: str, q_deg: str) -> str:
    return text.replace(GOAL, f"q_deg = {q_deg}")


def test_a_joint_goal_in_a_box_is_refused_naming_it(tmp_path):
    _, free = _scenario(tmp_path, _joint_goal(STATIC, "[0.0, 45.0, 45.0]"), "free.toml")
    x = free.goal  # where that configuration puts the end effector
    box = BOX_ON_GOAL.replace("[0.45, 0.55, 0.80]", str([round(float(v), 4) for v in x]))
    _, scenario = _scenario(tmp_path, _joint_goal(STATIC, "[0.0, 45.0, 45.0]") + box)
    plan = deplan.plan(scenario)
    assert plan.status == "goal_unreachable" and plan.steps == 0
    assert "joint goal" in plan.message and "obstacle 3 (box)" in plan.message
    assert goal_checks.joint_goal_problem(free, free_backend(free), free.goal_spec.q) is None


def free_backend(scenario):
    from deplan.planning.run import scenario_backend

    return scenario_backend(scenario)


def test_a_joint_goal_in_the_floor_is_refused(tmp_path):
    ur5 = (EXAMPLES / "ur5.toml").read_text()
    # shoulder lift +60 deg points the upper arm down, through the floor
    text = ur5.replace("position = [-0.35, 0.45, 0.35]   # m", "q_deg = [0, 60, 0, 0, 0, 0]")
    _, scenario = _scenario(tmp_path, text)
    reason = goal_checks.joint_goal_problem(scenario, free_backend(scenario), scenario.goal_spec.q)
    assert reason is not None and "the floor" in reason, reason


def test_the_horizon_is_the_duration_else_max_steps_times_dt(tmp_path):
    _, scenario = _scenario(tmp_path, STATIC)
    assert goal_checks.horizon(scenario) == pytest.approx(200 * 0.1)
    assert goal_checks.horizon(scenario.with_options(duration=3.0)) == 3.0
    times, delta = goal_checks.sample_times(scenario)
    assert times.tolist() == [0.0] and delta == 0.0  # nothing moves: one sample
    np.testing.assert_allclose(goal_checks.horizon(scenario), 20.0)
