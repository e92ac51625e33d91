"""The time law and its mechanical energy for many motions at once (the whole-path search).

A batch holds C motions of different lengths, concatenated: motion c is the waypoints
``Q[offsets[c]:offsets[c + 1]]`` at ``t_i = i dt``.  Each is timed by the same clamped
cubic spline as :class:`deplan.motion.energy.ClampedSpline` (zero velocity at both ends);
with equally spaced knots its tridiagonal system is ``h A1 m = (6 / h) D q``, solved here
per motion and joint by the Thomas algorithm in one compiled loop.

The energy is the same integral as :func:`deplan.motion.energy.motion_energy`,
``E = integral of P dt`` (trapezoidal rule on ``per_step`` samples per waypoint interval)
of the mechanical power ``sum_j |tau_j qd_j|`` (braking counted as spent) or the drives'
electrical power, with the torques of every sample of every motion computed by one
batched RNEA call.
"""

from __future__ import annotations

from collections.abc import Callable

import numba
import numpy as np

from deplan.motion.energy import Power, mechanical_power, trapezoids


@numba.njit(cache=True)
def _uniform_second_derivatives(q: np.ndarray, h: float) -> np.ndarray:
    """Knot second derivatives ``(n + 1, nq)`` of the clamped spline through ``q`` with
    knot spacing ``h`` (s)."""
    n = q.shape[0] - 1
    nq = q.shape[1]
    m = np.zeros((n + 1, nq))
    if n < 1:
        return m
    c = np.empty(n + 1)
    d = np.empty(n + 1)
    for j in range(nq):
        for i in range(n + 1):  # forward sweep of the Thomas algorithm
            if i == 0:
                diag, sup, rhs = 2.0 * h, h, 6.0 * (q[1, j] - q[0, j]) / h
                c[0] = sup / diag
                d[0] = rhs / diag
                continue
            if i == n:
                sub, diag, sup, rhs = h, 2.0 * h, 0.0, -6.0 * (q[n, j] - q[n - 1, j]) / h
            else:
                sub, diag, sup = h, 4.0 * h, h
                rhs = 6.0 * (q[i + 1, j] - 2.0 * q[i, j] + q[i - 1, j]) / h
            denom = diag - sub * c[i - 1]
            c[i] = sup / denom
            d[i] = (rhs - sub * d[i - 1]) / denom
        m[n, j] = d[n]
        for i in range(n - 1, -1, -1):
            m[i, j] = d[i] - c[i] * m[i + 1, j]
    return m


@numba.njit(cache=True)
def _spline_at(q, m, h, times, pos, vel, acc, row):
    """Positions, velocities, accelerations of the spline (knots ``q``, second derivatives
    ``m``, spacing ``h``) at ``times``, written from ``row`` on."""
    n = q.shape[0] - 1
    for k in range(times.shape[0]):
        t = times[k]
        i = min(max(int(np.floor(t / h)), 0), n - 1)
        a = ((i + 1) * h - t) / h
        b = 1.0 - a
        for j in range(q.shape[1]):
            q0, q1, m0, m1 = q[i, j], q[i + 1, j], m[i, j], m[i + 1, j]
            pos[row + k, j] = a * q0 + b * q1 + ((a**3 - a) * m0 + (b**3 - b) * m1) * h * h / 6
            vel[row + k, j] = (
                (q1 - q0) / h - (3 * a * a - 1) / 6 * h * m0 + (3 * b * b - 1) / 6 * h * m1
            )
            acc[row + k, j] = a * m0 + b * m1


