"""Distance from a point to the upper half of an ellipse, compiled with numba.

The ellipse is ``x1^2 / a^2 + x2^2 / b^2 = 1`` (``a >= b > 0``, m), its upper half the
points with ``x2 >= 0``.  The points of the ellipse where the distance to ``q`` is
stationary satisfy the Lagrange conditions ``x_i = a_i^2 q_i / (t + a_i^2)`` with ``t`` a
root of

    F(t) = (a q1 / (t + a^2))^2 + (b q2 / (t + b^2))^2 = 1,

(up to four roots: one in ``t > -b^2``, the nearest point; zero or two in
``-a^2 < t < -b^2``, inside the evolute ``(a q1)^(2/3) + (b q2)^(2/3) < c^(2/3)``; one in
``t < -a^2``, the farthest point), with ``c = a^2 - b^2``.  ``F`` is convex on each
interval between its poles, decreasing on ``t > -b^2``, and least on ``(-a^2, -b^2)`` at
``t + b^2 = -c B / (A + B)``, ``A = (a q1)^(2/3)``, ``B = (b |q2|)^(2/3)``.  So each root
of interest is bracketed where ``F`` is monotone and convex and found by Newton's method
from the bracket's side where ``F > 1`` (the iterates rise monotonically to the root), in
the variable (``t + a^2`` or ``t + b^2``) that has no cancellation there.  When ``q1`` or
``q2`` is 0 the stationary points at the poles ``t = -a^2`` / ``t = -b^2`` are added.

Each candidate is put back on the ellipse (``x = (a u1, b u2)``, ``u`` the unit vector
along ``(x1 / a, x2 / b)``) before its distance is taken, so every value returned is the
distance to a true point of the half ellipse: the result never understates the distance
to the arc, and since the distance is stationary at the candidates, an error ``delta`` in
a root moves it by only ``O(delta^2)``.  The arc's ends ``(+-a, 0)`` are not candidates
(the caller has them).
"""

from __future__ import annotations

import numba
import numpy as np

#: Newton iteration cap (far from a root near a pole each step grows the variable by about
#: half; near the root convergence is quadratic, a handful of steps).
NEWTON_STEPS = 100
#: Newton stops at a relative step below this: the point on the ellipse is then exact to
#: about this relative error, the distance (stationary there) to its square.
ROOT_RTOL = 1e-13


@numba.njit(cache=True, inline="always")
def _arc_gap(x1: float, x2: float, q1: float, q2: float, a: float, b: float) -> float:
    """``|q - y|`` (m) for ``y = (a u1, b u2)``, ``u`` the unit vector along
    ``(x1 / a, x2 / b)`` (a point of the ellipse); ``inf`` when ``y`` is on the lower half."""
    u1, u2 = x1 / a, x2 / b
    norm = np.sqrt(u1 * u1 + u2 * u2)
    if not norm > 0.0 or u2 < 0.0:
        return np.inf
    e1, e2 = q1 - a * u1 / norm, q2 - b * u2 / norm
    return np.sqrt(e1 * e1 + e2 * e2)


@numba.njit(cache=True, inline="always")
def _f_and_slope(A: float, B: float, c: float, v: float, mode: int) -> tuple:
    """``(F(v) - 1, F'(v))`` in the variable of ``mode``: 0 -- ``v = t + b^2 > 0``,
    ``F = (A / (v + c))^2 + (B / v)^2``; 1 -- ``v = t + a^2``, ``F = (A / v)^2 +
    (B / (c - v))^2``; 2 -- ``v = -(t + b^2)``, ``F = (A / (c - v))^2 + (B / v)^2``
    (``A = a q1``, ``B = b |q2|``).  ``F`` is convex and decreasing on the brackets used."""
    if mode == 0:
        g, k = A / (v + c), B / v
        return g * g + k * k - 1.0, -2.0 * g * g / (v + c) - 2.0 * k * k / v
    if mode == 1:
        g, k = A / v, B / (c - v)
        return g * g + k * k - 1.0, -2.0 * g * g / v + 2.0 * k * k / (c - v)
    g, k = A / (c - v), B / v
    return g * g + k * k - 1.0, 2.0 * g * g / (c - v) - 2.0 * k * k / v


