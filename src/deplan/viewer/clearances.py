"""Signed clearances (m) from the arm's capsules to obstacles of every shape, for the
warning colours.

The capsules' segments come from the backend's kinematics (``backend.segments``); the
distances from :func:`deplan.kernel.shape_distance.clearances`, which measures a capsule
against a sphere, box, capsule, cylinder or plane.  Pure numpy and the kernel: no meshcat.
"""

from __future__ import annotations

import numpy as np

from deplan.backends.base import Backend
from deplan.kernel.shape_distance import clearances
from deplan.world.obstacles import ObstacleSet


def shape_clearances(
    backend: Backend, Q: np.ndarray, times: np.ndarray, obstacles: ObstacleSet
) -> np.ndarray:
    """Signed distance (m) from the arm at ``Q[s]`` to each obstacle at ``times[s]``:
    ``(S, J)``, the smallest over the arm's capsules; +inf without obstacles or capsules.

    Only ``backend.segments`` and ``backend.robot`` are used, so any backend will do
    (one built without obstacles included).  Each obstacle keeps its rotation and moves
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
        )
        out[:, j] = table.reshape(S, C).min(axis=1)
    return out
