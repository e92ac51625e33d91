"""Mechanical energy of a planned motion, in joules.

The waypoints say where the arm is at ``t_i = i dt``, not how it moves in
between.  To measure energy the motion needs a smooth time law: deplan fits a
*clamped cubic spline* per joint through the waypoints at their times, with
zero velocity at both ends (the arm starts and stops at rest).  The spline
is C2 (continuous accelerations), so torques are continuous; with two
waypoints it is the rest-to-rest cubic ``q0 + (q1 - q0)(3 s^2 - 2 s^3)``,
``s = t / T``, whose peak speed is ``1.5 |q1 - q0| / T``.

Torques come from RNEA, ``tau = M(q) qdd + C(q, qd) qd + g(q)`` (Pinocchio),
on a fine time grid, and the energy is the work the motors do, counting
braking as spent (no regeneration):

    E = integral of sum_j |tau_j(t) qd_j(t)| dt     (trapezoidal rule)

For a rest-to-rest motion E >= |Delta P| (the potential energy gained), and
for a joint that only speeds up and slows down against its inertia I,
E = 2 * 1/2 I v_max^2.

The same integral over another power -- the electrical power the drives draw
(:meth:`deplan.robot.drive.DriveModel.power`) -- is the electrical energy
(:func:`motion_energy` with ``power``).  Which one a plan is costed with is the energy
model (``[planner.cost] energy``, :func:`energy_model`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
import pinocchio as pin

from deplan.errors import ScenarioError

#: Time samples per waypoint interval for the energy integral.
SAMPLES_PER_STEP = 40
#: ``power(qd, qdd, tau) -> (S,)`` (W) of ``(S, nq)`` samples
Power = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def mechanical_power(qd: np.ndarray, qdd: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """``sum_j |tau_j qd_j|`` (W) at each sample: the motors' work, braking counted as spent."""
    return np.abs(tau * qd).sum(axis=1)


def energy_model(choice: str, drive) -> str:
    """The energy model ``choice`` (``[planner.cost] energy``: auto, electrical, mechanical)
    means for an arm whose drives are
    ``drive`` (a :class:`~deplan.robot.drive.DriveModel` or None): ``electrical`` or
    ``mechanical``.  ``electrical`` without drive parameters is an error."""
    if choice == "auto":
        return "mechanical" if drive is None else "electrical"
    if choice == "electrical" and drive is None:
        raise ScenarioError(
            '[planner.cost] energy = "electrical": the arm has no drive parameters; give '
            '[robot.drive] (see `deplan robots NAME --drive`), or energy = "mechanical"'
        )
    return choice


def power_of(model: str, drive) -> Power:
    """The power function of the energy model ``model`` (``electrical`` or ``mechanical``)."""
    return drive.power if model == "electrical" else mechanical_power


@numba.njit(cache=True)
def _tridiagonal_solve(sub, diag, sup, rhs):
    """Solve a tridiagonal system (Thomas algorithm; the spline's is diagonally dominant)
    for every column of ``rhs``: row i reads ``sub[i] x[i-1] + diag[i] x[i] + sup[i] x[i+1]``."""
    n, k = rhs.shape
    c = np.empty(n)
    d = np.empty((n, k))
    c[0] = sup[0] / diag[0]
    d[0] = rhs[0] / diag[0]
    for i in range(1, n):
        denom = diag[i] - sub[i] * c[i - 1]
        c[i] = sup[i] / denom
        d[i] = (rhs[i] - sub[i] * d[i - 1]) / denom
    x = np.empty((n, k))
    x[n - 1] = d[n - 1]
    for i in range(n - 2, -1, -1):
        x[i] = d[i] - c[i] * x[i + 1]
    return x


