"""The obstacles of a scenario as arrays, for the kernels: shapes, placements and motions.

For J obstacles (K the most keyframes of any, 1 when none has keyframes):

============  =============  ===========================================================
array         shape          meaning
============  =============  ===========================================================
centers       (J, 3) float   centre at t = 0 (m)
velocities    (J, 3) float   constant velocity (m/s); zeros for static and keyframed ones
kinds         (J,) int64     shape code (:mod:`deplan.shape_kinds.registry`)
dims          (J, 3) float   the shape's dimensions (m), packed by its description
points        (P, 3) float   the points of every point cloud, one after the other (m,
                             each in its obstacle's local frame)
point_start   (J + 1,) int   obstacle j's points are ``points[point_start[j]:
                             point_start[j + 1]]`` (none but for a cloud)
rotations     (J, 3, 3)      world from local; a plane's third column is its normal
key_t         (J, K) float   keyframe times (s); padding repeats the last key
key_centers   (J, K, 3)      keyframe centres (m); padding repeats the last key
key_count     (J,) int64     keys of each obstacle; 0 when it has no keyframes
is_floor      (J,) bool      the floor plane (:meth:`ObstacleSet.with_floor`)
============  =============  ===========================================================
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from deplan import geometry
from deplan.errors import ObstacleError, UnsupportedShapeError
from deplan.shape_kinds.registry import KINDS, PLANE, SHAPE_NAMES, SPHERE
from deplan.world.motion import (
    keyed_max_speed,
    keyframe_centers,
    padded_keyframes,
    segment_speeds,
)

if TYPE_CHECKING:
    from deplan.world.obstacles import Obstacle


def _rows(name: str, value: object, shape: tuple[int, ...] | None, dtype: type) -> np.ndarray:
    """``value`` as an array of ``dtype`` and ``shape`` (None: any ``(n, 3)``)."""
    array = np.asarray(value, dtype=dtype)
    if shape is None:
        array = array.reshape(-1, 3) if array.size == 0 else array
        shape = (len(array), 3)
    if array.shape != shape:
        raise ObstacleError(f"{name} has shape {array.shape}; expected {shape}", "ObstacleSet ")
    return array


@dataclass(frozen=True, eq=False, init=False)
class ObstacleSet:
    """J obstacles as arrays (see the module's table); built by :meth:`of`, or as
    ``ObstacleSet(centers, velocities, radii)`` for spheres at constant velocity."""

    centers: np.ndarray
    velocities: np.ndarray
    kinds: np.ndarray
    dims: np.ndarray
    rotations: np.ndarray
    key_t: np.ndarray
    key_centers: np.ndarray
    key_count: np.ndarray
    is_floor: np.ndarray
    points: np.ndarray
    point_start: np.ndarray

    def __init__(
        self,
        centers: np.ndarray,
        velocities: np.ndarray,
        radii: np.ndarray | None = None,
        *,
        kinds: np.ndarray | None = None,
        dims: np.ndarray | None = None,
        rotations: np.ndarray | None = None,
        key_t: np.ndarray | None = None,
        key_centers: np.ndarray | None = None,
        key_count: np.ndarray | None = None,
        is_floor: np.ndarray | None = None,
        points: np.ndarray | None = None,
        point_start: np.ndarray | None = None,
    ) -> None:
        centers = np.asarray(centers, dtype=float).reshape(-1, 3)
        J = len(centers)
        if radii is not None:
            if kinds is not None or dims is not None:
                raise ObstacleError(
                    "takes radii (spheres) or kinds and dims, not both", "ObstacleSet "
                )
            radii = _rows("radii", radii, (J,), float)
            kinds, dims = np.zeros(J, dtype=np.int64), np.zeros((J, 3))
            dims[:, 0] = radii
        if kinds is None or dims is None:
            if J:
                raise ObstacleError("needs radii (spheres) or kinds and dims", "ObstacleSet ")
            kinds, dims = np.zeros(0, dtype=np.int64), np.zeros((0, 3))
        if key_t is None or key_centers is None or key_count is None:
            key_t, key_centers, key_count = padded_keyframes([None] * J, centers)
        K = np.shape(key_t)[1] if np.ndim(key_t) == 2 else 1
        rotations = np.tile(np.eye(3), (J, 1, 1)) if rotations is None else rotations
        values = {
            "centers": centers,
            "velocities": _rows("velocities", velocities, (J, 3), float),
            "kinds": _rows("kinds", kinds, (J,), np.int64),
            "dims": _rows("dims", dims, (J, 3), float),
            "rotations": _rows("rotations", rotations, (J, 3, 3), float),
            "key_t": _rows("key_t", key_t, (J, K), float),
            "key_centers": _rows("key_centers", key_centers, (J, K, 3), float),
            "key_count": _rows("key_count", key_count, (J,), np.int64),
            "is_floor": _rows(
                "is_floor", np.zeros(J, bool) if is_floor is None else is_floor, (J,), bool
            ),
            "points": _rows(
                "points", np.zeros((0, 3)) if points is None else points, None, float
            ),
        }
        P = len(values["points"])
        start = np.zeros(J + 1, np.int64) if point_start is None else point_start
        if point_start is None and P:
            raise ObstacleError("takes points with their point_start", "ObstacleSet ")
        values["point_start"] = _rows("point_start", start, (J + 1,), np.int64)
        steps = np.diff(values["point_start"])
        if values["point_start"][0] != 0 or values["point_start"][-1] != P or np.any(steps < 0):
            raise ObstacleError(
                f"point_start = {values['point_start'].tolist()}: expected a nondecreasing "
                f"index from 0 to {P} (the number of points)",
                "ObstacleSet ",
            )
        for key, value in values.items():
            object.__setattr__(self, key, value)
        # what the hot paths (at, max_speed) would otherwise recompute on every call
        keyed = np.flatnonzero(values["key_count"] > 0)
        object.__setattr__(self, "_keyed", keyed)
        speed = keyed_max_speed(values["key_t"], values["key_centers"], values["key_count"])
        object.__setattr__(self, "_keyed_speed", speed)

    @classmethod
    def of(
        cls, obstacles: Sequence[Obstacle], is_floor: Sequence[bool] | None = None
    ) -> ObstacleSet:
        """The arrays of ``obstacles`` (in order); ``is_floor`` flags floor planes."""
        if not obstacles:
            return cls(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))
        centers = np.array([o.center for o in obstacles], dtype=float)
        key_t, key_centers, key_count = padded_keyframes([o.keyframes for o in obstacles], centers)
        clouds = [o.cloud for o in obstacles]
        return cls(
            centers,
            np.array([o.velocity for o in obstacles], dtype=float),
            kinds=np.array([o.kind for o in obstacles], dtype=np.int64),
            dims=np.array([o.dims for o in obstacles], dtype=float),
            rotations=np.array([o.rotation for o in obstacles], dtype=float),
            key_t=key_t,
            key_centers=key_centers,
            key_count=key_count,
            is_floor=None if is_floor is None else np.array(is_floor, dtype=bool),
            points=np.concatenate(clouds),
            point_start=np.concatenate([[0], np.cumsum([len(c) for c in clouds])]),
        )

    def __len__(self) -> int:
        return len(self.kinds)

    @property
    def all_spheres(self) -> bool:
        """Whether every obstacle is a sphere (true for an empty set)."""
        return bool(np.all(self.kinds == SPHERE))

    @property
    def has_keyframes(self) -> bool:
        """Whether some obstacle moves along keyframes (else every centre is ``c + t v``)."""
        return bool(self._keyed.size)

    @property
    def shape_names(self) -> tuple[str, ...]:
        """Each obstacle's shape name (``"sphere"``, ``"box"`` ...)."""
        return tuple(SHAPE_NAMES[int(k)] for k in self.kinds)

    def cloud(self, j: int) -> np.ndarray:
        """Obstacle ``j``'s points (local frame, m), ``(n, 3)``: empty but for a cloud."""
        return self.points[self.point_start[j] : self.point_start[j + 1]]

    @property
    def labels(self) -> tuple[str, ...]:
        """``"obstacle 1"``, ``"obstacle 2"`` ... (counting the scenario's obstacles) and
        ``"floor"`` for the floor plane."""
        numbers = np.cumsum(~self.is_floor)
        return tuple("floor" if f else f"obstacle {n}" for f, n in zip(self.is_floor, numbers))

    @property
    def radii(self) -> np.ndarray:
        """Sphere radii (m), ``(J,)``: for sets of spheres only.  Raises
        :class:`~deplan.errors.UnsupportedShapeError` naming the first other shape, so that
        code written for spheres fails loudly rather than treating a box as a ball."""
        if not self.all_spheres:
            j = int(np.argmax(self.kinds != SPHERE))
            name = SHAPE_NAMES[int(self.kinds[j])]
            what = "the floor (a plane)" if self.is_floor[j] else f"{self.labels[j]} is a {name};"
            raise UnsupportedShapeError(
                f"{what} this code handles spherical obstacles only (ObstacleSet.radii); "
                f"other shapes need kinds, dims and rotations"
            )
        return np.ascontiguousarray(self.dims[:, 0])

    @property
    def speeds(self) -> np.ndarray:
        """Each obstacle's speed bound (m/s), ``(J,)``: ``|velocity|``, or for a keyframed one
        the speed of its fastest segment (its ``velocities`` row is zero)."""
        speeds = np.linalg.norm(self.velocities, axis=1)
        for j in self._keyed:
            n = int(self.key_count[j])
            speeds[j] = float(segment_speeds(self.key_t[j, :n], self.key_centers[j, :n]).max())
        return speeds

    @property
    def bounding_radii(self) -> np.ndarray:
        """Radius (m) of each obstacle's bounding sphere about its centre, ``(J,)``: its
        description's (a sphere's radius; a box's half diagonal ``|h|``; a capsule's ``L/2 +
        r``; a cylinder's ``sqrt(r^2 + (L/2)^2)``; a cloud's farthest point plus its
        radius; ``inf`` for a plane).  For heuristics (seeding); checks use the exact shapes."""
        return np.array(
            [
                KINDS[int(k)].bounding_radius(self.dims[j], self.cloud(j))
                for j, k in enumerate(self.kinds)
            ],
            dtype=float,
        )

    @property
    def max_speed(self) -> float:
        """Fastest speed of any obstacle at any time (m/s): the largest ``|velocity|`` and the
        fastest keyframe segment; 0 without obstacles."""
        if not len(self):
            return 0.0
        speed = float(np.linalg.norm(self.velocities, axis=1).max())
        return max(speed, self._keyed_speed) if self._keyed.size else speed

    def at(self, times: np.ndarray | float) -> np.ndarray:
        """Centres (m) at each time (s), ``(S, J, 3)``: ``c + t v`` for every obstacle, then
        keyframed obstacles interpolated (:func:`~deplan.world.motion.keyframe_centers`)."""
        times = np.atleast_1d(times)
        out = geometry.obstacle_centers(self.centers, self.velocities, times)
        keyed = self._keyed
        if keyed.size:
            out[:, keyed] = keyframe_centers(
                self.key_t[keyed], self.key_centers[keyed], self.key_count[keyed], times
            )
        return out

    def subset(self, mask: np.ndarray) -> ObstacleSet:
        """The obstacles where ``mask`` (bool, ``(J,)``) is true, in order."""
        mask = np.asarray(mask, dtype=bool)
        clouds = [self.cloud(j) for j in np.flatnonzero(mask)]
        return ObstacleSet(
            self.centers[mask],
            self.velocities[mask],
            kinds=self.kinds[mask],
            dims=self.dims[mask],
            rotations=self.rotations[mask],
            key_t=self.key_t[mask],
            key_centers=self.key_centers[mask],
            key_count=self.key_count[mask],
            is_floor=self.is_floor[mask],
            points=np.concatenate([np.zeros((0, 3)), *clouds]),
            point_start=np.concatenate([[0], np.cumsum([len(c) for c in clouds])]),
        )

    def without_floor(self) -> ObstacleSet:
        """The obstacles other than the floor."""
        return self if not self.is_floor.any() else self.subset(~self.is_floor)

    def with_floor(self, height: float) -> ObstacleSet:
        """These obstacles (any floor dropped) and, appended, the floor: the static plane
        through ``(0, 0, height)`` (m) with normal +z, the solid ``z <= height``."""
        own = self.without_floor()
        K = own.key_t.shape[1]
        center = np.array([[0.0, 0.0, float(height)]])
        return ObstacleSet(
            np.concatenate([own.centers, center]),
            np.concatenate([own.velocities, np.zeros((1, 3))]),
            kinds=np.append(own.kinds, PLANE),
            dims=np.concatenate([own.dims, np.zeros((1, 3))]),
            rotations=np.concatenate([own.rotations, np.eye(3)[None]]),
            key_t=np.concatenate([own.key_t, np.zeros((1, K))]),
            key_centers=np.concatenate([own.key_centers, np.repeat(center[:, None], K, axis=1)]),
            key_count=np.append(own.key_count, 0),
            is_floor=np.append(own.is_floor, True),
            points=own.points,
            point_start=np.append(own.point_start, own.point_start[-1]),
        )
