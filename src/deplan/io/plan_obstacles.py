"""The ``obstacles`` of a plan JSON: written from an
:class:`~deplan.world.obstacle_set.ObstacleSet`, read back to one.

``deplan.plan/2`` (``docs/plan-format.md``): one object per obstacle, the floor included,

* ``shape``: ``"sphere"``, ``"box"``, ``"capsule"``, ``"cylinder"`` or ``"plane"``;
* ``center`` (m, at t = 0);
* dimensions: ``radius`` (sphere); ``size`` (box, full edge lengths); ``radius`` and
  ``length`` (capsule, cylinder: the full length of the axis, along local z); ``normal``
  (plane, unit, out of the solid ``n · (x - center) <= 0``);
* ``rotation``: 3×3, row-major, world from local, for a rotated box, capsule or cylinder
  (absent: the identity; never for a sphere or a plane, whose rotation comes from its
  normal);
* ``velocity`` (m/s, ``c(t) = center + t velocity``; zeros when static) or
  ``keyframes`` ``{t, center}`` (linear between keys, held after the last);
* ``floor``: ``true`` on the floor plane only.

``deplan.plan/1`` obstacles are spheres ``{center, radius, velocity}``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from deplan.errors import ObstacleError, PlanFileError, shown
from deplan.world import shapes
from deplan.world.motion import Keyframes
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle

FORMAT_1, FORMAT_2 = "deplan.plan/1", "deplan.plan/2"


def _entry(obstacles: ObstacleSet, j: int) -> dict[str, Any]:
    kind, dims, rotation = int(obstacles.kinds[j]), obstacles.dims[j], obstacles.rotations[j]
    entry: dict[str, Any] = {
        "shape": shapes.SHAPE_NAMES[kind],
        "center": obstacles.centers[j].tolist(),
    }
    if kind == shapes.SPHERE:
        entry["radius"] = float(dims[0])
    elif kind == shapes.BOX:
        entry["size"] = (2.0 * dims).tolist()
    elif kind in (shapes.CAPSULE, shapes.CYLINDER):
        entry["radius"], entry["length"] = float(dims[0]), float(2.0 * dims[1])
    else:
        entry["normal"] = rotation[:, 2].tolist()
    if kind in (shapes.BOX, shapes.CAPSULE, shapes.CYLINDER):
        if not np.array_equal(rotation, np.eye(3)):
            entry["rotation"] = rotation.tolist()
    count = int(obstacles.key_count[j])
    if count:
        entry["keyframes"] = {
            "t": obstacles.key_t[j, :count].tolist(),
            "center": obstacles.key_centers[j, :count].tolist(),
        }
    else:
        entry["velocity"] = obstacles.velocities[j].tolist()
    if obstacles.is_floor[j]:
        entry["floor"] = True
    return entry


def obstacle_entries(obstacles: ObstacleSet) -> list[dict[str, Any]]:
    """The ``deplan.plan/2`` ``obstacles`` list of ``obstacles`` (see the module's notes)."""
    return [_entry(obstacles, j) for j in range(len(obstacles))]


def _spheres(entries: list[dict[str, Any]], path: Path) -> ObstacleSet:
    """``deplan.plan/1`` obstacles: spheres ``{center, radius, velocity}``."""
    count = len(entries)
    if not count:
        return ObstacleSet(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))

    def array(key: str, shape: tuple[int, ...]) -> np.ndarray:
        name = f"obstacles.{key}"
        try:
            out = np.array([o.get(key) for o in entries], dtype=float)
        except (TypeError, ValueError):
            raise PlanFileError(f"{path}: '{name}' is not numeric") from None
        if out.shape != shape:
            raise PlanFileError(f"{path}: '{name}' has shape {out.shape}, expected {shape}")
        if not np.all(np.isfinite(out)):
            raise PlanFileError(f"{path}: '{name}' holds non-finite values")
        return out

    return ObstacleSet(
        array("center", (count, 3)), array("velocity", (count, 3)), array("radius", (count,))
    )


def _obstacle(entry: dict[str, Any], j: int, path: Path) -> Obstacle:
    """One ``deplan.plan/2`` obstacle; PlanFileError naming ``obstacles[j]`` and the key."""
    course = entry.get("keyframes")
    try:
        if course is not None:
            if not isinstance(course, dict):
                raise ObstacleError(
                    f"keyframes = {shown(course)}: expected an object {{t, center}}"
                )
            course = Keyframes(course.get("t"), course.get("center"))
        return Obstacle(
            center=entry.get("center"),
            radius=entry.get("radius"),
            velocity=entry.get("velocity", [0.0, 0.0, 0.0]),
            shape=entry.get("shape", "sphere"),
            size=entry.get("size"),
            length=entry.get("length"),
            normal=entry.get("normal"),
            rotation=entry.get("rotation"),
            keyframes=course,
        )
    except ObstacleError as exc:
        raise PlanFileError(f"{path}: obstacles[{j}] {exc.problem}") from None


def _is_floor(entry: dict[str, Any], obstacle: Obstacle, j: int, path: Path) -> bool:
    flag = entry.get("floor", False)
    if not isinstance(flag, bool):
        raise PlanFileError(f"{path}: obstacles[{j}] floor = {shown(flag)}: expected true or false")
    if flag and obstacle.shape != "plane":
        raise PlanFileError(
            f"{path}: obstacles[{j}] has floor = true but is a {obstacle.shape}; expected a plane"
        )
    return flag


def read_obstacles(entries: Any, path: Path, version: str) -> tuple[ObstacleSet, ObstacleSet]:
    """The plan's obstacles without the floor, and with it (the floor flagged ``is_floor``),
    from the document's ``obstacles`` list of format ``version``; raises PlanFileError."""
    if not isinstance(entries, list) or not all(isinstance(o, dict) for o in entries):
        raise PlanFileError(f"{path}: 'obstacles' must be a list of objects")
    if version == FORMAT_1:
        spheres = _spheres(entries, path)
        return spheres, spheres
    obstacles = [_obstacle(entry, j, path) for j, entry in enumerate(entries)]
    floors = [_is_floor(e, o, j, path) for j, (e, o) in enumerate(zip(entries, obstacles))]
    world = ObstacleSet.of(obstacles, is_floor=floors)
    return world.without_floor(), world
