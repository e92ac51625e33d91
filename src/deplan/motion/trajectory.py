"""The executed motion: the time law the robot runs, retimed to its limits and sampled.

The motion is the clamped cubic spline through the waypoints
(:class:`~deplan.motion.energy.ClampedSpline`, zero velocity at both ends) with
waypoint i at ``t_i = i dt s``.  Slowing a motion down uniformly by ``s`` divides
velocities by ``s`` and accelerations by ``s^2``, and RNEA torques become

    tau_s = g(q) + (tau_1 - g(q)) / s^2

(``M qdd`` and ``C(q, qd) qd`` both scale by ``1 / s^2``).  The time scale is the smallest
``s >= 1`` that keeps, on a fine grid (:data:`GRID_PER_STEP` samples per waypoint
interval), ``|qd| <= v_max`` (``s_v = max |qd_1| / v_max``), ``|qdd| <= a_max``
(``s_a = sqrt(max |qdd_1| / a_max)``) and ``|tau| <= effort`` (solved from the formula
above, gravity included).  Where gravity alone breaks an effort limit no ``s`` helps:
:func:`time_scale` says so.  The scale is then raised by :data:`GROWTH` until the
samples at ``rate_hz`` are within every limit too.  Unknown limits (``inf``) are not
checked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from deplan.motion.energy import ClampedSpline

DEFAULT_RATE_HZ = 125.0
GRID_PER_STEP = 40
GROWTH = 1.005
LIMIT_NAMES = ("velocity", "acceleration", "effort")
#: bisection steps of :func:`shortest_duration` (a 2^-30 bracket of the time scale)
BISECTIONS = 30


class LimitError(ValueError):
    """No time scale brings the motion within its limits (gravity alone exceeds an effort)."""


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Samples of the executed motion at ``rate_hz`` (the end time included): ``t`` (s),
    ``q`` (rad), ``qd`` (rad/s), ``qdd`` (rad/s^2), ``tau`` (N m, RNEA, gravity included);
    ``time_scale`` is ``s`` (waypoint i at ``i dt s``)."""

    rate_hz: float
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    time_scale: float = 1.0

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def peak_fractions(self, velocity, acceleration, effort) -> dict[str, float]:
        """``max |qd| / v_max``, ``max |qdd| / a_max``, ``max |tau| / effort`` over every
        sample and joint; NaN where every joint's limit is unknown (inf)."""
        return {
            name: peak_fraction(values, limit)
            for name, values, limit in zip(
                LIMIT_NAMES, (self.qd, self.qdd, self.tau), (velocity, acceleration, effort)
            )
        }

    def as_dict(self) -> dict:
        return {
            "rate_hz": self.rate_hz,
            "time_scale": self.time_scale,
            "t": self.t.tolist(),
            "q": self.q.tolist(),
            "qd": self.qd.tolist(),
            "qdd": self.qdd.tolist(),
            "tau": self.tau.tolist(),
        }


def peak_fraction(values: np.ndarray, limit: np.ndarray) -> float:
    """``max |values| / limit`` over the joints whose limit is known (finite); NaN if none."""
    limit = np.asarray(limit, dtype=float)
    known = np.isfinite(limit)
    if not known.any() or len(values) == 0:
        return math.nan
    return float((np.abs(values[:, known]) / limit[known]).max())


