"""The paper's greedy loop (``method = "greedy"``, Sec. IV), one DE solve per waypoint.

From the start, for i = 1, 2, ... the waypoint ``q_i`` (reached at ``t_i = i dt``)
is the DE minimiser of the step cost (:mod:`deplan.planning.cost`) over the box

    [max(lower, q_{i-1} - w_max dt), min(upper, q_{i-1} + w_max dt)]

(joint limits intersected with what the velocity limits allow in one step; tightened
by :func:`step_bounds` so that the spline through the waypoints keeps within the
velocity and acceleration limits: ``w_max dt / SPLINE_OVERSHOOT`` and a change of step of
at most ``a_max dt^2``),
until the end effector is within ``goal_tolerance`` of the goal with the last step no
larger than the acceleration box's change (so the arm can stop there), or ``max_steps``
waypoints were placed.  A *rescuer* (:mod:`deplan.planning.rescue`) may take over
when the loop stalls (``stall_steps`` steps without 1 mm of progress) or is
cornered (its best step comes closer than the safety margin to a collision).
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from deplan.backends import Backend
from deplan.backends.sweep import grid_size
from deplan.config.scenario import Scenario
from deplan.optimize.result import OptimizeResult
from deplan.planning.budget import Budget
from deplan.planning.cost import StepCost
from deplan.planning.goal import goal_errors, goal_term
from deplan.planning.ik import pose_kinematics, solve_ik
from deplan.planning.result import Plan
from deplan.planning.run import Request, Run

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Waypoint:
    """What a greedy loop reports after each DE solve (for progress bars and live viewers)."""

    index: int
    q: np.ndarray
    goal_error: float
    cost: float


WaypointCallback = Callable[[Waypoint], None]
#: A greedy step closer to the goal by less than this (m) is no progress (see stall_steps).
STALL_PROGRESS = 1e-3
#: A per-waypoint optimiser: ``(cost, lower, upper, rng, de_options) -> OptimizeResult``
#: (:mod:`deplan.optimize.result`); the DE options give the evaluation budget,
#: ``population * (generations + 1)``.
WaypointOptimizer = Callable[..., OptimizeResult]


class Rescuer(Protocol):
    """Takes over a greedy run that is ``why`` ("stalled" or "cornered"), for the
    ``number``-th time (1, 2, ...; at most ``attempts``); returns the step from which it
    replaced the run's path, or None when it found nothing."""

    attempts: int

    def __call__(self, run: Run, number: int, why: str) -> int | None: ...


#: The velocity box is ``w_max dt / SPLINE_OVERSHOOT``: the spline through the waypoints
#: peaks above the step velocity where the steps change (1.37x from rest without the
#: acceleration box, 1.05x with it on the paper example).
SPLINE_OVERSHOOT = 1.06
#: The spline through the waypoints peaks above their step-to-step acceleration
#: ``|q_{i+1} - 2 q_i + q_{i-1}| / dt^2``: up to 3x where the second differences alternate
#: (the spline's knot accelerations solve ``(1, 4, 1) M = 6 D``), measured 2.3-4.7x on the
#: UR5 and Panda examples' greedy plans; the acceleration box uses ``a_max / k``.
SPLINE_ACCELERATION = 3.0
#: Without an acceleration limit, the step changes by at most ``w_max dt / RAMP_STEPS``.
RAMP_STEPS = 3.0
#: Damped least-squares iterations of :func:`goal_configuration` (from the last waypoint).
BRAKE_IK_ITERATIONS = 50


def step_change(robot, dt: float) -> np.ndarray:
    """How much one step may differ from the previous one, per joint (rad): ``a_max dt^2 / k``
    (``a_max`` the acceleration limit, ``k`` = :data:`SPLINE_ACCELERATION`), or
    ``w_max dt / RAMP_STEPS`` where the acceleration limit is unknown."""
    accel = np.asarray(robot.acceleration_limit, dtype=float) / SPLINE_ACCELERATION
    accel = np.where(np.isfinite(accel), accel, robot.velocity_limit / (RAMP_STEPS * dt))
    return accel * dt * dt


def braking_reach(remaining: np.ndarray, change: np.ndarray) -> np.ndarray:
    """The largest step per joint (rad) from which the joint still comes to rest within
    ``remaining`` (rad), slowing by ``change`` a step: a step ``u`` takes ``n = u / change``
    steps to stop and covers about ``u (n + 1) / 2``, so ``u (u / change + 1) / 2 <= d``;
    zero at the target (the acceleration box then brakes as hard as it allows)."""
    d = np.abs(np.asarray(remaining, dtype=float))
    return change * (np.sqrt(1.0 + 8.0 * d / change) - 1.0) / 2.0


def goal_configuration(scenario: Scenario, q: np.ndarray) -> np.ndarray:
    """Where the joints are headed: the joint goal, or the position IK solution nearest
    ``q`` (damped least squares from ``q``, a few iterations)."""
    spec = scenario.goal_spec
    if spec.q is not None:
        return np.asarray(spec.q, dtype=float)
    return solve_ik(scenario.robot, scenario.goal, q, iterations=BRAKE_IK_ITERATIONS)[0]


