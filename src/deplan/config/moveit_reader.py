"""A deplan :class:`~deplan.config.scenario.Scenario` from a MoveIt planning problem: a
``PlanningScene`` YAML (the obstacles, :mod:`deplan.config.moveit_scene`) and a
``MotionPlanRequest`` YAML (start and goal, :mod:`deplan.config.moveit_request`).

The robot is a known arm by name (``deplan robots``) or a loaded
:class:`~deplan.robot.Robot`; the scene's world frame is the robot's base frame unless
``base_pose`` places the base in it.  There is no floor unless asked (MoveIt scenes model
the floor as an object when they have one).  Joints of the YAML that the robot model
lacks are dropped and reported in :attr:`MoveItProblem.dropped` and the log.  Every bad
value raises :class:`~deplan.errors.ScenarioError` naming the file, the field, the value
and what was expected.  SI units: m, rad.
"""

from __future__ import annotations

import functools
import logging
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from deplan.config.goal import ORIENTING_JOINTS, GoalSpec, end_effector_position
from deplan.config.moveit_request import DroppedJoint, PoseGoal, RequestParts, read_request
from deplan.config.moveit_scene import IDENTITY, Frame, read_scene
from deplan.config.planner_options import PlannerOptions
from deplan.config.robot_reader import read_robot
from deplan.config.scenario import Scenario
from deplan.config.start_check import start_problem
from deplan.config.yaml_fields import Field, document, load_yaml
from deplan.errors import ScenarioError, shown
from deplan.robot import Robot
from deplan.robot import known as robots
from deplan.world.floor import World

log = logging.getLogger(__name__)

#: the bounds of ``[planner] goal_tolerance`` (m), for a tolerance taken from a request
GOAL_TOLERANCE_BOUNDS = (1e-6, 10.0)


@dataclass(frozen=True, eq=False)
class MoveItProblem:
    """A MoveIt problem read into deplan: the ``scenario``; for each of its obstacles the
    id of the collision object it came from (``labels``); the joint values of the YAML
    the robot model lacks (``dropped``); and ``notes`` on anything else not used."""

    scenario: Scenario
    labels: tuple[str, ...]
    dropped: tuple[DroppedJoint, ...]
    notes: tuple[str, ...]

    def dropped_text(self) -> str:
        """The dropped joints in one line (empty when none)."""
        if not self.dropped:
            return ""
        return "dropped joints the model lacks: " + "; ".join(map(str, self.dropped))


def base_frames(robot: Robot) -> set[str]:
    """The frame names that mean the robot's base frame: ``world`` and the frames fixed
    at the model's origin (for the Panda ``panda_link0``)."""
    names = {"world"}
    for frame in robot.model.frames:
        fixed = frame.parentJoint == 0 and frame.type in (
            pin.FrameType.BODY,
            pin.FrameType.FIXED_JOINT,
        )
        if fixed and frame.placement.isIdentity(1e-12):
            names.add(frame.name)
    return names


@functools.lru_cache(maxsize=8)
def _known_robot(name: str, link: str | None, locks: tuple[tuple[str, float], ...]) -> Robot:
    """The known arm ``name``, its end effector ``link`` (None: the arm's own) and its
    joints ``locks`` held at other values (loaded once per set of arguments)."""
    table: dict[str, Any] = {"name": name}
    if link is not None:
        table["ee_frame"] = link
    if locks:
        table["locked_joints"] = dict(locks)
    return read_robot(f"robot {name!r}", table, Path("."))


def _robot(robot: str | Robot, link: str | None, locks: dict[str, float], source: str) -> Robot:
    """The robot, its end effector ``link`` when a pose goal names another frame, its
    locked joints held at ``locks`` (a known arm only: a given Robot keeps its own)."""
    if isinstance(robot, Robot):
        if link is not None and link != robot.ee_frame:
            raise ScenarioError(
                f"{source}: position_constraints link_name = {link!r}: expected the robot's "
                f"end-effector frame {robot.ee_frame!r} (load the robot with that ee_frame, "
                f"or give it by name)"
            )
        return robot
    if not isinstance(robot, str):
        raise ScenarioError(f"robot = {shown(robot)}: expected a known arm's name or a Robot")
    return _known_robot(robot, link, tuple(sorted(locks.items())))


