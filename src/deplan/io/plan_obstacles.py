"""The ``obstacles`` of a plan JSON: written from an
:class:`~deplan.world.obstacle_set.ObstacleSet`, read back to one.

``deplan.plan/2`` (``docs/plan-format.md``): one object per obstacle, the floor included,
in the keys of a scenario's obstacle table -- the one codec of
:mod:`deplan.world.obstacle_codec` writes and reads both:

* ``shape`` (always written), ``center`` (m, at t = 0; written with keyframes too);
* the shape's dimension keys (its description's: ``radius``; ``size``; ``radius`` and
  ``length``; ``normal``; ``radius`` and ``points``, inline);
* ``rotation``: 3×3, row-major, world from local, for a rotated shape (absent: the
  identity);
* ``velocity`` (m/s, ``c(t) = center + t velocity``; zeros when static) or
  ``keyframes`` ``{t, center}`` (linear between keys, held after the last);
* ``floor``: ``true`` on the floor plane only, which also holds ``exempt_capsules``: the
  indices (into the plan's ``capsules``) of the capsules exempt from the floor, whose
  floor pair no check looks at; and ``resting_ends``: ``[capsule, "a" or "b"]`` for each
  capsule end that rests within the margin of the floor without ever touching it, left
  out of its capsule's floor pair (:mod:`deplan.robot.floor_contact`).

``deplan.plan/1`` obstacles are spheres ``{center, radius, velocity}``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from deplan.config.method_options import CostOptions
from deplan.errors import ObstacleError, PlanFileError, shown
from deplan.kernel.obstacles import END_B
from deplan.robot import Robot
from deplan.robot.floor_contact import floor_ends, floor_exempt
from deplan.shape_kinds.registry import KINDS, PLANE
from deplan.world.obstacle_codec import PlainEntry, read_entry, write_entry
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle

FORMAT_1, FORMAT_2 = "deplan.plan/1", "deplan.plan/2"


def _entry(obstacles: ObstacleSet, j: int, contact: tuple = ((), ())) -> dict[str, Any]:
    count = int(obstacles.key_count[j])
    course = (obstacles.key_t[j, :count], obstacles.key_centers[j, :count]) if count else None
    entry = write_entry(
        KINDS[int(obstacles.kinds[j])],
        obstacles.centers[j],
        obstacles.velocities[j],
        obstacles.rotations[j],
        course,
        obstacles.dims[j],
        obstacles.cloud(j),
        plan=True,
    )
    if obstacles.is_floor[j]:
        entry["floor"] = True
        entry["exempt_capsules"] = [int(c) for c in contact[0]]
        entry["resting_ends"] = [[int(c), str(end)] for c, end in contact[1]]
    return entry


def obstacle_entries(
    obstacles: ObstacleSet,
    floor_exempt: tuple[int, ...] = (),
    resting_ends: tuple[tuple[int, str], ...] = (),
) -> list[dict[str, Any]]:
    """The ``deplan.plan/2`` ``obstacles`` list of ``obstacles`` (see the module's notes);
    ``floor_exempt`` are the capsules exempt from the floor and ``resting_ends`` the
    capsule ends left out of their floor pair (the floor's ``exempt_capsules`` and
    ``resting_ends``)."""
    contact = (floor_exempt, resting_ends)
    return [_entry(obstacles, j, contact) for j in range(len(obstacles))]


def rule_floor_contact(
    robot: Robot, world: ObstacleSet, margin: float | None
) -> tuple[tuple[int, ...], tuple[tuple[int, str], ...]]:
    """The capsules exempt from the floor of ``world`` (if it has one) and the resting
    capsule ends ``(c, "a" or "b")``, by the rule of :mod:`deplan.robot.floor_contact` at
    ``margin`` (m; None: the default safety margin): for a plan that did not record them."""
    if not world.is_floor.any():
        return (), ()
    height = float(world.centers[world.is_floor][0, 2])
    margin = CostOptions().safety_margin if margin is None else float(margin)
    exempt = np.flatnonzero(floor_exempt(robot, height, margin))
    ends = floor_ends(robot, height, margin)
    resting = [(int(c), "a" if ends[c] == END_B else "b") for c in np.flatnonzero(ends)]
    return tuple(int(c) for c in exempt), tuple(resting)


def _index(c: Any, capsules: int) -> bool:
    return isinstance(c, int) and not isinstance(c, bool) and 0 <= c < capsules


def floor_contact(
    entries: Any, capsules: int, path: Path
) -> tuple[tuple[int, ...], tuple[tuple[int, str], ...]]:
    """The floor's ``exempt_capsules`` and ``resting_ends`` of a ``deplan.plan/2``
    ``obstacles`` list (empty without a floor or without the keys, as in plans written
    before them); PlanFileError unless they are distinct capsule indices in ``[0,
    capsules)`` and ``[index, "a" or "b"]`` pairs."""
    for j, entry in enumerate(entries if isinstance(entries, list) else []):
        if not isinstance(entry, dict) or entry.get("floor") is not True:
            continue
        exempt, resting = entry.get("exempt_capsules", []), entry.get("resting_ends", [])
        good = isinstance(exempt, list) and all(_index(c, capsules) for c in exempt)
        if not good or len(set(exempt)) != len(exempt):
            raise PlanFileError(
                f"{path}: obstacles[{j}] exempt_capsules = {shown(exempt)}: expected a list "
                f"of distinct capsule indices in [0, {capsules})"
            )
        pairs = isinstance(resting, list) and all(
            isinstance(p, list) and len(p) == 2 and _index(p[0], capsules) and p[1] in "ab"
            for p in resting
        )
        if not pairs:
            raise PlanFileError(
                f"{path}: obstacles[{j}] resting_ends = {shown(resting)}: expected a list of "
                f'[capsule index in [0, {capsules}), "a" or "b"]'
            )
        return tuple(exempt), tuple((int(c), str(e)) for c, e in resting)
    return (), ()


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
    try:
        return read_entry(PlainEntry(entry, path.parent))
    except ObstacleError as exc:
        raise PlanFileError(f"{path}: obstacles[{j}] {exc.problem}") from None


def _is_floor(entry: dict[str, Any], obstacle: Obstacle, j: int, path: Path) -> bool:
    flag = entry.get("floor", False)
    if not isinstance(flag, bool):
        raise PlanFileError(f"{path}: obstacles[{j}] floor = {shown(flag)}: expected true or false")
    if flag and obstacle.kind != PLANE:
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
