"""The obstacles' courses as plain arrays, and their centres at any time, compiled.

The same law as :meth:`deplan.world.obstacle_set.ObstacleSet.at`: obstacle j is at
``c_j + t v_j`` (m, t in s), or, when it has keyframes, on the straight line between the two
keys around ``t`` (held at the first and last key outside them,
:func:`deplan.world.motion.keyframe_centers`).  ``tests/test_feasible.py`` ties the two
together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from deplan.world.obstacle_set import ObstacleSet


@dataclass(frozen=True, eq=False)
class Course:
    """``centers (J, 3)`` at t = 0 (m), ``velocities (J, 3)`` (m/s), keyframes ``key_t (J, K)``
    (s), ``key_centers (J, K, 3)`` (m), ``key_count (J,)`` (0: no keyframes), ``speed`` the
    fastest obstacle (m/s) and ``moving`` whether any obstacle moves."""

    centers: np.ndarray
    velocities: np.ndarray
    key_t: np.ndarray
    key_centers: np.ndarray
    key_count: np.ndarray
    speed: float
    moving: bool

    @classmethod
    def of(cls, obstacles: ObstacleSet) -> Course:
        J = len(obstacles)
        if J == 0:
            return cls(
                np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 1)), np.zeros((0, 1, 3)),
                np.zeros(0, np.int64), 0.0, False,
            )  # fmt: skip
        count = np.asarray(obstacles.key_count, dtype=np.int64).copy()
        speed = float(obstacles.max_speed)
        return cls(
            np.ascontiguousarray(obstacles.centers, dtype=float),
            np.ascontiguousarray(obstacles.velocities, dtype=float),
            np.ascontiguousarray(obstacles.key_t, dtype=float),
            np.ascontiguousarray(obstacles.key_centers, dtype=float),
            count,
            speed,
            speed > 0.0,
        )

    @property
    def args(self) -> tuple:
        """What :func:`centers_at` takes after ``t`` and ``out``."""
        return (self.centers, self.velocities, self.key_t, self.key_centers, self.key_count)


@numba.njit(cache=True, nogil=True)
def centers_at(t: float, out: np.ndarray, centers, velocities, key_t, key_centers, key_count):
    """Write the obstacles' centres at time ``t`` (s) into ``out (J, 3)`` (m)."""
    for j in range(centers.shape[0]):
        n = key_count[j]
        if n < 2:
            for k in range(3):
                out[j, k] = centers[j, k] + t * velocities[j, k]
            continue
        reached = 0
        for i in range(1, n):
            if key_t[j, i] <= t:
                reached += 1
        seg = min(max(reached, 0), n - 2)
        t0, t1 = key_t[j, seg], key_t[j, seg + 1]
        a = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
        for k in range(3):
            out[j, k] = (1.0 - a) * key_centers[j, seg, k] + a * key_centers[j, seg + 1, k]
