"""Signed clearance between a capsule and a solid cylinder, compiled with numba.

Everything is in the cylinder frame: the cylinder is ``x^2 + y^2 <= R^2, |z| <= h``
(radius ``R``, half length ``h``, m), the link's segment ``p(u) = a + u d``, ``u in [0, 1]``,
its radius ``r``.  Whether the segment meets the cylinder is decided exactly: clip it to
the slab ``|z| <= h`` and minimise the quadratic ``x^2 + y^2`` over the clipped range.

Separated: the clearance is ``min_u dist(p(u), cyl) - r``.  ``g(u) = dist(p(u), cyl)^2``
is convex and continuously differentiable, ``g'(u) = 2 d . e(p(u))`` with the excess
``e = p - proj_cyl(p)``.  ``g`` is smooth between the ``u`` where ``p(u)`` crosses a cap
plane or the lateral surface; evaluating ``g'`` there brackets its root on one smooth
piece, on which Newton's method (with the exact ``g''``, safeguarded by bisection) runs
until a step is below ``ROOT_TOL`` in ``u``: the distance is converged to rounding
(``g`` is stationary at the root; on the pieces where ``g'`` is linear one step is exact).

Penetrating: the depth is ``min_{|n| = 1} h_M(n)``, the support function of the Minkowski
difference ``M = cyl - segment``: ``h_M(n) = R |n_xy| + h |n_z| - min(n.a, n.b)``.  Its
minimiser ``n*`` is one of (every candidate's value is an upper bound of the depth, so the
least is the depth):

* ``n* . d != 0``: then locally ``h_M = h_cyl(n) - n.p`` for one end ``p``, whose local
  minima are the axial directions ``+-z`` -- ``h - min(a_z, b_z)``, ``h + max(a_z, b_z)`` --
  and horizontal ones; over every horizontal ``n`` the least value is
  ``R - dist_2d(0, segment_xy)``;
* ``n* . d = 0`` (the segment's side rests on the rim): projecting along ``d`` onto the
  plane spanned by ``e1 = z x d / |z x d|`` and ``e2 = d x e1 / |d|``, the cylinder
  becomes ``K = ellipse(R, R kappa) + segment(0, +-h zeta)`` (``kappa = |d_z| / |d|``,
  ``zeta = |d_xy| / |d|``): two straight edges ``x1 = +-R`` and two half ellipses centred
  at ``(0, +-h zeta)``.  The segment becomes a point ``p`` in ``K`` and the least value on
  that great circle is ``dist(p, boundary K)``: the nearest edge, or a critical point of
  the distance to a half ellipse (the Lagrange conditions ``x_i = a_i^2 q_i / (t + a_i^2)``,
  roots of ``F(t) = sum (a_i q_i / (t + a_i^2))^2 = 1`` found by Newton's method where
  ``F`` is monotone and convex, :mod:`deplan.kernel.ellipse`); a half ellipse is skipped
  when ``max(-q2, |q| - R)`` (a lower bound of its distance) already loses, and one
  flatter than ``FLAT_ELLIPSE`` is its major axis.

So the depth is exact up to those root searches (converged to rounding); each candidate
boundary point is put back on its ellipse before its distance is taken, so an unconverged
search could only overstate the depth, never understate it.  The capsule's depth is the
segment's plus ``r``: the clearance is ``-depth - r``, negative whenever the capsule and
the cylinder overlap.
"""

from __future__ import annotations

import numba
import numpy as np

from deplan.kernel.box_distance import excess, to_local
from deplan.kernel.ellipse import half_ellipse_distance

#: Newton/bisection stop: the last step in ``u`` (dimensionless) below this.
ROOT_TOL = 1e-15
#: Iteration cap of that search (bisection alone halves the bracket 64 times).
MAX_ITERATIONS = 64
#: Half ellipses with minor/major axis below this are treated as their major axis.
FLAT_ELLIPSE = 1e-15