def step_bounds(
    backend: Backend,
    q_prev: np.ndarray,
    dt: float,
    q_before: np.ndarray | None = None,
    target: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The DE box of one step: joint limits intersected with ``q_prev +- w_max dt / k``
    (``k`` = :data:`SPLINE_OVERSHOOT`) and, around the previous step's continuation
    ``q_prev + (q_prev - q_before)`` (``q_before`` None: from rest), ``+- a_max dt^2``
    (:func:`step_change`).  Given the configuration the joints are headed for
    (``target``, :func:`goal_configuration`), the velocity part shrinks per joint to
    :func:`braking_reach` of the joint's remaining distance, so that the arm can still
    stop at the goal within the acceleration box."""
    robot = backend.robot
    change = step_change(robot, dt)
    reach_ = robot.velocity_limit * dt / SPLINE_OVERSHOOT
    if target is not None:
        reach_ = np.minimum(reach_, braking_reach(target - q_prev, change))
    lower, upper = (
        np.maximum(robot.lower, q_prev - reach_),
        np.minimum(robot.upper, q_prev + reach_),
    )
    ahead = q_prev if q_before is None else 2.0 * q_prev - q_before
    low, high = np.maximum(lower, ahead - change), np.minimum(upper, ahead + change)
    # where the continuation leaves the velocity box, brake as hard as allowed
    low, high = np.minimum(low, upper), np.maximum(high, lower)
    return low, high


def plan_greedy(request: Request) -> Plan:
    """``method = "greedy"``: the paper's loop, as it is."""
    return run_greedy(
        request.scenario,
        request.backend,
        request.on_waypoint,
        request.optimizer,
        budget=request.budget,
        progress=request.on_progress,
    )


def run_greedy(
    scenario: Scenario,
    backend: Backend,
    on_waypoint: WaypointCallback | None,
    optimizer: WaypointOptimizer,
    rescuer: Rescuer | None = None,
    stop_on_stall: bool = False,
    budget: Budget | None = None,
    progress: Callable[[str], None] | None = None,
) -> Plan:
    """The greedy loop (module docstring); ``rescuer`` is called when it is cornered or
    stalled (:mod:`deplan.planning.rescue`), ``stop_on_stall`` ends it at a stall, and
    it stops when the time ``budget`` runs out."""
    budget = budget or Budget()
    run = Run.start(scenario, backend)
    run.on_progress = progress
    opts, obstacles, goal = scenario.options, scenario.world_obstacles, scenario.goal
    rng = np.random.default_rng(opts.seed)
    stopped = run.precheck(rng)
    if stopped is not None:
        return dataclasses.replace(stopped, method=opts.method)
    grid = grid_size(scenario.robot, opts.dt, obstacles.max_speed, opts.cost.safety_margin)
    log.debug("collision sweep: %d grid intervals per step", grid)
    q, records = run.q, run.records
    error = float(np.linalg.norm(backend.ee_position(q[0][None])[0] - goal))
    best_error, progress_at, rescued_at, rescues = error, 0, None, 0
    i = 0
    spec = scenario.goal_spec
    extra = None if spec.is_position_only else goal_term(pose_kinematics(scenario.robot), spec)

    change = step_change(scenario.robot, opts.dt)

    def arrived(error: float) -> bool:
        return _arrived(scenario, q, error, change)

    while len(q) - 1 < opts.max_steps and not arrived(error):
        if budget.expired():
            break
        i = len(q)
        q_prev = q[-1]
        cost = StepCost(
            backend, obstacles, goal, q_prev, (i - 1) * opts.dt, opts.dt, opts.cost, grid, extra
        )
        before = q[-2] if len(q) > 1 else None
        target = goal_configuration(scenario, q_prev)
        lower, upper = step_bounds(backend, q_prev, opts.dt, before, target)
        result = optimizer(cost, lower, upper, rng, opts.de)
        run.evaluations += result.nfev
        terms = cost.terms(result.x[None])
        # no step keeps the margin (an obstacle is overtaking the arm): rescue before the
        # step is taken
        cornered = float(terms.clearance[0]) < min(opts.cost.safety_margin, cost.start_clearance)
        if rescuer is not None and cornered and rescues < rescuer.attempts:
            rescues += 1
            rescued_at = rescuer(run, rescues, "cornered")
            if rescued_at is not None:
                break
        q.append(result.x)
        error = float(terms.distance[0])
        records.add(terms, result.history)
        if on_waypoint is not None:
            on_waypoint(Waypoint(i, result.x, error, result.fun))
        if error < best_error - STALL_PROGRESS:
            best_error, progress_at = error, i
        if stop_on_stall and i - progress_at >= opts.stall_steps:
            break
        stalled = i - progress_at >= opts.stall_steps and not arrived(error)
        if rescuer is not None and stalled and rescues < rescuer.attempts:
            rescues += 1
            rescued_at = rescuer(run, rescues, "stalled")
            if rescued_at is not None:
                break
            progress_at = i  # give the greedy loop another stall period
    result = run.conclude()
    return dataclasses.replace(result, method=opts.method, rescued_at_step=rescued_at)


def _arrived(scenario: Scenario, q: list, error: float, change: np.ndarray) -> bool:
    """Within the goal tolerance (position, and orientation or joints where asked), with
    the last step no larger than ``change``: still moving, the spline could not stop
    within a_max at the end."""
    opts, spec = scenario.options, scenario.goal_spec
    if error > opts.goal_tolerance:
        return False
    if len(q) > 1 and (np.abs(q[-1] - q[-2]) > change * (1.0 + 1e-9)).any():
        return False
    return spec.is_position_only or goal_errors(scenario.robot, scenario.goal, spec, q[-1]).met(
        opts.goal_tolerance, spec
    )
