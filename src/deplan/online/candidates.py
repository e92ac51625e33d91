"""Candidate motions of one tick, batched: where they go, how close they pass, what they cost.

At tick ``k`` the control points up to ``C_(k+3)`` are committed (segment ``k``, now being
executed, uses ``C_k .. C_(k+3)``).  A candidate gives the points from ``C_(k+4)`` on, ending
at rest (:mod:`deplan.online.bspline`); its motion starts at ``t_(k+1)`` with segment
``k + 1`` (``C_(k+1) .. C_(k+4)``).  Each of its segments is sampled at ``s = 1/S, 2/S,
.., 1`` (``S = samples_per_tick``) and measured against the *predicted* obstacles at the
same times: the clearance of a candidate is the smallest over its samples, every
obstacle pair and self pair (the backend's ``min_clearance``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from deplan.backends.base import Backend
from deplan.online.bspline import basis
from deplan.online.certificate import Certificate, branch


@dataclass(frozen=True, eq=False)
class TickProblem:
    """What a planner is given at tick ``k``: the committed ``prefix`` ``C_(k+1) .. C_(k+3)``
    ``(3, nq)``, the time ``t_next`` (s) at which a new motion would start (``t_(k+1)``), the
    tick ``period`` (s), the largest step change a tick (``change``, rad), the predicted
    obstacle centres (``predict(times) -> (S, J, 3)``), the backend, and
    ``samples`` per tick; the loop's safety ``certificate`` (None: off)."""

    backend: Backend
    prefix: np.ndarray
    t_next: float
    period: float
    change: np.ndarray
    predict: object
    samples: int
    certificate: Certificate | None = None

    def windows(self, new: np.ndarray) -> np.ndarray:
        """The four control points of each segment of candidates ``new`` ``(N, M, nq)``:
        ``(N, M, nq, 4)``, segment ``m`` starting at ``t_next + m T``."""
        N, M, nq = new.shape
        points = np.concatenate([np.broadcast_to(self.prefix, (N, 3, nq)), new], axis=1)
        return sliding_window_view(points, 4, axis=1)[:, :M]

    def sample(self, new: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sample times ``(M S,)`` (s) and configurations ``(M S, N, nq)`` of candidates whose
        new points are ``new`` ``(N, M, nq)`` (M segments)."""
        N, M, nq = new.shape
        s = np.arange(1, self.samples + 1) / self.samples
        b = basis(s)[0]  # (S, 4)
        Q = np.einsum("nmjk,sk->msnj", self.windows(new), b).reshape(M * len(s), N, nq)
        times = self.t_next + (np.arange(M)[:, None] + s[None, :]).reshape(-1) * self.period
        return times, Q

    def states(self, new: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, ...]:
        """``q`` (rad), ``qd`` (rad/s) and ``qdd`` (rad/s^2) of candidates ``new`` ``(N, M,
        nq)`` at fractions ``s`` of every segment, each ``(M len(s), N, nq)``."""
        N, M, nq = new.shape
        windows = self.windows(new)
        T = self.period
        out = []
        for weights, scale in zip(basis(s), (1.0, 1.0 / T, 1.0 / T**2)):
            values = np.einsum("nmjk,sk->msnj", windows, weights) * scale
            out.append(values.reshape(M * len(s), N, nq))
        return tuple(out)

    def clearance(self, new: np.ndarray) -> np.ndarray:
        """The smallest predicted clearance (m) along each candidate's motion, ``(N,)``."""
        times, Q = self.sample(new)
        centers = self.predict(times)
        return self.backend.min_clearance(Q, centers).min(axis=0)

    def held_clearance(self, new: np.ndarray, hold: float) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`clearance`, and the smallest predicted clearance (m) of the motion and of its
        rest (its last point) held ``hold`` seconds more (one sample a tick), from one batch:
        2 x ``(N,)``."""
        times, Q = self.sample(new)
        ticks = math.ceil(hold / self.period - 1e-9)
        end = self.t_next + (new.shape[1] + 2) * self.period  # at rest from here
        times = np.append(times, end + np.arange(ticks) * self.period)
        rest = np.broadcast_to(new[:, -1], (ticks, *new[:, -1].shape))
        c = self.backend.min_clearance(np.concatenate([Q, rest]), self.predict(times))
        moving = c[: len(c) - ticks].min(axis=0)
        return moving, np.minimum(moving, c[len(c) - ticks :].min(axis=0, initial=np.inf))

    def certified(self, new: np.ndarray, fine: bool = False, whole: bool = False) -> np.ndarray:
        """A sound lower bound (m) of the reachable clearance of each candidate's branch (its
        first point, then the brake: :mod:`deplan.online.certificate`), or of the whole
        candidate when ``whole``; sampled ``samples`` times a tick, or as the adoption check
        samples when ``fine``; ``(N,)``, ``+inf`` without a certificate."""
        if self.certificate is None:
            return np.full(len(new), np.inf)
        motion = new if whole else branch(new, self.prefix[-1], self.change)
        samples = None if fine else self.samples
        return self.certificate.bound(self.prefix, motion, self.t_next, self.period, samples)

    def limit_excess(self, new: np.ndarray) -> np.ndarray:
        """How far (rad) each candidate's points leave the joint limits, ``(N,)`` (0: within;
        the motion then stays within them, by the convex hull)."""
        robot = self.backend.robot
        over = np.maximum(new - robot.upper, 0.0) + np.maximum(robot.lower - new, 0.0)
        return over.max(axis=(1, 2))
