"""A planning run: the pre-checks, the waypoints so far, the final check and the plan.

Every check runs against the world's obstacles (``Scenario.world_obstacles``: the
scenario's obstacles and, when the floor is on, the floor plane, which the capsules
standing on it are exempt from, :mod:`deplan.robot.floor_contact`).  Before planning,
``goal_unreachable`` if the goal lies below the floor, or if no configuration within the
joint limits puts the end effector within tolerance of the goal
(:func:`deplan.planning.ik.closest_configuration`), ``start_in_collision`` if the
start overlaps an obstacle, the floor or itself at t = 0.  After planning the whole path is
checked for collisions continuously in time (:mod:`deplan.collision.path_check`),
whatever obstacle model drove the search, and the status is ``reached`` only when the
goal was reached and the check passed; ``collision`` when the path collides;
``not_reached`` otherwise.  The executed motion (:mod:`deplan.motion.trajectory`: the
clamped spline through the waypoints, slowed down uniformly to the robot's velocity,
acceleration and effort limits) is checked too, on its own time law
(:func:`deplan.collision.path_check.check_timed`): a motion that collides once retimed is
``collision``, one that no time scale brings within the effort limits ``not_reached``.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from deplan.backends import Backend
from deplan.collision.path_check import PathCheck, check_path, check_timed
from deplan.config.scenario import Scenario
from deplan.motion.energy import ClampedSpline, energy_model
from deplan.motion.metrics import joint_travel, motion_metrics
from deplan.motion.profile import trapezoid_time
from deplan.motion.trajectory import (
    LimitError,
    Trajectory,
    executed_motion,
    rounded_up,
    shortest_duration,
    within_limits,
)
from deplan.planning import goal_checks, ik
from deplan.planning.budget import Budget
from deplan.planning.goal import goal_errors, orientation_reach
from deplan.planning.result import Plan
from deplan.planning.scenario_backend import check_backend, floor_contact_of, scenario_backend
from deplan.planning.step_records import StepRecords

log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class Request:
    """What a planning method is given: the scenario, the backend to plan with, a callback
    for each greedy waypoint (or None), the per-waypoint optimiser and the time budget."""

    scenario: Scenario
    backend: Backend
    on_waypoint: Callable | None
    optimizer: Callable
    budget: Budget = field(default_factory=Budget)
    #: told what planning is doing, in a few words (the whole-path search, the final check)
    on_progress: Callable[[str], None] | None = None


@dataclass
class Run:
    """A planning run in progress: its problem (the scenario), backend, waypoints and
    bookkeeping.

    Shared by every method and by the benchmark's contenders, so that all of them get
    the same pre-checks, final check and :class:`~deplan.planning.result.Plan`.
    """

    scenario: Scenario
    backend: Backend
    began: float
    q: list[np.ndarray]
    evaluations: int = 0
    #: the whole-path search's history when its motion is used (Plan.search_history)
    search_history: np.ndarray | None = None
    #: told what the run is doing (see Request.on_progress)
    on_progress: Callable[[str], None] | None = None
    #: the greedy cost's terms of each step (what the plan's terms report)
    records: StepRecords = field(default_factory=StepRecords)
    #: the executed motion of the final waypoints and its collision check (conclude)
    trajectory: Trajectory | None = None
    motion_check: PathCheck | None = None

    @classmethod
    def start(cls, scenario: Scenario, backend: Backend | None = None) -> Run:
        """A run of ``scenario`` on ``backend`` (default :func:`scenario_backend`), which
        must have been built for the scenario's world obstacles."""
        backend = scenario_backend(scenario) if backend is None else backend
        check_backend(scenario, backend)
        return cls(scenario, backend, time.perf_counter(), [scenario.start.copy()])

    def precheck(self, rng: np.random.Generator) -> Plan | None:
        """The plan of a scenario that cannot be planned (goal below the floor or out of
        reach, start in collision), or None."""
        opts, goal, spec = self.scenario.options, self.scenario.goal, self.scenario.goal_spec
        world = self.scenario.world
        if world.floor and goal[2] < world.floor_height:
            return self.finish(
                "goal_unreachable",
                f"goal {np.round(goal, 4).tolist()} m is below the floor (z = "
                f"{world.floor_height:g} m): no configuration can put the end effector there",
            )
        covered = (
            goal_checks.position_goal_problem(self.scenario)
            if spec.q is None
            else goal_checks.joint_goal_problem(self.scenario, self.backend, spec.q)
        )
        if covered is not None:
            return self.finish("goal_unreachable", covered)
        too_short = self.duration_problem()
        if too_short is not None:
            return self.finish("goal_unreachable", too_short)
        if spec.q is None:  # a joint goal is reachable by construction (within limits)
            closest_q, closest = ik.closest_configuration(self.backend, goal, rng)
            self.evaluations += ik.SEARCH.population * (ik.SEARCH.generations + 1)
            if closest > opts.goal_tolerance:
                return self.finish(
                    "goal_unreachable",
                    f"goal {np.round(goal, 4).tolist()} m is out of reach: the closest the end "
                    f"effector gets within its joint limits is {closest:.4f} m from the goal "
                    f"(tolerance {opts.goal_tolerance} m)",
                )
            if spec.rotation is not None:
                angle = orientation_reach(self.scenario, closest_q, rng)
                if angle > spec.orientation_tolerance:
                    return self.finish(
                        "goal_unreachable",
                        f"no configuration within the joint limits puts the end effector on the "
                        f"goal with the asked orientation: the closest found is "
                        f"{math.degrees(angle):.2f} deg off (tolerance "
                        f"{math.degrees(spec.orientation_tolerance):.2f} deg)",
                    )
        check = check_path(
            self.backend,
            self.q[0][None],
            opts.dt,
            self.scenario.world_obstacles,
            opts.check_resolution,
        )
        if check.min_clearance < 0:
            return self.finish(
                "start_in_collision",
                f"the start configuration is in collision at t = 0 (with an obstacle, the floor "
                f"or itself), by {-check.min_clearance:.4f} m",
                check,
            )
        if check.min_clearance < opts.cost.safety_margin:
            log.warning(
                "start is %.4f m from a collision, inside the safety margin", check.min_clearance
            )
        return None

    def duration_problem(self) -> str | None:
        """Why ``[planner] duration`` cannot get to a joint goal, or None: no motion reaches
        it sooner than the synchronised trapezoidal move within the velocity and
        acceleration limits (:func:`~deplan.motion.profile.trapezoid_time`)."""
        opts, spec, robot = self.scenario.options, self.scenario.goal_spec, self.scenario.robot
        if opts.duration is None or spec.q is None:
            return None
        fastest = trapezoid_time(
            self.scenario.start, spec.q, robot.velocity_limit, robot.acceleration_limit
        )
        if opts.duration >= fastest * (1.0 - DURATION_SLACK):
            return None
        return (
            f"duration = {opts.duration:g} s is too short to get to the goal configuration: "
            f"within the joints' velocity and acceleration limits no motion takes less than "
            f"{rounded_up(fastest, opts.duration)} s (the synchronised trapezoidal move)"
        )

    def conclude(self) -> Plan:
        """Check the whole path continuously in time and give it its status."""
        opts, spec = self.scenario.options, self.scenario.goal_spec
        if self.on_progress is not None:
            self.on_progress("final collision check")
        Q = np.array(self.q)
        error = float(np.linalg.norm(self.backend.ee_position(Q[-1:])[0] - self.scenario.goal))
        errors = goal_errors(self.scenario.robot, self.scenario.goal, spec, Q[-1])
        check = check_path(
            self.backend, Q, opts.dt, self.scenario.world_obstacles, opts.check_resolution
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
        if not spec.is_position_only and not errors.met(opts.goal_tolerance, spec):
            return self.finish(
                "not_reached",
                f"goal not reached after {steps} steps: {errors.describe()} (tolerances "
                f"{opts.goal_tolerance} m, {math.degrees(spec.orientation_tolerance):.2f} deg "
                f"orientation, {math.degrees(spec.joint_tolerance):.2f} deg per joint)",
                check,
            )
        travel = float(joint_travel(Q).sum())
        if opts.max_joint_travel is not None and travel > opts.max_joint_travel + 1e-9:
            return self.finish(
                "not_reached",
                f"the motion's joints travel {travel:.3f} rad in all, more than max_joint_travel "
                f"= {opts.max_joint_travel:g} rad",
                check,
            )
        refused = self.check_executed(Q)  # only a plan that is otherwise reached
        if refused is not None:
            return self.finish(*refused, check)
        return self.finish(
            "reached",
            f"goal reached in {steps} steps ({steps * opts.dt:.2f} s), "
            f"{errors.describe() if not spec.is_position_only else f'{error * 1000:.2f} mm'} "
            f"from it, collision-free (executed motion, {self.trajectory.duration:.2f} s: "
            f"{self.motion_check.describe()})",
            check,
        )

    def check_executed(self, Q: np.ndarray) -> tuple[str, str] | None:
        """Build the executed motion of ``Q`` and check it for collisions on its own time
        law; ``(status, message)`` when it fails, else None."""
        opts = self.scenario.options
        try:
            self.trajectory = trajectory = timed_motion(self.scenario, Q)
        except LimitError as exc:
            return "not_reached", f"the executed motion cannot keep within the limits: {exc}"
        knots = np.arange(len(Q)) * opts.dt * trajectory.time_scale
        spline = ClampedSpline(knots, Q)
        self.motion_check = check = check_timed(
            self.backend,
            trajectory.t,
            trajectory.qd,
            np.abs(spline.m).max(axis=0),
            lambda times: spline(times)[0],
            self.scenario.world_obstacles,
            opts.check_resolution,
            knots,
        )
        if check.collision_free:
            return None
        timing = (
            f"retimed {trajectory.time_scale:.2f}x to last duration = {opts.duration:g} s"
            if opts.duration is not None
            else f"slowed down {trajectory.time_scale:.2f}x to the robot's limits"
        )
        return (
            "collision",
            f"the executed motion (the spline through the waypoints, {timing}) collides: "
            f"clearance {check.min_clearance:.4f} m at t = {check.time_of_min:.3f} s",
        )

    def finish(self, status: str, message: str, path_check=None) -> Plan:
        scenario, backend, opts = self.scenario, self.backend, self.scenario.options
        robot, goal = scenario.robot, scenario.goal
        Q = np.array(self.q)
        if self.trajectory is None:  # conclude builds it; a plan stopped earlier gets it here
            try:
                self.trajectory = timed_motion(scenario, Q)
            except LimitError:
                self.trajectory = None
        scale = 1.0 if self.trajectory is None else self.trajectory.time_scale
        final = goal_errors(robot, goal, scenario.goal_spec, Q[-1])
        ee = backend.ee_position(Q)
        distances = np.linalg.norm(ee - goal, axis=1)
        records = self.records
        records.complete(backend, Q, opts.dt)  # steps a planner took without the greedy cost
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
            potential_change=np.array(records.potential_change),
            kinetic=np.array(records.kinetic),
            goal_distance=distances,
            obstacle_term=np.array(records.obstacle),
            cost=np.array(records.cost),
            history=tuple(records.history),
            path_check=path_check,
            start=scenario.start.copy(),
            safety_margin=opts.cost.safety_margin,
            search_history=self.search_history,
            scenario=scenario,
            metrics=motion_metrics(
                robot.model,
                robot.ee_frame_id,
                Q,
                opts.dt,
                goal,
                scale,
                robot.drive,
                energy_model(opts.cost.energy, robot.drive),
            ),
            trajectory=self.trajectory,
            time_scale=scale,
            motion_check=self.motion_check,
            goal_orientation_error=final.orientation,
            goal_joint_error=final.joint,
            **floor_contact_of(backend),
        )


