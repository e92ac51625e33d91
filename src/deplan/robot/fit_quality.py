"""How well a link's capsules fit its surface: coverage, union volume, surface excess.

* *inside*: ``dist(p, [a, b]) <= r`` for some capsule (m);
* *union volume* (m^3): Monte Carlo, the share of uniform points in the capsules'
  bounding box that lie inside, times the box's volume;
* *excess* (m): for points sampled uniformly on the union's boundary (points of a capsule's
  surface inside no other capsule), the distance to the link's surface -- a one-sided
  Hausdorff distance from the union to the link (the union covers the link, so every such
  point is outside the link's solid and its distance to the solid is that to the surface).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import coal
import numba
import numpy as np

from deplan.robot.link_surface import LinkSurface

Fit = tuple[np.ndarray, np.ndarray, float]


def hull_volume(surface: LinkSurface) -> float:
    """Volume of the convex hull of the link's triangle corners and balls (m^3; Coal's
    Qhull hull, each ball as the 6 points at ``centre +- r e_axis``)."""
    balls = [
        c + s * r * e
        for c, r in zip(surface.ball_centres, surface.ball_radii)
        for e in np.eye(3)
        for s in (-1.0, 1.0)
    ]
    points = np.vstack([surface.vertices, *balls]) if balls else surface.vertices
    bvh = coal.BVHModelOBBRSS()
    bvh.beginModel(0, len(points))
    bvh.addVertices(np.ascontiguousarray(points, dtype=float))
    bvh.endModel()
    bvh.buildConvexHull(True, "Qt")
    return float(bvh.convex.computeVolume())


def capsule_depth(points: np.ndarray, fit: Fit) -> np.ndarray:
    """``dist(p, [a, b]) - r`` per point ``(n, 3)`` (m): <= 0 inside the capsule."""
    a, b, radius = (np.asarray(fit[0], float), np.asarray(fit[1], float), float(fit[2]))
    ab = b - a
    ab2 = float(ab @ ab)
    u = np.zeros(len(points)) if ab2 == 0 else np.clip((points - a) @ ab / ab2, 0.0, 1.0)
    return np.linalg.norm(points - a - u[:, None] * ab, axis=1) - radius


def union_depth(points: np.ndarray, fits: Sequence[Fit]) -> np.ndarray:
    """The least :func:`capsule_depth` over ``fits`` per point (m): <= 0 inside the union."""
    return np.min([capsule_depth(points, f) for f in fits], axis=0)


def union_box(fits: Sequence[Fit]) -> tuple[np.ndarray, np.ndarray]:
    """``(lower, upper)`` corners of the axis-aligned box around the capsules (m)."""
    lows = [np.minimum(a, b) - r for a, b, r in fits]
    highs = [np.maximum(a, b) + r for a, b, r in fits]
    return np.min(lows, axis=0), np.max(highs, axis=0)


def union_volume(fits: Sequence[Fit], samples: int = 200_000, seed: int = 0) -> float:
    """Monte Carlo volume of the capsules' union (m^3)."""
    lo, hi = union_box(fits)
    points = np.random.default_rng(seed).uniform(lo, hi, (samples, 3))
    return float(np.prod(hi - lo) * (union_depth(points, fits) <= 0).mean())


