"""The paper's planner: one DE solve per waypoint, obstacles advanced each step.

Main loop (the paper's Sec. IV): from the start, for i = 1, 2, ... the
waypoint ``q_i`` (reached at ``t_i = i dt``) is the DE minimiser of the
step cost (:mod:`deplan.cost`) over the box

    [max(lower, q_{i-1} - w_max dt), min(upper, q_{i-1} + w_max dt)]

(joint limits intersected with what the velocity limits allow in one step),
until the end effector is within ``goal_tolerance`` of the goal or
``max_steps`` waypoints were placed.

Before planning: ``goal_unreachable`` if no configuration within the joint
limits puts the end effector within tolerance of the goal (:mod:`deplan.reach`),
``start_in_collision`` if the start overlaps an obstacle at t = 0.  After
planning the whole path is checked for collisions continuously in time
(:mod:`deplan.path_check`), whatever obstacle model drove the search, and the
status is ``reached`` only when the goal was reached and the check passed;
``collision`` when the path collides; ``not_reached`` otherwise.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from deplan import de, reach
from deplan.backends import Backend, make_backend
from deplan.cost import StepCost
from deplan.metrics import motion_metrics
from deplan.path_check import check_path
from deplan.plan import Plan
from deplan.scenario import Scenario
from deplan.sweep import grid_size

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Waypoint:
    """What :func:`plan` reports after each DE solve (for progress bars and live viewers)."""

    index: int
    q: np.ndarray
    goal_error: float
    cost: float


WaypointCallback = Callable[[Waypoint], None]


def step_bounds(backend: Backend, q_prev: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The DE box of one step: joint limits intersected with ``q_prev +- w_max dt``."""
    robot = backend.robot
    reach_ = robot.velocity_limit * dt
    return np.maximum(robot.lower, q_prev - reach_), np.minimum(robot.upper, q_prev + reach_)


def plan(
    scenario: Scenario,
    backend: Backend | None = None,
    on_waypoint: WaypointCallback | None = None,
) -> Plan:
    """Plan ``scenario`` with its options; ``backend`` overrides the one the options name."""
    began = time.perf_counter()
    opts = scenario.options
    obstacles = scenario.obstacle_set
    if backend is None:
        backend = make_backend(opts.backend, scenario.robot, obstacles.radii)
    rng = np.random.default_rng(opts.seed)
    goal = scenario.goal
    q = [scenario.start.copy()]
    records: dict[str, list] = {k: [] for k in ("dP", "K", "A", "F", "history")}
    evaluations = 0

    robot = scenario.robot

    def finish(status: str, message: str, path_check=None) -> Plan:
        Q = np.array(q)
        ee = backend.ee_position(Q)
        distances = np.linalg.norm(ee - goal, axis=1)
        return Plan(
            status=status,
            message=message,
            robot=scenario.robot,
            dt=opts.dt,
            q=Q,
            ee=ee,
            goal=goal.copy(),
            goal_tolerance=opts.goal_tolerance,
            obstacles=obstacles,
            goal_error=float(distances[-1]),
            planning_time_s=time.perf_counter() - began,
            evaluations=evaluations,
            backend=backend.name,
            obstacle_model=opts.cost.obstacle_model,
            seed=opts.seed,
            potential_change=np.array(records["dP"]),
            kinetic=np.array(records["K"]),
            goal_distance=distances,
            obstacle_term=np.array(records["A"]),
            cost=np.array(records["F"]),
            history=tuple(records["history"]),
            path_check=path_check,
            start=scenario.start.copy(),
            safety_margin=opts.cost.safety_margin,
            metrics=motion_metrics(robot.model, robot.ee_frame_id, Q, opts.dt, goal),
        )

    _, closest = reach.closest_configuration(backend, goal, rng)
    evaluations += reach.SEARCH.population * (reach.SEARCH.generations + 1)
    if closest > opts.goal_tolerance:
        return finish(
            "goal_unreachable",
            f"goal {np.round(goal, 4).tolist()} m is out of reach: the closest the end effector "
            f"gets within its joint limits is {closest:.4f} m (tolerance {opts.goal_tolerance} m)",
        )
    start_check = check_path(backend, q[0][None], opts.dt, obstacles, opts.check_resolution)
    if start_check.min_clearance < 0:
        return finish(
            "start_in_collision",
            f"the start configuration is in collision at t = 0 (with an obstacle or itself), "
            f"by {-start_check.min_clearance:.4f} m",
            start_check,
        )
    if start_check.min_clearance < opts.cost.safety_margin:
        log.warning(
            "start is %.4f m from a collision, inside the safety margin", start_check.min_clearance
        )

    grid = grid_size(scenario.robot, opts.dt, obstacles.max_speed, opts.cost.safety_margin)
    log.debug("collision sweep: %d grid intervals per step", grid)
    error = float(np.linalg.norm(backend.ee_position(q[0][None])[0] - goal))
    for i in range(1, opts.max_steps + 1):
        if error <= opts.goal_tolerance:
            break
        q_prev = q[-1]
        cost = StepCost(
            backend, obstacles, goal, q_prev, (i - 1) * opts.dt, opts.dt, opts.cost, grid
        )
        lower, upper = step_bounds(backend, q_prev, opts.dt)
        result = de.minimize(cost, lower, upper, rng, opts.de)
        evaluations += result.nfev
        terms = cost.terms(result.x[None])
        q.append(result.x)
        error = float(terms.distance[0])
        records["dP"].append(float(terms.potential_change[0]))
        records["K"].append(float(terms.kinetic[0]))
        records["A"].append(float(terms.obstacle[0]))
        records["F"].append(float(terms.cost[0]))
        records["history"].append(result.history)
        if on_waypoint is not None:
            on_waypoint(Waypoint(i, result.x, error, result.fun))

    check = check_path(backend, np.array(q), opts.dt, obstacles, opts.check_resolution)
    reached = error <= opts.goal_tolerance
    steps = len(q) - 1
    if not check.collision_free:
        return finish(
            "collision",
            f"the path collides: clearance {check.min_clearance:.4f} m at t = "
            f"{check.time_of_min:.3f} s (checked every {check.resolution} m of motion)",
            check,
        )
    if not reached:
        return finish(
            "not_reached",
            f"goal not reached after {steps} steps: {error:.4f} m from the goal "
            f"(tolerance {opts.goal_tolerance} m)",
            check,
        )
    return finish(
        "reached",
        f"goal reached in {steps} steps ({steps * opts.dt:.2f} s), {error * 1000:.2f} mm from it, "
        f"collision-free (min clearance {check.min_clearance:.4f} m)",
        check,
    )
