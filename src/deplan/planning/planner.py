"""deplan's planners: the paper's greedy loop, the whole-path method, and greedy with rescue.

``[planner] method`` (:func:`plan`):

* ``greedy`` -- the paper's loop, below;
* ``path`` -- whole-path DE in joules (:mod:`deplan.planning.whole_path`), seeded with the
  greedy plan; the cheaper of the two is kept, and when neither reaches the goal the
  greedy loop with rescues (below) is tried last;
* ``rescue`` -- the greedy loop, handing over to the whole-path search when it stalls
  (``stall_steps`` steps without 1 mm of progress) or is cornered (its best step comes
  closer than the safety margin to a collision): from its last waypoint, then from
  half-way back, then from the start (at most ``RESCUE_ATTEMPTS`` searches).

Greedy loop (the paper's Sec. IV): from the start, for i = 1, 2, ... the
waypoint ``q_i`` (reached at ``t_i = i dt``) is the DE minimiser of the
step cost (:mod:`deplan.planning.cost`) over the box

    [max(lower, q_{i-1} - w_max dt), min(upper, q_{i-1} + w_max dt)]

(joint limits intersected with what the velocity limits allow in one step),
until the end effector is within ``goal_tolerance`` of the goal or
``max_steps`` waypoints were placed.

Every method shares :class:`Attempt`: before planning, ``goal_unreachable`` if
no configuration within the joint limits puts the end effector within
tolerance of the goal (:mod:`deplan.planning.reach`), ``start_in_collision`` if the
start overlaps an obstacle (or itself) at t = 0.  After
planning the whole path is checked for collisions continuously in time
(:mod:`deplan.collision.path_check`), whatever obstacle model drove the search, and the
status is ``reached`` only when the goal was reached and the check passed;
``collision`` when the path collides; ``not_reached`` otherwise.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from deplan.optimize import de
from deplan.planning import reach
from deplan.backends import Backend, make_backend
from deplan.planning.cost import StepCost
from deplan.motion.metrics import motion_metrics
from deplan.collision.path_check import check_path
from deplan.planning.whole_path import PathProblem, plan_path
from deplan.io.plan_file import Plan
from deplan.config.scenario import Scenario
from deplan.collision.sweep import grid_size

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Waypoint:
    """What :func:`plan` reports after each DE solve (for progress bars and live viewers)."""

    index: int
    q: np.ndarray
    goal_error: float
    cost: float


WaypointCallback = Callable[[Waypoint], None]
#: A greedy step closer to the goal by less than this (m) is no progress (see stall_steps).
STALL_PROGRESS = 1e-3
#: Whole-path searches a rescued greedy loop may try (see :func:`_rescue`).
RESCUE_ATTEMPTS = 3
#: A per-waypoint optimiser: ``(cost, lower, upper, rng, de_options) -> result`` where the
#: result has ``x``, ``fun``, ``nfev`` and ``history`` like :class:`deplan.optimize.de.DEResult`, and
#: the DE options give the evaluation budget, ``population * (generations + 1)``.
WaypointOptimizer = Callable[..., de.DEResult]


def step_bounds(backend: Backend, q_prev: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The DE box of one step: joint limits intersected with ``q_prev +- w_max dt``."""
    robot = backend.robot
    reach_ = robot.velocity_limit * dt
    return np.maximum(robot.lower, q_prev - reach_), np.minimum(robot.upper, q_prev + reach_)


