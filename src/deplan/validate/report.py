"""An independent check of a plan file: limits, continuous collisions, goal.

It uses only the plan's data, the URDF (through Pinocchio) and Coal -- not the
planner's cost, backends or collision sweep:

* the first waypoint equals the recorded start;
* every waypoint within the joint position limits, every step within the
  velocity limits (``|dq| <= w_max dt``);
* collisions **continuously in time**: between waypoints the joints move
  linearly and the obstacles on their true motion (velocity or keyframes).  Each
  step is sampled so that no point of any link moves more than ``spacing``
  (default 5 mm) between samples (bound: ``sum_j |dq_j| R_j``,
  ``Robot.motion_radius``) and no obstacle either (its speed bound
  ``ObstacleSet.max_speed``: the largest velocity or fastest keyframe segment);
  every capsule-obstacle pair (spheres, boxes, capsules, cylinders, half-spaces and
  the floor) and self-collision pair is measured with Coal at every sample
  (:mod:`deplan.validate.world`).  Reported: the smallest signed clearance, where
  and when, and every interval of samples in collision.  Between two samples the
  clearance can dip at most ``spacing`` below the smaller of them;
* the floor: capsules its entry exempts (``exempt_capsules``) are left out of the
  floor check only when no joint can change their height (or both their ends rest),
  capsule ends it lists as resting (``resting_ends``) only when they never reach the
  floor (:mod:`deplan.validate.resting`; a capsule with one resting end is measured by
  the ball at its other end, as the planner does), and the goal must not be below it
  (:func:`deplan.validate.world.check_floor`);
* the clearances by kind, under the planner's names and definitions: ``obstacle``
  (capsules and obstacles other than the floor), ``floor`` and ``self``;
* the final goal error against the tolerance;
* when the plan has a ``trajectory`` (the executed motion), that motion instead of the
  linear one for collisions, and its limits, consistency and rest
  (:mod:`deplan.validate.motion`); a plan without one is checked the old way, with a
  warning.

:func:`validate` takes a :class:`~deplan.planning.result.Plan`, a plan file or its path;
:func:`validate_plan` a parsed plan file.  The package :mod:`deplan.validate` is callable
with :func:`validate`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from deplan.errors import PlanFileError
from deplan.io.plan_reader import parse_plan, read_plan
from deplan.io.plan_record import PlanFile
from deplan.io.plan_robot import plan_drive
from deplan.io.plan_writer import plan_to_dict
from deplan.motion.energy import mechanical_power, sampled_energy
from deplan.motion.metrics import MotionMetrics, motion_metrics
from deplan.robot import Robot
from deplan.validate.motion import check_motion, motion_samples
from deplan.validate.resting import both_ends_rest, checked_resting_ends
from deplan.validate.world import CollisionInterval, WorldScene, check_floor, continuous_check

if TYPE_CHECKING:
    from deplan.planning.result import Plan

DEFAULT_SPACING = 0.005  # m
LIMIT_TOLERANCE = 1e-9  # rad, rad/s
ENERGY_TOLERANCE = 1e-6  # relative, for the energies a plan states


@dataclass(frozen=True, eq=False)
class ValidationReport:
    """What :func:`validate_plan` found: the verdict (``valid``), each problem in words
    (``problems``, empty when valid) and the measurements, in SI units (m, s).

    ``checks`` names each check made (``start``, ``position_limits``,
    ``velocity_limits``, ``collision_free``, ``goal``, and with a floor
    ``goal_above_floor`` and ``floor_exemptions``) with whether it passed.
    """

    valid: bool
    problems: tuple[str, ...]
    goal_error_m: float
    goal_tolerance_m: float
    min_clearance_m: float
    min_clearance_time_s: float
    min_clearance_pair: str
    collisions: tuple[CollisionInterval, ...]
    samples: int
    spacing_m: float
    metrics: MotionMetrics
    checks: dict[str, bool] = field(default_factory=dict)
    #: what was not checked, one sentence each (no trajectory, unknown limits)
    warnings: tuple[str, ...] = ()
    #: peak |qd| / v_max, |qdd| / a_max, |tau| / effort of the executed motion (NaN: unknown)
    peak_fractions: dict[str, float] = field(default_factory=dict)
    #: the capsule-floor pairs left unmeasured (valid ``exempt_capsules``), as labels
    exempt_pairs: tuple[str, ...] = ()
    #: the smallest signed clearance (m) between a capsule and an obstacle other than the
    #: floor; between the floor and the capsules not exempt from it (resting ends left
    #: out); between the capsules of a self pair (+inf: nothing of that kind)
    obstacle_clearance_m: float = math.inf
    floor_clearance_m: float = math.inf
    self_clearance_m: float = math.inf


def validate_plan(plan: PlanFile, spacing: float = DEFAULT_SPACING) -> ValidationReport:
    """Check ``plan`` (see the module docstring); raises PlanFileError on unusable files."""
    if not (math.isfinite(spacing) and spacing > 0):
        raise PlanFileError(f"spacing = {spacing}: expected a number > 0 (m)")
    robot = plan.load_robot()
    world = plan.world_obstacles if plan.world_obstacles is not None else plan.obstacles
    problems: list[str] = []
    checks: dict[str, bool] = {}
    _check_start(plan, problems, checks)
    _check_limits(robot, plan, problems, checks)
    exempt = check_floor(robot, plan, problems, checks)

    warnings: list[str] = []
    fractions: dict[str, float] = {}
    if plan.trajectory is not None:
        fractions = check_motion(robot, plan, problems, checks)
        warnings += [
            f"the {name} limits are unknown: not checked"
            for name, value in fractions.items()
            if math.isnan(value)
        ]
        times, configs = motion_samples(
            plan.trajectory, robot.motion_radius(), world.max_speed, spacing
        )
    else:
        warnings.append(
            "the plan has no trajectory (executed motion): checked with joints linear "
            "between waypoints, without acceleration or effort limits"
        )
        times, configs = _linear_samples(robot, plan, world.max_speed, spacing)
    exempt, balls = _floor_pairs(robot, plan, exempt, problems, checks)
    scene = WorldScene(robot, world, exempt, balls)
    collisions, low, low_t, low_pair, samples, kinds = continuous_check(scene, times, configs)
    if scene.failures:
        warnings.append(
            f"Coal failed {scene.failures} distance queries with tight tolerances (near "
            f"contact); they were measured with its defaults, or taken as contact"
        )
    checks["collision_free"] = not collisions
    for c in collisions:
        problems.append(
            f"collision from t = {c.start_s:.3f} s to {c.end_s:.3f} s, "
            f"{-c.depth_m * 1000:.1f} mm deep ({', '.join(c.pairs)})"
        )

    scale = float(plan.document.get("time_scale", 1.0))
    drive, model = plan_drive(plan.document)
    metrics = motion_metrics(
        robot.model, robot.ee_frame_id, plan.q, plan.dt, plan.goal, scale, drive, model
    )
    if "online" in plan.document and plan.trajectory is not None:
        metrics = _recorded_energies(metrics, plan.trajectory, drive)
    checks["goal"] = metrics.goal_error_m <= plan.goal_tolerance + 1e-12
    if not checks["goal"]:
        problems.append(
            f"final goal error {metrics.goal_error_m * 1000:.2f} mm exceeds the "
            f"tolerance {plan.goal_tolerance * 1000:.2f} mm"
        )
    _check_goal_pose(robot, plan, problems, checks)
    _check_energy(plan.document.get("metrics"), metrics, problems, checks)
    return ValidationReport(
        valid=not problems,
        problems=tuple(problems),
        goal_error_m=metrics.goal_error_m,
        goal_tolerance_m=plan.goal_tolerance,
        min_clearance_m=low,
        min_clearance_time_s=low_t,
        min_clearance_pair=low_pair,
        collisions=tuple(collisions),
        samples=samples,
        spacing_m=spacing,
        metrics=metrics,
        checks=checks,
        warnings=tuple(warnings),
        peak_fractions=fractions,
        exempt_pairs=tuple(f"{robot.capsules[i].name} / floor" for i, _ in sorted(exempt)),
        obstacle_clearance_m=kinds["obstacle"],
        floor_clearance_m=kinds["floor"],
        self_clearance_m=kinds["self"],
    )


def _floor_pairs(robot, plan, exempt, problems, checks):
    """The capsule-floor pairs left unmeasured (``exempt`` and the capsules whose two ends
    rest) and those measured by one end (``{(capsule, floor): end}``), from the plan's
    ``resting_ends`` that hold."""
    world = plan.world_obstacles if plan.world_obstacles is not None else plan.obstacles
    exempt, balls = set(exempt), {}
    for j in np.flatnonzero(world.is_floor):
        held = checked_resting_ends(robot, plan, int(j), problems, checks)
        for c, ends in held.items():
            if both_ends_rest(held, c):
                exempt.add((c, int(j)))
            elif (c, int(j)) not in exempt:
                balls[c, int(j)] = "b" if "a" in ends else "a"
    return frozenset(exempt), balls


def _recorded_energies(metrics: MotionMetrics, trajectory: dict, drive) -> MotionMetrics:
    """A closed-loop record's energies: its executed motion is known by its samples (not
    a spline through its waypoints), so they are integrated over the samples."""
    samples = [np.asarray(trajectory[k], dtype=float) for k in ("t", "qd", "qdd", "tau")]
    return dataclasses.replace(
        metrics,
        energy=sampled_energy(*samples, mechanical_power),
        electrical=None if drive is None else sampled_energy(*samples, drive.power),
    )


def _check_energy(recorded, metrics: MotionMetrics, problems: list[str], checks) -> None:
    """The plan's stated energies (``metrics.energy_mechanical_J``, ``energy_electrical_J``)
    against the validator's own, within ``ENERGY_TOLERANCE`` relative."""
    if not isinstance(recorded, dict):
        return
    own = {
        "energy_mechanical_J": metrics.energy.energy,
        "energy_electrical_J": None if metrics.electrical is None else metrics.electrical.energy,
    }
    checks["energy"] = True
    for key, value in own.items():
        stated = recorded.get(key)
        if stated is None or value is None:
            continue
        if abs(float(stated) - value) > ENERGY_TOLERANCE * max(abs(value), 1.0):
            checks["energy"] = False
            problems.append(f"metrics.{key} = {float(stated):.6g} J; the motion's is {value:.6g} J")


