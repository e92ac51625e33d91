"""Fit a capsule around a link's collision (or visual) geometry.

A link's shapes are turned into *balls*: points with a radius that every
point of the shape lies within the union of (mesh vertices and box corners
are balls of radius 0; a sphere is one ball; a capsule two; a cylinder's rims
are the corners of circumscribed 64-gons, so their convex hull contains the
cylinder).  The capsule, being convex, then contains the shape whenever it
contains every ball.

The capsule's axis is the balls' principal axis (largest singular vector of
the centred centres), through the centre of the smallest circle enclosing
the centres projected on the plane normal to it.  Along that axis, for a
radius R every ball (axial t_i, radial rho_i, radius b_i) is inside the
capsule with segment [s0, s1] iff ``s0 - h_i <= t_i <= s1 + h_i`` with
``h_i = sqrt((R - b_i)^2 - rho_i^2)``, so the tightest segment is
``s0 = min(t_i + h_i)``, ``s1 = max(t_i - h_i)`` (a sphere when s1 < s0), and
R is chosen to minimise the capsule's volume ``pi R^2 |s1 - s0| + 4/3 pi R^3``.
"""

from __future__ import annotations

import math

import coal
import numba
import numpy as np

#: Sides of the polygon circumscribing a cylinder's rim.
RIM_SIDES = 64


def shape_balls(shape: coal.CollisionGeometry) -> tuple[np.ndarray, np.ndarray]:
    """Balls ``(centres (n, 3), radii (n,))`` in the shape's frame covering ``shape``."""
    if isinstance(shape, coal.Sphere):
        return np.zeros((1, 3)), np.array([shape.radius])
    if isinstance(shape, coal.Capsule):
        half = shape.halfLength
        return np.array([[0.0, 0.0, -half], [0.0, 0.0, half]]), np.full(2, shape.radius)
    if isinstance(shape, coal.Box):
        corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
        return corners * np.asarray(shape.halfSide), np.zeros(8)
    if isinstance(shape, coal.Cylinder):
        angle = 2 * np.pi * np.arange(RIM_SIDES) / RIM_SIDES
        rim = shape.radius / math.cos(math.pi / RIM_SIDES)
        ring = np.stack([rim * np.cos(angle), rim * np.sin(angle)], axis=1)
        top = np.hstack([ring, np.full((RIM_SIDES, 1), shape.halfLength)])
        bottom = np.hstack([ring, np.full((RIM_SIDES, 1), -shape.halfLength)])
        return np.vstack([top, bottom]), np.zeros(2 * RIM_SIDES)
    if hasattr(shape, "vertices"):
        vertices = np.asarray(shape.vertices(), dtype=float)
        return vertices, np.zeros(len(vertices))
    raise ValueError(f"cannot fit a capsule to {type(shape).__name__} geometry")


@numba.njit(cache=True)
def _monotone_chain(pts):
    """Hull vertices of lexicographically sorted 2-D points, counter-clockwise."""
    n = pts.shape[0]
    hull = np.empty((2 * n, 2))
    k = 0
    for sweep in range(2):
        start = k
        for idx in range(n):
            i = idx if sweep == 0 else n - 1 - idx
            px, py = pts[i, 0], pts[i, 1]
            while k >= start + 2:
                ax, ay = hull[k - 2, 0], hull[k - 2, 1]
                bx, by = hull[k - 1, 0], hull[k - 1, 1]
                if (bx - ax) * (py - ay) - (by - ay) * (px - ax) > 0:
                    break
                k -= 1
            hull[k, 0], hull[k, 1] = px, py
            k += 1
        k -= 1  # the last point of each half starts the other
    return hull[:k].copy()


def convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """Vertices of the convex hull of 2-D ``points`` (Andrew's monotone chain), ``(h, 2)``.

    The smallest enclosing circle of a point set is that of its hull, which
    is usually a few dozen of a mesh's thousands of vertices.
    """
    pts = np.unique(points, axis=0)  # sorted by x, then y
    if len(pts) <= 2:
        return pts
    return _monotone_chain(pts)


@numba.njit(cache=True)
def _segment_bounds(t, rho, radii, radius):
    """``(s0, s1)``: the tightest segment along the axis for a capsule of ``radius``."""
    s0, s1 = np.inf, -np.inf
    for i in range(t.shape[0]):
        reach = radius - radii[i]
        h = np.sqrt(max(reach * reach - rho[i] * rho[i], 0.0))
        s0 = min(s0, t[i] + h)
        s1 = max(s1, t[i] - h)
    return s0, s1


