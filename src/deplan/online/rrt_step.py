"""OMPL's RRT-Connect in the loop (``planner = "rrt-connect"``), a contender: replanned at
every tick against the predicted obstacles, its path followed within the B-spline's box.

At tick ``k`` RRT-Connect searches joint space from ``C_(k+3)`` (where a new motion leaves
from) to the goal configuration ``g``, a state being valid when every obstacle, at its
predicted centre at ``t_(k+1)`` and grown by how far its observed velocity carries it in
``LOOKAHEAD`` seconds, and every self pair clear the safety margin (the offline contender's
rule, :func:`deplan.planning.ompl_rrt.clearance_check`, with the prediction for the truth).  The
solve is given ``SOLVE_SHARE`` of the tick's budget in validity checks (the share over
``evaluation_cost``), whatever the clock, OMPL's generator seeded per tick from ``[planner]
seed`` and the tick, so that the run is the same from one process to the next
(:mod:`deplan.planning.ompl_rrt`; the clock decides only overruns).
The path found (simplified) is run through at the velocity limits and followed for
``horizon`` seconds within the box limits, then braked to rest
(:mod:`deplan.online.follow`); the loop checks the followed motion's predicted clearance
like any proposal.  Without a path the committed motion is proposed again.

The evaluations are the validity checks.
"""

from __future__ import annotations

import math

import numpy as np

from deplan.online import follow
from deplan.online.greedy_step import Proposal
from deplan.planning import ompl_rrt

#: how far ahead (s) an obstacle's observed velocity grows it
LOOKAHEAD = 0.5
#: the share of the tick's budget given to OMPL's solve and simplification
SOLVE_SHARE = 0.5


class RrtPlanner:
    """``planner = "rrt-connect"`` (module docstring)."""

    #: replanned until the arm rests at the goal (its plan reaches a horizon ahead)
    final_on_arrival = False

    def __init__(self, sim) -> None:
        self.sim = sim
        robot = sim.scenario.robot
        self.space = ompl_rrt.JointSpace(robot.lower, robot.upper, "online planner rrt-connect")
        self.ticks = max(1, math.ceil(sim.options.horizon / sim.options.replan_period - 1e-9))

    def search(
        self, start: np.ndarray, goal: np.ndarray, centres: np.ndarray, grow, seconds, k=0
    ):
        """RRT-Connect's simplified path from ``start`` to ``goal`` (rad, ``(P, nq)``, the
        start first) among obstacles at ``centres`` ``(1, J, 3)`` grown by ``grow`` (m), or
        None; and the validity checks it made (:mod:`deplan.planning.ompl_rrt`).  ``seconds``
        by the run's clock; ``k`` the tick (the evaluations clock's seed)."""
        sim = self.sim
        margin = sim.scenario.options.cost.safety_margin
        valid = ompl_rrt.clearance_check(sim.backend, centres, grow, margin)
        before = self.space.checks
        # budgeted by validity checks whatever the clock, so that a seed gives one run
        seed = 1 + (int(sim.scenario.options.seed) * 100_003 + k) % (2**31 - 2)
        counted = {"seed": seed, "max_checks": seconds / sim.options.evaluation_cost}
        path = self.space.search(start, goal, valid, seconds, budgeted=True, **counted)
        return path, self.space.checks - before

    def propose(self, k: int) -> Proposal:
        sim = self.sim
        problem, goal = sim.problem(k), sim.target(k)
        robot, x_prev = sim.scenario.robot, problem.prefix[-1]
        observation = sim.predictor.observation
        grow = np.linalg.norm(observation.velocities, axis=1) * LOOKAHEAD
        centres = sim.predictor.at(problem.t_next)
        seconds = SOLVE_SHARE * sim.options.tick_budget
        path, checks = self.search(x_prev, goal, centres, grow, seconds, k)
        if path is None:
            new = np.array(sim.state.points[k + 4 :] or sim.state.points[-1:])[None]
        else:
            path[0] = x_prev
            step = robot.velocity_limit * problem.period
            reference = follow.timed_polylines(path[None], step, np.ones(1), self.ticks)
            new = follow.track(
                robot, problem.period, problem.change, problem.prefix, reference, goal
            )
        cost = float(len(path)) if path is not None else math.inf
        return Proposal.of_motion(sim, problem, new, cost, checks)