def yaml_locks(robot: Robot, dropped: tuple[DroppedJoint, ...]) -> dict[str, float]:
    """The start state's values of the joints ``robot`` locks, each brought within its
    URDF limits (the Panda's fingers: 0.065 m in MotionBenchMaker, 0.04 m at most)."""
    named = {d.name: d.position for d in dropped if d.where.startswith("start_state")}
    wanted = {k: v for k, v in named.items() if k in robot.locked_joints}
    if not wanted:
        return {}
    full = pin.buildModelFromUrdf(str(robot.urdf_path))
    locks = {}
    for name, value in wanted.items():
        joint = full.joints[full.getJointId(name)]
        low = float(full.lowerPositionLimit[joint.idx_q])
        high = float(full.upperPositionLimit[joint.idx_q])
        locks[name] = min(max(value, low), high)
    return locks


def _limits_problem(robot: Robot, q: np.ndarray, where: str) -> str | None:
    problem = start_problem(robot, q)
    return None if problem is None else problem.replace("[start]", where)


def _goal(robot: Robot, parts: RequestParts, source: str) -> tuple[np.ndarray, GoalSpec]:
    """The goal position (m) and its spec; joint goals checked against the limits."""
    if parts.goal_q is not None:
        problem = _limits_problem(robot, parts.goal_q, "goal_constraints[0].joint_constraints:")
        if problem is not None:
            raise ScenarioError(f"{source}: {problem}")
        spec = GoalSpec(q=parts.goal_q)
        if parts.joint_tolerance is not None:
            spec = replace(spec, joint_tolerance=parts.joint_tolerance)
        return end_effector_position(robot, parts.goal_q), spec
    pose: PoseGoal = parts.pose  # type: ignore[assignment]
    if pose.rotation is None:
        return pose.position, GoalSpec()
    if robot.nq < ORIENTING_JOINTS:
        raise ScenarioError(
            f"{source}: goal_constraints[0].orientation_constraints: robot {robot.name!r} has "
            f"{robot.nq} joints, none left to orient its end effector (at least "
            f"{ORIENTING_JOINTS} are needed)"
        )
    spec = GoalSpec(rotation=pose.rotation)
    if pose.orientation_tolerance is not None:
        spec = replace(spec, orientation_tolerance=pose.orientation_tolerance)
    return pose.position, spec


def _options(
    parts: RequestParts, safety_margin: float | None, planner_options: dict[str, Any]
) -> tuple[PlannerOptions, list[str]]:
    """The planner options: deplan's defaults, the request's position tolerance (unless
    ``goal_tolerance`` is given), ``safety_margin`` (m) and ``planner_options``."""
    options, notes = PlannerOptions(), []
    tolerance = None if parts.pose is None else parts.pose.position_tolerance
    if tolerance is not None and "goal_tolerance" not in planner_options:
        low, high = GOAL_TOLERANCE_BOUNDS
        tolerance = min(max(tolerance, low), high)
        options = replace(options, goal_tolerance=tolerance)
        notes.append(f"goal tolerance {tolerance:g} m, from the position constraint's region")
    if safety_margin is not None:
        options = replace(options, cost=replace(options.cost, safety_margin=safety_margin))
    return options, notes