def min_enclosing_circle(points: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """Smallest circle containing 2-D ``points`` (Welzl's algorithm); ``(centre, radius)``."""
    pts = points[rng.permutation(len(points))]

    def circle2(a, b):
        c = (a + b) / 2
        return c, float(np.linalg.norm(a - c))

    def circle3(a, b, c):
        d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
        if abs(d) < 1e-18:  # collinear: the widest pair
            pairs = [circle2(a, b), circle2(a, c), circle2(b, c)]
            return max(pairs, key=lambda p: p[1])
        a2, b2, c2 = a @ a, b @ b, c @ c
        ux = (a2 * (b[1] - c[1]) + b2 * (c[1] - a[1]) + c2 * (a[1] - b[1])) / d
        uy = (a2 * (c[0] - b[0]) + b2 * (a[0] - c[0]) + c2 * (b[0] - a[0])) / d
        centre = np.array([ux, uy])
        return centre, float(np.linalg.norm(a - centre))

    def inside(c, r, p):
        return np.linalg.norm(p - c) <= r * (1 + 1e-12) + 1e-15

    centre, radius = pts[0].copy(), 0.0
    for i in range(1, len(pts)):
        if inside(centre, radius, pts[i]):
            continue
        centre, radius = pts[i].copy(), 0.0
        for j in range(i):
            if inside(centre, radius, pts[j]):
                continue
            centre, radius = circle2(pts[i], pts[j])
            for k in range(j):
                if not inside(centre, radius, pts[k]):
                    centre, radius = circle3(pts[i], pts[j], pts[k])
    return centre, radius


def principal_frame(centres: np.ndarray) -> tuple[np.ndarray, ...]:
    """``(mean, axis, e1, e2)`` of points ``centres (n, 3)``: their mean, their principal
    axis (the largest singular vector of the centred points; z for a single point) and two
    unit vectors completing it to an orthonormal frame."""
    mean = centres.mean(axis=0)
    offsets = centres - mean
    if len(centres) > 1 and np.abs(offsets).max() > 0:
        axis = np.linalg.svd(offsets, full_matrices=False)[2][0]
    else:
        axis = np.array([0.0, 0.0, 1.0])
    helper = np.eye(3)[np.argmin(np.abs(axis))]
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    return mean, axis, e1, np.cross(axis, e1)


def fit_capsule(
    centres: np.ndarray, radii: np.ndarray, samples: int = 64
) -> tuple[np.ndarray, np.ndarray, float]:
    """The capsule ``(a, b, radius)`` around balls at ``centres`` ``(n, 3)`` of ``radii``."""
    centres = np.asarray(centres, dtype=float)
    radii = np.asarray(radii, dtype=float)
    mean, axis, e1, e2 = principal_frame(centres)
    planar = np.stack([(centres - mean) @ e1, (centres - mean) @ e2], axis=1)
    centre2, _ = min_enclosing_circle(convex_hull_2d(planar), np.random.default_rng(0))
    origin = mean + centre2[0] * e1 + centre2[1] * e2
    rel = centres - origin
    t = rel @ axis
    rho = np.linalg.norm(rel - t[:, None] * axis, axis=1)
    r_min = float((rho + radii).max())
    span = float((t + radii).max() - (t - radii).min())

    def volume(radius: float) -> float:
        s0, s1 = _segment_bounds(t, rho, radii, radius)
        return math.pi * radius**2 * max(s1 - s0, 0.0) + 4.0 / 3.0 * math.pi * radius**3

    # A coarse scan of R in [r_min, r_min + span / 2] (at the top the capsule is a sphere),
    # then golden-section refinement around the best sample.
    grid = np.linspace(r_min, r_min + span / 2, samples)
    k = int(np.argmin([volume(r) for r in grid]))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, samples - 1)]
    golden = (math.sqrt(5) - 1) / 2
    for _ in range(60):
        x1, x2 = hi - golden * (hi - lo), lo + golden * (hi - lo)
        if volume(x1) <= volume(x2):
            hi = x2
        else:
            lo = x1
    best = min((lo, hi, grid[k]), key=volume)
    s0, s1 = _segment_bounds(t, rho, radii, best)
    if s1 < s0:  # a sphere: any point of [s1, s0] is within reach of every ball
        s0 = s1 = (s0 + s1) / 2
    return origin + s0 * axis, origin + s1 * axis, best


def capsule_excess(
    a: np.ndarray, b: np.ndarray, radius: float, centres: np.ndarray, radii: np.ndarray
) -> np.ndarray:
    """``dist(centre_i, [a, b]) + radii_i - radius`` per ball: <= 0 when the ball is inside."""
    ab = b - a
    ab2 = float(ab @ ab)
    u = np.zeros(len(centres)) if ab2 == 0 else np.clip((centres - a) @ ab / ab2, 0.0, 1.0)
    closest = a + u[:, None] * ab
    return np.linalg.norm(centres - closest, axis=1) + radii - radius