def capsule_surface_samples(fit: Fit, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` points uniform by area on a capsule's surface, ``(count, 3)`` (m)."""
    a, b, radius = (np.asarray(fit[0], float), np.asarray(fit[1], float), float(fit[2]))
    ab = b - a
    length = float(np.linalg.norm(ab))
    side = 2 * math.pi * radius * length
    balls = 4 * math.pi * radius**2
    direction = rng.normal(size=(count, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    if length == 0:
        return a + radius * direction
    axis = ab / length
    on_side = rng.random(count) < side / (side + balls)
    radial = direction - (direction @ axis)[:, None] * axis
    radial /= np.maximum(np.linalg.norm(radial, axis=1, keepdims=True), 1e-300)
    t = rng.random(count)
    along = a + t[:, None] * ab + radius * radial
    end = np.where(((direction @ axis) > 0)[:, None], b, a) + radius * direction
    return np.where(on_side[:, None], along, end)


@numba.njit(cache=True)
def _segment_distance(p, a, b):
    ab = b - a
    ab2 = ab @ ab
    u = 0.0 if ab2 == 0.0 else min(max((p - a) @ ab / ab2, 0.0), 1.0)
    d = p - a - u * ab
    return np.sqrt(d @ d)


@numba.njit(cache=True)
def _triangle_distance(p, t0, t1, t2):
    """Distance from ``p`` to the closed triangle: to its plane when the foot falls inside
    it, else to its nearest edge."""
    n = np.cross(t1 - t0, t2 - t0)
    nn = n @ n
    if nn > 0.0:
        h = (p - t0) @ n / nn
        foot = p - h * n
        inside = (
            np.cross(t1 - t0, foot - t0) @ n >= 0.0
            and np.cross(t2 - t1, foot - t1) @ n >= 0.0
            and np.cross(t0 - t2, foot - t2) @ n >= 0.0
        )
        if inside:
            return abs(h) * np.sqrt(nn)
    d01 = _segment_distance(p, t0, t1)
    return min(d01, _segment_distance(p, t1, t2), _segment_distance(p, t2, t0))


@numba.njit(cache=True)
def triangles_distance(points, triangles):
    """Distance ``(n,)`` from each point ``(n, 3)`` to the nearest of ``triangles (T, 3, 3)``
    (m; ``inf`` without triangles), by brute force."""
    out = np.full(points.shape[0], np.inf)
    for i in range(points.shape[0]):
        for t in range(triangles.shape[0]):
            d = _triangle_distance(points[i], triangles[t, 0], triangles[t, 1], triangles[t, 2])
            if d < out[i]:
                out[i] = d
    return out


def surface_distance(points: np.ndarray, surface: LinkSurface) -> np.ndarray:
    """Distance from each point to the link's surface (triangles and balls), m."""
    out = triangles_distance(np.ascontiguousarray(points, dtype=float), surface.triangles)
    for centre, radius in zip(surface.ball_centres, surface.ball_radii):
        out = np.minimum(out, np.abs(np.linalg.norm(points - centre, axis=1) - radius))
    return out


def boundary_samples(fits: Sequence[Fit], count: int, seed: int = 0) -> np.ndarray:
    """Points uniform by area on the union's boundary: each capsule's surface samples
    (``count`` over all, shared by area) that lie in no other capsule, ``(n, 3)`` (m)."""
    rng = np.random.default_rng(seed)
    areas = np.array(
        [2 * math.pi * r * np.linalg.norm(b - a) + 4 * math.pi * r**2 for a, b, r in fits]
    )
    shares = np.maximum((count * areas / areas.sum()).astype(int), 1)
    kept = []
    for i, (fit, n) in enumerate(zip(fits, shares)):
        pts = capsule_surface_samples(fit, int(n), rng)
        others = [f for j, f in enumerate(fits) if j != i]
        if others:
            pts = pts[union_depth(pts, others) > 0]
        kept.append(pts)
    return np.vstack(kept)


@dataclass(frozen=True)
class FitQuality:
    """A link's fit: capsules, convex hull and union volumes (m^3), surface excess (m),
    and the worst coverage of its surface (m; <= 0: every tested point is inside)."""

    capsules: int
    hull_volume: float
    union_volume: float
    max_excess: float
    mean_excess: float
    worst_depth: float

    @property
    def volume_ratio(self) -> float:
        return self.union_volume / self.hull_volume


def coverage_points(surface: LinkSurface, per_triangle: int = 8, seed: int = 0) -> np.ndarray:
    """The surface's vertices and ``per_triangle`` random points on every triangle (m)."""
    rng = np.random.default_rng(seed)
    tris = surface.triangles
    u, v = rng.random((len(tris), per_triangle)), rng.random((len(tris), per_triangle))
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    inner = (
        tris[:, None, 0]
        + u[..., None] * (tris[:, None, 1] - tris[:, None, 0])
        + v[..., None] * (tris[:, None, 2] - tris[:, None, 0])
    )
    return np.vstack([surface.vertices, inner.reshape(-1, 3), surface.ball_centres])


def fit_quality(
    surface: LinkSurface, fits: Sequence[Fit], hull_volume: float, samples: int = 4000
) -> FitQuality:
    """The measures of ``fits`` around ``surface`` (``hull_volume`` of its convex hull)."""
    excess = surface_distance(boundary_samples(fits, samples), surface)
    depth = union_depth(coverage_points(surface), fits)
    if len(surface.ball_radii):
        balls = (
            np.min([capsule_depth(surface.ball_centres, f) for f in fits], axis=0)
            + surface.ball_radii
        )
        depth = np.concatenate([depth, balls])
    return FitQuality(
        capsules=len(fits),
        hull_volume=hull_volume,
        union_volume=union_volume(fits),
        max_excess=float(excess.max()),
        mean_excess=float(excess.mean()),
        worst_depth=float(depth.max()),
    )
