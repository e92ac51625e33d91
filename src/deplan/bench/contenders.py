"""The planners the benchmark compares, each a planning function of the methods' one shape,
``(Request) -> Plan``, planned through :func:`deplan.planning.plan`: scenario in, plan out.

* ``deplan`` -- deplan as the scenario configures it (its ``[planner] method``);
* ``greedy``, ``path``, ``rescue`` -- deplan's three methods (:func:`deplan.planning.plan`),
  all with the sound ``clearance`` obstacle model;
* ``de-paper``, ``de-paper-basic`` -- the greedy loop with the paper's two
  obstacle models;
* ``scipy-de``, ``ga``, ``pso``, ``cmaes``, ``random`` -- the greedy loop and cost,
  each waypoint chosen by another optimiser with the same evaluation budget
  (:mod:`deplan.optimize.adapters`);
* ``straight`` -- straight joint interpolation, at the velocity limits, to the
  IK solution nearest the start; ignores obstacles;
* ``rrt-connect`` -- OMPL's RRT-Connect in joint space, replanned every
  ``horizon`` against the obstacles (any shape, the floor included) where they are, each
  held to clear the safety margin plus the distance it can travel before the next replan
  (its speed bound, ``ObstacleSet.speeds``), then followed at the velocity limits.
  Replanning was chosen over planning in joint x time: RRT-Connect grows a tree
  from the goal too, and in joint x time the goal's arrival time is unknown.  Not
  bit-reproducible: OMPL's random generator is seeded once per process.

Every plan is then checked by the same final check (and, in the runner, by
the independent validator).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from deplan.config.scenario import Scenario
from deplan.optimize import adapters as optimizers
from deplan.planning import ompl_rrt, plan
from deplan.planning.ik import ik_solutions
from deplan.planning.result import Plan
from deplan.planning.run import Request, Run
from deplan.registry import Entry, Registry


@dataclass(frozen=True)
class Contender(Entry):
    """A planner the benchmark compares.  ``target`` is a planning function of the methods'
    one shape, ``(Request) -> Plan`` (None: the scenario's own ``[planner] method``);
    ``configure`` changes the scenario's options first (the method, the obstacle model);
    ``optimizer`` picks each greedy waypoint; ``deterministic``: the same rows on every run.
    Every contender plans through :func:`deplan.planning.plan`, so each gets the same time
    budget, fixed duration and final check."""

    configure: Callable[[Scenario], Scenario] | None = None
    optimizer: Callable | None = None
    deterministic: bool = True

    def run(self, scenario: Scenario) -> Plan:
        """Plan ``scenario`` as this contender does."""
        if self.configure is not None:
            scenario = self.configure(scenario)
        return plan(scenario, optimizer=self.optimizer, method=self.load())


def _with_model(model: str) -> Callable[[Scenario], Scenario]:
    def configure(scenario: Scenario) -> Scenario:
        cost = dataclasses.replace(scenario.options.cost, obstacle_model=model)
        return scenario.with_options(cost=cost, method="greedy")

    return configure


def _with_method(method: str) -> Callable[[Scenario], Scenario]:
    def configure(scenario: Scenario) -> Scenario:
        return scenario.with_options(method=method)

    return configure


def _goal_configuration(attempt: Run, rng: np.random.Generator) -> np.ndarray | None:
    scenario = attempt.scenario
    solutions = ik_solutions(scenario.robot, scenario.goal, scenario.start, rng)
    return solutions[0] if solutions else None


def follow(
    q_from: np.ndarray, path: list[np.ndarray], step: np.ndarray, count: int
) -> list[np.ndarray]:
    """Up to ``count`` waypoints along the polyline ``path`` from ``q_from``, each moving no
    joint by more than ``step`` (rad): the path followed at the velocity limits."""
    out: list[np.ndarray] = []
    current = np.asarray(q_from, dtype=float)
    for target in path:
        delta = np.asarray(target, dtype=float) - current
        n = int(math.ceil(float(np.max(np.abs(delta) / step)) - 1e-12)) if delta.any() else 0
        for k in range(1, n + 1):
            out.append(current + delta * k / n)
            if len(out) == count:
                return out
        current = np.asarray(target, dtype=float)
    return out


def straight_line(request: Request) -> Plan:
    """Straight joint interpolation at the velocity limits to the IK solution nearest the
    start, ignoring obstacles (a planning method: ``(Request) -> Plan``)."""
    scenario = request.scenario
    attempt = Run.start(scenario, request.backend)
    rng = np.random.default_rng(scenario.options.seed)
    stopped = attempt.precheck(rng)
    if stopped is not None:
        return stopped
    goal_q = _goal_configuration(attempt, rng)
    if goal_q is not None:
        step = scenario.robot.velocity_limit * scenario.options.dt
        attempt.q += follow(scenario.start, [goal_q], step, scenario.options.max_steps)
    return attempt.conclude()


def rrt_connect(request: Request, horizon: float = 0.5, solve_time: float = 0.5) -> Plan:
    """OMPL's RRT-Connect, replanned every ``horizon`` s (see the module docstring; a
    planning method: ``(Request) -> Plan``; the set-up: :mod:`deplan.planning.ompl_rrt`)."""
    scenario = request.scenario
    space = ompl_rrt.JointSpace(scenario.robot.lower, scenario.robot.upper)
    attempt = Run.start(scenario, request.backend)
    opts, robot = scenario.options, scenario.robot
    rng = np.random.default_rng(opts.seed)
    stopped = attempt.precheck(rng)
    if stopped is not None:
        return stopped
    goal_q = _goal_configuration(attempt, rng)
    if goal_q is None:
        return attempt.conclude()
    obstacles, backend = scenario.world_obstacles, attempt.backend
    margin = opts.cost.safety_margin
    # each obstacle grown by how far it can move before the next replan (its speed bound,
    # keyframes included): its clearance must exceed the margin by that much
    grow = obstacles.speeds * horizon
    step = robot.velocity_limit * opts.dt
    period = max(1, int(round(horizon / opts.dt)))
    while len(attempt.q) - 1 < opts.max_steps:
        q_now = attempt.q[-1]
        if np.abs(q_now - goal_q).max() < 1e-9:
            break
        t_now = (len(attempt.q) - 1) * opts.dt
        valid = ompl_rrt.clearance_check(backend, obstacles.at(t_now), grow, margin)
        found = space.search(q_now, goal_q, valid, solve_time)
        path = list(found[1:]) if found is not None else []
        moves = follow(q_now, path, step, period) if path else []
        attempt.q += moves or [q_now.copy()] * period  # no way found: hold still
    attempt.evaluations += space.checks
    del attempt.q[opts.max_steps + 1 :]
    return attempt.conclude()


GREEDY = _with_method("greedy")

CONTENDERS = Registry(
    "planner",
    (
        Contender("deplan", None, "deplan with the scenario's [planner] method"),
        Contender("greedy", None, "the paper's greedy loop, DE, clearance model", GREEDY),
        Contender(
            "path", None, "whole-path DE seeded with the greedy plan", _with_method("path")
        ),
        Contender(
            "rescue",
            None,
            "greedy, handing over to the whole-path search on a stall",
            _with_method("rescue"),
        ),
        Contender(
            "de-paper", None, "greedy DE, the paper's refined obstacle model", _with_model("paper")
        ),
        Contender(
            "de-paper-basic",
            None,
            "greedy DE, the paper's basic obstacle model",
            _with_model("paper-basic"),
        ),
        Contender(
            "scipy-de",
            None,
            "greedy, scipy differential_evolution per waypoint",
            GREEDY,
            optimizers.scipy_de,
        ),
        Contender("ga", None, "greedy, pymoo GA per waypoint", GREEDY, optimizers.pymoo_ga),
        Contender("pso", None, "greedy, pymoo PSO per waypoint", GREEDY, optimizers.pymoo_pso),
        Contender("cmaes", None, "greedy, CMA-ES (cma) per waypoint", GREEDY, optimizers.cma_es),
        Contender(
            "random", None, "greedy, random search per waypoint", GREEDY, optimizers.random_search
        ),
        Contender(
            "straight", straight_line, "straight joint line to an IK solution, ignores obstacles"
        ),
        Contender(
            "rrt-connect",
            rrt_connect,
            "OMPL RRT-Connect, replanned every 0.5 s",
            deterministic=False,
        ),
    ),
)


def contender(name: str) -> Contender:
    return CONTENDERS.entry(name)
