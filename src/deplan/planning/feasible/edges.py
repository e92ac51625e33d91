"""Compiled, early-exit collision checks of space-time states and straight edges.

A *state* is a configuration ``q`` (rad) at a time ``t`` (s); it is *free* when the
smallest signed clearance of the arm (every checked capsule-obstacle pair, the obstacles at
their centres at ``t`` (:mod:`.course`), and every self pair: the kernel's
:func:`deplan.kernel.distance.min_rows`, bit for bit) is at least ``margin`` (m).

An *edge* from ``(q_a, t_a)`` to ``(q_b, t_b)`` moves the joints along the straight segment
between them on the rest-to-rest cubic ``q(t) = q_a + (q_b - q_a) sigma(u)``,
``sigma(u) = 3 u^2 - 2 u^3``, ``u = (t - t_a) / (t_b - t_a)`` (at rest at both ends, so edges
chain into a motion within the acceleration limits; peak speed ``1.5 |q_b - q_a| / (t_b -
t_a)``); an untimed edge (``t_a = t_b``, a static world) is the segment alone.  Its states are
sampled at ``n`` equal fractions of time, ``n = ceil(travel / resolution)`` with ``travel =
1.5 sum_j |q_b,j - q_a,j| rho_j + v_obs |t_b - t_a|`` (``rho`` the arm's motion radius,
:meth:`deplan.robot.Robot.motion_radius`; ``v_obs`` the fastest obstacle; 1.5 the cubic's
peak speed over its mean): between
two samples no point of the arm moves more than ``resolution`` relative to any obstacle,
so the clearance along the whole edge is at least ``margin - resolution / 2`` when every
sample is free (the rule of :mod:`deplan.collision.path_check`).  The end state is checked
first, then the samples in bisection order (halves, quarters, ...), and the check stops
at the first sample that is not free: a colliding edge usually costs a few samples.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from deplan.kernel.distance import min_rows
from deplan.planning.feasible.course import centers_at


@numba.njit(cache=True, nogil=True)
def _state_clearance(kin, caps, shapes, pairs, course, q, t, Q, X, out) -> float:
    Q[0, :] = q
    centers_at(t, X[0], course[0], course[1], course[2], course[3], course[4])
    min_rows(0, 1, kin, caps, Q, 1, X, shapes, pairs, out)
    return out[0]


@numba.njit(cache=True, nogil=True)
def states_clearance(kin, caps, shapes, pairs, course, Q, T, out) -> None:
    """``out[m]``: the smallest signed clearance (m) of configuration ``Q[m]`` at ``T[m]``."""
    nq, J = Q.shape[1], course[0].shape[0]
    row, X, one = np.empty((1, nq)), np.empty((1, J, 3)), np.empty(1)
    for m in range(Q.shape[0]):
        out[m] = _state_clearance(kin, caps, shapes, pairs, course, Q[m], T[m], row, X, one)


@numba.njit(cache=True, nogil=True)
def samples_needed(qa, qb, ta, tb, rho, speed, resolution) -> int:
    """The sample count ``n`` of the edge (module docstring), at least 1."""
    travel = 0.0
    for j in range(qa.shape[0]):
        travel += abs(qb[j] - qa[j]) * rho[j]
    travel = 1.5 * travel + speed * abs(tb - ta)
    return max(1, int(math.ceil(travel / resolution)))


@numba.njit(cache=True, nogil=True)
def edge_free(kin, caps, shapes, pairs, course, qa, qb, ta, tb, rho, speed, resolution, margin):
    """Whether every sample of the edge ``(qa, ta) -> (qb, tb)`` is free (module docstring);
    the start state is taken as checked.  Returns ``(free, samples checked)``."""
    nq, J = qa.shape[0], course[0].shape[0]
    row, X, one = np.empty((1, nq)), np.empty((1, J, 3)), np.empty(1)
    q = np.empty(nq)
    n = samples_needed(qa, qb, ta, tb, rho, speed, resolution)
    if _state_clearance(kin, caps, shapes, pairs, course, qb, tb, row, X, one) < margin:
        return False, 1
    checked = 1
    stride = 1
    while stride * 2 < n:
        stride *= 2
    first = True
    while stride >= 1:
        i = stride
        while i < n:
            if first or (i // stride) % 2 == 1:
                u = i / n
                s = u * u * (3.0 - 2.0 * u)
                for j in range(nq):
                    q[j] = qa[j] + s * (qb[j] - qa[j])
                t = ta + u * (tb - ta)
                checked += 1
                if _state_clearance(kin, caps, shapes, pairs, course, q, t, row, X, one) < margin:
                    return False, checked
            i += stride
        first = False
        stride //= 2
    return True, checked


@numba.njit(cache=True, nogil=True)
def path_free(kin, caps, shapes, pairs, course, Q, T, rho, speed, resolution, margin):
    """Whether every edge of the polyline ``Q (M, nq)`` at times ``T (M,)`` is free (its first
    state included); ``(free, samples checked)``."""
    nq, J = Q.shape[1], course[0].shape[0]
    row, X, one = np.empty((1, nq)), np.empty((1, J, 3)), np.empty(1)
    if _state_clearance(kin, caps, shapes, pairs, course, Q[0], T[0], row, X, one) < margin:
        return False, 1
    total = 1
    for m in range(1, Q.shape[0]):
        args = (Q[m - 1], Q[m], T[m - 1], T[m], rho, speed, resolution, margin)
        free, used = edge_free(kin, caps, shapes, pairs, course, *args)
        total += used
        if not free:
            return False, total
    return True, total