@numba.njit(cache=True, inline="always")
def _decreasing_root(A: float, B: float, c: float, lo: float, hi: float, mode: int) -> float:
    """The root in ``[lo, hi]`` of ``F(v) = 1`` (``F(lo) >= 1 >= F(hi)``, ``F`` convex and
    decreasing, :func:`_f_and_slope`) by Newton's method from ``lo``: each tangent lies
    below the convex ``F``, so the iterates rise monotonically to the root."""
    v = lo
    for _ in range(NEWTON_STEPS):
        f, slope = _f_and_slope(A, B, c, v, mode)
        if f <= 0.0 or not slope < 0.0:
            break
        step = -f / slope
        if v + step >= hi:
            step = 0.5 * (hi - v)
        v += step
        if step <= ROOT_RTOL * v:
            break
    return v


@numba.njit(cache=True, inline="always")
def _pole_gaps(q1: float, q2: float, a: float, b: float, c: float) -> float:
    """The stationary points at the poles, which exist when ``q1 = 0`` (``t = -a^2``) or
    ``q2 = 0`` (``t = -b^2``), for ``q2 <= 0``; ``inf`` when there is none."""
    best = np.inf
    if q2 == 0.0:
        x1 = a * a * q1 / c
        if x1 <= a:
            best = _arc_gap(x1, b * np.sqrt(max(1.0 - (x1 / a) ** 2, 0.0)), q1, q2, a, b)
    if q1 == 0.0:
        x2 = -b * b * q2 / c
        if x2 <= b:
            best = min(best, _arc_gap(a * np.sqrt(max(1.0 - (x2 / b) ** 2, 0.0)), x2, q1, q2, a, b))
    return best


@numba.njit(cache=True)
def half_ellipse_distance(q1: float, q2: float, a: float, b: float, c: float) -> float:
    """The least distance (m) from ``q = (q1, q2)``, ``q1 >= 0``, to the stationary points
    of the distance on the upper half of the ellipse of semi-axes ``a >= b > 0``;
    ``c = a^2 - b^2`` (passed in, to avoid its cancellation).  ``inf`` when there is none
    (the arc's nearest point is then one of its ends)."""
    A, B = a * q1, b * abs(q2)
    if q2 > 0.0:  # the nearest point, t > -b^2: F >= 1 up to max(B, A - c), F(A + B) <= 1
        s = _decreasing_root(A, B, c, max(B, A - c), A + B, 0)
        return _arc_gap(a * a * q1 / (s + c), b * b * q2 / s, q1, q2, a, b)
    best = np.inf
    if c <= 0.0:
        return best
    best = _pole_gaps(q1, q2, a, b, c)
    a3, b3 = A ** (2.0 / 3.0), B ** (2.0 / 3.0)
    if a3 + b3 > c ** (2.0 / 3.0) or a3 + b3 == 0.0:
        return best  # outside the evolute: no stationary point on (-a^2, -b^2)
    w_star = c * a3 / (a3 + b3)  # t + a^2 at the least F
    v_star = c * b3 / (a3 + b3)  # -(t + b^2) there
    if w_star > 0.0:  # the root with -a^2 < t < t*, in v = t + a^2
        w = _decreasing_root(A, B, c, min(A, w_star), w_star, 1)
        best = min(best, _arc_gap(a * a * q1 / w, b * b * -q2 / (c - w), q1, q2, a, b))
    if v_star > 0.0:  # the root with t* < t < -b^2, in v = -(t + b^2)
        v = _decreasing_root(A, B, c, min(B, v_star), v_star, 2)
        best = min(best, _arc_gap(a * a * q1 / (c - v), b * b * -q2 / v, q1, q2, a, b))
    return best