def rnea(model: pin.Model, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """Joint torques ``(N, nq)`` (N m) of ``N`` states, batched on one thread."""
    pool = pin.ModelPool(model, 1)
    tau = pin.rneaInParallel(
        1, pool, np.asfortranarray(q.T), np.asfortranarray(qd.T), np.asfortranarray(qdd.T)
    )
    return np.asarray(tau).T.reshape(len(q), model.nv)


def _effort_scale(tau: np.ndarray, gravity: np.ndarray, effort: np.ndarray) -> float:
    """The smallest ``s >= 1`` with ``|g + (tau - g) / s^2| <= effort`` at every sample."""
    known = np.isfinite(effort)
    if not known.any():
        return 1.0
    g, d, e = gravity[:, known], (tau - gravity)[:, known], effort[known]
    heavy = np.abs(g) > e
    if heavy.any():
        k, j = map(int, np.argwhere(heavy)[0])
        joint = int(np.flatnonzero(known)[j])
        raise LimitError(
            f"gravity alone needs {abs(g[k, j]):.2f} N m at joint {joint + 1} "
            f"(effort limit {e[j]:.2f} N m): no slower motion holds the arm"
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = np.where(d > 0, (e - g) / d, np.where(d < 0, (e + g) / -d, np.inf))
    u = float(np.min(bound, initial=np.inf))  # largest admissible 1 / s^2
    if u <= 0.0:
        raise LimitError("gravity alone reaches an effort limit: no slower motion keeps within it")
    return max(1.0, 1.0 / math.sqrt(u)) if math.isfinite(u) else 1.0


def time_scale(model, t: np.ndarray, q: np.ndarray, velocity, acceleration, effort) -> float:
    """The smallest uniform time scale ``s >= 1`` on the fine grid (module docstring) for
    waypoints ``q`` at times ``t`` (unscaled); raises :class:`LimitError`."""
    if len(q) < 2:
        return 1.0
    grid = np.linspace(t[0], t[-1], (len(t) - 1) * GRID_PER_STEP + 1)
    pos, vel, acc = ClampedSpline(t, q)(grid)
    s_v = _ratio(np.abs(vel).max(axis=0), velocity)
    s_a = math.sqrt(_ratio(np.abs(acc).max(axis=0), acceleration))
    tau = rnea(model, pos, vel, acc)
    gravity = rnea(model, pos, np.zeros_like(vel), np.zeros_like(acc))
    return max(1.0, s_v, s_a, _effort_scale(tau, gravity, np.asarray(effort, dtype=float)))


def _ratio(peak: np.ndarray, limit) -> float:
    limit = np.asarray(limit, dtype=float)
    known = np.isfinite(limit)
    return float((peak[known] / limit[known]).max(initial=0.0))


def sample(model, t: np.ndarray, q: np.ndarray, scale: float, rate_hz: float) -> Trajectory:
    """The spline through ``q`` at times ``t * scale``, sampled at ``rate_hz`` (end included)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    knots = np.asarray(t, dtype=float) * scale
    end = float(knots[-1])
    count = int(math.floor(end * rate_hz + 1e-9)) + 1
    times = np.arange(count) / rate_hz
    if end - times[-1] > 1e-9:
        times = np.append(times, end)
    pos, vel, acc = ClampedSpline(knots, q)(times)
    vel[[0, -1]] = 0.0  # zero by construction (clamped ends); drop the rounding
    return Trajectory(rate_hz, times, pos, vel, acc, rnea(model, pos, vel, acc), scale)


def executed_motion(
    robot, q: np.ndarray, dt: float, rate_hz: float = DEFAULT_RATE_HZ, scale: float | None = None
) -> Trajectory:
    """The motion ``robot`` runs through waypoints ``q`` (nominally ``dt`` apart): retimed to
    its limits (``scale`` None: :func:`time_scale`, then raised by :data:`GROWTH` until the
    samples are within every limit) and sampled at ``rate_hz``.  A given ``scale`` is used
    as it is.  Raises :class:`LimitError` where no scale helps."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    t = np.arange(len(q)) * dt
    limits = (robot.velocity_limit, robot.acceleration_limit, robot.effort_limit)
    if scale is not None:
        return sample(robot.model, t, q, scale, rate_hz)
    scale = time_scale(robot.model, t, q, *limits)
    for _ in range(400):
        trajectory = sample(robot.model, t, q, scale, rate_hz)
        fractions = trajectory.peak_fractions(*limits).values()
        if all(not f > 1.0 for f in fractions):
            return trajectory
        scale *= GROWTH
    raise LimitError(f"no time scale up to {scale:.2f} keeps the samples within the limits")


def within_limits(robot, trajectory: Trajectory) -> bool:
    """Whether every sample of ``trajectory`` keeps within ``robot``'s limits."""
    limits = (robot.velocity_limit, robot.acceleration_limit, robot.effort_limit)
    return all(not f > 1.0 for f in trajectory.peak_fractions(*limits).values())


def shortest_duration(robot, Q: np.ndarray, dt: float, low: float, high: float) -> float:
    """The shortest duration (s) of waypoints ``Q`` (``dt`` apart), retimed uniformly, whose
    samples keep within the limits: bisected between a scale ``low`` that breaks them and
    one ``high`` that keeps within them."""
    for _ in range(BISECTIONS):
        middle = 0.5 * (low + high)
        if within_limits(robot, executed_motion(robot, Q, dt, scale=middle)):
            high = middle
        else:
            low = middle
    return high * (len(Q) - 1) * dt


def rounded_up(seconds: float, other: float) -> str:
    """``seconds`` rounded up to milliseconds, with more decimals where that would not tell
    it from ``other`` (a duration it exceeds): a refusal never quotes the duration it
    refused as the shortest."""
    for decimals in range(3, 13):
        factor = 10.0**decimals
        up = math.ceil(seconds * factor - 1e-6) / factor
        if round(up, decimals) != round(other, decimals) or decimals == 12:
            return f"{up:.{decimals}f}"
    return f"{seconds!r}"
