"""The whole-path step in the loop (``planner = "path"``): DE over the motion within the
receding horizon, warm-started from the previous tick's motion.

At tick ``k`` a candidate is ``x = [v_1, .., v_K, lam]``: ``K = path_vias`` via
configurations (rad) and a speed fraction ``lam`` in ``[LAM_MIN, 1]``.  Its reference is the
polyline ``C_(k+3) -> v_1 -> .. -> v_K -> g`` (``g`` the goal configuration nearest the arm)
run through at ``lam`` times the velocity limit, and its control points follow that
reference for ``n = ceil(horizon / T)`` ticks within the B-spline's box limits, then brake
to rest (:mod:`deplan.online.follow`): every candidate keeps the velocity, acceleration and
joint limits by construction.  The cost of a candidate's new points ``C_(k+4) .. C_(k+3+M)``
(the greedy cost summed over its ticks, with the motion's true energy):

    F = E / E_s + w_D (T / t_p) sum_i D(C_i) / L + A

``E`` (J) the energy of its motion to rest under the plan's energy model (electrical when
the arm has drive parameters: the drives' power, :mod:`deplan.motion.energy`), integrated
with the midpoint rule on ``samples_per_tick`` samples a tick (RNEA, :class:`deplan.kernel.
Kernel`); ``D`` the goal distance (m) of each of its points, so that ``T sum_i D`` is the
time integral of the distance (m s) and arriving sooner costs less -- a plan does not put
its arrival off from tick to tick -- weighed over ``t_p = PROGRESS_TIME``; ``A`` the
penalties of the offline search's feasibility rules (:mod:`deplan.planning.path_decode`):
``n_f (1 + (m - c) / L)`` when the predicted clearance ``c`` is below the margin ``m``, and
``n_f (1 + e)`` for points beyond the joint limits (``e`` rad) or torques beyond the effort
limits (``e`` the excess fraction).  ``E_s``, ``L``, ``w_D``, ``n_f`` are ``[planner.cost]``'s.

The first population holds the previous tick's motion (the committed points from
``C_(k+4)``, read as vias), the greedy step's proposal and the straight line to ``g``; the
greedy proposal and the committed motion themselves are costed too, and the cheapest of
all is proposed.  DE stops early when the evaluations charged (``evaluation_cost`` each,
whatever the clock: a seed gives one run) reach
``BUDGET_SHARE`` of the budget.
"""

from __future__ import annotations

import math

import numpy as np

from deplan.kernel import Kernel
from deplan.motion.energy import energy_model, power_of
from deplan.online import follow
from deplan.online.greedy_step import GreedyPlanner, Proposal
from deplan.optimize import de
from deplan.optimize.options import DEOptions
from deplan.planning.cost import violation_penalty

#: the slowest speed fraction of a candidate: slow enough to creep past an obstacle, as the
#: safety certificate wants near one (its brake must keep clear of the reachable sets)
LAM_MIN = 0.05
#: DE stops once the tick's compute reaches this share of the budget
BUDGET_SHARE = 0.6
#: the time (s) over which the goal distance weighs as much as one ``w_D D / L`` term
PROGRESS_TIME = 1.0


def pad(new: np.ndarray, count: int) -> np.ndarray:
    """Motions ``(N, M, nq)`` made ``count`` points long by repeating their rest point."""
    extra = count - new.shape[1]
    if extra <= 0:
        return new
    return np.concatenate([new, np.repeat(new[:, -1:], extra, axis=1)], axis=1)


class MotionCost:
    """``F`` of the module docstring for candidates' new points ``(N, M, nq)``."""

    def __init__(self, sim, problem, kernel: Kernel, power) -> None:
        self.sim, self.problem, self.kernel, self.power = sim, problem, kernel, power
        self.opts = sim.scenario.options.cost
        self.energy_scale, self.length_scale = self.opts.scales(sim.scenario.robot)
        self.evaluations = 0

    def terms(self, new: np.ndarray) -> dict[str, np.ndarray]:
        problem, robot = self.problem, self.sim.scenario.robot
        N, M, nq = new.shape
        self.evaluations += N
        S = problem.samples
        q, qd, qdd = (a.reshape(-1, nq) for a in problem.states(new, (np.arange(S) + 0.5) / S))
        tau = self.kernel.rnea(q, qd, qdd)
        watts = self.power(qd, qdd, tau).reshape(M * S, N)
        energy = watts.sum(axis=0) * problem.period / S
        effort = (np.abs(tau) / robot.effort_limit).reshape(M * S, N, nq).max(axis=(0, 2))
        distance = self.sim.goal_cost(new.reshape(-1, nq)).reshape(N, M).sum(axis=1)
        distance = distance * problem.period / PROGRESS_TIME  # m s over PROGRESS_TIME
        clearance = problem.clearance(new)
        certified = problem.certified(new)
        excess = problem.limit_excess(new)
        L, opts = self.length_scale, self.opts
        penalty = violation_penalty(opts.safety_margin - clearance, opts.penalty, L)
        penalty += violation_penalty(opts.safety_margin - certified, opts.penalty, L)
        penalty += violation_penalty(excess, opts.penalty, 1.0)  # rad over 1 rad
        penalty += np.where(effort > 1.0, opts.penalty * effort, 0.0)
        cost = energy / self.energy_scale + opts.w_distance * distance / L + penalty
        return {
            "cost": cost, "clearance": clearance, "certified": certified, "excess": excess,
            "energy": energy,
        }  # fmt: skip


