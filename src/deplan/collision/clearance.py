"""Clearances sampled along a path of waypoints, joints moving linearly between them.

The time law of collision checking (until a smooth executed motion replaces it) is:
waypoint i at ``t0 + i dt``, joints linear in between, obstacles on their lines.
Everything that samples clearance along a path at fixed points -- the whole-path
search's constraint (all candidates at once, :func:`steps_samples`), the clearance
figure, the viewer's warning colours -- uses these functions; the certified step sweep
(:mod:`deplan.backends.sweep`) and the final path check (:mod:`deplan.collision.path_check`)
choose their samples adaptively on the same time law.
"""

from __future__ import annotations

import numpy as np

from deplan.backends.base import Backend
from deplan.kernel.points_distance import PointClouds
from deplan.kernel.shape_distance import clearances
from deplan.world.obstacle_set import ObstacleSet


def interpolate_path(t: np.ndarray, q: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Configurations (rad) at ``times`` (s), joints moving linearly between waypoints
    ``q`` at ``t``; held at the ends outside ``[t[0], t[-1]]``."""
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    times = np.clip(np.asarray(times, dtype=float), t[0], t[-1])
    if len(t) < 2:
        return np.repeat(q[:1], len(times), axis=0)
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 2)
    w = ((times - t[i]) / (t[i + 1] - t[i]))[:, None]
    return q[i] + w * (q[i + 1] - q[i])


def step_samples(
    q: np.ndarray, t0: float, dt: float, per_step: int
) -> tuple[np.ndarray, np.ndarray]:
    """``per_step`` samples of each step of the waypoints ``q`` (the step's end included,
    its start not): configurations ``(M, nq)`` and times ``(M,)``, M = steps x per_step."""
    q = np.asarray(q, dtype=float)
    steps = np.arange(len(q) - 1)
    return steps_samples(q, steps, steps, t0, dt, per_step)


def steps_samples(
    q: np.ndarray, rows: np.ndarray, local: np.ndarray, t0: float, dt: float, per_step: int
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`step_samples` of chosen steps ``q[rows[k]] -> q[rows[k] + 1]``, the step of
    index ``local[k]`` of its motion (so reached at ``t0 + (local[k] + 1) dt``): many
    motions' steps at once, ``(len(rows) x per_step, nq)`` and times."""
    tau = np.arange(1, per_step + 1) / per_step
    start, step = q[rows], q[rows + 1] - q[rows]
    samples = start[:, None, :] + tau[None, :, None] * step[:, None, :]
    times = t0 + (np.asarray(local)[:, None] + tau[None, :]) * dt
    return samples.reshape(-1, q.shape[1]), times.ravel()


def min_clearance_along(
    backend: Backend, q: np.ndarray, t0: float, dt: float, obstacles: ObstacleSet, per_step: int
) -> float:
    """Smallest signed clearance (m, obstacles and self-collision) over :func:`step_samples`."""
    configs, times = step_samples(q, t0, dt, per_step)
    return float(backend.min_clearance(configs[:, None, :], obstacles.at(times)).min())


def self_clearance(backend: Backend, Q: np.ndarray) -> np.ndarray:
    """Smallest self-collision clearance (m) at each configuration: ``(S,)``, +inf without pairs."""
    own = backend.self_clearances(np.asarray(Q, dtype=float)[:, None, :])[:, 0]
    return own.min(axis=1) if own.shape[1] else np.full(len(Q), np.inf)


def shape_clearances(
    backend: Backend, Q: np.ndarray, times: np.ndarray, obstacles: ObstacleSet
) -> np.ndarray:
    """Signed distance (m) from the arm at ``Q[s]`` to each obstacle at ``times[s]``:
    ``(S, J)``, the smallest over the arm's capsules; +inf without obstacles or capsules.

    Only ``backend.segments`` and ``backend.robot`` are used, so any backend will do
    (one built without obstacles included); the distances are
    :func:`deplan.kernel.shape_distance.clearances` (the viewer's warning colours and the
    clearance figure).  Each obstacle keeps its rotation and moves
    by translation only, so the arm is moved the other way instead: one kernel call per
    obstacle, for all samples at once.
    """
    Q = np.asarray(Q, dtype=float).reshape(-1, backend.robot.model.nq)
    S, J = len(Q), len(obstacles)
    radii = np.array([c.radius for c in backend.robot.capsules], dtype=float)
    if J == 0 or len(radii) == 0 or S == 0:
        return np.full((S, J), np.inf)
    A, B = backend.segments(Q[:, None, :])
    A, B = A[:, 0], B[:, 0]  # (S, C, 3)
    C = len(radii)
    r = np.tile(radii, S)
    shifts = obstacles.at(np.asarray(times, dtype=float)) - obstacles.centers[None]  # (S, J, 3)
    out = np.empty((S, J))
    clouds = PointClouds.of(obstacles)
    for j in range(J):
        shift = shifts[:, j, None, :]
        table = clearances(
            (A - shift).reshape(-1, 3),
            (B - shift).reshape(-1, 3),
            r,
            obstacles.kinds[j : j + 1],
            obstacles.centers[j : j + 1],
            obstacles.rotations[j : j + 1],
            obstacles.dims[j : j + 1],
            clouds.select(np.array([j])),
        )
        out[:, j] = table.reshape(S, C).min(axis=1)
    return out
