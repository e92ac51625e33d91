"""Scenario files (TOML): robot, start, goal, moving obstacles and planner options.

The key names are a contract that outside tools write; every key is checked
and an unknown key is an error, so a typo is never silently ignored.  See the
README's "Scenario format" for a commented example.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from deplan import schema
from deplan.config.planner_options import PlannerOptions
from deplan.errors import DeplanError, OptionError, ScenarioError
from deplan.robot import CapsuleSpec, LimitOverrides, Robot, load_robot
from deplan.robot import known as robots
from deplan.world.obstacles import CUBE_TO_SPHERE, Obstacle, ObstacleSet

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

TOP_KEYS = {"name", "description", "robot", "start", "goal", "obstacle", "planner"}
ROBOT_KEYS = {
    "name",
    "urdf",
    "ee_frame",
    "package_dirs",
    "srdf",
    "locked_joints",
    "self_collision",
    "limits",
    "capsule",
}
LIMIT_KEYS = {"lower", "upper", "velocity", "lower_deg", "upper_deg", "velocity_deg"}
CAPSULE_KEYS = {"link", "a", "b", "radius"}
START_KEYS = {"q", "q_deg"}
GOAL_KEYS = {"position"}
OBSTACLE_KEYS = {"center", "velocity", "radius", "cube_edge"}
@dataclass(frozen=True, eq=False)
class Scenario:
    """A planning problem: robot, start configuration (rad), goal (m), obstacles, options."""

    robot: Robot
    start: np.ndarray
    goal: np.ndarray
    obstacles: tuple[Obstacle, ...]
    options: PlannerOptions
    name: str = ""
    source: Path | None = None

    @property
    def obstacle_set(self) -> ObstacleSet:
        return ObstacleSet.of(self.obstacles)

    @classmethod
    def from_toml(cls, path: str | Path) -> Scenario:
        """Read and validate a scenario file (:func:`load_scenario`)."""
        return load_scenario(path)

    @classmethod
    def from_dict(cls, data: dict[str, Any], base_dir: str | Path = ".") -> Scenario:
        """A scenario from the tables of a scenario file given as a dict (the same schema
        and checks as TOML); relative paths are from ``base_dir``."""
        base = Path(base_dir).expanduser().resolve()
        return parse_scenario(data, "scenario", base)

    def with_options(self, **changes: Any) -> Scenario:
        """A copy whose planner options have ``changes`` (validated)."""
        return replace(self, options=replace(self.options, **changes))


class _Reader:
    """Typed access to one TOML table, with messages that name file, table, key and value."""

    def __init__(self, source: str, table: str, data: Any, allowed: set[str]) -> None:
        self.source, self.table = source, table
        if not isinstance(data, dict):
            self.fail(f"[{table}] must be a table, got {type(data).__name__}")
        self.data = data
        unknown = sorted(set(data) - allowed)
        if unknown:
            self.fail(
                f"[{table}] has unknown key(s) {', '.join(repr(k) for k in unknown)}; "
                f"expected some of: {', '.join(sorted(allowed))}"
            )

    def fail(self, message: str) -> None:
        raise ScenarioError(f"{self.source}: {message}")

    def where(self, key: str) -> str:
        return f"[{self.table}] {key}"

    def has(self, key: str) -> bool:
        return key in self.data

    def require(self, key: str) -> Any:
        if key not in self.data:
            self.fail(f"[{self.table}] is missing '{key}'")
        return self.data[key]

    def number(
        self,
        key: str,
        default: float | None = None,
        *,
        positive: bool = False,
        nonnegative: bool = False,
        unit: str = "",
    ) -> float:
        if key not in self.data:
            if default is None:
                self.require(key)
            return default  # type: ignore[return-value]
        value = self.data[key]
        unit_text = f" ({unit})" if unit else ""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(f"{self.where(key)} = {value!r}: expected a number{unit_text}")
        if not math.isfinite(value):
            self.fail(f"{self.where(key)} = {value}: expected a finite number{unit_text}")
        if positive and value <= 0:
            self.fail(f"{self.where(key)} = {value}: expected a number > 0{unit_text}")
        if nonnegative and value < 0:
            self.fail(f"{self.where(key)} = {value}: expected a number >= 0{unit_text}")
        return float(value)

    def integer(self, key: str, default: int, minimum: int) -> int:
        value = self.data.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            self.fail(f"{self.where(key)} = {value!r}: expected an integer >= {minimum}")
        return int(value)

    def boolean(self, key: str, default: bool) -> bool:
        value = self.data.get(key, default)
        if not isinstance(value, bool):
            self.fail(f"{self.where(key)} = {value!r}: expected true or false")
        return value

    def choice(self, key: str, default: str, choices: tuple[str, ...]) -> str:
        value = self.data.get(key, default)
        if value not in choices:
            self.fail(
                f"{self.where(key)} = {value!r}: expected one of "
                f"{', '.join(repr(c) for c in choices)}"
            )
        return value

    def string(self, key: str, default: str | None = None) -> str:
        value = self.data.get(key, default) if default is not None else self.require(key)
        if not isinstance(value, str) or not value:
            self.fail(f"{self.where(key)} = {value!r}: expected a non-empty string")
        return value

    def vector(
        self, key: str, length: int, unit: str, default: list[float] | None = None
    ) -> np.ndarray:
        if key not in self.data and default is not None:
            return np.array(default, dtype=float)
        value = self.require(key)
        if not isinstance(value, list) or any(
            isinstance(v, bool) or not isinstance(v, (int, float)) for v in value
        ):
            self.fail(
                f"{self.where(key)} = {value!r}: expected a list of {length} numbers ({unit})"
            )
        if len(value) != length:
            self.fail(f"{self.where(key)} has {len(value)} values; expected {length} ({unit})")
        array = np.array(value, dtype=float)
        if not np.all(np.isfinite(array)):
            self.fail(f"{self.where(key)} = {value}: expected finite numbers ({unit})")
        return array


def _numbers(reader: _Reader, key: str, unit: str) -> np.ndarray:
    """A list of finite numbers of any length (checked against the robot later)."""
    value = reader.require(key)
    if not isinstance(value, list) or any(
        isinstance(v, bool) or not isinstance(v, (int, float)) for v in value
    ):
        reader.fail(f"{reader.where(key)} = {value!r}: expected a list of numbers ({unit})")
    array = np.array(value, dtype=float)
    if not np.all(np.isfinite(array)):
        reader.fail(f"{reader.where(key)} = {value}: expected finite numbers ({unit})")
    return array


def _limits(source: str, data: Any) -> LimitOverrides | None:
    if data is None:
        return None
    table = _Reader(source, "robot.limits", data, LIMIT_KEYS)
    values: dict[str, np.ndarray | None] = {}
    for key, unit in (("lower", "rad"), ("upper", "rad"), ("velocity", "rad/s")):
        if table.has(key) and table.has(f"{key}_deg"):
            table.fail(f"[robot.limits] give '{key}' ({unit}) or '{key}_deg', not both")
        if table.has(key):
            values[key] = _numbers(table, key, unit)
        elif table.has(f"{key}_deg"):
            values[key] = np.radians(_numbers(table, f"{key}_deg", "degrees"))
        else:
            values[key] = None
    if values["velocity"] is not None and np.any(values["velocity"] <= 0):
        table.fail(f"[robot.limits] velocity = {values['velocity'].tolist()}: expected > 0")
    return LimitOverrides(**values)


def _capsules(source: str, data: Any) -> list[CapsuleSpec]:
    if not isinstance(data, list):
        raise ScenarioError(f"{source}: capsules are written as [[robot.capsule]] tables")
    specs = []
    for k, entry in enumerate(data):
        table = _Reader(source, f"robot.capsule {k + 1}", entry, CAPSULE_KEYS)
        specs.append(
            CapsuleSpec(
                link=table.string("link"),
                a=table.vector("a", 3, "m, in the link's frame"),
                b=table.vector("b", 3, "m, in the link's frame"),
                radius=table.number("radius", positive=True, unit="m"),
            )
        )
    return specs


def _robot(source: str, data: Any, base_dir: Path) -> Robot:
    table = _Reader(source, "robot", data, ROBOT_KEYS)
    if table.has("name") == table.has("urdf"):
        table.fail(
            "[robot] needs exactly one of 'name' (a known arm, see `deplan robots`) or "
            "'urdf' (a file)"
        )
    dirs = table.data.get("package_dirs", [])
    if not isinstance(dirs, list) or not all(isinstance(d, str) for d in dirs):
        table.fail(f"[robot] package_dirs = {dirs!r}: expected a list of folder paths")
    package_dirs = [base_dir / d for d in dirs]
    locked = table.data.get("locked_joints", None)
    if locked is not None and (
        not isinstance(locked, dict)
        or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in locked.values())
    ):
        table.fail(f"[robot] locked_joints = {locked!r}: expected a table of joint = value (rad)")
    srdf = base_dir / table.string("srdf") if table.has("srdf") else None
    try:
        if table.has("name"):
            arm, urdf, default_srdf = robots.resolve(table.string("name"))
            ee_frame = table.string("ee_frame", arm.ee_frame)
            package_dirs.append(robots.package_dir())
            srdf = srdf or default_srdf
            locked = {**arm.locked_joints, **(locked or {})}
            name = arm.name
        else:
            urdf = base_dir / table.string("urdf")
            ee_frame = table.string("ee_frame")
            name = None
        return load_robot(
            urdf,
            ee_frame,
            package_dirs,
            srdf=srdf,
            locked_joints={k: float(v) for k, v in (locked or {}).items()},
            capsules=_capsules(source, table.data.get("capsule", [])),
            limits=_limits(source, table.data.get("limits")),
            self_collision=table.boolean("self_collision", True),
            name=name,
        )
    except DeplanError as exc:
        if str(exc).startswith(source):
            raise
        raise type(exc)(f"{source}: [robot] {exc}") from None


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


def _obstacle(src: str, index: int, data: Any) -> Obstacle:
    table = _Reader(src, f"obstacle {index + 1}", data, OBSTACLE_KEYS)
    center = table.vector("center", 3, "m")
    velocity = table.vector("velocity", 3, "m/s", default=[0.0, 0.0, 0.0])
    if table.has("radius") == table.has("cube_edge"):
        table.fail(f"[obstacle {index + 1}] needs exactly one of 'radius' (m) or 'cube_edge' (m)")
    if table.has("radius"):
        radius = table.number("radius", positive=True, unit="m")
    else:
        radius = CUBE_TO_SPHERE * table.number("cube_edge", positive=True, unit="m")
    return Obstacle(center=center, radius=radius, velocity=velocity)


def parse_scenario(data: dict[str, Any], source: str, base_dir: Path) -> Scenario:
    """Build a :class:`Scenario` from parsed TOML ``data``; relative paths are from ``base_dir``."""
    top = _Reader(source, "scenario", data, TOP_KEYS)
    robot = _robot(source, top.require("robot"), base_dir)

    start_table = _Reader(source, "start", top.require("start"), START_KEYS)
    if start_table.has("q") == start_table.has("q_deg"):
        start_table.fail("[start] needs exactly one of 'q' (rad) or 'q_deg' (degrees)")
    if start_table.has("q"):
        start = start_table.vector("q", robot.nq, "rad")
    else:
        start = np.radians(start_table.vector("q_deg", robot.nq, "degrees"))
    outside = (start < robot.lower) | (start > robot.upper)
    if outside.any():
        j = int(np.argmax(outside))
        start_table.fail(
            f"[start] joint '{robot.joint_names[j]}' = {math.degrees(start[j]):.3f} deg is outside "
            f"its limits [{math.degrees(robot.lower[j]):.3f}, "
            f"{math.degrees(robot.upper[j]):.3f}] deg"
        )

    goal = _Reader(source, "goal", top.require("goal"), GOAL_KEYS).vector("position", 3, "m")
    raw_obstacles = data.get("obstacle", [])
    if not isinstance(raw_obstacles, list):
        top.fail("obstacles are written as [[obstacle]] tables")
    obstacles = tuple(_obstacle(source, i, o) for i, o in enumerate(raw_obstacles))
    options = _planner_options(source, data.get("planner", {}))
    for key in ("name", "description"):
        if not isinstance(top.data.get(key, ""), str):
            top.fail(f"{key} = {top.data[key]!r}: expected a string")
    name = top.data.get("name", "")
    return Scenario(robot, start, goal, obstacles, options, name=name)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file; raises ScenarioError/RobotModelError on bad input."""
    path = Path(path).expanduser().resolve()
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
    path = Path(path).expanduser().resolve()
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
