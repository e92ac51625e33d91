"""Scenario files (TOML): robot, start, goal, world, obstacles and planner options.

The key names are a contract that outside tools write; every key is checked
and an unknown key is an error, so a typo is never silently ignored.  See the
README's "Scenario format" for a commented example.  The `[robot]` table is read by
:mod:`deplan.config.robot_reader`.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from deplan import schema
from deplan.config.goal import GOAL_KEYS, GoalSpec, read_goal
from deplan.config.obstacle_reader import OBSTACLE_KEYS, read_obstacle  # noqa: F401
from deplan.config.online_reader import online_problem, read_online
from deplan.config.planner_options import PlannerOptions
from deplan.config.robot_reader import (  # noqa: F401  (the keys are re-exported)
    CAPSULE_KEYS,
    LIMIT_KEYS,
    ROBOT_KEYS,
    read_robot,
)
from deplan.config.start_check import start_problem
from deplan.config.table_reader import TableReader as _Reader
from deplan.config.world_reader import (  # noqa: F401  (the keys are re-exported)
    WORLD_KEYS,
    base_height,
    default_world,
    read_world,
)
from deplan.errors import (
    OptionError,
    ScenarioError,
    checked_arguments,
    path_of,
    shown,
    unknown_names,
)
from deplan.robot import Robot
from deplan.world.floor import World, floor_problem
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

TOP_KEYS = {
    "name",
    "description",
    "robot",
    "start",
    "goal",
    "world",
    "obstacle",
    "planner",
    "online",
}
START_KEYS = {"q", "q_deg"}


@checked_arguments
@dataclass(frozen=True, eq=False)
class Scenario:
    """A planning problem: robot, start configuration (rad), goal (m), obstacles, options,
    and the ``world`` around them (the floor; by default on for a robot loaded by a known
    name, off for one loaded from a URDF file, :func:`~deplan.config.world_reader.default_world`).

    Checked on construction, whoever builds it: a start of the wrong length or outside
    the joint limits, a goal that is not 3 finite numbers (m), obstacles that are not
    :class:`~deplan.world.obstacles.Obstacle` or options that are not
    :class:`~deplan.config.planner_options.PlannerOptions` raise
    :class:`~deplan.errors.ScenarioError` with the scenario reader's message.
    A ``world`` whose floor lies above the robot's base is refused too, and so is an
    ``online`` table the reader would refuse (:mod:`~deplan.config.online_reader`).
    ``start`` and ``goal`` are stored as float arrays, ``online`` as a copy.
    """

    robot: Robot
    start: np.ndarray
    goal: np.ndarray
    obstacles: tuple[Obstacle, ...]
    options: PlannerOptions
    name: str = ""
    source: Path | None = None
    #: the goal beyond its position: an orientation, or a joint configuration
    goal_spec: GoalSpec = field(default_factory=GoalSpec)
    #: the floor; None on construction means :func:`default_world` of the robot
    world: World | None = None
    #: the raw ``[online]`` table, for the online simulator (not interpreted here)
    online: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        where = f"scenario {self.name!r}" if self.name else "scenario"
        for key, value, kind, what in (
            ("robot", self.robot, Robot, "a Robot (deplan.load_robot)"),
            ("goal_spec", self.goal_spec, GoalSpec, "a GoalSpec"),
            ("online", self.online, dict, "a dict (the [online] table)"),
            ("name", self.name, str, "a string"),
        ):
            if not isinstance(value, kind):
                raise ScenarioError(f"{where}: {key} = {shown(value)}: expected {what}")
        if self.source is not None and not isinstance(self.source, (str, Path)):
            raise ScenarioError(f"{where}: source = {shown(self.source)}: expected a path or None")
        if isinstance(self.obstacles, (str, bytes)) or not hasattr(self.obstacles, "__iter__"):
            raise ScenarioError(
                f"{where}: obstacles = {shown(self.obstacles)}: expected a sequence of Obstacle"
            )
        problem = start_problem(self.robot, self.start)
        if problem is not None:
            raise ScenarioError(f"{where}: {problem}")
        try:
            goal = np.array(self.goal, dtype=float)
        except (TypeError, ValueError, OverflowError):
            goal = np.full(0, np.nan)
        if goal.shape != (3,) or not np.all(np.isfinite(goal)):
            raise ScenarioError(
                f"{where}: [goal] position = {shown(self.goal)}: expected 3 finite numbers (m)"
            )
        obstacles = tuple(self.obstacles)
        for k, obstacle in enumerate(obstacles):
            if not isinstance(obstacle, Obstacle):
                raise ScenarioError(
                    f"{where}: obstacle {k + 1} = {shown(obstacle)}: expected an Obstacle"
                )
        if not isinstance(self.options, PlannerOptions):
            raise ScenarioError(
                f"{where}: options = {shown(self.options)}: expected PlannerOptions"
            )
        world = default_world(self.robot) if self.world is None else self.world
        if not isinstance(world, World):
            raise ScenarioError(f"{where}: world = {shown(world)}: expected a World")
        problem = floor_problem(world.floor, world.floor_height, base_height(self.robot))
        if problem is not None:
            raise ScenarioError(f"{where}: {problem}")
        problem = online_problem(self.online)
        if problem is not None:
            raise ScenarioError(f"{where}: {problem}")
        object.__setattr__(self, "online", dict(self.online))
        object.__setattr__(self, "start", np.array(self.start, dtype=float))
        object.__setattr__(self, "goal", goal)
        object.__setattr__(self, "obstacles", obstacles)
        object.__setattr__(self, "world", world)

    @property
    def obstacle_set(self) -> ObstacleSet:
        """The scenario's own obstacles (no floor), as arrays."""
        return ObstacleSet.of(self.obstacles)

    @property
    def world_obstacles(self) -> ObstacleSet:
        """The obstacles and, when the floor is on, the floor plane appended (``is_floor``)."""
        own = self.obstacle_set
        return own.with_floor(self.world.floor_height) if self.world.floor else own

    @classmethod
    def from_toml(cls, path: str | Path) -> Scenario:
        """Read and validate a scenario file (:func:`load_scenario`)."""
        return load_scenario(path)

    @classmethod
    def from_dict(cls, data: dict[str, Any], base_dir: str | Path = ".") -> Scenario:
        """A scenario from the tables of a scenario file given as a dict (the same schema
        and checks as TOML); relative paths are from ``base_dir``."""
        base = path_of(base_dir, "base_dir", ScenarioError)
        return parse_scenario(data, "scenario", base)

    def with_options(self, /, **changes: Any) -> Scenario:
        """A copy whose planner options have ``changes`` (validated): an unknown option name
        raises :class:`~deplan.errors.OptionError` with a "did you mean", a bad value the
        option's own OptionError."""
        known = [f.name for f in fields(self.options) if f.init]
        unknown_names("scenario.with_options()", changes, known)
        return replace(self, options=replace(self.options, **changes))