@dataclass
class Attempt:
    """A planning run in progress: its backend, waypoints and bookkeeping.

    Shared by every planner (the greedy loop here, the benchmark's contenders) so
    that all of them get the same pre-checks, final check and :class:`Plan`.
    """

    scenario: Scenario
    backend: Backend
    began: float
    q: list[np.ndarray]
    evaluations: int = 0
    #: the whole-path search's history when its motion is used (Plan.search_history)
    search_history: np.ndarray | None = None
    records: dict[str, list] = field(
        default_factory=lambda: {k: [] for k in ("dP", "K", "A", "F", "history")}
    )

    @classmethod
    def start(cls, scenario: Scenario, backend: Backend | None = None) -> Attempt:
        opts = scenario.options
        if backend is None:
            backend = make_backend(opts.backend, scenario.robot, scenario.obstacle_set.radii)
        return cls(scenario, backend, time.perf_counter(), [scenario.start.copy()])

    def precheck(self, rng: np.random.Generator) -> Plan | None:
        """The plan of a scenario that cannot be planned (goal out of reach, start in
        collision), or None."""
        opts, goal = self.scenario.options, self.scenario.goal
        _, closest = reach.closest_configuration(self.backend, goal, rng)
        self.evaluations += reach.SEARCH.population * (reach.SEARCH.generations + 1)
        if closest > opts.goal_tolerance:
            return self.finish(
                "goal_unreachable",
                f"goal {np.round(goal, 4).tolist()} m is out of reach: the closest the end "
                f"effector gets within its joint limits is {closest:.4f} m (tolerance "
                f"{opts.goal_tolerance} m)",
            )
        check = check_path(
            self.backend,
            self.q[0][None],
            opts.dt,
            self.scenario.obstacle_set,
            opts.check_resolution,
        )
        if check.min_clearance < 0:
            return self.finish(
                "start_in_collision",
                f"the start configuration is in collision at t = 0 (with an obstacle or itself), "
                f"by {-check.min_clearance:.4f} m",
                check,
            )
        if check.min_clearance < opts.cost.safety_margin:
            log.warning(
                "start is %.4f m from a collision, inside the safety margin", check.min_clearance
            )
        return None

    def conclude(self) -> Plan:
        """Check the whole path continuously in time and give it its status."""
        opts = self.scenario.options
        Q = np.array(self.q)
        error = float(np.linalg.norm(self.backend.ee_position(Q[-1:])[0] - self.scenario.goal))
        check = check_path(
            self.backend, Q, opts.dt, self.scenario.obstacle_set, opts.check_resolution
        )
        steps = len(Q) - 1
        if not check.collision_free:
            return self.finish(
                "collision",
                f"the path collides: clearance {check.min_clearance:.4f} m at t = "
                f"{check.time_of_min:.3f} s (checked every {check.resolution} m of motion)",
                check,
            )
        if error > opts.goal_tolerance:
            return self.finish(
                "not_reached",
                f"goal not reached after {steps} steps: {error:.4f} m from the goal "
                f"(tolerance {opts.goal_tolerance} m)",
                check,
            )
        return self.finish(
            "reached",
            f"goal reached in {steps} steps ({steps * opts.dt:.2f} s), {error * 1000:.2f} mm "
            f"from it, collision-free (min clearance {check.min_clearance:.4f} m)",
            check,
        )

    def finish(self, status: str, message: str, path_check=None) -> Plan:
        scenario, backend, opts = self.scenario, self.backend, self.scenario.options
        robot, goal = scenario.robot, scenario.goal
        Q = np.array(self.q)
        ee = backend.ee_position(Q)
        distances = np.linalg.norm(ee - goal, axis=1)
        records = self.records
        missing = len(Q) - 1 - len(records["dP"])
        if missing > 0:  # steps a planner took without the greedy cost's terms
            records["dP"], records["K"] = (list(x) for x in step_energies(backend, Q, opts.dt))
            records["A"] = records["A"] + [float("nan")] * missing
            records["F"] = records["F"] + [float("nan")] * missing
        return Plan(
            status=status,
            message=message,
            robot=robot,
            dt=opts.dt,
            q=Q,
            ee=ee,
            goal=goal.copy(),
            goal_tolerance=opts.goal_tolerance,
            obstacles=scenario.obstacle_set,
            goal_error=float(distances[-1]),
            planning_time_s=time.perf_counter() - self.began,
            evaluations=self.evaluations,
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
            search_history=self.search_history,
            metrics=motion_metrics(robot.model, robot.ee_frame_id, Q, opts.dt, goal),
        )


