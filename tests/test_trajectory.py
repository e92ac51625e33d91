"""The executed motion: retimed to the limits, checked for collisions on its own time law,
exported, and checked again by the validator."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import deplan
from deplan.io.trajectory_export import read_joint_trajectory, write_joint_trajectory
from deplan.motion.trajectory import executed_motion
from deplan.planning.run import Run
from deplan.world.obstacles import Obstacle

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _limits(robot):
    return robot.velocity_limit, robot.acceleration_limit, robot.effort_limit


@pytest.fixture(scope="module")
def static_plan():
    scenario = deplan.load_scenario(EXAMPLES / "static.toml").with_options(method="greedy")
    return deplan.plan(scenario)


@pytest.fixture(
    scope="module",
    params=[("ur5.toml", "greedy"), ("panda.toml", "greedy"), ("ur5.toml", "path"),
            ("panda.toml", "path")],
    ids=lambda p: f"{p[0]}-{p[1]}",
)
def arm_plan(request):
    example, method = request.param
    scenario = deplan.load_scenario(EXAMPLES / example).with_options(method=method)
    return deplan.plan(scenario)


def test_spline_overshooting_the_velocity_limit_is_refused(static_plan, tmp_path):
    """Waypoints one velocity-limit step apart (valid as straight joint segments): the
    clamped spline through them, started from rest, overshoots the limit; unslowed, the
    validator refuses it."""
    robot = static_plan.robot
    steps = np.arange(9)[:, None] * (robot.velocity_limit * static_plan.dt)[None, :]
    q = static_plan.q[0] + steps * np.eye(robot.nq)[0]
    fast = executed_motion(robot, q, static_plan.dt, scale=1.0)
    assert fast.peak_fractions(*_limits(robot))["velocity"] > 1.0, "the spline overshoots"
    hand_made = dataclasses.replace(
        static_plan, q=q, trajectory=fast, time_scale=1.0
    )
    report = deplan.validate(hand_made.to_json(tmp_path / "fast.json"))
    assert not report.valid and not report.checks["trajectory_velocity"]
    assert any("velocity" in p and "exceeds" in p for p in report.problems)
    # the planner's own, retimed motion passes the same check
    report = deplan.validate(static_plan.to_json(tmp_path / "plan.json"))
    assert report.checks["trajectory_velocity"], report.problems
    assert static_plan.time_scale >= 1.0
    assert np.allclose(
        static_plan.t, np.arange(len(static_plan.q)) * static_plan.dt * static_plan.time_scale
    )


@pytest.mark.slow
def test_example_arms_keep_within_every_limit(arm_plan, tmp_path):
    robot, motion = arm_plan.robot, arm_plan.trajectory
    fractions = motion.peak_fractions(*_limits(robot))
    assert all(value <= 1.0 for value in fractions.values()), fractions
    assert np.all(motion.qd[[0, -1]] == 0.0), "starts and ends at rest"
    assert np.allclose(motion.q[-1], arm_plan.q[-1]) and np.allclose(motion.q[0], arm_plan.q[0])
    report = deplan.validate(arm_plan.to_json(tmp_path / "plan.json"))
    for check in ("velocity", "acceleration", "effort", "consistent", "shape", "torques"):
        assert report.checks[f"trajectory_{check}"], report.problems
    assert report.peak_fractions == pytest.approx(fractions, rel=1e-6)
    assert report.checks["collision_free"] == (arm_plan.motion_check.collision_free)


def test_finite_differences_match_velocities_and_accelerations(arm_plan):
    """Between two samples with no waypoint (knot) between them the motion is one cubic, so
    the corrected trapezoid rules hold to rounding; across a knot they err by at most the
    bend of ``qdd`` (``|j_1 - j_2| h^2 / 8``), which the validator allows for."""
    m = arm_plan.trajectory
    h = np.diff(m.t)[:, None]
    dq = np.diff(m.q, axis=0) - h * (m.qd[1:] + m.qd[:-1]) / 2
    dq += h**2 * (m.qdd[1:] - m.qdd[:-1]) / 12
    dv = np.diff(m.qd, axis=0) - h * (m.qdd[1:] + m.qdd[:-1]) / 2
    knots = arm_plan.t
    across = np.array(
        [np.any((knots > a + 1e-12) & (knots < b - 1e-12)) for a, b in zip(m.t[:-1], m.t[1:])]
    )
    assert across.any() and (~across).sum() > len(across) / 2
    assert np.abs(dq[~across]).max() <= 1e-9 * max(1.0, np.abs(m.q).max())
    assert np.abs(dv[~across]).max() <= 1e-9 * max(1.0, np.abs(m.qd).max())
    jerk = np.abs(np.diff(m.qdd, axis=0) / h).max()
    assert np.abs(dv[across]).max() <= 2 * jerk * h.max() ** 2 / 8 + 1e-9


def test_validator_refuses_an_inconsistent_trajectory(static_plan, tmp_path):
    doc = json.loads(static_plan.to_json(tmp_path / "plan.json").read_text())
    doc["trajectory"]["qd"] = (np.array(doc["trajectory"]["qd"]) * 0.5).tolist()
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    report = deplan.validate(tmp_path / "bad.json")
    assert not report.checks["trajectory_consistent"]


def test_plan_without_trajectory_is_checked_the_old_way(static_plan, tmp_path):
    doc = json.loads(static_plan.to_json(tmp_path / "plan.json").read_text())
    del doc["trajectory"]
    (tmp_path / "old.json").write_text(json.dumps(doc))
    report = deplan.validate(tmp_path / "old.json")
    assert any("no trajectory" in w for w in report.warnings)
    assert "trajectory_velocity" not in report.checks


@pytest.mark.parametrize("suffix", [".json", ".yaml"])
def test_joint_trajectory_export_parses_back(static_plan, tmp_path, suffix):
    motion = static_plan.trajectory
    path = write_joint_trajectory(motion, static_plan.joint_names, tmp_path / f"m{suffix}")
    back = read_joint_trajectory(path)
    assert back["joint_names"] == list(static_plan.joint_names)
    assert np.allclose(back["t"], motion.t, atol=1e-9, rtol=0)
    for key in ("q", "qd", "qdd", "tau"):
        assert np.array_equal(back[key], getattr(motion, key)), key


def test_cli_writes_trajectory_and_refuses_unknown_suffix(tmp_path):
    from deplan.cli import main

    scenario = EXAMPLES / "static.toml"
    out = tmp_path / "motion.json"
    code = main(
        [
            "plan",
            str(scenario),
            "--method",
            "greedy",
            "-q",
            "--trajectory",
            str(out),
            "--rate",
            "50",
            "--trajectory-csv",
            str(tmp_path / "motion.csv"),
        ]
    )
    assert code == 0
    back = read_joint_trajectory(out)
    assert np.allclose(np.diff(back["t"])[:-1], 0.02)
    assert (tmp_path / "motion.csv").read_text().startswith("t_s,")
    assert main(["plan", str(scenario), "-q", "--trajectory", str(tmp_path / "m.txt")]) != 0


def _crossing_scenario():
    """The paper's arm swings its first joint; a ball crosses its tool's route halfway,
    just after the tool passes at the nominal timing (a low acceleration limit slows the
    executed motion down into the ball's way)."""
    robot = deplan.load_scenario(EXAMPLES / "static.toml").robot
    q0, q1 = np.array([-0.8, 0.6, 0.6]), np.array([0.8, 0.6, 0.6])
    steps, dt = 20, 0.1  # 0.08 rad per step, under the 1 rad/s limit
    Q = np.linspace(q0, q1, steps + 1)
    from deplan.backends import make_backend

    backend = make_backend("pinocchio", robot, np.zeros(0))
    mid = backend.ee_position(Q[steps // 2][None])[0]
    goal = backend.ee_position(Q[-1:])[0]
    text = {
        "robot": {
            "urdf": str(robot.urdf_path),
            "ee_frame": "ee",
            "limits": {"acceleration": [0.4, 0.4, 0.4]},
        },
        "start": {"q": q0.tolist()},
        "goal": {"position": goal.tolist()},
        "obstacle": [],
        "planner": {"dt": dt, "backend": "pinocchio", "goal_tolerance": 0.01},
    }
    scenario = deplan.Scenario.from_dict(text)
    return scenario, Q, mid, steps * dt


def test_retimed_motion_into_a_crossing_obstacle_is_caught():
    scenario, Q, mid, duration = _crossing_scenario()
    probe = executed_motion(scenario.robot, Q, scenario.options.dt)
    scale = probe.time_scale
    assert scale > 1.5
    # the ball crosses the tool's halfway point when the slowed arm is there, moving
    # along z at 1 m/s: at the nominal halfway time it is (scale - 1) * duration / 2 away
    crossing = scale * duration / 2
    centre = mid - np.array([0.0, 0.0, 1.0]) * crossing
    scenario = dataclasses.replace(
        scenario,
        obstacles=(Obstacle(center=centre, radius=0.05, velocity=np.array([0.0, 0.0, 1.0])),),
    )
    run = Run.start(scenario)
    run.q = [q for q in Q]
    plan = run.conclude()
    assert plan.path_check.collision_free, "the waypoints at their nominal times are clear"
    assert plan.status == "collision" and "executed motion" in plan.message, plan.message
    assert not plan.motion_check.collision_free
