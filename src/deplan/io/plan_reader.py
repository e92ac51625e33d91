"""Reading a plan JSON (``deplan.plan/2``; ``/1`` is still read) into a
:class:`~deplan.io.plan_record.PlanFile`, every contract field checked: a bad one is a
:class:`~deplan.errors.PlanFileError` naming it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from deplan.errors import PlanFileError, path_of
from deplan.io.plan_obstacles import FORMAT_1, FORMAT_2, floor_contact, read_obstacles
from deplan.io.plan_record import PlanFile
from deplan.io.plan_robot import robot_refs

#: the formats deplan reads
FORMATS = (FORMAT_1, FORMAT_2)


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
