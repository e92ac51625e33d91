"""The feasibility engine: a valid motion of a scenario, fast, or an honest "not found".

One attempt: the goal configurations (:mod:`.goals`), a space-time RRT-Connect search
(:mod:`.search`) over the edge limits (:mod:`.limits`: the robot's speed and acceleration
limits times a headroom :data:`FRACTION`), shortcuts (:mod:`.timing`), and the path sampled
every ``dt`` into waypoints.  The caller checks the waypoints as every plan is checked
(``accept``: the executed spline, continuously in time, within every limit); an attempt
that fails there, or finds nothing in its time, is followed by another: every second
attempt keeps only a tenth of the safety margin (:data:`NARROW`; a valid motion needs only a
positive clearance, and a corridor narrower than the margin is still a way through), after
every two a timed search looks further ahead (its horizon doubled), and after each motion
the checks refused the edges use less of the limits (times :data:`SLOWER`),
until one is accepted or the time runs out.  It never claims that no motion exists: it
says what it tried.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from deplan.backends.kernel_backend import KernelBackend
from deplan.config.scenario import Scenario
from deplan.planning.feasible.checker import Checker
from deplan.planning.feasible.goals import MOST, goal_configurations
from deplan.planning.feasible.limits import EdgeLimits
from deplan.planning.feasible.search import SpaceTimeSearch
from deplan.planning.feasible.timing import shortcut, timed, waypoints
from deplan.planning.scenario_backend import scenario_backend

log = logging.getLogger(__name__)

#: the share of the speed and acceleration limits a first attempt's edges may use
FRACTION = 0.9
#: the headroom of each attempt after one whose motion was refused
SLOWER = 0.7
#: the largest joint move (rad) of one extension of a tree
STEP = 0.5
#: random shortcut attempts on a found path
SHORTCUTS = 60
#: the share of the safety margin every second attempt keeps
NARROW = 0.1
#: the smallest clearance (m) the engine keeps when the safety margin is below it
MIN_MARGIN = 1e-3
#: how long (s) the start's own clearance bounds the margin of a timed search
START_WINDOW = 0.3
#: a timed search's first horizon: this many times the fastest straight move, plus HORIZON_PAD s
HORIZON_FACTOR, HORIZON_PAD = 3.0, 2.0


@dataclass(frozen=True, eq=False)
class Attempt:
    """What one attempt found: waypoints ``q`` (``dt`` apart; None when the search found no
    path), the search's rounds, the states it checked, and its seconds."""

    q: np.ndarray | None
    rounds: int
    samples: int
    seconds: float
    reason: str = ""


class Engine:
    """The engine for one scenario (module docstring)."""

    def __init__(self, scenario: Scenario, backend: KernelBackend) -> None:
        opts = scenario.options
        self.scenario = scenario
        self.safety = self.margin = max(opts.cost.safety_margin, MIN_MARGIN)
        self.checker = Checker(backend, scenario.world_obstacles, self.margin)
        self.timed = self.checker.moving
        self.dt = opts.dt
        self.fixed = opts.duration is not None
        self.latest = opts.max_steps * opts.dt  # the longest motion the plan may hold (s)
        #: motions of earlier attempts that the plan's checks refused (each one makes the
        #: next attempts' edges use less of the limits)
        self.refused = 0
        self.goals: list[np.ndarray] | None = None

    def attempt(
        self,
        rng: np.random.Generator,
        expired: Callable[[], bool],
        round_: int = 0,
        rounds: int | None = None,
    ) -> Attempt:
        """One attempt (module docstring) of at most ``rounds`` search rounds (None: until
        ``expired``); ``round_`` counts the attempts before it."""
        began = time.perf_counter()
        checker, scenario = self.checker, self.scenario
        samples = checker.samples
        if self.goals is None or (round_ > 0 and len(self.goals) < MOST):
            # the first attempt's goals, and more from fresh IK starts after one that failed
            checker.keep(MIN_MARGIN)  # goals inside the margin may still be arrived at
            self.goals = goal_configurations(scenario, checker, rng, self.goals or [])
            self.margin = self._endpoint_margin()
        if not self.goals:
            return Attempt(
                None, 0, checker.samples - samples, 0.0, "no goal configuration is clear"
            )
        level = round_ // 2
        margin = self.margin if round_ % 2 == 0 else max(NARROW * self.margin, MIN_MARGIN)
        checker.keep(margin)
        limits = EdgeLimits.of(scenario.robot, FRACTION * SLOWER**self.refused, 2.0 * self.dt)
        q0 = scenario.start
        horizon = self._horizon(limits, q0, level)
        search = SpaceTimeSearch(checker, limits, rng, self.timed, horizon, STEP)
        path = search.run(q0, self.goals, expired, rounds)
        if path is None:
            return self._failed(search, samples, began, "the search found no path in the time")
        Q, T = path
        Q, T = shortcut(checker, Q, T, rng, SHORTCUTS, expired)
        if not self.timed:
            T = timed(Q, limits)
        if self.fixed and not self.timed and T[-1] <= self.latest:
            T = T * (self.latest / T[-1])  # a static world's motion stretched to the duration
        q = waypoints(Q, T, self.dt)
        if len(q) - 1 > round(self.latest / self.dt):
            why = f"the path found needs {T[-1]:.2f} s, more than the plan may last"
            return self._failed(search, samples, began, why)
        return Attempt(q, search.rounds, checker.samples - samples, time.perf_counter() - began)

    def _failed(self, search: SpaceTimeSearch, samples: int, began: float, why: str) -> Attempt:
        used = self.checker.samples - samples
        return Attempt(None, search.rounds, used, time.perf_counter() - began, why)

    def _endpoint_margin(self) -> float:
        """The margin the full-margin attempts keep: the safety margin, or less when the start
        (over its first :data:`START_WINDOW` s) or every goal configuration (in a static
        world) lies closer than it to an obstacle -- nine tenths of that clearance, at least
        :data:`MIN_MARGIN`."""
        # the arm needs time to leave its start: its clearance there over the first
        # START_WINDOW s (an obstacle may be closing in) bounds what any motion keeps
        times = np.linspace(0.0, START_WINDOW if self.timed else 0.0, 11)
        start = np.repeat(self.scenario.start[None], len(times), axis=0)
        closest = float(self.checker.clearance(start, times).min())
        if self.goals and not self.timed:
            goal = self.checker.clearance(np.array(self.goals), np.zeros(len(self.goals)))
            closest = min(closest, float(goal.max()))
        return max(MIN_MARGIN, min(self.safety, 0.9 * closest))

    def _horizon(self, limits: EdgeLimits, q0: np.ndarray, round_: int) -> float:
        """The latest arrival (s) of a timed search: all of a fixed duration, else a few
        times the fastest straight move to the farthest goal, doubled each attempt."""
        if self.fixed:
            return self.latest
        fastest = max(float(limits.shortest(g - q0)) for g in self.goals)
        return min(self.latest, (HORIZON_FACTOR * fastest + HORIZON_PAD) * 2.0**round_)


def engine_backend(scenario: Scenario, backend) -> KernelBackend:
    """``backend`` when it is the compiled kernel's, else a kernel backend for the scenario's
    world (the engine always searches on compiled checks; the plan is checked on ``backend``)."""
    if isinstance(backend, KernelBackend):
        return backend
    return scenario_backend(scenario, "kernel")
