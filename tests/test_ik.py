"""Inverse kinematics: position IK with Pinocchio, the one compiled IK (position and pose)
tied to Pinocchio, and the closest configuration to a goal."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from deplan.backends import make_backend
from deplan.kernel import ik as compiled
from deplan.motion.metrics import end_effector_path
from deplan.optimize import de
from deplan.planning.ik import (
    SEARCH,
    closest_configuration,
    ik_solutions,
    pose_kinematics,
    solve_ik,
    solve_ik_batch,
    solve_pose_ik_batch,
)


def test_ik_reaches_reachable_goals(arm):
    rng = np.random.default_rng(0)
    for _ in range(10):
        target = rng.uniform(arm.lower * 0.8, arm.upper * 0.8)
        goal = end_effector_path(arm.model, arm.ee_frame_id, target[None])[0]
        solutions = ik_solutions(arm, goal, np.zeros(3), rng)
        assert solutions, "a goal made from a configuration has a solution"
        for q in solutions:
            assert np.all(q >= arm.lower) and np.all(q <= arm.upper)
            x = end_effector_path(arm.model, arm.ee_frame_id, q[None])[0]
            assert np.linalg.norm(x - goal) < 1e-5


def test_ik_finds_both_elbow_branches(arm):
    """In front of and above the shoulder the goal has an elbow-up and an elbow-down solution."""
    goal = np.array([0.0, 0.55, 1.1])
    solutions = ik_solutions(arm, goal, np.zeros(3), np.random.default_rng(1), restarts=40)
    assert len(solutions) == 2
    elbows = sorted(np.sign(q[2]) for q in solutions)
    assert elbows == [-1.0, 1.0]


def test_ik_reports_the_error_of_unreachable_goals(arm):
    q, error = solve_ik(arm, np.array([3.0, 0.0, 0.66]), np.zeros(3))
    assert error > 2.0


# -- the one compiled IK (deplan.kernel.ik.dls_rows), Pinocchio the oracle -------------


def _robot(name, arm, known_arms):
    return arm if name == "arm3dof" else known_arms(name)


def _pin_pose(robot, q):
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    frame = data.oMf[robot.ee_frame_id]
    return frame.translation.copy(), frame.rotation.copy()


@pytest.mark.parametrize("name", ["arm3dof", "ur5", "panda"])
def test_position_ik_is_pose_ik_with_orientation_weight_zero(name, arm, known_arms):
    robot = _robot(name, arm, known_arms)
    rng = np.random.default_rng(5)
    starts = rng.uniform(robot.lower, robot.upper, (16, robot.nq))
    goal, _ = _pin_pose(robot, rng.uniform(robot.lower, robot.upper))
    Q, errors = solve_ik_batch(pose_kinematics(robot), goal, starts, robot.lower, robot.upper, 60)
    rotation = np.eye(3)  # any: it weighs nothing
    kinematics = pose_kinematics(robot)
    Qp, errors_p, _ = solve_pose_ik_batch(
        kinematics, goal, rotation, starts, robot.lower, robot.upper, 60, 1e-5, math.inf, 0.0
    )
    np.testing.assert_allclose(Qp, Q, atol=1e-9)
    np.testing.assert_allclose(errors_p, errors, atol=1e-12)
    assert (errors < 1e-5).sum() >= 4  # most starts converge: the comparison means something


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_pose_ik_reaches_poses_as_pinocchio_measures_them(name, known_arms):
    robot = known_arms(name)
    rng = np.random.default_rng(11)
    position, rotation = _pin_pose(robot, rng.uniform(robot.lower, robot.upper))
    starts = rng.uniform(robot.lower, robot.upper, (24, robot.nq))
    Q, errors, angles = solve_pose_ik_batch(
        pose_kinematics(robot), position, rotation, starts, robot.lower, robot.upper, 100, 1e-7,
        1e-7,
    )
    done = (errors < 1e-7) & (angles < 1e-7)
    assert done.sum() >= 3
    for q, error, angle in zip(Q[done], errors[done], angles[done]):
        assert np.all(q >= robot.lower) and np.all(q <= robot.upper)
        x, R = _pin_pose(robot, q)  # converged rows stop before a step: errors are q's own
        assert np.linalg.norm(x - position) == pytest.approx(error, abs=1e-9)
        assert np.linalg.norm(pin.log3(rotation.T @ R)) == pytest.approx(angle, abs=1e-7)


def test_log3_matches_pinocchio_small_middle_and_near_pi():
    rng = np.random.default_rng(2)
    out = np.empty(3)
    for angle in (0.0, 1e-9, 1e-4, 0.7, 2.5, math.pi - 2e-3, math.pi - 1e-6, math.pi):
        for _ in range(5):
            axis = rng.normal(size=3)
            axis /= np.linalg.norm(axis)
            R = pin.exp3(angle * axis)
            compiled.log3(R, out)
            expected = pin.log3(R)
            if angle > math.pi - 1e-5:  # +-pi a are the same rotation
                assert np.linalg.norm(out) == pytest.approx(np.linalg.norm(expected), abs=1e-6)
                np.testing.assert_allclose(pin.exp3(out), R, atol=1e-9)
            else:
                np.testing.assert_allclose(out, expected, atol=1e-9)


def test_closest_configuration_polishes_de_onto_a_reachable_goal(arm):
    backend = make_backend("pinocchio", arm, np.zeros(0))
    goal, _ = _pin_pose(arm, np.array([0.4, 0.3, -0.8]))
    q, error = closest_configuration(backend, goal, np.random.default_rng(0))
    assert error < 1e-9
    x, _ = _pin_pose(arm, q)
    assert np.linalg.norm(x - goal) == pytest.approx(error, abs=1e-12)


def test_closest_configuration_of_an_unreachable_goal_is_no_worse_than_de(arm):
    backend = make_backend("pinocchio", arm, np.zeros(0))
    goal = np.array([3.0, 0.0, 0.66])
    q, error = closest_configuration(backend, goal, np.random.default_rng(0))

    def distance(Q):
        return np.linalg.norm(backend.ee_position(Q) - goal, axis=1)

    found = de.minimize(distance, arm.lower, arm.upper, np.random.default_rng(0), SEARCH)
    assert error <= found.fun
    assert float(distance(q[None])[0]) == error
    assert error > 2.0
