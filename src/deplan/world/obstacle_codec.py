"""The one obstacle codec: an obstacle table of a scenario (TOML or a dict) and an obstacle
entry of a plan JSON share their keys, and are read and written here.

Keys (lengths in m, times in s, velocities in m/s, angles in degrees):

* ``shape``: a name of :mod:`deplan.shape_kinds.registry` (default: a sphere);
* its dimension keys, read and written by its description
  (:meth:`~deplan.shape_kinds.base.ShapeKind.read`, ``unpack``);
* orientation (rotated shapes; at most one): ``rotation_deg`` (roll, pitch, yaw,
  ``R = Rz(yaw) Ry(pitch) Rx(roll)``), ``quaternion`` ``[x, y, z, w]`` (unit within
  1e-6), or ``rotation`` (3 rows of a rotation matrix, world from local);
* motion (at most one): ``velocity`` or ``keyframes = {t = [...], center = [[...], ...]}``;
  ``center`` is required without keyframes, optional with them (then it must be the
  first key's).

Reading goes through an *entry reader*, which says how values are fetched and how a
problem is reported: the scenario's :class:`~deplan.config.table_reader.TableReader`
(typed, ``file: [obstacle N] ...``), or :class:`PlainEntry` here (values handed to the
:class:`~deplan.world.obstacles.Obstacle` as given, which checks them; problems as
:class:`~deplan.errors.ObstacleError`, for the plan reader to name ``obstacles[j]``).
An entry reader has ``data``, ``folder`` (where relative file names start), ``has``,
``require``, ``number``, ``vector``, ``path``, ``subtable`` and ``refuse``
(a problem of this obstacle).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from deplan.errors import ObstacleError, shown
from deplan.shape_kinds.base import DIMENSION_FIELDS, ROTATION_KEYS, ShapeKind
from deplan.shape_kinds.orientation import QUATERNION_TOLERANCE, quaternion_matrix, rpy_matrix
from deplan.shape_kinds.registry import DEFAULT_SHAPE, KINDS, kind_of, shape_problem
from deplan.shape_kinds.values import floats
from deplan.world.motion import Keyframes
from deplan.world.obstacles import Obstacle

MOTION_KEYS = ("velocity", "keyframes")
KEYFRAME_KEYS = {"t", "center"}
#: the keys each shape accepts besides shape, center and a motion
SHAPE_KEYS = {
    k.name: {*k.keys, *k.scenario_keys, *(ROTATION_KEYS if k.rotated else ())} for k in KINDS
}
#: every key an obstacle table may hold
OBSTACLE_KEYS = {"shape", "center", *MOTION_KEYS}.union(*SHAPE_KEYS.values())


class PlainEntry:
    """An entry reader (module docstring) that hands values on as given: the plan JSON's."""

    def __init__(self, data: dict[str, Any], folder: Path, name: str = "") -> None:
        self.data, self.folder, self.name = data, folder, name

    def has(self, key: str) -> bool:
        return key in self.data

    def require(self, key: str) -> Any:
        return self.data.get(key)

    def number(self, key: str, **_: Any) -> Any:
        return self.data.get(key)

    def vector(self, key: str, length: int, unit: str, default: list | None = None) -> Any:
        return self.data.get(key, default)

    def path(self, key: str) -> str:
        value = self.data.get(key)
        if not isinstance(value, str) or not value or "\x00" in value:
            self.refuse(f"{key} = {shown(value)}: expected a file name (a non-empty string)")
        return value

    def subtable(self, key: str, allowed: set[str]) -> PlainEntry:
        value = self.data.get(key)
        if not isinstance(value, dict):
            self.refuse(
                f"{key} = {shown(value)}: expected an object {{{', '.join(sorted(allowed))}}}"
            )
        return PlainEntry(value, self.folder, f"{self.name}{key}.")

    def refuse(self, message: str) -> NoReturn:
        raise ObstacleError(message)


def _numbers(entry: Any, key: str, length: int, unit: str) -> np.ndarray:
    """``length`` finite numbers of ``key``, or the reader refuses them."""
    array = floats(entry.vector(key, length, unit))
    if array is None or array.shape != (length,) or not np.all(np.isfinite(array)):
        entry.refuse(f"{key} = {shown(entry.data[key])}: expected {length} finite numbers ({unit})")
    return array


