"""Plan files: plan JSON (``deplan.plan/2``; ``/1`` is still read) and CSV, written from a
:class:`~deplan.planning.result.Plan` and read back as a :class:`PlanFile`.

The contract keys (``docs/plan-format.md``) are read by the validator, the viewer
and outside tools; other keys may be added, those never renamed.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from deplan.collision.path_check import PathCheck
from deplan.config.scenario import Scenario
from deplan.config.scenario_writer import scenario_to_dict
from deplan.errors import PlanFileError, path_of
from deplan.io.plan_obstacles import (
    FORMAT_1,
    FORMAT_2,
    floor_contact,
    obstacle_entries,
    read_obstacles,
    rule_floor_contact,
)
from deplan.io.plan_robot import RobotRef, load_plan_robot, robot_block, robot_refs
from deplan.numbers import finite_or_none
from deplan.robot import Robot
from deplan.world.obstacle_set import ObstacleSet

if TYPE_CHECKING:  # a type only: planning.result imports this module for Plan.to_json
    from deplan.planning.result import Plan

#: the format deplan writes
FORMAT = FORMAT_2
#: the formats deplan reads
FORMATS = (FORMAT_1, FORMAT_2)


def _floats(array: np.ndarray) -> Any:
    """JSON-safe nested lists: non-finite numbers become None."""
    values = np.asarray(array, dtype=float).tolist()

    def clean(v: Any) -> Any:
        if isinstance(v, list):
            return [clean(x) for x in v]
        return finite_or_none(v)

    return clean(values)


def plan_to_dict(plan: Plan, folder: str | Path = ".") -> dict[str, Any]:
    """The ``deplan.plan/2`` document of ``plan``, as a file in ``folder`` (relative paths in
    its ``robot`` and ``scenario`` blocks are from there)."""
    check = plan.path_check
    doc: dict[str, Any] = {
        "format": FORMAT,
        "robot": robot_block(plan.robot, folder),
        "dt": plan.dt,
        "t": _floats(plan.t),
        "q": _floats(plan.q),
        "goal": _floats(plan.goal),
        "goal_tolerance": plan.goal_tolerance,
        "obstacles": obstacle_entries(_world_obstacles(plan), *_floor_contact(plan)),
        "capsules": [
            {"frame": c.link, "a": _floats(c.a), "b": _floats(c.b), "radius": c.radius}
            for c in plan.capsules
        ],
        "status": plan.status,
        "message": plan.message,
        "goal_error": finite_or_none(plan.goal_error),
        "planning_time_s": plan.planning_time_s,
        "evaluations": plan.evaluations,
        "history": [_floats(h) for h in plan.history],
        "backend": plan.backend,
        "obstacle_model": plan.obstacle_model,
        "seed": plan.seed,
        "ee": _floats(plan.ee),
        "terms": {
            "potential_change_J": _floats(plan.potential_change),
            "kinetic_J": _floats(plan.kinetic),
            "goal_distance_m": _floats(plan.goal_distance),
            "obstacle": _floats(plan.obstacle_term),
            "cost": _floats(plan.cost),
        },
        "energy_proxy_J": float(plan.potential_change.sum() + plan.kinetic.sum()),
        "limits": {
            "lower": _floats(plan.robot.lower),
            "upper": _floats(plan.robot.upper),
            "velocity": _floats(plan.robot.velocity_limit),
            "acceleration": _floats(plan.robot.acceleration_limit),
            "effort": _floats(plan.robot.effort_limit),
        },
        "time_scale": plan.time_scale,
    }
    if plan.trajectory is not None:
        doc["trajectory"] = trajectory_block(plan)
    if plan.start is not None:
        doc["start"] = _floats(plan.start)
    if plan.safety_margin is not None:
        doc["safety_margin_m"] = plan.safety_margin
    if plan.metrics is not None:
        doc["metrics"] = plan.metrics.as_dict()
    doc["method"] = plan.method
    doc["time_limit_hit"] = plan.time_limit_hit
    if plan.scenario is not None:
        doc.update(_goal_block(plan))
    if plan.greedy_energy is not None:
        doc["greedy_energy_J"] = plan.greedy_energy
    if plan.rescued_at_step is not None:
        doc["rescued_at_step"] = plan.rescued_at_step
    if plan.search_history is not None:
        doc["search_history_J"] = _floats(plan.search_history)
        doc["search_seed_energy_J"] = finite_or_none(plan.search_seed_energy)
        doc["search_energy_J"] = finite_or_none(plan.search_energy)
    if check is not None:
        doc["collision_check"] = _check_block(check)
    if plan.motion_check is not None:
        doc["trajectory_check"] = _check_block(plan.motion_check)
    if plan.scenario is not None:
        doc.update(provenance_blocks(plan.scenario, folder))
    return doc


def _world_obstacles(plan: Plan) -> ObstacleSet:
    """The plan's obstacles, with the floor plane appended when its scenario has the floor
    on (and the plan's obstacles do not hold it already)."""
    obstacles, scenario = plan.obstacles, plan.scenario
    if scenario is None or not scenario.world.floor or obstacles.is_floor.any():
        return obstacles
    return obstacles.with_floor(scenario.world.floor_height)


def _floor_contact(plan: Plan) -> tuple[tuple[int, ...], tuple[tuple[int, str], ...]]:
    """The plan's capsules exempt from the floor and its resting capsule ends: as planning
    recorded them, else by the rule (:func:`deplan.io.plan_obstacles.rule_floor_contact`)."""
    if plan.floor_exempt is not None:
        return plan.floor_exempt, plan.floor_resting_ends or ()
    return rule_floor_contact(plan.robot, _world_obstacles(plan), plan.safety_margin)


def trajectory_block(plan: Plan) -> dict[str, Any]:
    """The ``trajectory`` block: the executed motion's samples and its peak fractions."""
    trajectory, robot = plan.trajectory, plan.robot
    fractions = trajectory.peak_fractions(
        robot.velocity_limit, robot.acceleration_limit, robot.effort_limit
    )
    block = {key: _floats(value) for key, value in trajectory.as_dict().items()}
    block["peak_fraction"] = {k: finite_or_none(v) for k, v in fractions.items()}
    return block


def _goal_block(plan: Plan) -> dict[str, Any]:
    """The goal's orientation or joint configuration, their tolerances and final errors."""
    spec, out = plan.scenario.goal_spec, {}
    if spec.rotation is not None:
        out["goal_orientation"] = spec.quaternion()
        out["orientation_tolerance_deg"] = math.degrees(spec.orientation_tolerance)
        out["goal_orientation_error_deg"] = math.degrees(plan.goal_orientation_error)
    if spec.q is not None:
        out["goal_q"] = _floats(spec.q)
        out["joint_tolerance_deg"] = math.degrees(spec.joint_tolerance)
        out["goal_joint_error_deg"] = math.degrees(plan.goal_joint_error)
    return out


def _check_block(check: PathCheck) -> dict[str, Any]:
    """The ``collision_check`` block: the final path check's figures."""
    return {
        "min_clearance_m": finite_or_none(check.min_clearance),
        "time_of_min_s": check.time_of_min,
        "lower_bound_m": finite_or_none(check.lower_bound),
        "resolution_m": check.resolution,
        "samples": check.samples,
        "collision_free": check.collision_free,
        "step_clearance_m": _floats(check.step_clearance),
    }


def provenance_blocks(scenario: Scenario, folder: str | Path) -> dict[str, Any]:
    """The ``scenario`` block (robot, start, goal, obstacles as a scenario file holds them;
    paths relative to ``folder``) and the ``planner`` block (every option, and the deplan
    version) of a plan made from ``scenario``: what ``deplan plan --replay`` re-plans."""
    tables = scenario_to_dict(scenario, folder)
    planner = tables.pop("planner")
    planner["deplan_version"] = version("deplan")
    return {"scenario": tables, "planner": planner}


def write_plan_json(plan: Plan, path: str | Path) -> Path:
    """Write ``plan`` as a ``deplan.plan/2`` JSON file (``docs/plan-format.md``); paths in
    it are also recorded relative to the file's folder.  Returns the path."""
    path = Path(path)
    path.write_text(json.dumps(plan_to_dict(plan, path.resolve().parent), indent=1) + "\n")
    return path


def write_plan_csv(plan: Plan, path: str | Path) -> Path:
    """The joint trajectory: a header ``t_s,<joint>_rad,...`` and one row per waypoint."""
    path = Path(path)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["t_s"] + [f"{name}_rad" for name in plan.joint_names])
        for t, q in zip(plan.t, plan.q):
            writer.writerow([repr(float(t))] + [repr(float(v)) for v in q])
    return path