def _check_goal_pose(
    robot: Robot, plan: PlanFile, problems: list[str], checks: dict[str, bool]
) -> None:
    """``checks["goal_orientation"]`` / ``checks["goal_joints"]``: the final end-effector
    orientation within the plan's ``orientation_tolerance_deg`` of ``goal_orientation``
    (quaternion x, y, z, w; the angle of ``R_goal^T R``), the final configuration within
    ``joint_tolerance_deg`` of ``goal_q`` in every joint -- for plans whose goal asks."""
    doc, q_end = plan.document, plan.q[-1]
    found = []  # (check, error in degrees, tolerance key, what)
    if doc.get("goal_orientation") is not None:
        x, y, z, w = (float(v) for v in doc["goal_orientation"])
        wanted = pin.Quaternion(w, x, y, z).normalized().matrix()
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q_end)
        cosine = (np.trace(wanted.T @ data.oMf[robot.ee_frame_id].rotation) - 1.0) / 2.0
        angle = math.degrees(math.acos(min(1.0, max(-1.0, cosine))))
        found.append(("goal_orientation", angle, "orientation_tolerance_deg", "orientation"))
    if doc.get("goal_q") is not None:
        error = float(np.abs(q_end - np.asarray(doc["goal_q"], dtype=float)).max())
        found.append(("goal_joints", math.degrees(error), "joint_tolerance_deg", "joint goal"))
    for check, error, key, what in found:
        tolerance = float(doc.get(key, 0.0))
        checks[check] = error <= tolerance + 1e-9
        if not checks[check]:
            problems.append(
                f"final {what} error is {error:.2f} deg (tolerance {tolerance:.2f} deg)"
            )