@numba.njit(cache=True, inline="always")
def _slope_curvature(a: tuple, d: tuple, R: float, h: float, u: float) -> tuple:
    """``(g'(u) / 2, g''(u) / 2)`` (m^2) of ``g = dist(a + u d, cyl)^2``: ``d . e`` and
    ``[rho > R] ((1 - R / rho) |d_xy|^2 + R (p_xy . d_xy)^2 / rho^3) + [|p_z| > h] d_z^2``."""
    x, y, z = a[0] + u * d[0], a[1] + u * d[1], a[2] + u * d[2]
    ez = excess(z, h)
    s = d[2] * ez
    c = d[2] * d[2] if ez != 0.0 else 0.0
    rho2 = x * x + y * y
    if rho2 > R * R:
        rho = np.sqrt(rho2)
        f = 1.0 - R / rho
        pd = x * d[0] + y * d[1]
        s += f * pd
        c += f * (d[0] * d[0] + d[1] * d[1]) + R * pd * pd / (rho2 * rho)
    return s, c


@numba.njit(cache=True, inline="always")
def _cylinder_gap(a: tuple, d: tuple, R: float, h: float, u: float) -> float:
    """``dist(a + u d, cyl)`` (m): ``|(max(rho - R, 0), max(|z| - h, 0))|``."""
    x, y, z = a[0] + u * d[0], a[1] + u * d[1], a[2] + u * d[2]
    er = max(np.sqrt(x * x + y * y) - R, 0.0)
    ez = excess(z, h)
    return np.sqrt(er * er + ez * ez)


@numba.njit(cache=True, inline="always")
def _breaks(a: tuple, d: tuple, R: float, h: float) -> tuple:
    """The ``u`` where ``p(u)`` crosses the cap planes ``z = +-h`` or the lateral surface
    ``rho = R`` (where ``g''`` may jump), NaN where there is none."""
    t0 = t1 = t2 = t3 = np.nan
    if d[2] != 0.0:
        t0, t1 = (-h - a[2]) / d[2], (h - a[2]) / d[2]
    m2 = d[0] * d[0] + d[1] * d[1]
    if m2 > 0.0:  # m2 u^2 + 2 k u + c0 = 0, the stable quadratic formula
        k = a[0] * d[0] + a[1] * d[1]
        c0 = a[0] * a[0] + a[1] * a[1] - R * R
        disc = k * k - m2 * c0
        if disc > 0.0:
            q = -(k + np.copysign(np.sqrt(disc), k))
            t2 = q / m2
            if q != 0.0:
                t3 = c0 / q
    return t0, t1, t2, t3


@numba.njit(cache=True)
def segment_cylinder_distance(a: tuple, d: tuple, R: float, h: float) -> float:
    """``min_{u in [0, 1]} dist(a + u d, cyl)`` (m): bracket the root of ``g'`` between
    the ends and the breaks of :func:`_breaks` (``g'`` is nondecreasing), then Newton's
    method safeguarded by bisection on that smooth piece."""
    lo, hi = 0.0, 1.0
    slo, _ = _slope_curvature(a, d, R, h, lo)
    if slo >= 0.0:
        return _cylinder_gap(a, d, R, h, lo)
    shi, _ = _slope_curvature(a, d, R, h, hi)
    if shi <= 0.0:
        return _cylinder_gap(a, d, R, h, hi)
    for t in _breaks(a, d, R, h):
        if lo < t < hi:  # False for NaN
            st, _ = _slope_curvature(a, d, R, h, t)
            if st <= 0.0:
                lo, slo = t, st
            else:
                hi, shi = t, st
    u = lo + (hi - lo) * (-slo / (shi - slo))  # secant start
    for _ in range(MAX_ITERATIONS):
        s, c = _slope_curvature(a, d, R, h, u)
        if s == 0.0:
            break
        if s < 0.0:
            lo = u
        else:
            hi = u
        step = s / c if c > 0.0 else np.inf
        if abs(step) < ROOT_TOL:
            break
        if lo < u - step < hi:
            u -= step
        else:
            u = 0.5 * (lo + hi)
        if hi - lo < ROOT_TOL:
            break
    return _cylinder_gap(a, d, R, h, u)