class PathPlanner:
    """``planner = "path"`` (module docstring)."""

    #: a proposal that arrives is not final: the plan is made up to a horizon ahead, on a
    #: prediction, so the loop replans until the arm rests at the goal
    final_on_arrival = False

    def __init__(self, sim) -> None:
        self.sim = sim
        robot, opts = sim.scenario.robot, sim.options
        self.kernel = Kernel.for_robot(robot, threads=1)
        choice = sim.scenario.options.cost.energy
        self.power = power_of(energy_model(choice, robot.drive), robot.drive)
        self.ticks = max(1, math.ceil(opts.horizon / opts.replan_period - 1e-9))
        self.vias = opts.path_vias
        self.de = DEOptions(population=opts.path_population, generations=opts.path_generations)
        self.greedy = GreedyPlanner(sim)
        self.lam = 1.0

    def decode(self, problem, X: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """The new points ``(N, M, nq)`` of candidates ``X`` (module docstring)."""
        robot, N, nq = self.sim.scenario.robot, len(X), len(goal)
        vias = X[:, :-1].reshape(N, self.vias, nq)
        start = np.broadcast_to(problem.prefix[-1], (N, 1, nq))
        polylines = np.concatenate([start, vias, np.broadcast_to(goal, (N, 1, nq))], axis=1)
        step = robot.velocity_limit * problem.period
        reference = follow.timed_polylines(polylines, step, X[:, -1], self.ticks)
        return follow.track(robot, problem.period, problem.change, problem.prefix, reference, goal)

    def seeds(self, k: int, x_prev: np.ndarray, goal: np.ndarray, greedy: Proposal):
        """The previous motion (committed points read as vias), the greedy proposal's next
        point then straight to ``goal``, and the straight line to ``goal``: ``(3, D)``."""
        K = self.vias
        committed = np.array(self.sim.state.points[k + 4 :] or self.sim.state.points[-1:])
        at = np.minimum(np.arange(1, K + 1) * self.ticks // (K + 1), len(committed) - 1)
        fraction = (np.arange(1, K + 1) / (K + 1))[:, None]
        first = greedy.points[0]
        rows = [
            (committed[at], self.lam),
            (first + (fraction - fraction[0]) * (goal - first), 1.0),
            (x_prev + fraction * (goal - x_prev), 1.0),
        ]
        return np.array([np.append(vias.reshape(-1), lam) for vias, lam in rows])

    def propose(self, k: int) -> Proposal:
        sim = self.sim
        greedy = self.greedy.propose(k)
        problem, goal = sim.problem(k), sim.target(k)
        robot, x_prev = sim.scenario.robot, problem.prefix[-1]
        cost = MotionCost(sim, problem, self.kernel, self.power)
        reach = robot.velocity_limit * self.ticks * problem.period
        low = np.tile(np.maximum(robot.lower, x_prev - reach), self.vias)
        high = np.tile(np.minimum(robot.upper, x_prev + reach), self.vias)
        low, high = np.append(low, LAM_MIN), np.append(high, 1.0)
        used = greedy.evaluations
        budget = BUDGET_SHARE * sim.options.tick_budget

        def objective(X: np.ndarray) -> np.ndarray:
            return cost.terms(self.decode(problem, X, goal))["cost"]

        def spent() -> bool:
            return sim.spent(used + cost.evaluations) >= budget

        initial = self.seeds(k, x_prev, goal, greedy)
        result = de.minimize(objective, low, high, sim.rng, self.de, initial, stop=spent)
        found = self.decode(problem, result.x[None], goal)
        committed = np.array(sim.state.points[k + 4 :] or sim.state.points[-1:])[None]
        motions = [found, greedy.points[None], committed]
        M = max(m.shape[1] for m in motions)
        batch = np.concatenate([pad(m, M) for m in motions])
        terms = cost.terms(batch)
        best = int(np.argmin(terms["cost"]))
        if best == 0:
            self.lam = float(result.x[-1])
        return Proposal(
            points=batch[best],
            clearance=float(terms["clearance"][best]),
            cost=float(terms["cost"][best]),
            evaluations=used + cost.evaluations,
            rest_error=float(sim.rest_error(batch[best, -1])),
            history=np.asarray(result.history),
            limit_excess=float(terms["excess"][best]),
            certified=float(terms["certified"][best]),
        )
