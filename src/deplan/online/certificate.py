"""The safety certificate of the closed loop: a motion clear of every obstacle's reachable set.

**Assumptions.**  Every observed obstacle moves no faster than ``speed`` (m/s,
``[online] max_obstacle_speed``), and every reading's centre lies within ``noise`` (m,
``[online] noise_bound``) of the obstacle's true centre at the reading's time ``t_obs``.
The floor is known and static.  Obstacles translate (their shape and orientation are fixed).

**Reachable set.**  Then the obstacle's true solid at any ``t >= t_obs`` lies inside its
shape at the observed centre grown (Minkowski sum with a ball) by

    g(t) = speed (t - t_obs) + noise                                          (m)

and, for every convex shape, the signed distance of a capsule to the grown shape is the
distance to the shape minus ``g`` (exactly where they are apart; the sign is right where
they meet).  So the **reachable clearance** of a configuration ``q`` at ``t`` is

    f(q, t) = min( min_{j observed} d_j(q, c_obs_j) - g(t),  d_floor(q) )

**Continuous in time.**  Along the B-spline (:mod:`deplan.online.bspline`) segment ``m``
the joint speeds are at most ``V_j = max |C_(i+1),j - C_i,j| / T`` over its four control
points (the convex hull of the velocity's quadratic B-spline), so no capsule point moves
faster than ``sum_j rho_j V_j`` (``rho`` = :meth:`Robot.motion_radius`) and ``f`` is
Lipschitz in ``t`` with ``L_m = sum_j rho_j V_j + speed``.  Between two samples ``a, b``
``h`` apart, ``f >= (f_a + f_b - L_m h) / 2``: the smallest of these over a motion's sample
intervals is a **sound lower bound** of its reachable clearance (:meth:`Certificate.bound`).

**The certificate.**  At tick ``k`` a proposal's *branch* is its first new point
``C_(k+4)`` followed by the brake along ``C_(k+4) - C_(k+3)`` (:func:`branch`): the motion
the arm runs if no later proposal is adopted.  The branch is **certified** when the bound
over its segments from ``t_(k+1)`` until the arm rests keeps ``margin`` (the safety
margin).  Segments at rest (four equal control points) need nothing: a collision with an
arm at rest is the obstacle's doing.  The loop adopts only proposals whose branch is
certified, and otherwise follows the last certified branch, which was clear of the
reachable sets of the reading it was certified on (:mod:`deplan.online.loop`): as long as
the assumptions hold, **the arm never touches an obstacle while it moves**.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from deplan.backends.base import Backend
from deplan.online.bspline import basis, brake_points

#: the sample spacing of the adoption check: ``L_m h`` at most this share of the margin
FINE_SHARE = 0.2
#: the most samples a segment gets in the adoption check
FINE_MOST = 64


def branch(new: np.ndarray, x_prev: np.ndarray, change: np.ndarray) -> np.ndarray:
    """The branch of candidates ``new`` ``(N, M, nq)`` (rad): their first point, then the brake
    along the step from ``x_prev`` (``C_(k+3)``), ``(N, 1 + b, nq)`` (module docstring)."""
    first = new[:, 0]
    tail = brake_points(first, first - x_prev, change)
    return np.concatenate([first[:, None], tail], axis=1)


@dataclass(frozen=True)
class Reach:
    """The reachable sets of one reading: observed centres ``(J, 3)`` (m) at ``t_obs`` (s),
    which obstacles are observed ``(J,)``, the speed bound (m/s) and noise bound (m)."""

    centers: np.ndarray
    t_obs: float
    seen: np.ndarray
    speed: float
    noise: float

    def growth(self, times: np.ndarray) -> np.ndarray:
        """``g(t) = speed (t - t_obs) + noise`` (m) at ``times`` (s, never before ``t_obs``)."""
        return self.speed * np.maximum(np.asarray(times) - self.t_obs, 0.0) + self.noise


class Certificate:
    """Sound lower bounds of candidates' reachable clearance (module docstring) for one
    robot among one backend's obstacles; :meth:`observe` gives each tick's reading."""

    def __init__(self, backend: Backend, speed: float, noise: float, margin: float) -> None:
        self.backend, self.speed, self.noise, self.margin = backend, speed, noise, margin
        self.rho = np.asarray(backend.robot.motion_radius(), dtype=float)
        self.reach: Reach | None = None

    def observe(self, centers: np.ndarray, t_obs: float, seen: np.ndarray) -> None:
        """Take the reading of the obstacles' centres ``(J, 3)`` at ``t_obs``."""
        self.reach = Reach(np.array(centers, dtype=float), float(t_obs), np.array(seen),
                           self.speed, self.noise)  # fmt: skip

    def clearance(self, Q: np.ndarray, times: np.ndarray) -> np.ndarray:
        """The reachable clearance ``f`` (m) of configurations ``Q`` ``(S, N, nq)`` at
        ``times`` ``(S,)``: ``(S, N)``."""
        reach = self.reach
        centers = np.broadcast_to(reach.centers, (len(times), *reach.centers.shape))
        pairs = self.backend.clearances(Q, np.ascontiguousarray(centers))  # (S, N, C, J)
        out = np.full(pairs.shape[:2], np.inf)
        if reach.seen.any():
            seen = pairs[..., reach.seen].min(axis=(2, 3))
            out = seen - reach.growth(times)[:, None]
        if (~reach.seen).any():
            out = np.minimum(out, pairs[..., ~reach.seen].min(axis=(2, 3)))
        return out

    def bound(
        self, prefix: np.ndarray, motion: np.ndarray, t_next: float, period: float,
        samples: int | None = None,
    ) -> np.ndarray:  # fmt: skip
        """The sound lower bound (m) of the reachable clearance of each motion ``(N, M, nq)``
        (the points from ``C_(k+4)``, after the committed ``prefix`` ``C_(k+1) .. C_(k+3)``)
        over its moving segments from ``t_next`` on: ``(N,)``, ``+inf`` when it never moves.

        ``samples`` per segment (``s = 0, 1/n, .., (n - 1)/n``, and the motion's end); None:
        the adoption check's, each
        segment sampled so that ``L_m h <= FINE_SHARE margin`` (at most ``FINE_MOST``)."""
        N, M, nq = motion.shape
        points = np.concatenate([np.broadcast_to(prefix, (N, 3, nq)), motion], axis=1)
        windows = sliding_window_view(points, 4, axis=1)[:, :M]  # (N, M, nq, 4)
        steps = np.abs(np.diff(windows, axis=3)).max(axis=3) / period  # (N, M, nq)
        moving = steps.max(axis=2) > 0.0  # (N, M)
        lipschitz = steps @ self.rho + self.speed  # (N, M)
        if samples is None:
            most = float(lipschitz[moving].max(initial=0.0)) * period
            samples = min(FINE_MOST, max(1, math.ceil(most / (FINE_SHARE * self.margin))))
        s = np.arange(samples) / samples
        Q = np.einsum("nmjk,sk->msnj", windows, basis(s)[0]).reshape(M * samples, N, nq)
        end = np.einsum("njk,k->nj", windows[:, -1], basis(np.ones(1))[0][0])  # (N, nq)
        Q = np.concatenate([Q, end[None]])  # every segment's samples, then the motion's end
        times = t_next + np.arange(M * samples + 1) / samples * period
        f = self.clearance(Q, times)  # (M n + 1, N)
        segment = np.arange(M * samples) // samples
        h = period / samples
        lower = (f[:-1] + f[1:]) / 2.0 - lipschitz.T[segment] * h / 2.0  # (M n, N)
        return np.where(moving.T[segment], lower, np.inf).min(axis=0)
