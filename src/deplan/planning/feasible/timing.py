"""A path of states made a motion: its timing, its shortcuts, and the plan's waypoints.

A path ``Q (m, nq)`` at times ``T (m,)`` runs each edge on the rest-to-rest cubic of
:mod:`.edges` (at rest at every node).  :func:`timed` lays the fastest such timing within the
edge limits on an untimed path (a static world); :func:`shortcut` replaces stretches of a
path by single edges where they are free (superadditivity, :mod:`.limits`, keeps them within
the limits); :func:`waypoints` samples the motion every ``dt`` -- the plan's waypoints, whose
spline (:mod:`deplan.motion.trajectory`) is the executed motion, checked on its own.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from deplan.planning.feasible.checker import Checker
from deplan.planning.feasible.limits import EdgeLimits


def timed(Q: np.ndarray, limits: EdgeLimits, start: float = 0.0) -> np.ndarray:
    """Node times (s) of the fastest timing of the path ``Q`` within ``limits``."""
    return start + np.concatenate([[0.0], np.cumsum(limits.shortest(np.diff(Q, axis=0)))])


def shortcut(
    checker: Checker,
    Q: np.ndarray,
    T: np.ndarray,
    rng: np.random.Generator,
    attempts: int,
    expired: Callable[[], bool],
) -> tuple[np.ndarray, np.ndarray]:
    """``Q, T`` with up to ``attempts`` random shortcuts between two nodes (fewest first: each
    pair joins nodes at least two apart), each kept when its edge is free."""
    Q, T = np.array(Q), np.array(T)
    for _ in range(attempts):
        if len(Q) <= 2 or expired():
            break
        i, j = sorted(rng.choice(len(Q), size=2, replace=False))
        if j - i < 2:
            continue
        if checker.edge(Q[i], Q[j], T[i], T[j]):
            Q = np.vstack([Q[: i + 1], Q[j:]])
            T = np.concatenate([T[: i + 1], T[j:]])
    return Q, T


def positions(Q: np.ndarray, T: np.ndarray, times: np.ndarray) -> np.ndarray:
    """The motion's configurations (rad) at ``times`` (s): edge k, ``T[k] <= t < T[k+1]``, at
    ``Q[k] + (Q[k+1] - Q[k]) sigma(u)``; before the start ``Q[0]``, after the end ``Q[-1]``."""
    times = np.asarray(times, dtype=float)
    k = np.clip(np.searchsorted(T, times, side="right") - 1, 0, len(T) - 2)
    span = T[k + 1] - T[k]
    u = np.clip(np.where(span > 0, (times - T[k]) / np.where(span > 0, span, 1.0), 1.0), 0, 1)
    s = (u * u * (3.0 - 2.0 * u))[:, None]
    return Q[k] + (Q[k + 1] - Q[k]) * s


def waypoints(Q: np.ndarray, T: np.ndarray, dt: float) -> np.ndarray:
    """The motion sampled at ``i dt`` from 0 until it has arrived (the last waypoint is the
    path's end), ``(n + 1, nq)``."""
    if len(Q) < 2:
        return np.array(Q[:1])
    steps = max(1, int(np.ceil(T[-1] / dt - 1e-9)))
    out = positions(Q, T, np.arange(steps + 1) * dt)
    out[-1] = Q[-1]
    return out
