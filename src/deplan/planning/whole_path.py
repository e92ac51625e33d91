"""Whole-path planning ("path" method): DE over the entire motion, minimising joules.

The paper's loop picks each waypoint greedily and stalls wherever the way to
the goal first leads away from it.  This planner instead searches whole
motions.  A candidate is

    x = [v_1, ..., v_K (via configurations), q_end (final configuration), lam]

and decodes to a motion from ``q0`` (at ``t0``): the clamped cubic spline
(:mod:`deplan.motion.energy`) through ``q0, v_1, ..., v_K, q_end`` at equally spaced
times over a duration ``T = T_ref + lam (T_cap - T_ref)``, ``lam`` in [0, 1].
``T_ref`` is the time to traverse that polyline with every joint at most at
its velocity limit, times 1.5 (the spline's peak-to-mean speed); ``T_cap`` caps
the duration (slower is always cheaper in mechanical joules; the electrical energy has a
minimum of its own, so it gets a wider cap): ``max_stretch`` times
the fastest straight motion to the candidate's own end configuration (and at
least the greedy plan's duration when there is one).  The cap is per
candidate so that a goal configuration the long way round, perhaps the only
one clear of the obstacles, gets the time it needs.  A polyline too long to traverse within
``T_cap`` is infeasible.  Waypoints are the spline sampled every ``dt``,
clipped to the joint limits; ``q_end`` is first pulled onto the goal by IK
(:mod:`deplan.planning.ik`), a repair that keeps the goal constraint from being a
needle in a haystack for DE.

Objective: the energy (J) of the validator's time law through the waypoints, of the
plan's energy model (``[planner.cost] energy``: the drives' electrical energy, or the
mechanical energy).  Constraints: the goal within tolerance, every step within the
velocity limits, the joints' total travel ``sum_j sum_i |q_ij - q_(i-1)j|`` (rad) at most
``[planner] max_joint_travel`` when it is given, and the signed clearance (obstacles and
self-collision, ``samples_per_step`` samples per waypoint interval) at least the safety
margin.  They are handled with feasibility rules (Deb 2000): a feasible
candidate beats any infeasible one, feasible ones compare by energy,
infeasible ones by total normalised violation -- written as one scalar,
``E`` if feasible else ``1e9 (1 + violation)``, which DE's ``<=`` selection
ranks exactly so.  This needs no penalty weights, and never trades a
collision for joules.

DE's initial population is seeded with the cheap good guesses: the greedy
plan itself, straight joint paths to each IK branch of the goal (evenly spaced vias,
the rest-to-rest cubic itself and, for a fixed ``[planner] duration``, the synchronised
trapezoid-like time law, :func:`deplan.motion.profile.synchronised_knots`), and detours
through a free point beside the obstacle that blocks the straight route;
random members fill the rest.  A population is decoded at once, without a loop over
candidates (:mod:`deplan.planning.path_decode`).  The final plan is checked like every other
(continuously in time, :mod:`deplan.collision.path_check`).
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from deplan.backends.base import Backend
from deplan.config.goal import GoalSpec
from deplan.config.method_options import PathOptions
from deplan.config.scenario import Scenario
from deplan.kernel import Kernel
from deplan.motion.energy import Power, energy_model, mechanical_power, power_of
from deplan.motion.profile import synchronised_knots
from deplan.optimize import compass, de
from deplan.planning.budget import Budget
from deplan.planning.detours import detour_configurations
from deplan.planning.homotopy import shorter_rival
from deplan.planning.ik import PoseKinematics, distinct_rows, ik_solutions, solve_pose_ik_batch
from deplan.planning.path_decode import INFEASIBLE, PEAK_TO_MEAN, REST_TO_REST, decode_batch
from deplan.robot import Robot
from deplan.world.obstacle_set import ObstacleSet

log = logging.getLogger(__name__)

#: durations (the ``lam`` of a candidate) of the straight rest-to-rest seeds: the energy
#: against duration of a motion has its minimum anywhere in the span
CUBIC_STRETCHES = (0.0, 0.1, 0.25, 0.5, 0.8)


@dataclass(frozen=True, eq=False)
class Decoded:
    """A candidate's motion: waypoints ``q`` (from ``q0``), energy (J), total violation;
    for the result of a search, ``history``: the best energy (J) after each generation of
    the search that found it, NaN while no member was feasible."""

    q: np.ndarray
    energy: float
    violation: float
    history: np.ndarray | None = None

    @property
    def feasible(self) -> bool:
        return self.violation == 0.0


class PathProblem:
    """The batched objective of the whole-path search (see the module docstring)."""

    feasible_below = INFEASIBLE  #: costs from here up are infeasible (for DE's stall stop)

    def __init__(
        self,
        robot: Robot,
        backend: Backend,
        obstacles: ObstacleSet,
        goal: np.ndarray,
        q0: np.ndarray,
        t0: float,
        dt: float,
        max_steps: int,
        tolerance: float,
        margin: float,
        length_scale: float,
        options: PathOptions,
        goal_spec: GoalSpec | None = None,
        power: Power = mechanical_power,
    ) -> None:
        """``power(qd, qdd, tau)`` is what the energy integrates (W): the mechanical power
        or the drives' electrical power (:mod:`deplan.motion.energy`)."""
        self.power = power
        if options.max_stretch is None:  # derived from the energy model
            model = "mechanical" if power is mechanical_power else "electrical"
            options = dataclasses.replace(options, max_stretch=options.stretch_for(model))
        self.goal_spec = goal_spec or GoalSpec()
        self.robot, self.backend, self.obstacles = robot, backend, obstacles
        self.goal = np.asarray(goal, dtype=float)
        self.q0 = np.asarray(q0, dtype=float)
        self.t0, self.dt, self.max_steps = t0, dt, max_steps
        self.tolerance, self.margin, self.length = tolerance, margin, length_scale
        self.options = options
        nq, K = robot.nq, options.via_points
        self.knots = K + 2  # q0, vias, q_end
        self.lower = np.concatenate([np.tile(robot.lower, K + 1), [0.0]])
        self.upper = np.concatenate([np.tile(robot.upper, K + 1), [1.0]])
        self.nq = nq
        self.evaluations = 0
        self.greedy_duration = 0.0
        #: every motion takes all ``max_steps`` steps (``[planner] duration``)
        self.fixed_duration = False
        #: the most the joints may travel in all (rad, ``[planner] max_joint_travel``): a
        #: constraint, its excess over the bound (relative) a violation; None: unbounded
        self.max_joint_travel: float | None = None
        #: the configurations meeting the goal that seeded the search (:meth:`seeds`)
        self.branches: list[np.ndarray] = []
        #: waypoints executed before ``q0`` (a rescued loop's last ones), ``(P, nq)``: the
        #: limit peaks are measured on the spline through them and the candidate's motion
        self.prefix = np.zeros((0, nq))
        self.kinematics = Kernel.for_robot(robot)
        self.pose = PoseKinematics(self.kinematics, robot)

    @classmethod
    def for_scenario(
        cls, scenario: Scenario, backend: Backend, q0: np.ndarray, step: int
    ) -> PathProblem:
        """The search of ``scenario``'s motion from ``q0``, reached at waypoint ``step``."""
        opts = scenario.options
        model = energy_model(opts.cost.energy, scenario.robot.drive)
        problem = cls(
            scenario.robot,
            backend,
            scenario.world_obstacles,
            scenario.goal,
            q0,
            step * opts.dt,
            opts.dt,
            opts.max_steps - step,
            opts.goal_tolerance,
            opts.cost.safety_margin,
            scenario.robot.arm_length,
            opts.path,
            scenario.goal_spec,
            power_of(model, scenario.robot.drive),
        )
        problem.fixed_duration = opts.duration is not None
        problem.max_joint_travel = opts.max_joint_travel
        return problem

    def duration_cap(self, end: np.ndarray) -> float:
        """``T_cap`` of a motion ending at ``end`` (s): ``max_stretch`` times the fastest
        straight motion there, at least the greedy plan's duration, at most
        ``max_steps * dt``."""
        fastest = self.reference_time(np.vstack([self.q0, end]))
        cap = max(self.options.max_stretch * fastest, self.greedy_duration, self.dt)
        return min(cap, self.max_steps * self.dt)

    def reference_time(self, points: np.ndarray) -> float:
        """Time to traverse the polyline ``points`` at the velocity limits, x 1.5 (s), and
        at least what the acceleration limits ask of a rest-to-rest cubic over the joints'
        travel, ``sqrt(6 travel / a_max)`` (as
        :func:`~deplan.planning.path_decode.decode_batch` does)."""
        steps = np.abs(np.diff(points, axis=0))
        by_speed = PEAK_TO_MEAN * float((steps / self.robot.velocity_limit).max(axis=1).sum())
        accel = np.asarray(self.robot.acceleration_limit, dtype=float)
        by_accel = float(np.sqrt(REST_TO_REST * steps.sum(axis=0) / accel).max())
        return max(by_speed, by_accel)

    # --- encoding -----------------------------------------------------------------------
    def encode(self, knots: np.ndarray, stretch: float) -> np.ndarray:
        """``x`` of a motion through ``knots`` (``(K + 1, nq)``: vias then the end), with
        ``stretch`` the duration parameter ``lam`` in [0, 1] (see the module docstring)."""
        return np.concatenate([np.asarray(knots, dtype=float).ravel(), [stretch]])

    def decode(self, x: np.ndarray, energy_samples: int | None = None) -> Decoded:
        """The motion of one candidate (:func:`deplan.planning.path_decode.decode_batch`)."""
        batch = decode_batch(self, x[None], energy_samples or self.options.energy_samples)
        return Decoded(batch.motion(0), float(batch.energy[0]), float(batch.violation[0]))

    def __call__(self, X: np.ndarray, beat: np.ndarray | None = None) -> np.ndarray:
        """Feasibility-ranked costs of a population (the module docstring), decoded at once;
        a row that cannot match its ``beat`` (DE's target) gets a cost above it, unswept."""
        self.evaluations += len(X)
        batch = decode_batch(self, X, self.options.energy_samples, beat)
        if batch.unchecked is not None:
            self.skipped_checks = getattr(self, "skipped_checks", 0) + int(batch.unchecked.sum())
        return np.where(batch.violation == 0.0, batch.energy, INFEASIBLE * (1.0 + batch.violation))

    # --- seeds --------------------------------------------------------------------------
    def line_knots(self, end: np.ndarray, via: np.ndarray | None = None) -> np.ndarray:
        """Vias evenly along the joint polyline ``q0 -> end`` (or ``q0 -> via -> end``), and
        the end."""
        K = self.options.via_points
        corners = np.vstack([self.q0, end] if via is None else [self.q0, via, end])
        s = np.linspace(0.0, len(corners) - 1.0, K + 2)[1:-1]
        grid = np.arange(len(corners))
        vias = np.array([np.interp(s, grid, corners[:, j]) for j in range(self.nq)]).T
        return np.vstack([vias, end])

    def cubic_knots(self, end: np.ndarray) -> np.ndarray:
        """Vias of the straight joint motion to ``end``: the rest-to-rest cubic
        ``q0 + (end - q0)(3 s^2 - 2 s^3)`` at the knot times (the spline through them is
        that cubic, so the search never does worse than the straight motion it could
        take), and the end."""
        K = self.options.via_points
        s = np.linspace(0.0, 1.0, K + 2)[1:-1, None]
        return np.vstack([self.q0 + (end - self.q0) * (3 * s**2 - 2 * s**3), end])

    def straight_rival(self, best: Decoded) -> Decoded | None:
        """The straight joint motion (the rest-to-rest cubic) to ``best``'s end lasting as
        long, when it is feasible and cheaper than ``best`` (on ``best``'s 40 samples per
        step): so a plan is never dearer than the straight motion it could have been."""
        if not best.feasible or len(best.q) < 2:
            return None
        end = best.q[-1]
        steps = len(best.q) - 1
        knots = self.cubic_knots(end)
        reference = self.reference_time(np.vstack([self.q0, knots]))
        span = self.duration_cap(end) - reference
        stretch = 0.0 if span <= 0 else (steps * self.dt - reference) / span
        # the decode rounds the duration up to whole steps: aim just inside this step count
        stretch = float(np.clip(stretch - 1e-6 / max(span, 1e-9), 0.0, 1.0))
        rival = self.decode(self.encode(knots, stretch), energy_samples=40)
        if rival.feasible and len(rival.q) == len(best.q) and rival.energy < best.energy:
            return rival
        return None

    def path_knots(self, q: np.ndarray) -> np.ndarray:
        """Vias sampled from an existing path at the knot fractions, and its end."""
        K = self.options.via_points
        idx = np.round(np.linspace(0, len(q) - 1, K + 2)[1:-1]).astype(int)
        return np.vstack([q[idx], q[-1]])

    def seeds(self, rng: np.random.Generator, greedy_q: np.ndarray | None) -> list[np.ndarray]:
        """The starting guesses (see the module docstring); notes the greedy plan's
        duration for the duration cap too."""
        self.branches = branches = self.goal_branches(rng)
        out = []
        if greedy_q is not None and len(greedy_q) > 1:
            self.greedy_duration = (len(greedy_q) - 1) * self.dt
            knots = self.path_knots(greedy_q)
            reference = self.reference_time(np.vstack([self.q0, knots]))
            span = max(self.duration_cap(knots[-1]) - reference, 1e-9)
            stretch = float(np.clip((self.greedy_duration - reference) / span, 0.0, 1.0))
            out.append(self.encode(knots, stretch))
        for end in branches:
            if self.fixed_duration:  # near the fastest duration only a trapezoid-like law fits
                vias, steps = self.options.via_points, self.max_steps
                knots = synchronised_knots(self.q0, end, vias, steps, self.dt, self.robot)
                out.append(self.encode(knots, 0.0))
            for stretch in (0.05, 0.5):
                out.append(self.encode(self.line_knots(end), stretch))
            for stretch in CUBIC_STRETCHES:
                out.append(self.encode(self.cubic_knots(end), stretch))
        for via in detour_configurations(self, rng):
            for end in branches[:2]:
                out.append(self.encode(self.line_knots(end, via), 0.2))
        return out

    def goal_branches(self, rng: np.random.Generator) -> list[np.ndarray]:
        """Distinct configurations meeting the goal: the IK branches of its position, pulled
        onto its orientation when it has one; the joint goal itself when it is one."""
        spec = self.goal_spec
        if spec.q is not None:
            return [spec.q.copy()]
        branches = ik_solutions(self.robot, self.goal, self.q0, rng)
        if spec.rotation is None:
            return branches
        starts = np.vstack(
            branches + list(rng.uniform(self.robot.lower, self.robot.upper, (24, self.nq)))
        )
        Q, errors, angles = solve_pose_ik_batch(
            self.pose,
            self.goal,
            spec.rotation,
            starts,
            self.robot.lower,
            self.robot.upper,
            100,
            self.tolerance * 0.1,
            spec.orientation_tolerance * 0.1,
        )
        good = (errors <= self.tolerance) & (angles <= spec.orientation_tolerance)
        found = distinct_rows(Q[good])
        return sorted(found, key=lambda q: float(np.abs(q - self.q0).max()))