def write_trajectory_csv(trajectory, joint_names, path: str | Path) -> Path:
    """The executed motion: ``t_s``, then per joint ``<joint>_rad``, ``<joint>_rad_s``,
    ``<joint>_rad_s2`` and ``<joint>_Nm``, one row per sample."""
    path = Path(path)
    units = (("q", "rad"), ("qd", "rad_s"), ("qdd", "rad_s2"), ("tau", "Nm"))
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["t_s"] + [f"{n}_{u}" for _, u in units for n in joint_names])
        columns = [getattr(trajectory, key) for key, _ in units]
        for k, t in enumerate(trajectory.t):
            row = [repr(float(t))]
            for values in columns:
                row += [repr(float(v)) for v in values[k]]
            writer.writerow(row)
    return path


@dataclass(frozen=True, eq=False)
class PlanFile:
    """The contract fields of a plan JSON, as arrays; ``urdf`` resolved to an absolute path.

    ``obstacles`` are the plan's obstacles without the floor; ``world_obstacles`` the same
    with the floor plane (flagged ``is_floor``) when the plan has one, and ``floor_height``
    its height (m, None without a floor).
    """

    path: Path
    urdf: Path
    ee_frame: str
    joint_names: tuple[str, ...]
    dt: float
    t: np.ndarray
    q: np.ndarray
    goal: np.ndarray
    goal_tolerance: float
    obstacles: ObstacleSet
    capsules: tuple[dict[str, Any], ...]
    status: str
    goal_error: float | None
    document: dict[str, Any]
    package_dirs: tuple[Path, ...] = ()
    srdf: Path | None = None
    locked_joints: dict[str, float] | None = None
    self_pairs: tuple[tuple[int, int], ...] | None = None
    #: the ways to find the robot, tried in this order by :meth:`load_robot`
    robot_refs: tuple[RobotRef, ...] = ()
    world_obstacles: ObstacleSet | None = None
    floor_height: float | None = None
    #: the capsules (indices into ``capsules``) exempt from the floor and the resting
    #: capsule ends ``(index, "a" or "b")``: the floor entry's ``exempt_capsules`` and
    #: ``resting_ends`` (empty without a floor, and in plans written before them)
    floor_exempt: tuple[int, ...] = ()
    floor_resting_ends: tuple[tuple[int, str], ...] = ()
    #: the executed motion's arrays (``t``, ``q``, ``qd``, ``qdd``, ``tau``) and ``rate_hz``;
    #: None for plans written before it existed
    trajectory: dict[str, Any] | None = None

    def load_robot(self) -> Robot:
        """The plan's robot, with exactly the plan's capsules.

        Tried in order (:attr:`robot_refs`): the known arm by name, when the plan's robot
        is one; the URDF relative to the plan file; the URDF's absolute path.  The first
        that loads and has the plan's joints is used.  Raises PlanFileError saying what
        was tried (one line) when none does.
        """
        return load_plan_robot(self)


