"""The closed loop: observe, predict, replan within the budget, execute -- tick by tick.

Tick ``k`` is at ``t_k = k T`` (``T = replan_period``).  The arm executes the B-spline of
the committed control points (:mod:`deplan.online.bspline`); segment ``k`` (now running)
uses ``C_k .. C_(k+3)``, so a new motion can only start at ``t_(k+1)``, from the arm's
state there (position, velocity and acceleration, all continuous).  At each tick:

1. the sensor reads the obstacles (:mod:`deplan.online.sensor`), the predictor is updated;
2. the planner proposes the points from ``C_(k+4)`` on, ending at rest; its compute time
   is measured (``clock``);
3. a proposal that took longer than the budget is dropped (an *overrun*: the arm keeps its
   previous motion); one whose predicted clearance stays above the safety margin and whose
   torques keep within the effort limits is adopted (``planned``); when none does, the arm
   keeps its previous motion -- which ends in a brake to rest within the limits along its
   path -- unless the best proposal is predicted to pass farther from the obstacles than
   that (``evading``); ``braking`` otherwise;
4. a proposal that comes to rest within the goal tolerance is the last (``arrived``): the
   arm executes it to rest.

The run ends when the arm rests at the goal, or at the deadline (the arm then executes
its committed motion to rest).  The executed motion is the B-spline of the final control
points: every point it ran through was committed before it was reached.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from deplan.config.online_options import PLANNERS, OnlineOptions
from deplan.config.scenario import Scenario
from deplan.motion.trajectory import rnea
from deplan.online import bspline
from deplan.online.candidates import TickProblem
from deplan.online.certificate import Certificate, branch
from deplan.online.greedy_step import Proposal
from deplan.online.sensor import Observation, Predictor, Sensor
from deplan.optimize.options import DEOptions
from deplan.planning.goal import goal_errors, goal_term
from deplan.planning.greedy import goal_configuration
from deplan.planning.ik import ik_solutions, pose_kinematics
from deplan.planning.scenario_backend import scenario_backend

log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class Tick:
    """What happened at one tick (SI): the observation, the prediction error per obstacle
    at ``t`` (``|predicted - true|``, m), compute time (s), whether it overran, the
    planner's status, the adopted next control point (rad, None when none was adopted),
    the proposal's predicted clearance (m) and evaluations."""

    t: float
    observation: Observation
    predicted: np.ndarray
    true: np.ndarray
    compute_s: float
    overrun: bool
    status: str
    target: np.ndarray | None
    clearance: float
    evaluations: int
    rest_error: float
    #: the adoption check's lower bound (m) of the proposal's branch's reachable clearance
    #: (nan: not checked: no certificate, an overrun, a refusal before it, an arrival)
    certified: float = math.nan

    @property
    def prediction_error(self) -> np.ndarray:
        return np.linalg.norm(self.predicted - self.true, axis=1)


@dataclass(eq=False)
class LoopState:
    """The loop's mutable state: the committed control points and the ticks so far."""

    points: list[np.ndarray]
    ticks: list[Tick] = field(default_factory=list)
    arrived: bool = False
    histories: list[np.ndarray] = field(default_factory=list)

    def rest_tick(self) -> int:
        """The tick from which the committed motion rests for good: the first ``i`` with
        every point from ``C_i`` on equal (the B-spline repeats the last point)."""
        P = self.points
        i = len(P) - 1
        while i > 0 and np.array_equal(P[i - 1], P[-1]):
            i -= 1
        return i


class Planner(Protocol):
    """A planner of the loop (``OnlineOptions.planner``, registered in
    :data:`deplan.config.online_options.PLANNERS`): built once with the :class:`Simulation`
    (its problem, goal terms, options, generator and compute clock), asked at every tick
    ``k`` for the points from ``C_(k+4)`` on, ending at rest."""

    def __init__(self, sim: Simulation) -> None: ...

    def propose(self, k: int) -> Proposal: ...


def planner_class(name: str) -> type[Planner]:
    """The planner class registered as ``name``; an unknown name is an error naming the
    known ones."""
    return PLANNERS.load(name)


