"""OMPL's RRT-Connect in the loop (``planner = "rrt-connect"``), a contender: replanned at
every tick against the predicted obstacles, its path followed within the B-spline's box.

At tick ``k`` RRT-Connect searches joint space from ``C_(k+3)`` (where a new motion leaves
from) to the goal configuration ``g``, a state being valid when every obstacle, at its
predicted centre at ``t_(k+1)`` and grown by how far its observed velocity carries it in
``LOOKAHEAD`` seconds, and every self pair clear the safety margin (the offline contender's
rule, :func:`deplan.bench.contenders.rrt_connect`, with the prediction for the truth).  The
solve is given ``SOLVE_SHARE`` of the tick's budget (wall clock; simplification included).
The path found (simplified) is run through at the velocity limits and followed for
``horizon`` seconds within the box limits, then braked to rest
(:mod:`deplan.online.follow`); the loop checks the followed motion's predicted clearance
like any proposal.  Without a path the committed motion is proposed again.

OMPL's random generator is seeded before every search from the scenario's seed and the
tick (``ompl.util.RNG.setSeed``), so with the evaluations clock a run is the same from one
process to the next; with the wall clock the solve's length still varies with the load.
The evaluations are the validity checks.
"""

from __future__ import annotations

import math
import time

import numpy as np

from deplan.errors import DeplanError
from deplan.online import follow
from deplan.online.greedy_step import Proposal

#: how far ahead (s) an obstacle's observed velocity grows it
LOOKAHEAD = 0.5
#: the share of the tick's budget given to OMPL's solve and simplification
SOLVE_SHARE = 0.5
#: with the evaluations clock, the wall-clock guard of a solve, in multiples of its share
#: (only a search that found nothing waits for it: once the checks are spent no state is
#: valid, so what it finds no longer depends on time)
WALL_GUARD = 20.0


def _ompl():
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError:
        raise DeplanError(
            'online planner rrt-connect needs OMPL: pip install -e ".[bench]"'
        ) from None
    ou.setLogLevel(ou.LOG_NONE)
    return ob, og, ou


class RrtPlanner:
    """``planner = "rrt-connect"`` (module docstring)."""

    #: replanned until the arm rests at the goal (its plan reaches a horizon ahead)
    final_on_arrival = False

    def __init__(self, sim) -> None:
        self.sim = sim
        self.ob, self.og, self.ou = _ompl()
        robot = sim.scenario.robot
        self.space = self.ob.RealVectorStateSpace(robot.nq)
        bounds = self.ob.RealVectorBounds(robot.nq)
        for j in range(robot.nq):
            bounds.setLow(j, float(robot.lower[j]))
            bounds.setHigh(j, float(robot.upper[j]))
        self.space.setBounds(bounds)
        self.ticks = max(1, math.ceil(sim.options.horizon / sim.options.replan_period - 1e-9))

    def search(
        self, start: np.ndarray, goal: np.ndarray, centres: np.ndarray, grow, seconds, seed=1
    ):
        """RRT-Connect's simplified path from ``start`` to ``goal`` (rad, ``(P, nq)``, the
        start first) among obstacles at ``centres`` ``(1, J, 3)`` grown by ``grow`` (m), or
        None; and the validity checks it made.  ``seconds`` of compute by the run's clock;
        OMPL's generator seeded with ``seed`` (an integer above 0)."""
        sim, nq = self.sim, len(start)
        backend, margin = sim.backend, sim.scenario.options.cost.safety_margin
        checks, budget = 0, [math.inf]

        def valid(state) -> bool:
            nonlocal checks
            if checks >= budget[0]:  # the evaluations clock's share is spent
                return False
            checks += 1
            q = np.array([state[j] for j in range(nq)])[None, None]
            clear = backend.clearances(q, centres)[0, 0] - grow
            own = backend.self_clearances(q)[0, 0]
            return bool(min(clear.min(initial=np.inf), own.min(initial=np.inf)) >= margin)

        setup = self.og.SimpleSetup(self.space)
        setup.setStateValidityChecker(valid)
        setup.getSpaceInformation().setStateValidityCheckingResolution(0.005)
        a, b = self.space.allocState(), self.space.allocState()
        for j in range(nq):
            a[j], b[j] = float(start[j]), float(goal[j])
        setup.setStartAndGoalStates(a, b)
        self.ou.RNG.setSeed(int(seed))  # before the planner and sampler draw their seeds
        setup.setPlanner(self.og.RRTConnect(setup.getSpaceInformation()))
        if sim.options.clock == "wall":
            began = time.perf_counter()
            if not (setup.solve(seconds) and setup.haveExactSolutionPath()):
                return None, checks
            setup.simplifySolution(max(1e-3, seconds - (time.perf_counter() - began)))
        else:  # evaluations: every state is invalid once the checks have spent the share
            budget[0] = seconds / sim.options.evaluation_cost
            wall = WALL_GUARD * seconds
            if not (setup.solve(wall) and setup.haveExactSolutionPath()):
                return None, checks
            # what is left of the share simplifies, at least 1 ms (as with the wall clock)
            budget[0] = max(budget[0], checks + 1e-3 / sim.options.evaluation_cost)
            setup.simplifySolution(wall)
        found = setup.getSolutionPath()
        path = [[found.getState(i)[j] for j in range(nq)] for i in range(found.getStateCount())]
        return np.array(path), checks

    def propose(self, k: int) -> Proposal:
        sim = self.sim
        problem, goal = sim.problem(k), sim.target(k)
        robot, x_prev = sim.scenario.robot, problem.prefix[-1]
        observation = sim.predictor.observation
        grow = np.linalg.norm(observation.velocities, axis=1) * LOOKAHEAD
        centres = sim.predictor.at(problem.t_next)
        seconds = SOLVE_SHARE * sim.options.tick_budget
        seed = 1 + (int(sim.scenario.options.seed) * 100_003 + k) % (2**31 - 2)
        path, checks = self.search(x_prev, goal, centres, grow, seconds, seed)
        if path is None:
            new = np.array(sim.state.points[k + 4 :] or sim.state.points[-1:])[None]
        else:
            path[0] = x_prev
            step = robot.velocity_limit * problem.period
            reference = follow.timed_polylines(path[None], step, np.ones(1), self.ticks)
            new = follow.track(
                robot, problem.period, problem.change, problem.prefix, reference, goal
            )
        return Proposal(
            points=new[0],
            clearance=float(problem.clearance(new)[0]),
            cost=float(len(path) if path is not None else math.inf),
            evaluations=checks,
            rest_error=float(sim.rest_error(new[0, -1])),
            history=np.zeros(0),
            limit_excess=float(problem.limit_excess(new)[0]),
        )