def read_plan(path: str | Path) -> PlanFile:
    """Read and check a ``deplan.plan/1`` or ``/2`` file; raises PlanFileError naming the bad
    field."""
    path = path_of(path, "plan file", PlanFileError)
    if not path.is_file():
        raise PlanFileError(f"plan file not found: {path}")
    try:
        doc = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise PlanFileError(f"{path}: not valid JSON: {exc}") from None
    return parse_plan(doc, path)


def parse_plan(doc: Any, path: str | Path) -> PlanFile:
    """Check a parsed ``deplan.plan/1`` or ``/2`` document; ``path`` names it in messages,
    and relative paths in it are resolved from ``path``'s folder."""
    path = path_of(path, "plan file", PlanFileError)
    if not isinstance(doc, dict) or doc.get("format") not in FORMATS:
        raise PlanFileError(f"{path}: 'format' is not {FORMAT_1!r} or {FORMAT_2!r}")

    def field_(key: str, kind: type | tuple[type, ...], where: dict[str, Any] = doc) -> Any:
        if key not in where:
            raise PlanFileError(f"{path}: missing '{key}'")
        if not isinstance(where[key], kind):
            raise PlanFileError(f"{path}: '{key}' = {where[key]!r} has the wrong type")
        return where[key]

    def array(key: str, value: Any, shape: tuple[int | None, ...]) -> np.ndarray:
        try:
            out = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise PlanFileError(f"{path}: '{key}' is not numeric") from None
        if out.ndim != len(shape) or any(
            s is not None and s != n for s, n in zip(shape, out.shape)
        ):
            raise PlanFileError(f"{path}: '{key}' has shape {out.shape}, expected {shape}")
        if not np.all(np.isfinite(out)):
            raise PlanFileError(f"{path}: '{key}' holds non-finite values")
        return out

    robot = field_("robot", dict)
    urdf = Path(field_("urdf", str, robot))
    if not urdf.is_absolute():
        urdf = (path.parent / urdf).resolve()
    names = tuple(field_("joint_names", list, robot))
    dt = float(field_("dt", (int, float)))
    q = array("q", field_("q", list), (None, len(names)))
    t = array("t", field_("t", list), (len(q),))
    obstacles, world = read_obstacles(field_("obstacles", list), path, doc["format"])
    floor = world.centers[world.is_floor]
    goal_error = doc.get("goal_error")

    def optional_path(value: Any) -> Path | None:
        if value is None:
            return None
        candidate = Path(value)
        return candidate if candidate.is_absolute() else (path.parent / candidate).resolve()

    dirs, locked = robot.get("package_dirs", []), robot.get("locked_joints", {})
    pairs = robot.get("self_pairs")
    if not isinstance(dirs, list) or not isinstance(locked, dict):
        raise PlanFileError(f"{path}: 'robot.package_dirs' or 'robot.locked_joints' is malformed")
    package_dirs, srdf = tuple(optional_path(d) for d in dirs), optional_path(robot.get("srdf"))
    return PlanFile(
        path=path,
        urdf=urdf,
        ee_frame=field_("ee_frame", str, robot),
        joint_names=names,
        dt=dt,
        t=t,
        q=q,
        goal=array("goal", field_("goal", list), (3,)),
        goal_tolerance=float(field_("goal_tolerance", (int, float))),
        obstacles=obstacles,
        capsules=tuple(field_("capsules", list)),
        status=field_("status", str),
        goal_error=None if goal_error is None else float(goal_error),
        document=doc,
        package_dirs=package_dirs,
        srdf=srdf,
        locked_joints={str(k): float(v) for k, v in locked.items()},
        self_pairs=None if pairs is None else tuple(tuple(int(i) for i in p) for p in pairs),
        robot_refs=robot_refs(robot, path, urdf, package_dirs, srdf),
        world_obstacles=world,
        floor_height=float(floor[0, 2]) if len(floor) else None,
        **_contact_fields(doc, path),
        trajectory=_trajectory(doc.get("trajectory"), len(names), array, path),
    )


def _contact_fields(doc: dict[str, Any], path: Path) -> dict[str, tuple]:
    """``floor_exempt`` and ``floor_resting_ends`` of a checked document."""
    exempt, resting = floor_contact(doc["obstacles"], len(doc["capsules"]), path)
    return {"floor_exempt": exempt, "floor_resting_ends": resting}


def _trajectory(block: Any, nq: int, array, path: Path) -> dict[str, Any] | None:
    """The optional ``trajectory`` block as arrays, shapes checked."""
    if block is None:
        return None
    if not isinstance(block, dict) or not isinstance(block.get("rate_hz"), (int, float)):
        raise PlanFileError(f"{path}: 'trajectory' needs 'rate_hz' and the sample arrays")
    t = array("trajectory.t", block.get("t"), (None,))
    out: dict[str, Any] = {"rate_hz": float(block["rate_hz"]), "t": t}
    for key in ("q", "qd", "qdd", "tau"):
        out[key] = array(f"trajectory.{key}", block.get(key), (len(t), nq))
    return out