def _check_start(plan: PlanFile, problems: list[str], checks: dict[str, bool]) -> None:
    """``checks["start"]``: the first waypoint equals the recorded start (when one is)."""
    Q = plan.q
    start = plan.document.get("start")
    if start is None:
        return
    start = np.asarray(start, dtype=float)
    checks["start"] = start.shape == Q[0].shape and bool(
        np.allclose(Q[0], start, atol=LIMIT_TOLERANCE, rtol=0)
    )
    if not checks["start"]:
        problems.append(
            f"the first waypoint {Q[0].round(6).tolist()} is not the start "
            f"{start.round(6).tolist()}"
        )


def _check_limits(
    robot: Robot, plan: PlanFile, problems: list[str], checks: dict[str, bool]
) -> None:
    """The plan's limits within the URDF's, and ``checks["position_limits"]`` and
    ``checks["velocity_limits"]``: every waypoint and step within the plan's limits."""
    Q = plan.q
    limits = plan.document.get("limits", {})
    lower = np.asarray(limits.get("lower", robot.lower), dtype=float)
    upper = np.asarray(limits.get("upper", robot.upper), dtype=float)
    velocity = np.asarray(limits.get("velocity", robot.velocity_limit), dtype=float)
    for name, used, urdf, wider in (
        ("lower", lower, robot.lower, lower < robot.lower - LIMIT_TOLERANCE),
        ("upper", upper, robot.upper, upper > robot.upper + LIMIT_TOLERANCE),
        ("velocity", velocity, robot.velocity_limit, velocity > robot.velocity_limit + 1e-9),
    ):
        if np.any(wider):
            j = int(np.argmax(wider))
            problems.append(
                f"the plan's {name} limit of joint '{robot.joint_names[j]}' "
                f"({used[j]:.6g}) is beyond the URDF's ({urdf[j]:.6g})"
            )
    outside = (Q < lower - LIMIT_TOLERANCE) | (Q > upper + LIMIT_TOLERANCE)
    checks["position_limits"] = not outside.any()
    if outside.any():
        i, j = map(int, np.argwhere(outside)[0])
        problems.append(
            f"waypoint {i}: joint '{robot.joint_names[j]}' = {Q[i, j]:.6f} rad is "
            f"outside [{lower[j]:.6f}, {upper[j]:.6f}]"
        )
    speed = np.abs(np.diff(Q, axis=0)) / np.diff(plan.t)[:, None]
    fast = speed > velocity + LIMIT_TOLERANCE
    checks["velocity_limits"] = not fast.any()
    if fast.any():
        i, j = map(int, np.argwhere(fast)[0])
        problems.append(
            f"step {i + 1}: joint '{robot.joint_names[j]}' moves at "
            f"{speed[i, j]:.6f} rad/s, above its limit {velocity[j]:.6f}"
        )


