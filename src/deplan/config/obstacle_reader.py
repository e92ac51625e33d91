"""Reading one ``[[obstacle]]`` table: its shape, dimensions, orientation and motion.

Keys (lengths in m, times in s, velocities in m/s, angles in degrees):

* ``shape``: ``"sphere"`` (default), ``"box"``, ``"capsule"``, ``"cylinder"``, ``"plane"``;
* dimensions: sphere ``radius`` or ``cube_edge`` (the paper's circumsphere of a cube,
  ``R = sqrt(3)/2 edge``); box ``size`` (3 full edge lengths); capsule and cylinder
  ``radius`` and ``length`` (the full length along local z); plane ``normal`` (out of
  the solid);
* orientation (box, capsule, cylinder; at most one): ``rotation_deg`` (roll, pitch, yaw,
  ``R = Rz(yaw) Ry(pitch) Rx(roll)``), ``quaternion`` ``[x, y, z, w]`` (unit within
  1e-6), or ``rotation`` (3 rows of a rotation matrix, world from local);
* motion (at most one): ``velocity`` or ``keyframes = { t = [...], center = [[...], ...] }``;
  ``center`` is required without keyframes, optional with them (then it must be the
  first key's).

A key that does not belong to the shape is an error, never ignored.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from deplan.config.table_reader import TableReader
from deplan.errors import ObstacleError, shown
from deplan.world import shapes
from deplan.world.motion import Keyframes
from deplan.world.obstacles import CUBE_TO_SPHERE, Obstacle, shape_problem

ROTATION_KEYS = ("rotation_deg", "quaternion", "rotation")
MOTION_KEYS = ("velocity", "keyframes")
KEYFRAME_KEYS = {"t", "center"}
#: the keys each shape accepts
SHAPE_KEYS = {
    "sphere": {"radius", "cube_edge"},
    "box": {"size", *ROTATION_KEYS},
    "capsule": {"radius", "length", *ROTATION_KEYS},
    "cylinder": {"radius", "length", *ROTATION_KEYS},
    "plane": {"normal"},
}
#: what each shape takes, in words (besides center and a motion)
_TAKES = {
    "sphere": "radius or cube_edge",
    "box": "size (and rotation_deg, quaternion or rotation)",
    "capsule": "radius and length (and rotation_deg, quaternion or rotation)",
    "cylinder": "radius and length (and rotation_deg, quaternion or rotation)",
    "plane": "normal",
}
#: every key an obstacle table may hold
OBSTACLE_KEYS = {"shape", "center", *MOTION_KEYS}.union(*SHAPE_KEYS.values())


def _foreign_key_message(shape: str, key: str) -> str:
    """Why ``key`` does not belong in a table of ``shape``."""
    if key in ROTATION_KEYS and shape == "sphere":
        return f"{key} means nothing for a sphere (it looks the same from every side); leave it out"
    if key in ROTATION_KEYS and shape == "plane":
        return f"{key}: a plane takes no rotation; its rotation is built from its normal"
    if key == "cube_edge":
        return (
            f"cube_edge is the paper's sphere round a cube (R = sqrt(3)/2 edge); a {shape} "
            f'does not take it (a real cube is shape = "box", size = [edge, edge, edge])'
        )
    return f"{key} does not belong to a {shape}; a {shape} takes {_TAKES[shape]}"


def _dimensions(table: TableReader, tag: str, shape: str) -> dict[str, Any]:
    """The shape's dimension keys, read and checked for type (values by the Obstacle)."""
    if shape == "sphere":
        if table.has("radius") == table.has("cube_edge"):
            table.fail(f"{tag} needs exactly one of 'radius' (m) or 'cube_edge' (m)")
        if table.has("radius"):
            return {"radius": table.number("radius", positive=True, unit="m")}
        edge = table.number("cube_edge", positive=True, unit="m")
        return {"radius": CUBE_TO_SPHERE * edge}
    needed = {
        "box": "'size' (3 full edge lengths, m)",
        "capsule": "'radius' (m) and 'length' (m, of its axis)",
        "cylinder": "'radius' (m) and 'length' (m, of its axis)",
        "plane": "'normal' (3 numbers, out of the solid)",
    }[shape]
    if not all(table.has(k) for k in shapes.DIMENSION_KEYS[shape]):
        table.fail(f"{tag} a {shape} needs {needed}")
    if shape == "box":
        size = table.vector("size", 3, "m, full edge lengths")
        if not np.all(size > 0):
            table.fail(
                f"{tag} size = {shown(table.data['size'])}: expected 3 numbers > 0 (m, full "
                f"edge lengths)"
            )
        return {"size": size}
    if shape == "plane":
        return {"normal": table.vector("normal", 3, "a direction out of the solid")}
    return {
        "radius": table.number("radius", positive=True, unit="m"),
        "length": table.number("length", positive=True, unit="m"),
    }