@numba.njit(cache=True)
def sample_knot_splines(knots, durations, step, counts):
    """Each motion's spline through its K knots (``knots`` ``(C, K, nq)``, equally spaced
    over ``durations[c]``) sampled at ``0, step, ..., counts[c] * step``: the waypoints,
    concatenated ``(sum(counts + 1), nq)``."""
    C, K, nq = knots.shape
    total = 0
    for c in range(C):
        total += counts[c] + 1
    pos = np.empty((total, nq))
    vel = np.empty((total, nq))
    acc = np.empty((total, nq))
    row = 0
    for c in range(C):
        h = durations[c] / (K - 1)
        m = _uniform_second_derivatives(knots[c], h)
        times = np.arange(counts[c] + 1) * step
        _spline_at(knots[c], m, h, times, pos, vel, acc, row)
        row += counts[c] + 1
    return pos


@numba.njit(cache=True)
def sample_waypoint_splines(Q, offsets, dt, per_step):
    """The time law through each motion's waypoints (``Q[offsets[c]:offsets[c+1]]`` at
    ``i dt``) on ``per_step`` samples per interval: positions, velocities, accelerations
    and sample times, concatenated, and the sample offsets of each motion."""
    C = offsets.shape[0] - 1
    nq = Q.shape[1]
    starts = np.zeros(C + 1, dtype=np.int64)
    for c in range(C):
        n = offsets[c + 1] - offsets[c] - 1
        starts[c + 1] = starts[c] + (n * per_step + 1 if n > 0 else 1)
    total = starts[C]
    pos = np.empty((total, nq))
    vel = np.zeros((total, nq))
    acc = np.zeros((total, nq))
    times = np.zeros(total)
    for c in range(C):
        q = Q[offsets[c] : offsets[c + 1]]
        n = q.shape[0] - 1
        if n < 1:
            pos[starts[c]] = q[0]
            continue
        samples = n * per_step + 1
        local = np.empty(samples)
        for k in range(samples):
            local[k] = n * dt * k / (samples - 1)
        m = _uniform_second_derivatives(q, dt)
        _spline_at(q, m, dt, local, pos, vel, acc, starts[c])
        times[starts[c] : starts[c + 1]] = local
    return pos, vel, acc, times, starts


def energies(
    rnea: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    Q: np.ndarray,
    offsets: np.ndarray,
    dt: float,
    per_step: int,
    power: Power = mechanical_power,
) -> np.ndarray:
    """Energy (J) of each motion of the batch, ``(C,)``: the integral of ``power`` (default
    the mechanical ``sum_j |tau_j qd_j|``); ``rnea(q, qd, qdd)`` gives the joint torques
    (N m) of a batch of states."""
    return energies_and_peaks(rnea, Q, offsets, dt, per_step, power=power)[0]


def energies_and_peaks(
    rnea: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    Q: np.ndarray,
    offsets: np.ndarray,
    dt: float,
    per_step: int,
    limits: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    power: Power = mechanical_power,
) -> tuple[np.ndarray, np.ndarray | None]:
    """:func:`energies`, and with ``limits = (v_max, a_max, effort)`` (inf: unknown) each
    motion's peak fraction of each limit over its samples, ``(C, 3)``: ``max |qd| / v_max``,
    ``max |qdd| / a_max``, ``max |tau| / effort`` (0 where every limit is unknown)."""
    offsets = np.asarray(offsets, dtype=np.int64)
    pos, vel, acc, times, starts = sample_waypoint_splines(
        np.ascontiguousarray(Q, dtype=float), offsets, float(dt), int(per_step)
    )
    tau = rnea(pos, vel, acc)
    watts = power(vel, acc, tau)
    pieces = trapezoids(watts, times)
    ends = starts[1:] - 1  # the last sample of each motion
    # the trapezoids of motion c are pieces[starts[c] : ends[c]] (none between motions)
    cumulative = np.concatenate([[0.0], np.cumsum(pieces)])
    energy = cumulative[ends] - cumulative[starts[:-1]]
    if limits is None:
        return energy, None
    columns = []
    for values, limit in zip((vel, acc, tau), limits):
        ratio = np.abs(values) / np.asarray(limit, dtype=float)  # inf limit: 0
        columns.append(np.maximum.reduceat(ratio.max(axis=1), starts[:-1]))
    return energy, np.stack(columns, axis=1)
