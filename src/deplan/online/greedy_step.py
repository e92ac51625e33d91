"""The paper's greedy step in the loop: one new control point a tick, then a brake to rest.

At tick ``k`` the candidate is the next control point ``x = C_(k+4)`` (rad); the rest of
its motion is the brake along its last step (:func:`deplan.online.bspline.brake_points`),
so that whatever happens next (an overrun, nothing feasible) the arm stops within its
limits.  DE minimises the paper's cost over a box, as the offline greedy loop does
(:mod:`deplan.planning.cost`), with ``x_prev = C_(k+3)`` and the step's time ``T``:

    F(x) = w_P |P(x) - P(x_prev)| / E + w_K K(x, (x - x_prev) / T) / E + w_D D(x) / L + A

where ``A = n_f (1 + (m - c) / L)`` when the candidate's smallest predicted clearance ``c``
(its whole motion to rest, :class:`~deplan.online.candidates.TickProblem`) is below the
safety margin ``m``, plus ``n_f (1 + excess / L)`` when its brake leaves the joint limits.
With the loop's safety certificate (:mod:`deplan.online.certificate`) two more terms of the
same form: the predicted clearance of its rest held for ``horizon`` seconds after the brake
(so the arm does not stop where an obstacle is predicted to run into it), and, weighed
:data:`CERTIFY_WEIGHT` times, the sampled lower bound of its reachable clearance (a move
the loop would refuse costs more than one the prediction dislikes).
The box: ``|x - x_prev| <= v_max T`` (velocity), ``|x - 2 x_prev + C_(k+2)| <= a_max T^2``
(acceleration) and the joint limits -- hard, by the B-spline's convex hull -- narrowed where
possible to the braking reach towards the goal configuration (so the arm can stop there,
:func:`deplan.planning.greedy.braking_reach`).  The committed next point (the previous
motion's continuation) is a member of the first population.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from deplan.online import follow
from deplan.online.bspline import brake_points
from deplan.online.candidates import TickProblem
from deplan.optimize import de
from deplan.optimize.options import DEOptions
from deplan.planning.cost import paper_step_cost, violation_penalty


#: how much more an uncertified branch weighs than a predicted violation: a certified move
#: (away from an obstacle's course) is preferred to one the loop would refuse
CERTIFY_WEIGHT = 2.0


@dataclass(frozen=True, eq=False)
class Proposal:
    """A planner's answer at one tick: the new control points ``(M, nq)`` from ``C_(k+4)``
    on (ending at rest), their predicted clearance (m), cost, candidate evaluations, the
    end-effector distance to the goal at rest (m), and the DE history (best cost per
    generation)."""

    points: np.ndarray
    clearance: float
    cost: float
    evaluations: int
    rest_error: float
    history: np.ndarray
    limit_excess: float = 0.0
    #: the sampled lower bound (m) of its branch's reachable clearance (the certificate)
    certified: float = math.inf

    @classmethod
    def of_motion(cls, sim, problem: TickProblem, new: np.ndarray, cost: float,
                  evaluations: int) -> Proposal:  # fmt: skip
        """The proposal of one whole motion's new points ``new`` ``(1, M, nq)``, measured as
        the loop measures a proposal (predicted clearance, joint-limit excess, rest error)."""
        return cls(
            points=new[0],
            clearance=float(problem.clearance(new)[0]),
            cost=cost,
            evaluations=evaluations,
            rest_error=float(sim.rest_error(new[0, -1])),
            history=np.zeros(0),
            limit_excess=float(problem.limit_excess(new)[0]),
        )


class GreedyCost:
    """The batched cost of the module docstring for one tick."""

    def __init__(
        self, problem: TickProblem, goal_cost, cost_options, x_prev, before, hold: float = 0.0
    ) -> None:
        self.problem, self.goal_cost, self.opts, self.hold = problem, goal_cost, cost_options, hold
        backend = problem.backend
        self.energy_scale, self.length_scale = cost_options.scales(backend.robot)
        self.x_prev, self.before = x_prev, before
        self.p_prev = float(backend.potential_energy(x_prev[None])[0])

    def motions(self, X: np.ndarray) -> np.ndarray:
        """The new points of candidates ``X`` ``(N, nq)``: ``x`` then its brake, ``(N, M, nq)``."""
        tail = brake_points(X, X - self.x_prev, self.problem.change)
        return np.concatenate([X[:, None], tail], axis=1)

    def terms(self, X: np.ndarray) -> dict[str, np.ndarray]:
        backend, opts, T = self.problem.backend, self.opts, self.problem.period
        new = self.motions(X)
        potential = np.abs(backend.potential_energy(X) - self.p_prev)
        kinetic = backend.kinetic_energy(X, (X - self.x_prev) / T)
        distance = self.goal_cost(X)
        certified = self.problem.certified(new)
        if self.problem.certificate is None:
            clearance = held = self.problem.clearance(new)
        else:
            clearance, held = self.problem.held_clearance(new, self.hold)
        excess = self.problem.limit_excess(new)
        L = self.length_scale
        penalty = violation_penalty(opts.safety_margin - clearance, opts.penalty, L)
        if self.problem.certificate is not None:
            penalty += violation_penalty(opts.safety_margin - held, opts.penalty, L)
            penalty += CERTIFY_WEIGHT * violation_penalty(
                opts.safety_margin - certified, opts.penalty, L
            )
        penalty += violation_penalty(excess, opts.penalty, L)
        cost = paper_step_cost(opts, self.energy_scale, L, potential, kinetic, distance)
        cost += penalty
        return {
            "cost": cost, "clearance": clearance, "certified": certified, "excess": excess,
            "new": new,
        }  # fmt: skip

    def __call__(self, X: np.ndarray) -> np.ndarray:
        return self.terms(X)["cost"]


def step_box(problem: TickProblem, before, x_prev, target) -> tuple[np.ndarray, np.ndarray]:
    """The hard box (velocity, acceleration, joint limits; module docstring), narrowed to the
    braking reach towards ``target`` where that leaves it non-empty
    (:func:`deplan.online.follow.step_box`)."""
    robot = problem.backend.robot
    return follow.step_box(robot, problem.period, problem.change, before, x_prev, target)


def plan_greedy_step(
    problem: TickProblem,
    committed_next: np.ndarray,
    goal_cost,
    rest_error,
    cost_options,
    de_options: DEOptions,
    target: np.ndarray | None,
    rng: np.random.Generator,
    hold: float = 0.0,
) -> Proposal:
    """One tick of the greedy planner (module docstring); ``committed_next`` is the committed
    ``C_(k+4)`` (the previous motion's continuation), ``goal_cost(X) -> (N,)`` the goal
    distance term (m), ``rest_error(q) -> float`` the goal error of a rest configuration."""
    before, x_prev = problem.prefix[1], problem.prefix[2]
    low, high = step_box(problem, before, x_prev, target)
    cost = GreedyCost(problem, goal_cost, cost_options, x_prev, before, hold)
    result = de.minimize(cost, low, high, rng, de_options, initial=committed_next[None])
    terms = cost.terms(result.x[None])
    new = terms["new"][0]
    return Proposal(
        points=new,
        clearance=float(terms["clearance"][0]),
        cost=float(terms["cost"][0]),
        evaluations=int(result.nfev),
        rest_error=float(rest_error(new[-1])),
        history=np.asarray(result.history),
        limit_excess=float(terms["excess"][0]),
        certified=float(terms["certified"][0]),
    )


class GreedyPlanner:
    """``planner = "greedy"``: :func:`plan_greedy_step` at every tick, from the committed
    motion's next point, towards the goal configuration nearest the arm."""

    def __init__(self, sim) -> None:
        self.sim = sim

    def propose(self, k: int) -> Proposal:
        sim = self.sim
        problem = sim.problem(k)
        points = sim.state.points
        committed = points[k + 4] if k + 4 < len(points) else points[-1]
        return plan_greedy_step(
            problem,
            committed,
            sim.goal_cost,
            sim.rest_error,
            sim.scenario.options.cost,
            sim.de,
            sim.target(k),
            sim.rng,
            sim.options.horizon,
        )