def _rotation(table: TableReader, tag: str) -> np.ndarray | list | None:
    """The rotation matrix of ``rotation_deg``, ``quaternion`` or ``rotation``, or None."""
    given = [k for k in ROTATION_KEYS if table.has(k)]
    if len(given) > 1:
        table.fail(
            f"{tag} gives {' and '.join(repr(k) for k in given)}; expected at most one of "
            f"'rotation_deg' (roll, pitch, yaw in degrees), 'quaternion' [x, y, z, w] or "
            f"'rotation' (a matrix)"
        )
    if table.has("rotation_deg"):
        roll, pitch, yaw = np.radians(table.vector("rotation_deg", 3, "degrees"))
        return shapes.rpy_matrix(float(roll), float(pitch), float(yaw))
    if table.has("quaternion"):
        q = table.vector("quaternion", 4, "x, y, z, w")
        length = float(np.linalg.norm(q))
        if not abs(length - 1.0) <= shapes.QUATERNION_TOLERANCE:
            table.fail(
                f"{tag} quaternion = {shown(table.data['quaternion'])}: its length is "
                f"{length:.9g}; expected a unit quaternion [x, y, z, w] (length 1 within "
                f"{shapes.QUATERNION_TOLERANCE:g})"
            )
        return shapes.quaternion_matrix(q)
    return table.data.get("rotation")  # checked by the Obstacle


def _keyframes(table: TableReader, where: str) -> Keyframes | None:
    if not table.has("keyframes"):
        return None
    if table.has("velocity"):
        table.fail(
            f"[{where}] gives both 'velocity' and 'keyframes'; expected one motion: a "
            f"constant velocity (m/s) or keyframes (a course)"
        )
    keys = TableReader(table.source, f"{where}.keyframes", table.data["keyframes"], KEYFRAME_KEYS)
    return Keyframes(keys.require("t"), keys.require("center"))


def read_obstacle(source: str, index: int, data: Any) -> Obstacle:
    """The obstacle of the ``index``-th (from 0) ``[[obstacle]]`` table of ``source``;
    raises :class:`~deplan.errors.ScenarioError` naming ``[obstacle N]``, the key, the
    value and what was expected."""
    where = f"obstacle {index + 1}"
    tag = f"[{where}]"
    table = TableReader(source, where, data, OBSTACLE_KEYS)
    shape = table.data.get("shape", "sphere")
    problem = shape_problem(shape)
    if problem is not None:
        table.fail(f"{tag} {problem}")
    foreign = sorted(set(table.data) - SHAPE_KEYS[shape] - {"shape", "center", *MOTION_KEYS})
    if foreign:
        table.fail(f"{tag} {_foreign_key_message(shape, foreign[0])}")
    try:
        keyframes = _keyframes(table, where)
        center = None
        if keyframes is None or table.has("center"):
            center = table.vector("center", 3, "m")
        return Obstacle(
            center=center,
            velocity=table.vector("velocity", 3, "m/s", default=[0.0, 0.0, 0.0]),
            shape=shape,
            rotation=_rotation(table, tag),
            keyframes=keyframes,
            **_dimensions(table, tag, shape),
        )
    except ObstacleError as exc:
        table.fail(f"{tag} {exc.problem}")
        raise  # not reached: fail raises


def obstacle_table(obstacle: Obstacle) -> dict[str, Any]:
    """``obstacle`` as an ``[[obstacle]]`` table that :func:`read_obstacle` reads back to
    the same values, bit for bit: ``shape`` (left out for a sphere), ``center`` (left out
    with keyframes), ``velocity``, the dimensions, ``rotation`` (the
    matrix, for a rotated box, capsule or cylinder), ``keyframes``.  ``velocity`` is
    written for every sphere without keyframes (as deplan always has) and for other shapes
    that move at a constant velocity."""
    o = obstacle
    out: dict[str, Any] = {} if o.shape == "sphere" else {"shape": o.shape}
    if o.keyframes is None:
        out["center"] = o.center.tolist()
        if o.shape == "sphere" or o.moves:
            out["velocity"] = o.velocity.tolist()
    if o.shape in ("sphere", "capsule", "cylinder"):
        out["radius"] = o.radius
    if o.shape in ("capsule", "cylinder"):
        out["length"] = o.length
    if o.shape == "box":
        out["size"] = o.size.tolist()
    if o.shape == "plane":
        out["normal"] = o.normal.tolist()
    if o.shape in shapes.ROTATED and not np.array_equal(o.rotation, np.eye(3)):
        out["rotation"] = o.rotation.tolist()
    if o.keyframes is not None:
        out["keyframes"] = {"t": o.keyframes.t.tolist(), "center": o.keyframes.center.tolist()}
    return out
