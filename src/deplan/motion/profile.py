"""Synchronised rest-to-rest motions: the fastest move within the joint limits, and the
straight joint motion whose time law comes closest to it through a few knots.

Joint j moving ``|d_j|`` (rad) from rest to rest within ``v_j`` (rad/s) and ``a_j``
(rad/s^2) needs at least the trapezoidal time

    t_j = |d_j| / v_j + v_j / a_j      if |d_j| > v_j^2 / a_j   (it cruises at v_j)
    t_j = 2 sqrt(|d_j| / a_j)          otherwise                (a triangle)

and no motion of all the joints takes less than ``max_j t_j``.  The rest-to-rest cubic
peaks at 1.5 times the mean speed and at ``6 |d| / T^2``, 1.5 times the triangle's
acceleration, so a duration near that bound needs a time law shaped like the trapezoid.
The whole-path search's motion is the clamped spline through a few knots equally spaced
in time; :func:`synchronised_knots` gives the straight joint motion to ``end`` whose
knots follow the trapezoid with the acceleration phase (a fraction ``rho`` of the
duration at each end) that keeps the spline's waypoints, as the robot runs them, furthest
inside the velocity and acceleration limits.
"""

from __future__ import annotations

import numpy as np

from deplan.motion.batch import sample_knot_splines, sample_waypoint_splines

#: the acceleration fractions ``rho`` tried (the first pass; then a finer one round the best)
RHO_COARSE = np.linspace(0.02, 0.5, 49)
#: samples per waypoint interval of the peak measurement (the executed motion's grid)
PEAK_SAMPLES = 40


def trapezoid_time(q0: np.ndarray, q1: np.ndarray, velocity, acceleration) -> float:
    """The shortest rest-to-rest duration (s) from ``q0`` to ``q1`` (rad) within the
    velocity (rad/s) and acceleration (rad/s^2) limits: ``max_j t_j`` (module docstring);
    joints with an unknown (inf) limit are bound by the other one only."""
    return float(trapezoid_times(q0, q1, velocity, acceleration))


