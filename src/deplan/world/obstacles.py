"""Spherical obstacles moving at constant velocity (the paper's Sec. II-B-3)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from deplan import geometry
from deplan.errors import ScenarioError, shown
from deplan.schema import is_finite

#: A cube of edge s is replaced by its circumsphere, R = sqrt(3)/2 s (the paper's Sec. V).
CUBE_TO_SPHERE = math.sqrt(3.0) / 2.0
#: Fastest obstacle accepted (m/s): beyond it a scenario is a typo, not a moving obstacle.
MAX_SPEED = 100.0


def _vector3(value: object) -> np.ndarray | None:
    """``value`` as a float 3-vector, or None when it is not three numbers."""
    if isinstance(value, (str, bytes, bool)) or value is None:
        return None
    try:
        array = np.array(value, dtype=float)
    except OverflowError:  # an int too large for a float: three numbers, not finite
        return np.full(3, np.inf) if len(value) == 3 else None  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None
    return array if array.shape == (3,) else None


def _shown(value: object) -> str:
    return shown(value.tolist() if isinstance(value, np.ndarray) else value)


def obstacle_problem(center: object, radius: object, velocity: object) -> str | None:
    """What is wrong with an obstacle of these values, as ``key = value: expected ...``
    (one line), or None when nothing is: ``center`` (m) and ``velocity`` (m/s) three
    finite numbers, the speed at most :data:`MAX_SPEED`, ``radius`` (m) a finite number
    > 0."""
    for key, value, unit in (("center", center, "m"), ("velocity", velocity, "m/s")):
        vector = _vector3(value)
        if vector is None:
            return f"{key} = {_shown(value)}: expected a list of 3 numbers ({unit})"
        if not np.all(np.isfinite(vector)):
            return f"{key} = {_shown(value)}: expected 3 finite numbers ({unit})"
    speed = float(np.linalg.norm(_vector3(velocity)))
    if speed > MAX_SPEED:
        return (
            f"velocity = {_shown(velocity)}: a speed of {speed:.6g} m/s; expected at most "
            f"{MAX_SPEED:g} m/s"
        )
    if (
        isinstance(radius, bool)
        or not isinstance(radius, (int, float, np.integer, np.floating))
        or not is_finite(radius)
        or radius <= 0
    ):
        return f"radius = {shown(radius)}: expected a finite number > 0 (m)"
    return None


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A sphere of ``radius`` (m) whose centre is ``center + t * velocity`` (m, m/s).

    Checked on construction (:func:`obstacle_problem`): a bad value raises
    :class:`~deplan.errors.ScenarioError` naming the field and the value.  ``center`` and
    ``velocity`` are stored as float arrays of shape ``(3,)``.
    """

    center: np.ndarray
    radius: float
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        problem = obstacle_problem(self.center, self.radius, self.velocity)
        if problem is not None:
            raise ScenarioError(f"Obstacle {problem}")
        object.__setattr__(self, "center", np.array(self.center, dtype=float))
        object.__setattr__(self, "velocity", np.array(self.velocity, dtype=float))
        object.__setattr__(self, "radius", float(self.radius))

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
