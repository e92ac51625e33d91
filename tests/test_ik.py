"""Position IK with Pinocchio."""

from __future__ import annotations

import numpy as np

from deplan.motion.metrics import end_effector_path
from deplan.planning.ik import ik_solutions, solve_ik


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