def plan_path(
    problem: PathProblem,
    rng: np.random.Generator,
    greedy_q: np.ndarray | None = None,
    budget: Budget | None = None,
    progress: Callable[[str], None] | None = None,
) -> tuple[Decoded | None, int]:
    """Run the search -- DE, then a compass-search polish of its best
    (:mod:`deplan.optimize.compass`) -- and up to ``restarts`` more with fresh random
    members while nothing feasible was found, each stopping when the time ``budget`` runs
    out; ``(best motion or None, evaluations)``.  The motion's ``history`` is the best
    energy after each DE generation, then after each polish iteration."""
    budget = budget or Budget()
    seeds = problem.seeds(rng, greedy_q)
    initial = np.array(seeds) if seeds else None
    for search in range(problem.options.restarts + 1):
        if search > 0 and budget.expired():
            break
        options = problem.options.de_options()
        result = de.minimize(
            problem,
            problem.lower,
            problem.upper,
            rng,
            options,
            initial,
            stop=budget.expired,
            on_generation=_reporter(
                progress, f"whole-path search, generation {{}}/{options.generations}"
            ),
        )
        history = result.history
        if result.fun < INFEASIBLE and not budget.expired():
            polished = compass.refine(
                problem,
                result.x,
                result.fun,
                problem.lower,
                problem.upper,
                stop=budget.expired,
                on_iteration=_reporter(progress, "polishing the best motion, iteration {}"),
            )
            result, history = polished, np.concatenate([history, polished.history[1:]])
        best = problem.decode(result.x, energy_samples=40)
        straight = problem.straight_rival(best)
        if straight is not None:  # the straight motion to its end, as long, costs less
            best = straight
            history = np.append(history, straight.energy)
        shorter = shorter_rival(problem, best, CUBIC_STRETCHES)
        if shorter is not None:  # nearly as cheap, a much shorter way round
            log.info(
                "short-homotopy rule: %.3f J instead of %.3f J, a third less joint travel",
                shorter.energy,
                best.energy,
            )
            best = shorter
            history = np.append(history, shorter.energy)
        log.debug(
            "path search %d: best %.3f J feasible=%s after %d evaluations",
            search,
            best.energy,
            best.feasible,
            problem.evaluations,
        )
        if best.feasible:
            history = np.where(history < INFEASIBLE, history, np.nan)
            return dataclasses.replace(best, history=history), problem.evaluations
    return None, problem.evaluations


def _reporter(progress: Callable[[str], None] | None, what: str):
    """``(k, best) -> None`` telling ``progress`` "``what`` (k filled in): best E J" (or that
    nothing valid was found yet); None without ``progress``."""
    if progress is None:
        return None

    def report(k: int, best: float) -> None:
        found = f"best {best:.2f} J" if best < INFEASIBLE else "no valid motion yet"
        progress(f"{what.format(k)}: {found}")

    return report