def _rotation(entry: Any) -> np.ndarray | list | None:
    """The rotation matrix of ``rotation_deg``, ``quaternion`` or ``rotation``, or None."""
    given = [k for k in ROTATION_KEYS if entry.has(k)]
    if len(given) > 1:
        entry.refuse(
            f"gives {' and '.join(repr(k) for k in given)}; expected at most one of "
            f"'rotation_deg' (roll, pitch, yaw in degrees), 'quaternion' [x, y, z, w] or "
            f"'rotation' (a matrix)"
        )
    if entry.has("rotation_deg"):
        roll, pitch, yaw = np.radians(_numbers(entry, "rotation_deg", 3, "degrees"))
        return rpy_matrix(float(roll), float(pitch), float(yaw))
    if entry.has("quaternion"):
        q = _numbers(entry, "quaternion", 4, "x, y, z, w")
        length = float(np.linalg.norm(q))
        if not abs(length - 1.0) <= QUATERNION_TOLERANCE:
            entry.refuse(
                f"quaternion = {shown(entry.data['quaternion'])}: its length is "
                f"{length:.9g}; expected a unit quaternion [x, y, z, w] (length 1 within "
                f"{QUATERNION_TOLERANCE:g})"
            )
        return quaternion_matrix(q)
    return entry.data.get("rotation")  # checked by the Obstacle


def _keyframes(entry: Any) -> Keyframes | None:
    if not entry.has("keyframes"):
        return None
    if entry.has("velocity"):
        entry.refuse(
            "gives both 'velocity' and 'keyframes'; expected one motion: a constant velocity "
            "(m/s) or keyframes (a course)"
        )
    keys = entry.subtable("keyframes", KEYFRAME_KEYS)
    return Keyframes(keys.require("t"), keys.require("center"))


def read_entry(entry: Any) -> Obstacle:
    """The obstacle of one table or entry (module docstring), through the entry reader
    ``entry``; a bad value raises the reader's error or an ObstacleError (the caller names
    the obstacle).  Keys of other shapes are handed to the Obstacle, which refuses them."""
    shape = entry.data.get("shape", DEFAULT_SHAPE)
    problem = shape_problem(shape)
    if problem is not None:
        entry.refuse(problem)
    kind = kind_of(shape)
    keyframes = _keyframes(entry)
    center = None
    if keyframes is None or entry.has("center"):
        center = entry.vector("center", 3, "m")
    foreign = {k: entry.data[k] for k in DIMENSION_FIELDS if k in entry.data and k not in kind.keys}
    return Obstacle(
        center=center,
        velocity=entry.vector("velocity", 3, "m/s", default=[0.0, 0.0, 0.0]),
        shape=shape,
        rotation=_rotation(entry),
        keyframes=keyframes,
        **{**foreign, **kind.read(entry)},
    )


def write_entry(
    kind: ShapeKind,
    center: np.ndarray,
    velocity: np.ndarray,
    rotation: np.ndarray,
    keyframes: tuple[np.ndarray, np.ndarray] | None,
    dims: np.ndarray,
    points: np.ndarray,
    plan: bool,
) -> dict[str, Any]:
    """One obstacle's table (``plan`` False: a scenario's) or plan entry, read back by
    :func:`read_entry` to the same values bit for bit: ``shape`` (a scenario leaves it out
    for a sphere), ``center`` (a scenario leaves it out with keyframes), its dimension keys,
    ``rotation`` (the matrix, for a rotated shape not at the identity), and ``keyframes``
    ``{t, center}`` or ``velocity`` (a scenario writes it for every sphere and for other
    shapes that move; a plan always)."""
    default = kind.name == DEFAULT_SHAPE
    out: dict[str, Any] = {"shape": kind.name} if plan or not default else {}
    if plan or keyframes is None:
        out["center"] = np.asarray(center).tolist()
    out.update(kind.unpack(dims, rotation, points))
    if kind.rotated and not np.array_equal(rotation, np.eye(3)):
        out["rotation"] = np.asarray(rotation).tolist()
    if keyframes is not None:
        out["keyframes"] = {"t": keyframes[0].tolist(), "center": keyframes[1].tolist()}
    elif plan or default or np.any(velocity != 0):
        out["velocity"] = np.asarray(velocity).tolist()
    return out


def obstacle_table(obstacle: Obstacle, plan: bool = False) -> dict[str, Any]:
    """:func:`write_entry` of an :class:`~deplan.world.obstacles.Obstacle`."""
    o, course = obstacle, obstacle.keyframes
    keys = None if course is None else (course.t, course.center)
    return write_entry(o.description, o.center, o.velocity, o.rotation, keys, o.dims, o.cloud, plan)