class ClampedSpline:
    """Per-joint cubic spline through ``q`` (``(M, nq)``) at times ``t`` (``(M,)``, s),
    with zero velocity at ``t[0]`` and ``t[-1]``.

    Second derivatives ``m_i`` at the knots solve the tridiagonal system
    ``h_{i-1} m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_i m_{i+1} = 6 (d_i - d_{i-1})``
    (``d_i`` the slope of interval i), closed by ``2 h_0 m_0 + h_0 m_1 = 6 d_0``
    and ``h_{n-1} m_{n-1} + 2 h_{n-1} m_n = -6 d_{n-1}`` (zero end slopes).
    """

    def __init__(self, t: np.ndarray, q: np.ndarray) -> None:
        self.t = np.asarray(t, dtype=float)
        self.q = np.atleast_2d(np.asarray(q, dtype=float))
        n = len(self.t) - 1
        if n < 1:
            self.m = np.zeros_like(self.q)
            return
        h = np.diff(self.t)
        slope = np.diff(self.q, axis=0) / h[:, None]
        sub, diag, sup = np.zeros(n + 1), np.zeros(n + 1), np.zeros(n + 1)
        rhs = np.zeros_like(self.q)
        diag[0], sup[0], rhs[0] = 2 * h[0], h[0], 6 * slope[0]
        sub[n], diag[n], rhs[n] = h[n - 1], 2 * h[n - 1], -6 * slope[n - 1]
        sub[1:n], diag[1:n], sup[1:n] = h[:-1], 2 * (h[:-1] + h[1:]), h[1:]
        rhs[1:n] = 6 * (slope[1:] - slope[:-1])
        self.m = _tridiagonal_solve(sub, diag, sup, rhs)

    def __call__(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions, velocities and accelerations at ``times``, each ``(len(times), nq)``."""
        times = np.asarray(times, dtype=float)
        if len(self.t) == 1:
            zeros = np.zeros((len(times), self.q.shape[1]))
            return np.repeat(self.q, len(times), axis=0), zeros, zeros.copy()
        i = np.clip(np.searchsorted(self.t, times, side="right") - 1, 0, len(self.t) - 2)
        h = (self.t[i + 1] - self.t[i])[:, None]
        a = (self.t[i + 1][:, None] - times[:, None]) / h
        b = 1.0 - a
        q0, q1, m0, m1 = self.q[i], self.q[i + 1], self.m[i], self.m[i + 1]
        pos = a * q0 + b * q1 + ((a**3 - a) * m0 + (b**3 - b) * m1) * h**2 / 6
        vel = (q1 - q0) / h - (3 * a**2 - 1) / 6 * h * m0 + (3 * b**2 - 1) / 6 * h * m1
        acc = a * m0 + b * m1
        return pos, vel, acc


@dataclass(frozen=True, eq=False)
class EnergyReport:
    """Energy (J), peak |torque| per joint (N m), peak speed per joint (rad/s) of the time law."""

    energy: float
    peak_torque: np.ndarray
    peak_speed: np.ndarray
    times: np.ndarray
    power: np.ndarray  # the power integrated at each time (W)


def trapezoids(watts: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The trapezoidal rule's pieces ``(w_i + w_(i+1)) / 2 * (t_(i+1) - t_i)`` (J) of power
    samples ``watts`` (W) at times ``t`` (s), ``(S - 1,)``: the one energy integral, summed
    whole (:func:`trapezoid`) or per motion (:func:`deplan.motion.batch.energies`)."""
    return 0.5 * (watts[1:] + watts[:-1]) * np.diff(t)


def trapezoid(watts: np.ndarray, t: np.ndarray) -> float:
    """``integral of P dt`` (J) of power samples ``watts`` (W) at times ``t`` (s), by the
    trapezoidal rule; 0 for fewer than two samples."""
    return float(np.sum(trapezoids(np.asarray(watts, dtype=float), np.asarray(t, dtype=float))))


def sampled_energy(
    t: np.ndarray, qd: np.ndarray, qdd: np.ndarray, tau: np.ndarray, power: Power
) -> EnergyReport:
    """The integral of ``power`` (W) over given samples of a motion (times ``t``, s; joint
    speeds, accelerations and torques ``(S, nq)``), trapezoidal rule: the energy of a motion
    known only by its samples (the closed loop's executed record)."""
    t = np.asarray(t, dtype=float)
    watts = power(qd, qdd, tau)
    energy = trapezoid(watts, t)
    return EnergyReport(energy, np.abs(tau).max(axis=0), np.abs(qd).max(axis=0), t, watts)


def mechanical_energy(
    model: pin.Model,
    t: np.ndarray,
    q: np.ndarray,
    samples_per_step: int = SAMPLES_PER_STEP,
    pool: pin.ModelPool | None = None,
) -> EnergyReport:
    """Work done by the motors along the clamped-spline time law through ``q`` at ``t``."""
    return motion_energy(model, t, q, mechanical_power, samples_per_step, pool)


def motion_energy(
    model: pin.Model,
    t: np.ndarray,
    q: np.ndarray,
    power: Power = mechanical_power,
    samples_per_step: int = SAMPLES_PER_STEP,
    pool: pin.ModelPool | None = None,
) -> EnergyReport:
    """The integral of ``power`` (W) along the clamped-spline time law through ``q`` at
    ``t`` (J, trapezoidal rule on ``samples_per_step`` samples per interval).

    RNEA runs batched in Pinocchio (``rneaInParallel`` on one thread, so results are
    the same on every machine); pass a ``pin.ModelPool(model, 1)`` to reuse one.
    """
    t = np.asarray(t, dtype=float)
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if len(t) < 2:
        zeros = np.zeros(model.nv)
        return EnergyReport(0.0, zeros, zeros.copy(), t.copy(), np.zeros(len(t)))
    grid = np.linspace(t[0], t[-1], (len(t) - 1) * samples_per_step + 1)
    pos, vel, acc = ClampedSpline(t, q)(grid)
    pool = pin.ModelPool(model, 1) if pool is None else pool
    tau = pin.rneaInParallel(
        1, pool, np.asfortranarray(pos.T), np.asfortranarray(vel.T), np.asfortranarray(acc.T)
    ).T
    return sampled_energy(grid, vel, acc, tau, power)
