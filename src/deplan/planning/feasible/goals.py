"""The goal configurations the engine may arrive at.

A joint goal is its one configuration.  A position or pose goal has many: IK (the one
compiled solver, :func:`deplan.planning.ik.solve_pose_ik_batch`) from the start and
``restarts`` random configurations at once, the solutions within tolerance kept when they
are distinct (:func:`~deplan.planning.ik.distinct_rows`), nearest the start first.  In
a static world only those clear of the obstacles by the margin are kept; with moving
obstacles a configuration may be blocked now and free later, so the search checks each
at its arrival time.
"""

from __future__ import annotations

import numpy as np

from deplan.config.scenario import Scenario
from deplan.planning.feasible.checker import Checker
from deplan.planning.ik import distinct_rows, pose_kinematics, solve_pose_ik_batch

#: random IK starts for a position or pose goal
RESTARTS = 256
#: the most goal configurations kept
MOST = 16


def goal_configurations(
    scenario: Scenario,
    checker: Checker,
    rng: np.random.Generator,
    known: list[np.ndarray] = (),
) -> list[np.ndarray]:
    """The goal configurations (module docstring), after the ``known`` ones (kept first, new
    ones distinct from them); empty when none is found."""
    spec, robot, opts = scenario.goal_spec, scenario.robot, scenario.options
    q0 = scenario.start
    if spec.q is not None:
        found = [np.asarray(spec.q, dtype=float)]
    else:
        starts = np.vstack([q0[None], rng.uniform(robot.lower, robot.upper, (RESTARTS, robot.nq))])
        angle_tolerance = np.inf if spec.rotation is None else 0.1 * spec.orientation_tolerance
        Q, errors, angles = solve_pose_ik_batch(
            pose_kinematics(robot), scenario.goal, spec.rotation, starts,
            robot.lower, robot.upper, 200, 0.1 * opts.goal_tolerance, angle_tolerance,
        )  # fmt: skip
        good = errors <= 0.1 * opts.goal_tolerance
        if spec.rotation is not None:
            good &= angles <= spec.orientation_tolerance * 0.1
        order = np.argsort(np.abs(Q - q0).max(axis=1))
        found = distinct_rows(Q[order][good[order]], known)
    if not checker.moving and len(found) > len(known):
        fresh = found[len(known) :]
        free = checker.free(np.array(fresh), np.zeros(len(fresh)))
        found = list(known) + [q for q, ok in zip(fresh, free) if ok]
    return found[:MOST]
