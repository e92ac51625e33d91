"""A fast capsule around points for the tight fit's search (compiled, approximate but sound).

:func:`deplan.robot.capsule_fit.fit_capsule` finds the capsule's centre line through the
smallest circle enclosing the points projected across the principal axis (Welzl's
algorithm, in Python) and then the radius of least volume; the tight fit's search fits
thousands of candidate cells, so it uses this compiled stand-in: the same principal axis,
the circle's centre approximated by Badoiu-Clarkson iterations (``c += (p_far - c) /
(i + 2)``, within a few per cent of the smallest circle), and the radius by a grid scan
and golden-section refinement of the volume ``pi R^2 |s1 - s0| + 4/3 pi R^3``.  Whatever
the centre, the segment ``s0 = min(t_i + h_i)``, ``s1 = max(t_i - h_i)`` with
``h_i = sqrt((R - b_i)^2 - rho_i^2)`` puts every ball inside, so the capsule is a cover;
the search only ranks cells by it, and the cells it keeps are fitted by ``fit_capsule``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from deplan.robot.capsule_fit import _segment_bounds, principal_frame


@numba.njit(cache=True)
def _circle_centre(planar, iterations):
    """An approximate centre of the smallest circle around 2-D ``planar (n, 2)``."""
    cx, cy = planar[0, 0], planar[0, 1]
    for i in range(iterations):
        far, best = 0, -1.0
        for k in range(planar.shape[0]):
            d = (planar[k, 0] - cx) ** 2 + (planar[k, 1] - cy) ** 2
            if d > best:
                far, best = k, d
        cx += (planar[far, 0] - cx) / (i + 2)
        cy += (planar[far, 1] - cy) / (i + 2)
    return cx, cy


@numba.njit(cache=True)
def _volume(t, rho, radii, radius):
    s0, s1 = _segment_bounds(t, rho, radii, radius)
    return math.pi * radius * radius * max(s1 - s0, 0.0) + 4.0 / 3.0 * math.pi * radius**3


@numba.njit(cache=True)
def _best_radius(t, rho, radii, grid, iterations):
    """The radius of least capsule volume: a scan of ``grid`` then golden sections."""
    k, least = 0, np.inf
    for j in range(grid.shape[0]):
        v = _volume(t, rho, radii, grid[j])
        if v < least:
            k, least = j, v
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.shape[0] - 1)]
    golden = (math.sqrt(5.0) - 1.0) / 2.0
    for _ in range(iterations):
        x1, x2 = hi - golden * (hi - lo), lo + golden * (hi - lo)
        if _volume(t, rho, radii, x1) <= _volume(t, rho, radii, x2):
            hi = x2
        else:
            lo = x1
    best = grid[k]
    for r in (lo, hi):
        if _volume(t, rho, radii, r) < _volume(t, rho, radii, best):
            best = r
    return best


def quick_capsule(
    centres: np.ndarray, radii: np.ndarray, samples: int = 24, iterations: int = 30
) -> tuple[np.ndarray, np.ndarray, float]:
    """A capsule ``(a, b, radius)`` holding every ball ``(centres (n, 3), radii (n,))``, m."""
    mean, axis, e1, e2 = principal_frame(centres)
    offsets = centres - mean
    planar = np.ascontiguousarray(np.stack([offsets @ e1, offsets @ e2], axis=1))
    cx, cy = _circle_centre(planar, 60)
    origin = mean + cx * e1 + cy * e2
    rel = centres - origin
    t = rel @ axis
    rho = np.linalg.norm(rel - t[:, None] * axis, axis=1)
    r_min = float((rho + radii).max())
    span = float((t + radii).max() - (t - radii).min())
    grid = np.linspace(r_min, r_min + span / 2, samples)
    best = float(_best_radius(t, rho, radii, grid, iterations))
    s0, s1 = _segment_bounds(t, rho, radii, best)
    if s1 < s0:
        s0 = s1 = (s0 + s1) / 2
    return origin + s0 * axis, origin + s1 * axis, best