def _linear_samples(robot: Robot, plan: PlanFile, speed: float, spacing: float):
    """Joints linear between waypoints at the plan's times, each step sampled so that no
    point of the arm, and no obstacle moving at up to ``speed`` (m/s), moves more than
    ``spacing`` (m) between samples."""
    rho = robot.motion_radius()
    Q, T = plan.q, plan.t
    times, configs = [0.0], [Q[0]]
    for i in range(1, len(Q)):
        dt = T[i] - T[i - 1]
        travel = max(float(np.abs(Q[i] - Q[i - 1]) @ rho), speed * dt)
        k = max(1, math.ceil(travel / spacing))
        for s in range(1, k + 1):
            tau = s / k
            times.append(T[i - 1] + tau * dt)
            configs.append(Q[i - 1] + tau * (Q[i] - Q[i - 1]))
    return times, configs


def validate(
    plan_or_path: Plan | PlanFile | str | Path, spacing: float = DEFAULT_SPACING
) -> ValidationReport:
    """Check a plan independently of the planner (see the module docstring).

    ``plan_or_path`` is a :class:`~deplan.planning.result.Plan` (checked in memory, as
    the file ``Plan.to_json`` would write), a :class:`~deplan.io.plan_record.PlanFile` or
    the path of a plan JSON; ``spacing`` (m) is the largest motion of any point between
    two collision samples.  Returns a :class:`ValidationReport`; raises
    :class:`~deplan.errors.PlanFileError` when the file is missing or malformed, or its
    robot no longer loads.
    """
    from deplan.planning.result import Plan  # the data class only, no planner code

    if isinstance(plan_or_path, PlanFile):
        plan_file = plan_or_path
    elif isinstance(plan_or_path, (str, Path)):
        plan_file = read_plan(plan_or_path)
    elif isinstance(plan_or_path, Plan):
        folder = Path.cwd()
        plan_file = parse_plan(plan_to_dict(plan_or_path, folder), folder / "(in memory)")
    else:
        raise PlanFileError(
            f"validate({type(plan_or_path).__name__}): expected a Plan, a PlanFile or the "
            f"path of a plan JSON"
        )
    return validate_plan(plan_file, spacing=spacing)