def read_moveit(
    scene: Any,
    request: Any,
    robot: str | Robot | None = None,
    *,
    floor: bool = False,
    base_pose: tuple[Any, Any] | None = None,
    name: str = "",
    safety_margin: float | None = None,
    hold_yaml_locks: bool = True,
    **planner_options: Any,
) -> MoveItProblem:
    """The MoveIt problem of ``scene`` (a PlanningScene YAML file, or its parsed dict) and
    ``request`` (a MotionPlanRequest YAML file or dict) for ``robot`` (a known arm's name
    or a :class:`~deplan.robot.Robot`; None: the scene's ``robot_model_name`` when it is a
    known arm's name).

    ``floor`` adds deplan's floor plane z = 0; ``base_pose = (position (m), quaternion
    [x, y, z, w])`` is the robot base's pose in the scene's world (default: they coincide);
    ``safety_margin`` (m) sets ``[planner.cost] safety_margin``; ``hold_yaml_locks`` holds
    the joints a known arm locks (grippers) at the start state's values, brought within
    their URDF limits (:func:`yaml_locks`), instead of the arm's own (the Panda's fingers
    at 0, closed); ``planner_options`` are
    :class:`~deplan.config.planner_options.PlannerOptions` fields (``time_limit=2.0``).
    Raises :class:`~deplan.errors.ScenarioError` naming the field on bad input."""
    scene_data, scene_source = load_yaml(scene, "MoveIt scene")
    request_data, request_source = load_yaml(request, "MoveIt request")
    scene_root = document(scene_data, scene_source)
    request_root = document(request_data, request_source)
    robot = _robot_name(scene_root) if robot is None else robot
    model = _robot(robot, None, {}, request_source)
    parts = read_request(request_root, model, base_frames(model))
    link = parts.pose.link if parts.pose is not None else None
    link = None if link == model.ee_frame else link
    by_name = hold_yaml_locks and isinstance(robot, str)
    locks = yaml_locks(model, parts.dropped) if by_name else {}
    if link is not None or locks:
        model = _robot(robot, link, locks, request_source)
        parts = read_request(request_root, model, base_frames(model))
    problem = _limits_problem(model, parts.start, "start_state.joint_state:")
    if problem is not None:
        raise ScenarioError(f"{request_source}: {problem}")
    base = _base_frame(base_pose)
    found = read_scene(scene_root, base_frames(model), base)
    goal, spec = _goal(model, parts, request_source)
    options, notes = _options(parts, safety_margin, planner_options)
    scenario = Scenario(
        model,
        parts.start,
        goal,
        found.obstacles,
        options,
        name=name,
        goal_spec=spec,
        world=World(floor=bool(floor)),
    )
    if planner_options:
        scenario = scenario.with_options(**planner_options)
    result = MoveItProblem(scenario, found.labels, parts.dropped, (*parts.notes, *notes))
    if result.dropped:
        log.info("%s: %s", request_source, result.dropped_text())
    for note in result.notes:
        log.info("%s: %s", request_source, note)
    return result


def _robot_name(scene: Field) -> str:
    """The scene's ``robot_model_name``, when it is a known arm's name."""
    given = scene.get("robot_model_name", "")
    known = sorted(robots.KNOWN_ARMS)
    if isinstance(given.data, str) and given.data in robots.KNOWN_ARMS:
        return given.data
    if given.data == "":
        scene.fail(
            f"robot_model_name is missing: name the robot (robot=..., --robot NAME), one of "
            f"{', '.join(known)}"
        )
    given.refuse(f"a known arm ({', '.join(known)}); or name the robot (robot=..., --robot NAME)")


def _base_frame(base_pose: tuple[Any, Any] | None) -> Frame:
    if base_pose is None:
        return IDENTITY
    try:
        position, quaternion = base_pose
    except (TypeError, ValueError):
        raise ScenarioError(
            f"base_pose = {shown(base_pose)}: expected (position [x, y, z] m, quaternion "
            f"[x, y, z, w])"
        ) from None
    as_list = [list(v) if isinstance(v, (tuple, np.ndarray)) else v for v in (position, quaternion)]
    field = Field("base_pose", "base_pose", {"position": as_list[0], "orientation": as_list[1]})
    translation, rotation = field.pose()
    return Frame(translation, rotation)


def scenario_from_moveit(
    scene: Any, request: Any, robot: str | Robot | None = None, **options: Any
) -> Scenario:
    """The :class:`~deplan.config.scenario.Scenario` of a MoveIt scene and request
    (:func:`read_moveit`, which takes the same arguments and also reports the joints it
    dropped)."""
    return read_moveit(scene, request, robot, **options).scenario
