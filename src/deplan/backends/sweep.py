"""Collision checking of one motion step: a shared time grid, skipped where it is safe.

A candidate moves straight in joint space from ``q_prev`` (at ``t_prev``) to
``q`` (at ``t_prev + dt``), ``q(tau) = q_prev + tau (q - q_prev)``, while each
obstacle moves on its course (constant velocity or keyframes).  The signed clearance
``c_p(tau)`` of a pair p (an arm capsule and an obstacle of any shape, or two arm
capsules) is Lipschitz in tau with

    L_p = sum_j |q_j - q_prev_j| R_p[j]  (+ v_max dt for a pair with an obstacle)

where ``R_p[j]`` bounds how far joint j moves the pair's capsule(s) per radian
(``Robot.capsule_reach``, ``Robot.self_pair_reach``) and ``v_max`` is the fastest
obstacle's speed bound (``ObstacleSet.max_speed``: the largest ``|velocity|`` and the
fastest keyframe segment).  This holds for every shape: a signed distance between two
solids changes by no more than the farthest any point of either moves (it is 1-Lipschitz
in the translation of one solid, and a capsule whose segment ends move by at most ``d``
lies within ``d`` of where it was).  So the smallest clearance over a set of pairs is
``L = max_p L_p``-Lipschitz.  Between two
samples ``tau_a < tau_b`` it is at least ``(c_a + c_b - L (tau_b - tau_a)) / 2``.
So with a safety margin ``m``, if both samples are ``>= m`` and
``L (tau_b - tau_a) <= max(c_a, m)``, it stays ``>= m / 2`` in between: a
sample far from everything lets the next one be far along.

Samples lie on a grid ``tau = k / G`` shared by all candidates (so obstacles
are placed once per grid time), with ``G = ceil(L_max / m)`` for the largest
motion the step's box allows (:func:`grid_size`); from a sample each candidate
jumps to the last grid point within ``max(c, m) / L`` (at least the next one),
and the last sample is always the waypoint (``k = G``).  Below the margin the
jumps are one grid step, which finds the deepest violation to within ``m / 2``.

Pairs that cannot come within the margin during the step, whatever the
candidate, are not checked at all (:func:`prefilter`): a pair's clearance at the step's
start, less the most its capsules and obstacle can move in the step (the same bound,
for any shape), is a lower bound over the step; it stands in for the pair, and ``L`` is
the maximum over the pairs that are checked.  Pairs a backend never checks (a capsule
exempt from the floor) have clearance ``+inf`` and drop out here.
Candidates must lie within the step's box (``|q - q_prev| <= w_max dt``), as
the planner's do.  Both backends implement these rules, so they sample the
same times.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from deplan.robot import Robot
from deplan.world.obstacle_set import ObstacleSet


@dataclass(frozen=True, eq=False)
class SweepStep:
    """One motion step to sweep: from ``q_prev`` at ``t_prev`` (s), whose clearance there
    is ``start`` (m), lasting ``dt`` (s) while ``obstacles`` move; samples on a
    ``grid``-interval time grid certify ``margin`` (m)."""

    q_prev: np.ndarray
    start: float
    t_prev: float
    dt: float
    obstacles: ObstacleSet
    margin: float
    grid: int


def grid_size(robot: Robot, dt: float, obstacle_speed: float, margin: float) -> int:
    """``G``: grid intervals per step so that one interval moves nothing more than ``margin``.

    The largest motion of a step is every joint at its velocity limit, ``L_max =
    sum_j w_max_j dt rho_j + v_max dt``.
    """
    travel = float(np.dot(robot.velocity_limit * dt, robot.motion_radius())) + obstacle_speed * dt
    return max(1, math.ceil(travel / margin))


@numba.njit(cache=True)
def next_sample(k: int, grid: int, clearance: float, margin: float, lipschitz: float) -> int:
    """The grid index of the next sample after one at index ``k`` with ``clearance`` (m)."""
    if k >= grid:
        return grid + 1  # done
    if lipschitz <= 0.0:
        return grid  # nothing moves: the waypoint alone decides
    reach = max(clearance, margin) / lipschitz  # in tau
    if reach >= 1.0:
        return grid
    jump = int(math.floor((k / grid + reach) * grid + 1e-9))
    return min(grid, max(k + 1, jump))


def next_samples(
    k: int, grid: int, clearance: np.ndarray, margin: float, lipschitz: np.ndarray
) -> np.ndarray:
    """:func:`next_sample` for arrays of candidates (the same arithmetic, vectorised)."""
    if k >= grid:
        return np.full(len(clearance), grid + 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        reach = np.maximum(clearance, margin) / lipschitz
        jump = np.floor((k / grid + np.minimum(reach, 2.0)) * grid + 1e-9)
    jump = np.minimum(grid, np.maximum(k + 1, jump)).astype(np.int64)
    jump[(reach >= 1.0) | (lipschitz <= 0.0)] = grid
    return jump


def prefilter(
    pair_clearance: np.ndarray, margin: float, pair_travel: np.ndarray
) -> tuple[np.ndarray, float]:
    """Which pairs a step must check, and a floor for the others.

    A pair whose clearance is ``c0`` at the step's start and can change by at
    most ``travel`` over the step stays above ``c0 - travel``; when that is at
    least the margin the pair can neither cause nor deepen a penalty and is
    skipped.  Returns ``(active, floor)``: a mask over the pairs, and the
    smallest such lower bound of the skipped ones (``+inf`` if none), which
    stands in for them.
    """
    bound = pair_clearance - pair_travel
    active = bound < margin
    floor = float(bound[~active].min()) if (~active).any() else np.inf
    return active, floor


def pair_reach(
    robot: Robot, obstacles_count: int, capsule_reach: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Per pair, in the backends' pair order (capsule c with obstacle j at ``c * J + j``,
    then the self-collision pairs): joint reach ``(P, nq)`` (m/rad) from ``capsule_reach``,
    and whether the pair has an obstacle in it ``(P,)``, whose motion adds ``speed * dt``."""
    capsule = np.repeat(capsule_reach, obstacles_count, axis=0)
    reach = np.vstack([capsule, robot.self_pair_reach(capsule_reach)])
    with_obstacle = np.arange(len(reach)) < len(capsule)
    return reach, with_obstacle


