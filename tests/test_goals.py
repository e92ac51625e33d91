"""Orientation and joint-space goals: read, refused where the arm cannot, planned, checked."""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest

import deplan
from conftest import EXAMPLES, scenario_text
from deplan.config.goal import GoalSpec
from deplan.errors import ScenarioError
from deplan.io.plan_file import read_plan
from deplan.planning.goal import goal_errors
from deplan.validate import validate_plan

UR5 = {
    "robot": {"name": "ur5"},
    "start": {"q": [0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0]},
    "planner": {"seed": 1, "max_steps": 60},
}
PAPER = {"planner": {"backend": "analytic", "seed": 3}}  # the paper arm from its start


def _scenario(tmp_path, base: dict, goal: dict):
    """``base``'s scenario (UR5 or PAPER) with the ``[goal]`` table ``goal``, loaded."""
    path = tmp_path / "goal.toml"
    path.write_text(scenario_text(goal=goal, **base))
    return deplan.load_scenario(path)


def _ur5_pose(q):
    """Position and quaternion [x, y, z, w] of the UR5's end effector at ``q``."""
    robot = deplan.load_scenario(EXAMPLES / "ur5.toml").robot
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, np.asarray(q, dtype=float))
    frame = data.oMf[robot.ee_frame_id]
    return frame.translation.tolist(), pin.Quaternion(frame.rotation).coeffs().tolist()


GOAL_Q = [0.6, -1.2, 1.3, -1.7, -1.4, 0.3]


def test_an_orientation_goal_is_planned_and_validated(tmp_path):
    position, quaternion = _ur5_pose(GOAL_Q)
    goal = {"position": position, "orientation": quaternion, "orientation_tolerance_deg": 3.0}
    scenario = _scenario(tmp_path, UR5, goal)
    assert scenario.goal_spec.rotation is not None
    plan = deplan.plan(scenario)
    assert plan.reached, plan.message
    assert plan.goal_orientation_error <= math.radians(3.0)
    out = tmp_path / "plan.json"
    deplan.write_plan_json(plan, out)
    doc = json.loads(out.read_text())
    assert doc["goal_orientation_error_deg"] <= 3.0
    assert doc["goal_orientation"] == pytest.approx(quaternion)
    report = validate_plan(read_plan(out))
    assert report.valid, report.problems
    assert report.checks["goal_orientation"]
    # the validator catches a plan whose end is turned away from the asked orientation
    doc["goal_orientation"] = [1.0, 0.0, 0.0, 0.0]
    out.write_text(json.dumps(doc))
    report = validate_plan(read_plan(out))
    assert not report.checks["goal_orientation"]
    assert any("orientation" in p for p in report.problems)


def test_a_joint_goal_ends_in_that_configuration(tmp_path):
    goal_deg = [-20.0, 50.0, 40.0]
    scenario = _scenario(tmp_path, PAPER, {"q_deg": goal_deg, "joint_tolerance_deg": 1.0})
    spec = scenario.goal_spec
    np.testing.assert_allclose(spec.q, np.radians(goal_deg))
    errors = goal_errors(scenario.robot, scenario.goal, spec, spec.q)
    assert errors.position == pytest.approx(0.0, abs=1e-12)  # the goal position is FK(q)
    plan = deplan.plan(scenario)
    assert plan.reached, plan.message
    assert np.abs(plan.q[-1] - spec.q).max() <= math.radians(1.0)
    out = tmp_path / "plan.json"
    deplan.write_plan_json(plan, out)
    report = validate_plan(read_plan(out))
    assert report.valid and report.checks["goal_joints"]
    again = deplan.config.scenario.scenario_of_plan(json.loads(out.read_text()), out)
    np.testing.assert_allclose(again.goal_spec.q, spec.q)


AT = {"position": [0.7, 0.4, 0.88]}


@pytest.mark.parametrize(
    "goal, message",
    [
        ({**AT, "orientation": [0.0, 0.0, 0.0, 1.0]}, "none left to orient"),
        ({**AT, "rpy_deg": [0.0, 0.0, 0.0]}, "at least 6"),
        ({"q_deg": [170.0, 30.0, 60.0]}, "[goal] joint 'joint1' = 170.000 deg is outside"),
        ({**AT, "q_deg": [0.0, 0.0, 0.0]}, "exactly one of"),
        ({"q_deg": [0.0, 0.0]}, "has 2 values; expected 3"),
        ({**AT, "joint_tolerance_deg": 1.0}, "goes with a joint goal"),
        ({"q_deg": [0.0, 30.0, 60.0], "rpy_deg": [0.0, 0.0, 0.0]}, "goes with 'position'"),
        ({**AT, "orientation_tolerance_deg": 2.0}, "needs 'orientation'"),
    ],
)
def test_bad_goals_are_refused_clearly(tmp_path, goal, message):
    with pytest.raises(ScenarioError) as info:
        _scenario(tmp_path, PAPER, goal)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_quaternions_are_normalised_and_rpy_agrees(tmp_path, caplog):
    position, quaternion = _ur5_pose(GOAL_Q)
    doubled = [2.0 * v for v in quaternion]
    scenario = _scenario(tmp_path, UR5, {"position": position, "orientation": doubled})
    assert "normalised" in caplog.text
    rotation = scenario.goal_spec.rotation
    roll, pitch, yaw = (float(a) for a in np.degrees(pin.rpy.matrixToRpy(rotation)))
    other = _scenario(tmp_path, UR5, {"position": position, "rpy_deg": [roll, pitch, yaw]})
    np.testing.assert_allclose(other.goal_spec.rotation, rotation, atol=1e-12)
    assert GoalSpec().is_position_only


def test_an_unreachable_orientation_is_refused_before_planning(tmp_path):
    position, _ = _ur5_pose(GOAL_Q)
    # pointing the tool straight up from a point low beside the base cannot be reached
    low = [position[0], position[1], -0.6]
    goal = {"position": low, "rpy_deg": [0.0, 0.0, 0.0]}
    plan = deplan.plan(_scenario(tmp_path, UR5, goal))
    assert plan.status == "goal_unreachable"
