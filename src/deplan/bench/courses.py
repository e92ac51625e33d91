"""Obstacle courses in a bounded workspace: straight runs at one speed that turn at the walls.

The workspace (:class:`Workspace`) is a sphere less a vertical keep-out cylinder and what lies
below a floor plane (m).  A run from ``p`` along the unit ``d`` at speed ``v`` (m/s) is
``p + v (t - t_0) d``; it ends where the line first meets a wall (:meth:`Workspace.free_flight`,
in closed form), and the obstacle turns there: a new random direction, the same speed, drawn
again until it leads at least :data:`MIN_FLIGHT` into the workspace (:func:`heading`).  So
the keys lie on the walls (to rounding) and the course never leaves the workspace.

:func:`fly` flies such runs from a point and a direction until a given time and appends a
key at every turn and at the end; :func:`course` is a whole course from a random first
direction until a horizon (the ``random-obstacles`` family), and the ``interceptor`` family
re-aims it every few tenths of a second.  A wall met less than :data:`MIN_RUN` of travel
before the end time ends the flight there, so that no key is closer than that to the next
and every segment's speed, distance over time, is ``v`` to rounding (1e-10 relative).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from deplan.errors import DeplanError
from deplan.world.motion import Keyframes

#: Shortest straight run after a turn (m): a new direction must lead this far inside.
MIN_FLIGHT = 0.01
#: How far (m) a point may be outside the workspace and still count as in it.
TOLERANCE = 1e-9
#: Shortest run (m) a flight ends with: a wall met closer than this before the end time
#: ends the flight at the wall.
MIN_RUN = 1e-5


@dataclass(frozen=True)
class Workspace:
    """Where the obstacles' centres may be (m): ``|x - center| <= radius``, outside the
    vertical cylinder ``|x_xy - center_xy| >= keepout``, and ``z >= floor`` (``-inf``: no
    floor)."""

    center: np.ndarray
    radius: float
    keepout: float
    floor: float = -math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", np.array(self.center, dtype=float))
        if self.center.shape != (3,) or not np.all(np.isfinite(self.center)):
            raise DeplanError(f"workspace center = {self.center}: expected 3 finite numbers (m)")
        if not 0.0 <= self.keepout < self.radius:
            raise DeplanError(
                f"workspace keepout = {self.keepout:g} m, radius = {self.radius:g} m: "
                f"expected 0 <= keepout < radius"
            )
        if self.floor >= self.center[2] + self.radius:
            raise DeplanError(f"workspace floor = {self.floor:g} m: above the whole sphere")

    def contains(self, points: np.ndarray, tol: float = TOLERANCE) -> np.ndarray:
        """Whether each point ``(..., 3)`` is in the workspace, within ``tol`` (m)."""
        offset = np.asarray(points, dtype=float) - self.center
        inside = np.linalg.norm(offset, axis=-1) <= self.radius + tol
        outside_keepout = np.linalg.norm(offset[..., :2], axis=-1) >= self.keepout - tol
        return inside & outside_keepout & (offset[..., 2] + self.center[2] >= self.floor - tol)

    def boundary_gap(self, point: np.ndarray) -> float:
        """Distance (m) from ``point`` (in the workspace) to the nearest of its walls."""
        offset = np.asarray(point, dtype=float) - self.center
        return float(
            min(
                abs(np.linalg.norm(offset) - self.radius),
                abs(np.linalg.norm(offset[:2]) - self.keepout),
                abs(point[2] - self.floor),
            )
        )

    def free_flight(self, point: np.ndarray, direction: np.ndarray) -> float:
        """How far (m) ``point`` can move along the unit ``direction`` before it leaves the
        sphere, enters the cylinder or reaches the floor: the smallest ``s >= 0`` of
        ``|p + s d - c| = radius``, ``|(p + s d - c)_xy| = keepout`` (met from outside) and
        ``p_z + s d_z = floor``; 0 where it would leave at once."""
        p, d = np.asarray(point, dtype=float) - self.center, np.asarray(direction, dtype=float)
        b = float(p @ d)
        s = -b + math.sqrt(max(b * b - (float(p @ p) - self.radius**2), 0.0))  # sphere
        a, bb = float(d[:2] @ d[:2]), float(p[:2] @ d[:2])
        disc = bb * bb - a * (float(p[:2] @ p[:2]) - self.keepout**2)
        if a > 0.0 and bb < 0.0 and disc > 0.0:  # heading for the axis, meets the cylinder
            s = min(s, (-bb - math.sqrt(disc)) / a)
        if d[2] < 0.0:
            s = min(s, (self.floor - point[2]) / d[2])
        return max(s, 0.0)

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """A point drawn uniformly in the workspace (rejection from the sphere)."""
        for _ in range(10_000):
            point = self.center + self.radius * rng.uniform() ** (1 / 3) * unit_vector(rng)
            if self.contains(point, 0.0):
                return point
        raise RuntimeError("no point of the workspace in 10000 draws")


def unit_vector(rng: np.random.Generator) -> np.ndarray:
    """A direction drawn uniformly on the unit sphere."""
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def heading(space: Workspace, point: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A random direction that leads at least :data:`MIN_FLIGHT` into the workspace."""
    for _ in range(10_000):
        direction = unit_vector(rng)
        if space.free_flight(point, direction) >= MIN_FLIGHT:
            return direction
    raise RuntimeError(f"no way into the workspace from {point.tolist()} in 10000 draws")


def fly(
    space: Workspace,
    keys: tuple[list[float], list[np.ndarray]],
    direction: np.ndarray,
    speed: float,
    until: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Fly on from the last key of ``keys`` (times in s, centres in m; appended to in place)
    along the unit ``direction`` at ``speed`` (m/s) until time ``until`` (s), turning at the
    walls (module notes); returns the direction flown last.  The last key appended is at
    ``until``, or, where a wall is met less than :data:`MIN_RUN` before it, at that wall."""
    times, centers = keys
    t, point = times[-1], centers[-1]
    while True:
        flight = space.free_flight(point, direction)
        if t + flight / speed >= until:
            times.append(until)
            centers.append(point + (until - t) * speed * direction)
            return direction
        point, t = point + flight * direction, t + flight / speed
        times.append(t)
        centers.append(point)
        if (until - t) * speed < MIN_RUN:
            return direction
        direction = heading(space, point, rng)


def course(
    space: Workspace, start: np.ndarray, speed: float, horizon: float, rng: np.random.Generator
) -> Keyframes:
    """The keyframed course of an obstacle from ``start`` at ``speed`` (m/s) until
    ``horizon`` (s): straight runs at that speed, each ending where it would leave
    ``space`` and turning there to a new random direction (module notes); the last key is
    at ``horizon``, where the obstacle then stays (it holds at a wall met less than
    :data:`MIN_RUN` before the horizon)."""
    if not speed > 0.0 or not horizon > 0.0:
        raise DeplanError(f"course speed = {speed}, horizon = {horizon}: expected both > 0")
    start = np.asarray(start, dtype=float)
    keys: tuple[list[float], list[np.ndarray]] = ([0.0], [start])
    fly(space, keys, heading(space, start, rng), speed, horizon, rng)
    return held_until(keys, horizon)


def held_until(keys: tuple[list[float], list[np.ndarray]], horizon: float) -> Keyframes:
    """``keys`` as :class:`Keyframes`, with a key at ``horizon`` (s) holding the last centre
    when the last key is earlier."""
    times, centers = keys
    if times[-1] < horizon:
        times.append(horizon)
        centers.append(centers[-1])
    return Keyframes(np.array(times), np.array(centers))