def trapezoid_times(q0: np.ndarray, q1: np.ndarray, velocity, acceleration) -> np.ndarray:
    """:func:`trapezoid_time` of moves ``q0 -> q1`` batched over the leading axes (joints
    last): ``(...,)`` seconds."""
    d = np.abs(np.asarray(q1, dtype=float) - np.asarray(q0, dtype=float))
    v = np.asarray(velocity, dtype=float)
    a = np.asarray(acceleration, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        corner = v**2 / a  # inf where either limit is unknown: no cruise phase to bound
        cruise = d / v + v / a
        triangle = 2.0 * np.sqrt(d / a)  # 0 where the acceleration is unknown
        t = np.where(d > corner, cruise, np.maximum(triangle, d / v))
    return np.where(d > 0.0, t, 0.0).max(axis=-1, initial=0.0)


def trapezoid_shape(tau: np.ndarray, rho: np.ndarray) -> np.ndarray:
    """The trapezoidal time law from 0 to 1 at normalised times ``tau`` in [0, 1], with an
    acceleration phase of ``rho`` (in (0, 0.5]) of the duration at each end: ``(R, T)`` for
    ``R`` values of ``rho``."""
    tau = np.asarray(tau, dtype=float)[None, :]
    rho = np.asarray(rho, dtype=float)[:, None]
    cruise = 1.0 / (1.0 - rho)  # the cruise speed, per unit duration
    accel = cruise / rho
    rise = 0.5 * accel * tau**2
    fall = 1.0 - 0.5 * accel * (1.0 - tau) ** 2
    middle = 0.5 * accel * rho**2 + cruise * (tau - rho)
    return np.where(tau < rho, rise, np.where(tau > 1.0 - rho, fall, middle))


def ramp_shape(tau: np.ndarray, rho: np.ndarray) -> np.ndarray:
    """The knots ``(R, T)`` (from 0 to 1 at the equally spaced ``tau``) of the clamped spline
    whose acceleration is the trapezoid's at its knots: ``+A`` at the knots before ``rho``,
    ``-A`` after ``1 - rho``, 0 between (the knot nearest a switch in proportion), and
    linear between knots (so the spline ramps where the trapezoid jumps); ``A`` brings it
    from 0 to 1.  It is the spline through these knots, rest at both ends."""
    tau = np.asarray(tau, dtype=float)
    rho = np.asarray(rho, dtype=float)[:, None]
    h = tau[1] - tau[0]
    up = np.clip((rho - tau[None, :]) / h + 0.5, 0.0, 1.0)
    down = np.clip((tau[None, :] - (1.0 - rho)) / h + 0.5, 0.0, 1.0)
    m = up - down  # knot accelerations per unit A, linear between knots
    # integrate the piecewise-linear acceleration exactly: speed, then position, at knots
    speed = np.concatenate([np.zeros((len(m), 1)), np.cumsum(h * (m[:, :-1] + m[:, 1:]) / 2, 1)], 1)
    step = h * speed[:, :-1] + h**2 * (2 * m[:, :-1] + m[:, 1:]) / 6
    position = np.concatenate([np.zeros((len(m), 1)), np.cumsum(step, axis=1)], axis=1)
    return position / position[:, -1:]


def _shape_peaks(shapes: np.ndarray, duration: float, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Peak speed and acceleration (per unit of travel) of the executed motion of each knot
    shape ``(R, K + 2)``: its spline sampled at ``steps`` waypoints over ``duration`` (s),
    and the spline through those waypoints measured on :data:`PEAK_SAMPLES` per step."""
    R = len(shapes)
    dt = duration / steps
    knots = np.ascontiguousarray(shapes[:, :, None])
    waypoints = sample_knot_splines(knots, np.full(R, duration), dt, np.full(R, steps))
    offsets = np.arange(R + 1, dtype=np.int64) * (steps + 1)
    _, vel, acc, _, starts = sample_waypoint_splines(waypoints, offsets, dt, PEAK_SAMPLES)
    speed = np.maximum.reduceat(np.abs(vel[:, 0]), starts[:-1])
    accel = np.maximum.reduceat(np.abs(acc[:, 0]), starts[:-1])
    return speed, accel


def synchronised_knots(
    q0: np.ndarray, end: np.ndarray, vias: int, steps: int, dt: float, robot
) -> np.ndarray:
    """The vias and end ``(vias + 1, nq)`` of the straight joint motion from ``q0`` to ``end``
    (rad) in ``steps`` waypoints ``dt`` (s) apart whose knots follow the trapezoidal time
    law that keeps its executed motion furthest inside ``robot``'s velocity (rad/s) and
    acceleration (rad/s^2) limits (module docstring)."""
    q0, end = np.asarray(q0, dtype=float), np.asarray(end, dtype=float)
    d = np.abs(end - q0)
    duration = steps * dt
    with np.errstate(divide="ignore", invalid="ignore"):
        by_speed = float(np.nan_to_num(d / robot.velocity_limit).max(initial=0.0))
        by_accel = float(np.nan_to_num(d / robot.acceleration_limit).max(initial=0.0))
    tau = np.linspace(0.0, 1.0, vias + 2)
    rho = RHO_COARSE
    for _ in range(2):  # a coarse pass, then a finer one round its best
        shapes = np.vstack([trapezoid_shape(tau, rho), ramp_shape(tau, rho)])
        speed, accel = _shape_peaks(shapes, duration, steps)
        worst = np.maximum(speed * by_speed, accel * by_accel)
        best = int(np.argmin(worst))
        width = rho[1] - rho[0]
        centre = rho[best % len(rho)]
        rho = np.clip(np.linspace(centre - width, centre + width, 41), 1e-3, 0.5)
    shape = shapes[best]
    return q0 + (end - q0) * shape[1:, None]
