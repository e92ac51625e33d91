"""Spherical obstacles moving at constant velocity (the paper's Sec. II-B-3)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from deplan import geometry

#: A cube of edge s is replaced by its circumsphere, R = sqrt(3)/2 s (the paper's Sec. V).
CUBE_TO_SPHERE = math.sqrt(3.0) / 2.0


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A sphere of ``radius`` (m) whose centre is ``center + t * velocity`` (m, m/s)."""

    center: np.ndarray
    radius: float
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def center_at(self, t: float) -> np.ndarray:
        return self.center + t * self.velocity


@dataclass(frozen=True, eq=False)
class ObstacleSet:
    """The obstacles of a scenario as arrays: centres at t = 0 ``(J, 3)``, velocities, radii."""

    centers: np.ndarray
    velocities: np.ndarray
    radii: np.ndarray

    @classmethod
    def of(cls, obstacles: Sequence[Obstacle]) -> ObstacleSet:
        if not obstacles:
            return cls(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))
        return cls(
            np.array([o.center for o in obstacles], dtype=float),
            np.array([o.velocity for o in obstacles], dtype=float),
            np.array([o.radius for o in obstacles], dtype=float),
        )

    def __len__(self) -> int:
        return len(self.radii)

    @property
    def max_speed(self) -> float:
        """Fastest obstacle speed (m/s); 0 without obstacles."""
        return float(np.linalg.norm(self.velocities, axis=1).max()) if len(self) else 0.0

    def at(self, times: np.ndarray | float) -> np.ndarray:
        """Centres at each time, ``(S, J, 3)``."""
        return geometry.obstacle_centers(self.centers, self.velocities, np.atleast_1d(times))
