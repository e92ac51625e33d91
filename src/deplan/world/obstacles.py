"""Obstacles: a shape (sphere, box, capsule, cylinder, plane, points) placed by a centre and a
rotation, moving by a motion (static, constant velocity, keyframes; translation only).

The paper's obstacles (Sec. II-B-3) are spheres at constant velocity:
``Obstacle(center, radius, velocity)``.  Each shape's keys, checks and ``dims`` are its
description's (:mod:`deplan.shape_kinds`), motions are in :mod:`deplan.world.motion`;
the arrays the kernels read are :class:`~deplan.world.obstacle_set.ObstacleSet`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from deplan.errors import ObstacleError, checked_arguments, shown
from deplan.shape_kinds.base import DIMENSION_FIELDS, ShapeKind
from deplan.shape_kinds.registry import DEFAULT_SHAPE, kind_of, shape_problem
from deplan.shape_kinds.sphere import CUBE_TO_SPHERE
from deplan.shape_kinds.values import shown_value, vector3
from deplan.world.motion import MAX_SPEED, Keyframes, keyframe_centers, speed_problem

__all__ = ["CUBE_TO_SPHERE", "MAX_SPEED", "Keyframes", "Obstacle", "shape_problem"]


def _vector_problem(key: str, value: object, unit: str) -> str | None:
    vector = vector3(value)
    if vector is None:
        return f"{key} = {shown_value(value)}: expected a list of 3 numbers ({unit})"
    if not np.all(np.isfinite(vector)):
        return f"{key} = {shown_value(value)}: expected 3 finite numbers ({unit})"
    return None


def _dimension_problem(o: Obstacle, kind: ShapeKind) -> str | None:
    """The shape's own keys valid (its description's check); the other shapes' keys absent."""
    takes = kind.keys
    for key in DIMENSION_FIELDS:
        value = getattr(o, key)
        if key not in takes and value is not None:
            return (
                f"{key} = {shown_value(value)}: means nothing for a {o.shape}; a {o.shape} "
                f"takes {' and '.join(takes)}"
            )
    return kind.problem(o)


def _motion_problem(o: Obstacle) -> str | None:
    """Centre, velocity and keyframes: each valid, and at most one motion."""
    course = o.keyframes
    if course is not None and not isinstance(course, Keyframes):
        return f"keyframes = {shown(course)}: expected a Keyframes (times, centres)"
    if course is None or o.center is not None:
        problem = _vector_problem("center", o.center, "m")
        if problem is not None:
            return problem
    problem = _vector_problem("velocity", o.velocity, "m/s")
    if problem is not None:
        return problem
    velocity = vector3(o.velocity)
    if course is not None and np.any(velocity != 0):
        return (
            f"velocity = {shown_value(o.velocity)} with keyframes: expected one motion, a "
            f"constant velocity (m/s) or keyframes"
        )
    if course is not None and o.center is not None:
        if not np.array_equal(vector3(o.center), course.center[0]):
            return (
                f"center = {shown_value(o.center)}: expected keyframes.center[0] = "
                f"{course.center[0].tolist()} (or no center) with keyframes"
            )
    return speed_problem(velocity)


@checked_arguments
@dataclass(frozen=True, eq=False)
class Obstacle:
    """An obstacle: a ``shape`` placed by ``center`` (m, at t = 0) and ``rotation`` (world
    from local, 3×3), moving by translation only.

    * shape: ``"sphere"`` (``radius``), ``"box"`` (``size``, full edge lengths along the
      local axes), ``"capsule"`` or ``"cylinder"`` (``radius``; ``length``, the full
      length of the axis segment along local z), ``"plane"`` (``normal``, pointing out
      of the solid half-space ``n · (x - center) <= 0``; its rotation is built from it),
      ``"points"`` (``radius`` and ``points (n, 3)``, local frame: balls about each point).
      Lengths in m; each shape is described in :mod:`deplan.shape_kinds`.
    * motion: static, constant ``velocity`` (m/s; ``c(t) = center + t velocity``), or
      ``keyframes`` (linear between keys, held after the last; ``center`` may be left out
      and is then the first key's).

    Checked on construction: a bad value raises :class:`~deplan.errors.ObstacleError`
    (a :class:`~deplan.errors.ScenarioError`) naming the field and the value.  Arrays
    are stored as floats; ``normal`` as a unit vector, ``rotation`` always (identity by
    default), ``velocity`` zeros for static and keyframed obstacles.
    """

    center: np.ndarray | None = None
    radius: float | None = None
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    shape: str = DEFAULT_SHAPE
    size: np.ndarray | None = None
    length: float | None = None
    normal: np.ndarray | None = None
    rotation: np.ndarray | None = None
    keyframes: Keyframes | None = None
    points: np.ndarray | None = None

    def __post_init__(self) -> None:
        problem = shape_problem(self.shape) or _motion_problem(self)
        rotation = None
        if problem is None:
            problem = _dimension_problem(self, kind_of(self.shape))
        if problem is None:
            rotation, problem = kind_of(self.shape).rotation(self)
        if problem is not None:
            raise ObstacleError(problem, "Obstacle ")
        course = self.keyframes
        center = course.center[0].copy() if self.center is None else vector3(self.center)
        values: dict[str, Any] = {
            "center": center,
            "velocity": vector3(self.velocity),
            "rotation": rotation,
            "radius": None if self.radius is None else float(self.radius),
            "length": None if self.length is None else float(self.length),
            "size": None if self.size is None else vector3(self.size),
            "normal": None if self.normal is None else rotation[:, 2].copy(),
            "points": None if self.points is None else np.array(self.points, dtype=float),
        }
        for key, value in values.items():
            object.__setattr__(self, key, value)

    @property
    def description(self) -> ShapeKind:
        """The shape's description (:mod:`deplan.shape_kinds`)."""
        return kind_of(self.shape)

    @property
    def kind(self) -> int:
        """The shape's code (:data:`deplan.world.shapes.SPHERE` ...)."""
        return kind_of(self.shape).code

    @property
    def dims(self) -> np.ndarray:
        """The shape's ``dims`` row (m), as its description packs it."""
        return kind_of(self.shape).dims(self)

    @property
    def cloud(self) -> np.ndarray:
        """Its points (local frame, m), ``(n, 3)``: empty but for a point cloud."""
        return kind_of(self.shape).points(self)

    @property
    def max_speed(self) -> float:
        """Fastest speed at any time (m/s): ``|velocity|``, or the fastest keyframe segment."""
        if self.keyframes is not None:
            return self.keyframes.max_speed
        return float(np.linalg.norm(self.velocity))

    @property
    def moves(self) -> bool:
        return self.keyframes is not None or bool(np.any(self.velocity != 0))

    def center_at(self, t: float) -> np.ndarray:
        """The centre (m) at time ``t`` (s)."""
        course = self.keyframes
        if course is None:
            return self.center + t * self.velocity
        count = np.array([course.count])
        return keyframe_centers(course.t[None], course.center[None], count, np.array([t]))[0, 0]
