"""What an edge may do: the joint box, and the shortest duration of a straight move.

An edge moves joint j by ``d_j`` (rad) on the rest-to-rest cubic (:mod:`.edges`), whose peak
speed is ``1.5 |d_j| / tau`` and peak acceleration ``6 |d_j| / tau^2``; it keeps within the
speed bound ``v_j`` (rad/s) and the acceleration bound ``a_j`` (rad/s^2) when it lasts at least

    tau_min(d) = max(tau_floor, max_j max(1.5 |d_j| / v_j, sqrt(6 |d_j| / a_j)))

(an unknown acceleration limit, ``inf``, bounds nothing).  ``tau_floor`` (s) keeps every edge
at least two waypoint intervals long, so the waypoints sampled from a motion
(:mod:`.timing`) never skip a corner.  The bounds are the robot's limits times a headroom
``fraction`` < 1: the spline through the waypoints rounds the cubics' corners.

Superadditivity: a chain of edges within these bounds from ``q_i`` at ``t_i`` to ``q_k`` at
``t_k`` has ``tau_min(q_k - q_i) <= t_k - t_i`` (``|d|`` and ``sqrt`` add up below the sum), so a
shortcut between two states of a feasible chain is feasible too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class EdgeLimits:
    """``lower, upper (nq,)`` joint limits (rad), ``speed, accel (nq,)`` the bounds (module
    docstring), ``floor`` the shortest edge (s)."""

    lower: np.ndarray
    upper: np.ndarray
    speed: np.ndarray
    accel: np.ndarray
    floor: float

    @classmethod
    def of(cls, robot, fraction: float, floor: float) -> EdgeLimits:
        accel = np.asarray(robot.acceleration_limit, dtype=float)
        return cls(
            np.asarray(robot.lower, dtype=float),
            np.asarray(robot.upper, dtype=float),
            fraction * np.asarray(robot.velocity_limit, dtype=float),
            np.where(np.isfinite(accel), fraction * accel, np.inf),
            float(floor),
        )

    def shortest(self, D: np.ndarray) -> np.ndarray:
        """``tau_min`` (s) of joint moves ``D (..., nq)`` (rad), ``(...,)``."""
        A = np.abs(D)
        need = np.maximum(1.5 * A / self.speed, np.sqrt(6.0 * A / self.accel))
        return np.maximum(need.max(axis=-1), self.floor)
