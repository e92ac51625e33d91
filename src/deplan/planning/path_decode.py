"""Decoding a whole population of the whole-path search at once (no loop over candidates).

For candidates ``x = [v_1, ..., v_K, q_end, lam]`` (:mod:`deplan.planning.whole_path`):

1. ``q_end`` is pulled onto the goal by batched damped least squares
   (:func:`deplan.planning.ik.solve_ik_batch`, 30 iterations);
2. the duration ``T = T_ref + lam (T_cap - T_ref)`` and the step count follow per
   candidate from its polyline and its own duration cap (both at least what the
   acceleration limit asks of a rest-to-rest cubic, ``sqrt(6 |dq| / a_max)``); with a
   fixed ``[planner] duration`` every candidate takes all ``max_steps`` steps (``lam``
   unused) and only a duration shorter than the synchronised trapezoidal move to its end
   (:func:`deplan.motion.profile.trapezoid_time`) is a violation;
3. the clamped spline through ``q0, v_1, ..., v_K, q_end`` is sampled every ``dt``
   (:func:`deplan.motion.batch.sample_knot_splines`), clipped to the joint limits;
4. the violations -- goal, duration, velocity per step, clearance at
   ``samples_per_step`` points of every step (one backend call for all candidates) --
   are summed, normalised as in the module docstring of the search;
5. the feasible candidates' energy (the problem's ``power``) comes from one batched RNEA
   (:func:`deplan.motion.batch.energies_and_peaks`), and so do the peaks of the spline
   through their waypoints (the executed motion) against the velocity, acceleration and
   effort limits: a peak above :data:`PEAK_MARGIN` below a limit adds its excess
   (``peak / limit - 1``) to the violation, so the search prefers motions the robot
   runs as planned, unslowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from deplan.collision.clearance import steps_samples
from deplan.motion.batch import energies_and_peaks, sample_knot_splines
from deplan.motion.profile import trapezoid_times
from deplan.planning.ik import solve_ik_batch, solve_pose_ik_batch

#: the feasibility-ranked cost of an infeasible motion is at least this (``1e9 (1 + v)``)
INFEASIBLE = 1e9
PEAK_TO_MEAN = 1.5  # peak speed of the rest-to-rest cubic over its mean speed
REST_TO_REST = 6.0  # peak acceleration of the rest-to-rest cubic, times T^2 / |dq|
IK_ITERATIONS = 30
#: The search keeps this fraction below each limit on its samples, so that the executed
#: motion, measured finer, runs unslowed (as a fixed ``duration`` needs).
PEAK_MARGIN = 0.01


@dataclass(frozen=True, eq=False)
class DecodedBatch:
    """Motions of a population: waypoints of candidate n are ``q[offsets[n]:offsets[n+1]]``;
    ``energy`` (J, inf where infeasible) and total normalised ``violation`` per candidate."""

    q: np.ndarray
    offsets: np.ndarray
    energy: np.ndarray
    violation: np.ndarray
    #: rows whose clearance was not measured (they could not beat ``decode_batch``'s
    #: ``beat``): their energy and violation are lower bounds; None: every row measured
    unchecked: np.ndarray | None = None

    def motion(self, n: int) -> np.ndarray:
        return self.q[self.offsets[n] : self.offsets[n + 1]]


def decode_batch(
    problem, X: np.ndarray, energy_samples: int, beat: np.ndarray | None = None
) -> DecodedBatch:
    """Decode every row of ``X`` for ``problem``
    (a :class:`~deplan.planning.whole_path.PathProblem`).  ``beat`` (optional, per row):
    the feasibility-ranked cost each row must match or beat to be of any use (DE's target);
    a row that cannot -- already infeasible, or dearer in energy, than a feasible ``beat``,
    or already more in violation than an infeasible one -- skips the clearance sweep
    (``unchecked``; its energy and violation then bound its cost from below, above
    ``beat``)."""
    robot, opts = problem.robot, problem.options
    X = np.atleast_2d(np.asarray(X, dtype=float))
    N, nq, K = len(X), robot.nq, opts.via_points
    knots = X[:, :-1].reshape(N, K + 1, nq)
    stretch = X[:, -1]
    end, goal_violation = _repair(problem, knots[:, -1])
    q0 = np.broadcast_to(problem.q0, (N, 1, nq))
    points = np.concatenate([q0, knots[:, :-1], end[:, None]], axis=1)
    speed = robot.velocity_limit
    reference = PEAK_TO_MEAN * (np.abs(np.diff(points, axis=1)) / speed).max(axis=2).sum(axis=1)
    fastest = PEAK_TO_MEAN * (np.abs(end - problem.q0) / speed).max(axis=1)
    # within the acceleration limit too: a rest-to-rest cubic over T peaks at 6 |dq| / T^2
    accel = np.asarray(robot.acceleration_limit, dtype=float)
    travel = np.abs(np.diff(points, axis=1)).sum(axis=1)  # (N, nq) joint travel of the polyline
    reference = np.maximum(reference, np.sqrt(REST_TO_REST * travel / accel).max(axis=1))
    fastest = np.maximum(
        fastest, np.sqrt(REST_TO_REST * np.abs(end - problem.q0) / accel).max(axis=1)
    )
    if problem.fixed_duration:  # [planner] duration: every motion takes all the steps
        cap = np.full(N, problem.max_steps * problem.dt)
        steps = np.full(N, problem.max_steps, dtype=np.int64)
    else:
        cap = np.maximum(
            np.maximum(opts.max_stretch * fastest, problem.greedy_duration), problem.dt
        )
        cap = np.minimum(cap, problem.max_steps * problem.dt)
        wanted = reference + stretch * np.maximum(cap - reference, 0.0)
        steps = np.ceil(wanted / problem.dt - 1e-9)
        steps = np.minimum(problem.max_steps, np.maximum(1, steps)).astype(np.int64)
    q = sample_knot_splines(np.ascontiguousarray(points), steps * problem.dt, problem.dt, steps)
    q = np.clip(q, robot.lower, robot.upper)
    offsets = np.concatenate([[0], np.cumsum(steps + 1)])
    q[offsets[:-1]] = problem.q0
    q[offsets[1:] - 1] = np.clip(end, robot.lower, robot.upper)

    violation = goal_violation
    violation += _duration_violation(problem, end, reference, cap)
    rows, motion_of_row, local = _step_rows(offsets)
    too_fast = np.abs(q[rows + 1] - q[rows]) / (speed * problem.dt) - 1.0
    violation += np.bincount(motion_of_row, np.clip(too_fast, 0.0, None).sum(axis=1), minlength=N)
    bound = getattr(problem, "max_joint_travel", None)
    if bound is not None:  # [planner] max_joint_travel: sum over joints of sum |dq| (rad)
        moved = np.abs(q[rows + 1] - q[rows]).sum(axis=1)
        violation += np.maximum(0.0, np.bincount(motion_of_row, moved, minlength=N) - bound) / bound
    if beat is None:
        clearance = _clearance(problem, q, rows, motion_of_row, local, N)
        violation += np.maximum(0.0, problem.margin - clearance) / problem.length
        energy, excess = _energies(problem, q, offsets, violation == 0.0, energy_samples)
        violation += excess
        return DecodedBatch(q, offsets, energy, violation)
    return _decode_against(problem, q, offsets, violation, beat, energy_samples)


def _decode_against(problem, q, offsets, violation, beat, energy_samples: int) -> DecodedBatch:
    """The rest of :func:`decode_batch` with targets ``beat``: the motions ``q`` (split at
    ``offsets``) with their cheap constraints' ``violation`` so far get their clearance,
    energy and limit peaks, the clearance only where they can still match their target."""
    N = len(offsets) - 1
    # against a feasible target the energy and the limit peaks come first: a row that
    # cannot match it needs no clearance sweep
    target = np.asarray(beat, dtype=float)
    early = (violation == 0.0) & (target < INFEASIBLE)
    energy, excess = _energies(problem, q, offsets, early, energy_samples)
    lost = (target < INFEASIBLE) & ((violation + excess > 0.0) | (energy > target))
    # against an infeasible target the sweep only adds violation: already above, it loses
    lost |= (violation > 0.0) & (INFEASIBLE * (1.0 + violation) > target)
    checked = np.flatnonzero(~lost)
    clearance = np.full(N, np.inf)
    if len(checked):
        clearance[checked] = _clearance(problem, q, *_subset(offsets, checked), len(checked))
    violation += np.maximum(0.0, problem.margin - clearance) / problem.length
    late = (violation == 0.0) & ~early  # clear of everything, energy not yet known
    if late.any():
        found, over = _energies(problem, q, offsets, late, energy_samples)
        energy[late], excess[late] = found[late], over[late]
    open_rows = violation == 0.0  # the rows feasible before the limit peaks
    violation[open_rows] += excess[open_rows]
    energy[~open_rows & ~lost] = np.inf
    return DecodedBatch(q, offsets, energy, violation, lost)


def _energies(problem, q, offsets, rows: np.ndarray, energy_samples: int):
    """Energy (J; inf where not computed or beyond a limit) of the motions where ``rows``,
    and their limit excess (the sum of ``peak / limit - 1`` above each limit less
    :data:`PEAK_MARGIN`; 0 elsewhere)."""
    robot, N = problem.robot, len(offsets) - 1
    energy, excess_of = np.full(N, np.inf), np.zeros(N)
    feasible = np.flatnonzero(rows)
    if len(feasible):
        prefix = problem.prefix  # the waypoints executed before q0 (a rescue's), if any
        parts = [np.vstack([prefix, q[offsets[n] : offsets[n + 1]]]) for n in feasible]
        sub_offsets = np.concatenate([[0], np.cumsum([len(p) for p in parts])])
        margin = 1.0 - PEAK_MARGIN
        limits = (
            robot.velocity_limit * margin,
            robot.acceleration_limit * margin,
            robot.effort_limit * margin,
        )
        found, peaks = energies_and_peaks(
            problem.kinematics.rnea,
            np.vstack(parts),
            sub_offsets,
            problem.dt,
            energy_samples,
            limits,
            problem.power,
        )
        # the executed motion is this spline: beyond a limit it would be slowed down
        # (and meet the obstacles elsewhere), so it counts as a violation
        excess = np.clip(peaks - 1.0, 0.0, None).sum(axis=1)
        excess_of[feasible] = excess
        energy[feasible] = np.where(excess == 0.0, found, np.inf)
    return energy, excess_of


def _subset(offsets: np.ndarray, rows: np.ndarray):
    """:func:`_step_rows` of the motions ``rows`` only (their steps' first rows in the whole
    waypoint array, the index of their motion among ``rows``, their step index)."""
    counts = np.diff(offsets)[rows] - 1
    motion = np.repeat(np.arange(len(rows)), counts)
    local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    return offsets[:-1][rows][motion] + local, motion, local


def _duration_violation(problem, end, reference, cap) -> np.ndarray:
    """How far (relative) each motion's duration ``cap`` (s) falls short: of its polyline's
    reference time, or for a given ``[planner] duration`` of what no motion can beat (the
    rest-to-rest trapezoid of each joint's move; the limits themselves are checked on the
    spline's peaks)."""
    least = _fastest_moves(problem, end) if problem.fixed_duration else reference
    return np.maximum(0.0, least - cap) / cap


def _fastest_moves(problem, ends: np.ndarray) -> np.ndarray:
    """The shortest rest-to-rest duration (s) from ``q0`` to each of ``ends`` within the
    velocity and acceleration limits (:func:`~deplan.motion.profile.trapezoid_times`)."""
    robot = problem.robot
    speed, accel = robot.velocity_limit, robot.acceleration_limit
    return trapezoid_times(problem.q0, ends, speed, accel)


def _repair(problem, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each candidate's end configuration pulled onto the goal, and its goal violation:
    the position error beyond tolerance over the length scale, plus the orientation error
    beyond tolerance over pi; a joint goal is the end itself."""
    robot, spec, tolerance = problem.robot, problem.goal_spec, problem.tolerance
    if spec.q is not None:
        return np.broadcast_to(spec.q, ends.shape).copy(), np.zeros(len(ends))
    if spec.rotation is None:
        end, error = solve_ik_batch(
            problem.pose,
            problem.goal,
            ends,
            robot.lower,
            robot.upper,
            IK_ITERATIONS,
            tolerance * 0.1,
        )
        return end, np.maximum(0.0, error - tolerance) / problem.length
    end, error, angle = solve_pose_ik_batch(
        problem.pose,
        problem.goal,
        spec.rotation,
        ends,
        robot.lower,
        robot.upper,
        IK_ITERATIONS,
        tolerance * 0.1,
        spec.orientation_tolerance * 0.1,
    )
    violation = np.maximum(0.0, error - tolerance) / problem.length
    return end, violation + np.maximum(0.0, angle - spec.orientation_tolerance) / math.pi


def _step_rows(offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For the concatenated waypoints: the first row of every step (``q[r] -> q[r+1]``
    within one motion), the motion it belongs to, and its step index in that motion."""
    counts = np.diff(offsets) - 1  # steps per motion
    motion = np.repeat(np.arange(len(counts)), counts)
    local = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    return offsets[:-1][motion] + local, motion, local


def _clearance(problem, q, rows, motion_of_row, local, count: int) -> np.ndarray:
    """Smallest clearance per motion at ``samples_per_step`` points of each step (the
    step's end included), joints linear, obstacles where they are then."""
    S = problem.options.samples_per_step
    samples, times = steps_samples(q, rows, local, problem.t0, problem.dt, S)
    found = problem.backend.min_clearance(samples[:, None, :], problem.obstacles.at(times))[:, 0]
    # samples are grouped by motion, in order, and every motion has at least one step
    starts = np.searchsorted(np.repeat(motion_of_row, S), np.arange(count))
    return np.minimum.reduceat(found, starts)
