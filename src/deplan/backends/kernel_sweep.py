"""The kernel backend's step sweep, fused into one compiled loop per candidate.

The rules are :mod:`deplan.backends.sweep`'s (the shared grid, the skip rule
``next_sample``, the floor of the prefiltered pairs); for each candidate the loop visits
its due grid times, computes forward kinematics and the smallest clearance over the
checked obstacle pairs (any shape, :mod:`deplan.kernel.obstacles`) and self pairs there
(the same expressions as
:func:`deplan.kernel.distance.min_rows`), and jumps on -- no Python between grid times.
"""

from __future__ import annotations

import numba
import numpy as np

from deplan.backends.sweep import next_sample
from deplan.kernel.distance import shapes_min, sphere_min
from deplan.kernel.fk import fk_one, segments_one
from deplan.kernel.points_distance import STACK


@numba.njit(cache=True)
def sweep_rows(
    kin: tuple,
    caps: tuple,
    q_prev: np.ndarray,
    dQ: np.ndarray,
    grid: int,
    start: float,
    margin: float,
    lipschitz: np.ndarray,
    centers: np.ndarray,
    shapes: tuple,
    pairs: np.ndarray,
    floor: float,
    out: np.ndarray,
) -> None:
    """``out[n]``: the smallest sampled clearance (m, at most ``floor``) along
    ``q_prev + tau dQ[n]``, sampling grid index k at ``centers[k - 1]`` (``(grid, J, 3)``),
    over the obstacles of ``shapes`` (:attr:`deplan.kernel.obstacles.ShapeTable.args`)."""
    nj, C = kin[0].shape[0], caps[0].shape[0]
    nq = q_prev.shape[0]
    cap_radius = caps[3]
    kinds, rots, dims, mode, radius, plain, clouds = shapes
    R, p = np.empty((nj, 3, 3)), np.empty((nj, 3))
    L, E = np.empty((3, 3)), np.empty((3, 3))
    A, B = np.empty((C, 3)), np.empty((C, 3))
    half = np.empty(C)
    stack = np.empty(STACK, np.int64)
    q = np.empty(nq)
    for n in range(dQ.shape[0]):
        best_n = floor
        k = next_sample(0, grid, start, margin, lipschitz[n])
        while k <= grid:
            tau = k / grid
            for j in range(nq):
                q[j] = q_prev[j] + tau * dQ[n, j]
            fk_one(kin, q, nj - 1, R, p, L, E)
            segments_one(R, p, caps, A, B)
            x = centers[k - 1]
            if plain:
                best = sphere_min(A, B, cap_radius, x, radius, pairs, half)
            else:
                best = shapes_min(
                    A, B, cap_radius, x, kinds, rots, dims, mode, clouds, pairs, half, stack
                )
            found = min(best, floor)
            if found < best_n:
                best_n = found
            k = next_sample(k, grid, found, margin, lipschitz[n])
        out[n] = best_n