@dataclass(frozen=True, eq=False)
class StepPairs:
    """The pairs one step checks: mask, floor of the rest, and their Lipschitz data."""

    active: np.ndarray
    floor: float
    reach: np.ndarray  # (nq, A): joint reach of the active pairs (m/rad)
    drift: np.ndarray  # (A,): obstacle travel over the step of the active pairs (m)

    def lipschitz(self, dQ: np.ndarray) -> np.ndarray:
        """Per candidate, the clearance's Lipschitz constant in tau over the active pairs:
        ``max_p (sum_j |dq_j| reach[j, p] + drift[p])``."""
        return (np.abs(dQ) @ self.reach + self.drift).max(axis=1, initial=0.0)


class StepFilter:
    """:class:`StepPairs` of the current step for one backend, computed once per step.

    A DE solve calls the sweep once per generation with the same ``q_prev``:
    the pair clearances and the reach bounds at ``q_prev``
    (``Robot.capsule_reach_near``) are worked out on the first call and reused
    while the step stays the same.
    """

    def __init__(self, robot: Robot, obstacles_count: int) -> None:
        self.robot = robot
        self.obstacles_count = obstacles_count
        self._key: tuple | None = None
        self._value: StepPairs | None = None

    def __call__(
        self, backend, q_prev: np.ndarray, t_prev: float, dt: float, obstacles, margin: float
    ) -> StepPairs:
        q_prev = np.asarray(q_prev, dtype=float)
        key = (q_prev.tobytes(), t_prev, dt, margin, obstacles_key(obstacles))
        if key != self._key or self._value is None:
            joint_step = self.robot.velocity_limit * dt
            capsule = self.robot.capsule_reach_near(q_prev, joint_step)
            reach, with_obstacle = pair_reach(self.robot, self.obstacles_count, capsule)
            drift = np.where(with_obstacle, obstacles.max_speed * dt, 0.0)
            travel = reach @ joint_step + drift
            q = q_prev[None, None]
            pairs = np.concatenate(
                [
                    backend.clearances(q, obstacles.at(t_prev))[0, 0].ravel(),
                    backend.self_clearances(q)[0, 0],
                ]
            )
            active, floor = prefilter(pairs, margin, travel)
            self._key = key
            self._value = StepPairs(active, floor, reach[active].T.copy(), drift[active])
        return self._value


def obstacles_key(obstacles: ObstacleSet) -> tuple:
    """What a step's pair data depends on of its obstacles: every shape and motion array
    (centres, velocities, keyframes, shapes, dimensions, rotations, the floor flags, the
    clouds' points)."""
    arrays = (
        obstacles.centers,
        obstacles.velocities,
        obstacles.key_t,
        obstacles.key_centers,
        obstacles.key_count,
        obstacles.kinds,
        obstacles.dims,
        obstacles.rotations,
        obstacles.is_floor,
        obstacles.point_start,
        obstacles.points,
    )
    return tuple(a.tobytes() for a in arrays)


def sweep_start(
    step_filter: StepFilter, backend, step: SweepStep, count: int, has_pairs: bool
) -> tuple[StepPairs | None, np.ndarray]:
    """Where every backend's sweep of ``count`` candidates begins: ``(pairs, out)`` with
    ``out`` the floor of the pairs the step need not check (``+inf`` without any pair),
    and ``pairs`` the step's checked pairs -- None when there is nothing to check, and
    ``out`` is then the answer."""
    if not has_pairs:
        return None, np.full(count, np.inf)
    pairs = step_filter(backend, step.q_prev, step.t_prev, step.dt, step.obstacles, step.margin)
    out = np.full(count, pairs.floor)
    return (pairs if pairs.active.any() else None), out