def step_energies(backend: Backend, Q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Per step i >= 1: ``|P(q_i) - P(q_{i-1})|`` and ``K(q_i, (q_i - q_{i-1}) / dt)`` (J)."""
    Q = np.atleast_2d(Q)
    if len(Q) < 2:
        return np.zeros(0), np.zeros(0)
    potential = backend.potential_energy(Q)
    kinetic = backend.kinetic_energy(Q[1:], np.diff(Q, axis=0) / dt)
    return np.abs(np.diff(potential)), kinetic


def plan(
    scenario: Scenario,
    backend: Backend | None = None,
    on_waypoint: WaypointCallback | None = None,
    optimizer: WaypointOptimizer = de.minimize,
) -> Plan:
    """Plan ``scenario`` with its options; ``backend`` overrides the one the options name.

    ``[planner] method`` picks the planner: ``greedy`` (the paper's loop), ``path``
    (whole-path DE, :mod:`deplan.planning.whole_path`, seeded with the greedy plan; the greedy
    plan is kept when the whole-path search finds nothing better that is valid) or
    ``rescue`` (greedy, handing over to the whole-path search when it stalls).
    ``optimizer`` picks each greedy waypoint (deplan's DE/rand/1/bin by default); the
    benchmark swaps in other optimisers with the same evaluation budget.
    """
    method = scenario.options.method
    if backend is None:
        backend = make_backend(
            scenario.options.backend, scenario.robot, scenario.obstacle_set.radii
        )
    if method == "path":
        return _plan_path(scenario, backend, on_waypoint, optimizer)
    return _plan_greedy(scenario, backend, on_waypoint, optimizer, rescue=method == "rescue")


def _path_problem(scenario: Scenario, backend: Backend, q0: np.ndarray, step: int) -> PathProblem:
    opts = scenario.options
    return PathProblem(
        scenario.robot,
        backend,
        scenario.obstacle_set,
        scenario.goal,
        q0,
        step * opts.dt,
        opts.dt,
        opts.max_steps - step,
        opts.goal_tolerance,
        opts.cost.safety_margin,
        scenario.robot.arm_length,
        opts.path,
    )


def _plan_greedy(
    scenario: Scenario,
    backend: Backend,
    on_waypoint: WaypointCallback | None,
    optimizer: WaypointOptimizer,
    rescue: bool,
    stop_on_stall: bool = False,
) -> Plan:
    attempt = Attempt.start(scenario, backend)
    opts, obstacles, goal = scenario.options, scenario.obstacle_set, scenario.goal
    rng = np.random.default_rng(opts.seed)
    stopped = attempt.precheck(rng)
    if stopped is not None:
        return dataclasses.replace(stopped, method=opts.method)
    grid = grid_size(scenario.robot, opts.dt, obstacles.max_speed, opts.cost.safety_margin)
    log.debug("collision sweep: %d grid intervals per step", grid)
    q, records = attempt.q, attempt.records
    error = float(np.linalg.norm(backend.ee_position(q[0][None])[0] - goal))
    best_error, progress_at, rescued_at, rescues = error, 0, None, 0
    i = 0
    while len(q) - 1 < opts.max_steps and error > opts.goal_tolerance:
        i = len(q)
        q_prev = q[-1]
        cost = StepCost(
            backend, obstacles, goal, q_prev, (i - 1) * opts.dt, opts.dt, opts.cost, grid
        )
        lower, upper = step_bounds(backend, q_prev, opts.dt)
        result = optimizer(cost, lower, upper, rng, opts.de)
        attempt.evaluations += result.nfev
        terms = cost.terms(result.x[None])
        # no step keeps the margin (an obstacle is overtaking the arm): rescue before the
        # step is taken
        cornered = float(terms.clearance[0]) < min(opts.cost.safety_margin, cost.start_clearance)
        if rescue and cornered and rescues < RESCUE_ATTEMPTS:
            rescues += 1
            rescued_at = _rescue(scenario, backend, attempt, rescues, "cornered")
            if rescued_at is not None:
                break
        q.append(result.x)
        error = float(terms.distance[0])
        records["dP"].append(float(terms.potential_change[0]))
        records["K"].append(float(terms.kinetic[0]))
        records["A"].append(float(terms.obstacle[0]))
        records["F"].append(float(terms.cost[0]))
        records["history"].append(result.history)
        if on_waypoint is not None:
            on_waypoint(Waypoint(i, result.x, error, result.fun))
        if error < best_error - STALL_PROGRESS:
            best_error, progress_at = error, i
        if stop_on_stall and i - progress_at >= opts.stall_steps:
            break
        stalled = i - progress_at >= opts.stall_steps and error > opts.goal_tolerance
        if rescue and stalled and rescues < RESCUE_ATTEMPTS:
            rescues += 1
            rescued_at = _rescue(scenario, backend, attempt, rescues, "stalled")
            if rescued_at is not None:
                break
            progress_at = i  # give the greedy loop another stall period
    result = attempt.conclude()
    return dataclasses.replace(result, method=opts.method, rescued_at_step=rescued_at)


def _rescue(
    scenario: Scenario, backend: Backend, attempt: Attempt, number: int, why: str
) -> int | None:
    """Rescue ``number`` (1, 2, ...) of a greedy loop that is ``why``: the whole-path search
    from its last waypoint, then (when that fails) from half-way back, then from the start
    -- the loop's last steps may be what trapped it.  On success the attempt's path is
    cut there and the motion found appended; returns the step it starts from, or None."""
    q, records = attempt.q, attempt.records
    last = len(q) - 1
    step = round(last * (1.0 - (number - 1) / max(RESCUE_ATTEMPTS - 1, 1)))
    log.info("greedy loop %s at step %d: whole-path search from step %d", why, last, step)
    problem = _path_problem(scenario, backend, q[step], step)
    rng = np.random.default_rng([scenario.options.seed, last, step])
    found, evaluations = plan_path(problem, rng)
    attempt.evaluations += evaluations
    if found is None:
        return None
    del q[step + 1 :]
    for key in records:
        del records[key][step:]
    q.extend(found.q[1:])
    attempt.search_history = found.history
    return step


def _plan_path(
    scenario: Scenario,
    backend: Backend,
    on_waypoint: WaypointCallback | None,
    optimizer: WaypointOptimizer,
) -> Plan:
    attempt = Attempt.start(scenario, backend)
    # the greedy plan seeds the search (and stays the answer when nothing better is found);
    # a stalled one is cut short, its first steps are what help
    greedy = _plan_greedy(
        scenario, backend, on_waypoint, optimizer, rescue=False, stop_on_stall=True
    )
    if greedy.status in ("goal_unreachable", "start_in_collision"):
        return greedy
    opts = scenario.options
    problem = _path_problem(scenario, backend, scenario.start, 0)
    found, evaluations = plan_path(problem, np.random.default_rng([opts.seed, 0]), greedy.q)
    attempt.evaluations = greedy.evaluations + evaluations
    # the saving is only worth showing against a greedy plan that got there
    greedy_energy = greedy.metrics.energy.energy if greedy.reached else None
    if found is not None:
        attempt.q = list(found.q)
        attempt.search_history = found.history
        result = attempt.conclude()
        cheaper = greedy_energy is None or result.metrics.energy.energy <= greedy_energy
        if result.reached and cheaper:
            return dataclasses.replace(result, method="path", greedy_energy=greedy_energy)
        if result.reached:
            why = "; the greedy plan is kept: it costs less than the best whole-path motion found"
        else:
            why = f"; the whole-path motion was refused ({result.message}): the greedy plan is kept"
    else:
        why = "; the whole-path search found no valid motion: the greedy plan is kept"
    if not greedy.reached:
        # last resort: the greedy loop with rescues, which may search from further on
        # (its greedy steps replay those already shown: no callback for them)
        rescued = _plan_greedy(scenario, backend, None, optimizer, rescue=True)
        if rescued.reached:
            return dataclasses.replace(
                rescued,
                method="path",
                evaluations=attempt.evaluations + rescued.evaluations,
                planning_time_s=time.perf_counter() - attempt.began,
            )
    return dataclasses.replace(
        greedy,
        method="path",
        message=greedy.message + why,
        greedy_energy=greedy_energy,
        evaluations=attempt.evaluations,
        planning_time_s=time.perf_counter() - attempt.began,
    )