@numba.njit(cache=True)
def segment_meets_cylinder(a: tuple, d: tuple, R: float, h: float) -> bool:
    """Whether the segment ``a + u d`` (u in [0, 1]) meets the solid cylinder, exactly:
    clip ``u`` to the slab ``|z| <= h``, then minimise the quadratic ``x^2 + y^2`` on it."""
    u0, u1 = 0.0, 1.0
    if d[2] != 0.0:
        t0, t1 = (-h - a[2]) / d[2], (h - a[2]) / d[2]
        u0, u1 = max(u0, min(t0, t1)), min(u1, max(t0, t1))
        if u0 > u1:
            return False
    elif abs(a[2]) > h:
        return False
    m2 = d[0] * d[0] + d[1] * d[1]
    u = u0
    if m2 > 0.0:
        u = min(max(-(a[0] * d[0] + a[1] * d[1]) / m2, u0), u1)
    x, y = a[0] + u * d[0], a[1] + u * d[1]
    return x * x + y * y <= R * R


@numba.njit(cache=True, inline="always")
def _point_segment_2d(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """The distance (m) from ``(px, py)`` to the 2-D segment ``(ax, ay)``-``(bx, by)``."""
    dx, dy = bx - ax, by - ay
    wx, wy = px - ax, py - ay
    m2 = dx * dx + dy * dy
    u = 0.0
    if m2 > 0.0:
        u = min(max((wx * dx + wy * dy) / m2, 0.0), 1.0)
    ex, ey = wx - u * dx, wy - u * dy
    return np.sqrt(ex * ex + ey * ey)


@numba.njit(cache=True)
def _rim_depth(a: tuple, d: tuple, R: float, h: float) -> float:
    """``dist(p, boundary K)`` (m) on the great circle ``n . d = 0`` (module docstring);
    ``inf`` when ``d`` is parallel to the axis (that circle is then horizontal)."""
    m2 = d[0] * d[0] + d[1] * d[1]
    if m2 == 0.0:
        return np.inf
    m = np.sqrt(m2)
    length = np.sqrt(m2 + d[2] * d[2])
    zeta, kappa = m / length, abs(d[2]) / length
    p1 = (-d[1] * a[0] + d[0] * a[1]) / m  # e1 = (-d_y, d_x, 0) / m
    p2 = (-d[2] * (d[0] * a[0] + d[1] * a[1]) / m + m * a[2]) / length  # e2 = d x e1 / |d|
    hz = h * zeta
    er = R - abs(p1)
    ez = max(abs(p2) - hz, 0.0)
    best = np.sqrt(er * er + ez * ez)
    b = R * kappa
    if b <= FLAT_ELLIPSE * R:  # the half ellipses are the segments |x1| <= R
        for q2 in (p2 - hz, -p2 - hz):
            ex = max(abs(p1) - R, 0.0)
            best = min(best, np.sqrt(ex * ex + q2 * q2))
        return best
    c = R * R * zeta * zeta  # a^2 - b^2 without cancellation
    q1 = abs(p1)
    for q2 in (p2 - hz, -p2 - hz):  # each half ellipse seen from its centre, opening up
        if -q2 < best and np.sqrt(q1 * q1 + q2 * q2) - R < best:  # else it cannot be nearer
            best = min(best, half_ellipse_distance(q1, q2, R, b, c))
    return best


@numba.njit(cache=True)
def segment_cylinder_depth(a: tuple, b: tuple, R: float, h: float) -> float:
    """The penetration depth (m) of the segment ``a``-``b`` into the cylinder: the least of
    the axial, horizontal and rim candidates of the module docstring."""
    depth = min(h - min(a[2], b[2]), h + max(a[2], b[2]))
    depth = min(depth, R - _point_segment_2d(0.0, 0.0, a[0], a[1], b[0], b[1]))
    d = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    return min(depth, _rim_depth(a, d, R, h))


@numba.njit(cache=True, inline="always")
def capsule_cylinder_clearance(
    A: tuple, B: tuple, r: float, center: tuple, rot: tuple, dims: tuple
) -> float:
    """Signed clearance (m) of the capsule ``A``-``B`` (radius ``r``) and the cylinder at
    ``center``, axes ``rot`` (9 entries row by row; axis = local z), ``dims = (R, h, 0)``:
    ``distance - r`` when the segment misses the cylinder, ``-depth - r`` when it meets it."""
    a = to_local(A, center, rot)
    b = to_local(B, center, rot)
    d = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    R, h = dims[0], dims[1]
    if segment_meets_cylinder(a, d, R, h):
        return -segment_cylinder_depth(a, b, R, h) - r
    return segment_cylinder_distance(a, d, R, h) - r