class Simulation:
    """One closed-loop run of ``scenario`` (see the module docstring)."""

    def __init__(self, scenario: Scenario, options: OnlineOptions, rng: np.random.Generator):
        self.scenario, self.options, self.rng = scenario, options, rng
        self.backend = scenario_backend(scenario)
        self.truth = scenario.world_obstacles
        self.sensor = Sensor(self.truth, options.noise_m, options.noise_mps, options.latency)
        self.predictor = Predictor(self.truth, options.predictor)
        robot = scenario.robot
        self.period = options.replan_period
        self.change = bspline.step_change(robot, self.period, options.ramp_ticks)
        self.de = DEOptions(population=options.population, generations=options.generations)
        spec = scenario.goal_spec
        self.extra = None if spec.is_position_only else goal_term(pose_kinematics(robot), spec)
        self.state = LoopState([scenario.start.copy() for _ in range(4)])
        margin = scenario.options.cost.safety_margin
        self.certificate = (
            Certificate(self.backend, options.max_obstacle_speed, options.reach_noise, margin)
            if options.certify
            else None
        )
        #: the last certified motion (all its control points, to rest): the arm's fallback
        self.fallback = list(self.state.points)
        #: readings off the truth by more than the noise bound
        self.noise_exceeded = 0
        self._target: tuple[int, np.ndarray | None] = (-1, None)
        self._branches: list[np.ndarray] | None = None
        self._began = time.perf_counter()
        self.planner: Planner = planner_class(options.planner)(self)

    def goal_cost(self, X: np.ndarray) -> np.ndarray:
        offset = self.backend.ee_position(X) - self.scenario.goal
        distance = np.sqrt(np.einsum("ij,ij->i", offset, offset))
        if self.extra is not None:
            distance = distance + self.extra(X) * self.backend.robot.arm_length
        return distance

    def rest_error(self, q: np.ndarray) -> float:
        """The goal's position error (m) at ``q``; inf when another asked error is not met."""
        sc = self.scenario
        errors = goal_errors(sc.robot, sc.goal, sc.goal_spec, q)
        if not sc.goal_spec.is_position_only and not errors.met(math.inf, sc.goal_spec):
            return math.inf
        return errors.position

    def problem(self, k: int) -> TickProblem:
        prefix = np.array(self.state.points[k + 1 : k + 4])
        return TickProblem(
            self.backend,
            prefix,
            (k + 1) * self.period,
            self.period,
            self.change,
            self.predictor.at,
            self.options.samples_per_tick,
            self.certificate,
        )

    def target(self, k: int) -> np.ndarray:
        """The goal configuration nearest ``C_(k+3)`` (where a new motion leaves from), once
        a tick (:func:`~deplan.planning.greedy.goal_configuration`)."""
        if self._target[0] != k:
            here = self.state.points[k + 3]
            found = goal_configuration(self.scenario, here)
            if self.rest_error(found) > self.scenario.options.goal_tolerance:
                found = self.nearest_branch(here, found)
            self._target = (k, found)
        return self._target[1]

    def nearest_branch(self, here: np.ndarray, fallback: np.ndarray) -> np.ndarray:
        """The IK branch of the goal nearest ``here`` (largest joint difference), for when
        the IK from ``here`` stops short (a joint limit in the way: the way round is the
        other branch); the branches are found once, with a generator of their own."""
        if self._branches is None:
            seed = np.random.default_rng([self.scenario.options.seed, 17])
            robot, goal = self.scenario.robot, self.scenario.goal
            self._branches = ik_solutions(robot, goal, self.scenario.start, seed)
        if not self._branches:
            return fallback
        return min(self._branches, key=lambda q: float(np.abs(q - here).max()))

    def spent(self, evaluations: int) -> float:
        """The compute a planner's search has used this tick (s), as its budget counts it:
        ``evaluations * evaluation_cost``, whatever the clock -- a search stops after as many
        evaluations on every machine, so a seed gives one run; the clock decides overruns
        only (:meth:`measured`)."""
        return evaluations * self.options.evaluation_cost

    def measured(self, evaluations: int) -> float:
        """This tick's compute (s) by the run's ``clock``: wall seconds since the replan
        began, or the evaluations charged."""
        if self.options.clock == "wall":
            return time.perf_counter() - self._began
        return self.spent(evaluations)

    def propose(self, k: int) -> Proposal:
        """The planner's proposal at tick ``k`` (the points from ``C_(k+4)`` on)."""
        return self.planner.propose(k)

    def within_effort(self, k: int, new: np.ndarray) -> bool:
        """Whether the motion with ``new`` points from ``C_(k+4)`` keeps within the effort
        limits at its samples (RNEA, Pinocchio)."""
        effort = self.scenario.robot.effort_limit
        if not np.isfinite(effort).any():
            return True
        points = np.vstack([np.array(self.state.points[: k + 4]), new])
        S = self.options.samples_per_tick
        times = (k + 1 + np.arange(len(new) * S + 1) / S) * self.period
        q, qd, qdd = bspline.evaluate(points, self.period, times)
        tau = rnea(self.scenario.robot.model, q, qd, qdd)
        return bool(np.all(np.abs(tau) <= effort * (1 - 1e-9)))

    def within_box(self, k: int, new: np.ndarray) -> bool:
        """Whether the control points with ``new`` from ``C_(k+4)`` on keep the B-spline's box
        limits (joint limits, ``|dC| <= v_max T``, ``|d2C| <= change``) where they join the
        committed ones and after: the guard every adopted proposal passes, whatever the
        planner."""
        robot, slack = self.scenario.robot, 1e-9
        points = np.vstack([np.array(self.state.points[k + 2 : k + 4]), new])
        step = np.abs(np.diff(points, axis=0))[1:]
        bend = np.abs(np.diff(points, n=2, axis=0))
        return bool(
            np.all(new >= robot.lower - slack)
            and np.all(new <= robot.upper + slack)
            and np.all(step <= robot.velocity_limit * self.period * (1 + slack) + slack)
            and np.all(bend <= self.change * (1 + 1e-6) + slack)
        )

    def committed_clearance(self, k: int) -> float:
        points = self.state.points
        new = np.array(points[k + 4 :] or points[-1:])
        new = np.vstack([new, np.repeat(new[-1:], 3, axis=0)])[None]
        return float(self.problem(k).clearance(new)[0])

    def tick(self, k: int) -> None:
        t = k * self.period
        points = self.state.points
        points.extend([points[-1]] * max(0, k + 5 - len(points)))  # rests past its end
        fallback = self.fallback
        fallback.extend([fallback[-1]] * max(0, len(points) - len(fallback)))
        observation = self.sensor.observe(t, self.rng)
        self.predictor.update(observation)
        if self.certificate is not None:
            self.certificate.observe(observation.centers, observation.t_obs, observation.seen)
            self.count_noise(observation)
        predicted, true = self.predictor.at(t)[0], self.truth.at(t)[0]
        if self.state.arrived and getattr(self.planner, "final_on_arrival", True):
            record = dict(
                compute_s=0.0,
                overrun=False,
                status="arrived",
                target=None,
                clearance=math.nan,
                evaluations=0,
                rest_error=math.nan,
            )
        else:
            record = self.replan(k)
        self.state.ticks.append(Tick(t, observation, predicted, true, **record))

    def count_noise(self, observation: Observation) -> None:
        """Count the readings whose centre is off the truth by more than the noise bound
        (the certificate's assumption)."""
        true = self.truth.at(observation.t_obs)[0]
        off = np.linalg.norm(observation.centers - true, axis=1)[observation.seen]
        self.noise_exceeded += int((off > self.options.reach_noise).sum())

    def replan(self, k: int) -> dict:
        opts = self.options
        self._began = time.perf_counter()
        proposal = self.propose(k)
        compute = self.measured(proposal.evaluations)
        self.state.histories.append(proposal.history)
        record = dict(
            compute_s=compute,
            overrun=compute > opts.tick_budget,
            target=None,
            clearance=proposal.clearance,
            evaluations=proposal.evaluations,
            rest_error=proposal.rest_error,
        )
        if record["overrun"]:
            return record | {"status": "overrun"} | self.fall_back(k)
        margin = self.scenario.options.cost.safety_margin
        feasible = proposal.clearance >= margin and proposal.limit_excess <= 0
        if not feasible:
            better = proposal.limit_excess <= 0 and proposal.clearance > self.committed_clearance(k)
            if not better:
                return record | {"status": "braking"} | self.fall_back(k)
        if not self.within_box(k, proposal.points) or not self.within_effort(k, proposal.points):
            return record | {"status": "braking"} | self.fall_back(k)
        arrived = feasible and proposal.rest_error <= self.scenario.options.goal_tolerance
        final = arrived and getattr(self.planner, "final_on_arrival", True)
        certified = self.certify(k, proposal.points, whole=final)
        record["certified"] = certified
        if certified < margin:
            return record | {"status": "uncertified"} | self.fall_back(k)
        self.adopt(k, proposal.points, final)
        self.state.arrived = arrived
        status = "arrived" if arrived else ("planned" if feasible else "evading")
        return record | {"status": status, "target": proposal.points[0].copy()}

    def certify(self, k: int, new: np.ndarray, whole: bool = False) -> float:
        """The adoption check's lower bound (m) of the reachable clearance of the branch of
        ``new`` (the points from ``C_(k+4)``), or of the whole of ``new`` when ``whole`` (a
        final arrival: nothing is replanned after it); ``+inf`` without a certificate."""
        return float(self.problem(k).certified(new[None], fine=True, whole=whole)[0])

    def adopt(self, k: int, new: np.ndarray, final: bool) -> None:
        """Commit ``new`` from ``C_(k+4)``; its branch (all of it when ``final``) becomes the
        fallback."""
        points = self.state.points
        points[k + 4 :] = list(new)
        if self.certificate is not None:
            tail = new if final else branch(new[None], points[k + 3], self.change)[0]
            self.fallback = points[: k + 4] + list(tail)

    def fall_back(self, k: int) -> dict:
        """With a certificate, the arm follows its last certified motion from ``C_(k+4)`` on
        (the points before are the same: every adopted motion starts on it).  Returns no
        fields (it merges into a tick's record)."""
        if self.certificate is not None:
            self.state.points[k + 4 :] = self.fallback[k + 4 :]
        return {}

    def run(self, on_tick: Callable[[int, int], None] | None = None) -> LoopState:
        """Tick until the arm rests at the goal or the deadline passes; ``on_tick(k, last)``
        (if given) is told after each tick ``k`` of at most ``last``."""
        k, opts = 0, self.options
        last = int(math.floor(opts.deadline / self.period + 1e-9))
        while k <= last:
            if self.state.arrived and k >= self.state.rest_tick():
                break
            self.tick(k)
            if on_tick is not None:
                on_tick(k, last)
            k += 1
        log.debug("online run: %d ticks", len(self.state.ticks))
        return self.state