def _read_toml(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise ScenarioError(f"scenario file not found: {path}")
    try:
        with path.open("rb") as handle:
            return tomllib.load(handle)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: malformed TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not a UTF-8 text file: {exc}") from None


def _planner_options(src: str, data: Any) -> PlannerOptions:
    """The ``[planner]`` table and its sub-tables, read from the options' own declarations."""
    try:
        return schema.from_table(PlannerOptions, data, "[planner]")
    except OptionError as exc:
        raise ScenarioError(f"{src}: {exc}") from None


def parse_scenario(data: dict[str, Any], source: str, base_dir: Path) -> Scenario:
    """Build a :class:`Scenario` from parsed TOML ``data``; relative paths are from ``base_dir``."""
    top = _Reader(source, "scenario", data, TOP_KEYS)
    robot = read_robot(source, top.require("robot"), base_dir)

    start_table = _Reader(source, "start", top.require("start"), START_KEYS)
    if start_table.has("q") == start_table.has("q_deg"):
        start_table.fail("[start] needs exactly one of 'q' (rad) or 'q_deg' (degrees)")
    if start_table.has("q"):
        start = start_table.vector("q", robot.nq, "rad")
    else:
        start = np.radians(start_table.vector("q_deg", robot.nq, "degrees"))
    problem = start_problem(robot, start)
    if problem is not None:
        start_table.fail(problem)

    goal_reader = _Reader(source, "goal", top.require("goal"), GOAL_KEYS)
    goal, goal_spec = read_goal(goal_reader, robot, start_problem)
    raw_obstacles = data.get("obstacle", [])
    if not isinstance(raw_obstacles, list):
        top.fail("obstacles are written as [[obstacle]] tables")
    obstacles = tuple(read_obstacle(source, i, o, base_dir) for i, o in enumerate(raw_obstacles))
    world = read_world(source, data.get("world"), robot)
    options = _planner_options(source, data.get("planner", {}))
    online = read_online(source, data.get("online"))
    for key in ("name", "description"):
        if not isinstance(top.data.get(key, ""), str):
            top.fail(f"{key} = {shown(top.data[key])}: expected a string")
    name = top.data.get("name", "")
    return Scenario(
        robot,
        start,
        goal,
        obstacles,
        options,
        name=name,
        goal_spec=goal_spec,
        world=world,
        online=online,
    )


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file; raises ScenarioError/RobotModelError on bad input."""
    path = path_of(path, "scenario file", ScenarioError)
    data = _read_toml(path)
    scenario = parse_scenario(data, str(path), path.parent)
    return replace(scenario, source=path)


def scenario_of_plan(doc: dict[str, Any], path: str | Path) -> Scenario:
    """The scenario a plan document (read from ``path``) records in its ``scenario`` and
    ``planner`` blocks, to plan it again.

    The robot is found by name when it is a known arm; otherwise by its URDF path
    relative to the plan file, and when that is missing (the plan was copied
    elsewhere) by the absolute paths in the plan's ``robot`` block.
    """
    path = path_of(path, "plan file", ScenarioError)
    block, planner = doc.get("scenario"), doc.get("planner")
    if not isinstance(block, dict) or not isinstance(planner, dict):
        raise ScenarioError(
            f"{path}: the plan has no 'scenario' and 'planner' blocks to replay (plans record "
            f"them since deplan 0.2); plan its scenario file instead"
        )
    data = {**block, "planner": {k: v for k, v in planner.items() if k != "deplan_version"}}
    robot = data.get("robot")
    recorded = doc.get("robot", {})
    if isinstance(robot, dict) and "urdf" in robot and isinstance(recorded, dict):
        if not (path.parent / str(robot["urdf"])).is_file() and "urdf" in recorded:
            robot = {**robot, "urdf": recorded["urdf"]}
            for key in ("package_dirs", "srdf"):
                if key in robot and recorded.get(key) is not None:
                    robot[key] = recorded[key]
            data["robot"] = robot
    return parse_scenario(data, f"{path} (scenario block)", path.parent)
