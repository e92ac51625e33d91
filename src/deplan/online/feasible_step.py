"""The feasibility engine in the loop (``planner = "feasible"``): a space-time search on the
prediction at every tick, warm-started from the path it followed, the certificate on top.

At tick ``k`` the engine (:mod:`deplan.planning.feasible`) plans from ``C_(k+3)`` (where a
new motion leaves from), taken at ``t_(k+1)``, to the goal's configurations, among the
obstacles as the predictor carries them on: each observed obstacle on a straight course
from its observed centre at its observed velocity (the constant-velocity prediction, what
the engine's compiled courses hold), the floor as it is.  Its search is capped at
:data:`ROUNDS` rounds (a count: a seed gives one run on every machine).  The path it finds,
timed within the edge limits, is the **reference** the control points follow one tick
after the other within the B-spline's box, for ``horizon`` seconds, then brake to rest
(:mod:`deplan.online.follow`), as the other whole-motion planners do.  After a tick whose
proposal the certificate refused the reference is run through :data:`SLOWER` times as
fast (a slower arm brakes sooner, so it may pass nearer an obstacle), and faster again
after one it adopted.

**Warm start.**  The reference is kept from tick to tick: when what is left of it (from
``t_(k+1)`` on) is still free on the newest prediction (the engine's compiled path check)
it is followed again without a search; otherwise the engine searches anew.  Without a path,
or when the committed motion already comes to rest at the goal, the committed motion is
proposed again.  The goal configurations are found once (their IK
does not depend on the obstacles when they move).  The loop's certificate checks every
proposal's brake against the reachable sets, whatever the prediction said.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from deplan.online import follow
from deplan.online.greedy_step import Proposal
from deplan.planning.feasible.engine import Engine, engine_backend
from deplan.planning.feasible.goals import goal_configurations
from deplan.planning.feasible.timing import positions

#: search rounds a tick (each grows both trees once)
ROUNDS = 300
#: after a tick whose proposal the certificate refused, the reference is run through this
#: many times slower (down to :data:`SLOWEST`); after a certified one, it speeds up again
SLOWER, SLOWEST = 0.5, 0.05


class FeasiblePlanner:
    """``planner = "feasible"`` (module docstring)."""

    #: replanned until the arm rests at the goal (its plan reaches a horizon ahead)
    final_on_arrival = False

    def __init__(self, sim) -> None:
        self.sim = sim
        self.ticks = max(1, math.ceil(sim.options.horizon / sim.options.replan_period - 1e-9))
        self.backend = engine_backend(sim.scenario, sim.backend)
        self.goals: list[np.ndarray] | None = None
        #: the reference followed: configurations (rad) at absolute times (s)
        self.path: tuple[np.ndarray, np.ndarray] | None = None
        #: how fast the reference is run through (1: as timed within the edge limits)
        self.pace = 1.0

    def predicted(self, t0: float):
        """The scenario as the planner sees it from ``t0`` (s, its time 0): the start the arm
        leaves from is set by the caller; each observed obstacle on its predicted course."""
        sim = self.sim
        obs = sim.predictor.observation
        obstacles = []
        for j, o in enumerate(sim.scenario.obstacles):
            center = obs.centers[j] + (t0 - obs.t_obs) * obs.velocities[j]
            obstacles.append(
                dataclasses.replace(o, keyframes=None, center=center, velocity=obs.velocities[j])
            )
        return tuple(obstacles)

    def engine(self, k: int, start: np.ndarray) -> Engine:
        sim = self.sim
        t0 = (k + 1) * sim.period
        steps = max(1, math.ceil(sim.options.deadline / sim.period))
        local = dataclasses.replace(sim.scenario, start=start, obstacles=self.predicted(t0))
        local = local.with_options(dt=sim.period, max_steps=steps, duration=None)
        engine = Engine(local, self.backend)
        if self.goals is None:
            rng = np.random.default_rng([sim.scenario.options.seed, 23])
            self.goals = goal_configurations(local, engine.checker, rng)
        engine.goals = self.goals
        return engine

    def reference(self, k: int, start: np.ndarray) -> tuple[np.ndarray | None, int]:
        """The configurations the arm should be at from ``t_(k+2)`` on, one a tick
        (``(n, nq)``), or None; and the states the engine checked."""
        sim = self.sim
        t0 = (k + 1) * sim.period
        engine = self.engine(k, start)
        checker, before = engine.checker, engine.checker.samples
        if self.path is not None and self.path[1][-1] > t0:
            Q, T = self.path
            keep = T > t0
            Q = np.vstack([start[None], Q[keep]])
            T = np.concatenate([[0.0], T[keep] - t0])
            if checker.path(Q, T):
                self.path = (Q, T + t0)
                return self._ticks(Q, T), checker.samples - before
        attempt = engine.attempt(sim.rng, lambda: False, 0, ROUNDS)
        if attempt.q is None:
            self.path = None
            return None, checker.samples - before
        q = attempt.q
        T = np.arange(len(q)) * sim.period
        self.path = (q, T + t0)
        return self._ticks(q, T), checker.samples - before

    def _ticks(self, Q: np.ndarray, T: np.ndarray) -> np.ndarray:
        """The reference one tick apart from one tick after its start, run through at
        ``pace``, ``self.ticks`` long (past its end, its end)."""
        times = np.minimum(np.arange(1, self.ticks + 1) * self.sim.period * self.pace, T[-1])
        return positions(Q, T, times)

    def _set_pace(self) -> None:
        """Slower after a refusal by the certificate, faster again after an adoption."""
        ticks = self.sim.state.ticks
        if ticks and ticks[-1].status == "uncertified":
            self.pace = max(SLOWEST, self.pace * SLOWER)
        elif ticks and ticks[-1].status in ("planned", "arrived", "evading"):
            self.pace = min(1.0, self.pace / SLOWER)

    def propose(self, k: int) -> Proposal:
        sim = self.sim
        problem = sim.problem(k)
        robot, x_prev = sim.scenario.robot, problem.prefix[-1]
        self._set_pace()
        committed = np.array(sim.state.points[k + 4 :] or sim.state.points[-1:])[None]
        if sim.rest_error(committed[0, -1]) <= sim.scenario.options.goal_tolerance:
            reference, checks = None, 0  # it comes to rest at the goal: let it
        else:
            reference, checks = self.reference(k, x_prev)
        if reference is None:
            new = committed
        else:  # towards where the reference ends (the engine's goal configuration)
            end = self.path[0][-1]
            new = follow.track(
                robot, problem.period, problem.change, problem.prefix, reference[None], end
            )
        cost = float(len(reference)) if reference is not None else math.inf
        return Proposal.of_motion(sim, problem, new, cost, checks)