#: how far (relative) a fixed duration may fall below the motion's fastest and still be
#: run at its own scale: ``duration / (steps * dt)`` rounds (1.95 / (20 * 0.0975) is
#: 1 - 1.1e-16), far inside the validator's slack on the limits (1e-9)
DURATION_SLACK = 1e-12


def timed_motion(scenario: Scenario, Q: np.ndarray) -> Trajectory:
    """The executed motion of waypoints ``Q`` (``[planner] dt`` apart): slowed down to the
    robot's limits (:func:`~deplan.motion.trajectory.executed_motion`); with ``[planner]
    duration`` retimed uniformly to last exactly that long, with ``max_duration`` at most
    that long.  Raises LimitError when that breaks a limit."""
    opts, robot = scenario.options, scenario.robot
    trajectory = executed_motion(robot, Q, opts.dt)
    steps = len(Q) - 1
    if opts.duration is not None and steps > 0:
        scale = opts.duration / (steps * opts.dt)
        if scale >= trajectory.time_scale * (1.0 - DURATION_SLACK):
            return executed_motion(robot, Q, opts.dt, scale=scale)
        timed = executed_motion(robot, Q, opts.dt, scale=scale)
        if within_limits(robot, timed):  # below the growth loop's scale, yet within
            return timed
        shortest = shortest_duration(robot, Q, opts.dt, scale, trajectory.time_scale)
        raise LimitError(
            f"lasting duration = {opts.duration:g} s it breaks a limit: within its limits "
            f"it lasts at least {rounded_up(shortest, opts.duration)} s"
        )
    if opts.max_duration is not None and trajectory.duration > opts.max_duration + 1e-9:
        raise LimitError(
            f"within its limits it lasts {trajectory.duration:.3f} s, more than max_duration "
            f"= {opts.max_duration:g} s"
        )
    return trajectory
