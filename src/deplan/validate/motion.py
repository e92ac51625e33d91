"""The validator's check of a plan's executed motion (its ``trajectory`` block).

Like :mod:`deplan.validate` it uses only the plan's arrays, the URDF (Pinocchio) and
Coal, none of the planner's code:

* the samples start at t = 0, increase, end at the last waypoint's time, start at the
  first waypoint and end at the last, at rest (``|qd| <= REST_TOLERANCE``);
* consistency: over every sample interval (``h``), the corrected trapezoid rules
  ``q_b - q_a = h (qd_a + qd_b) / 2 - h^2 (qdd_b - qdd_a) / 12`` and
  ``qd_b - qd_a = h (qdd_a + qdd_b) / 2`` hold within ``FD_TOLERANCE`` times
  ``h max |qd_j|`` (resp. ``h max |qdd_j|``) plus 1e-9 (both exact for a cubic), plus
  what a knot of a piecewise cubic inside the interval allows: there ``qdd`` bends from
  jerk ``j_1`` to ``j_2`` and the velocity rule errs by at most ``|j_1 - j_2| h^2 / 8``
  (the position rule by ``h`` times that), with ``j_1, j_2`` the jerks
  ``(qdd_b - qdd_a) / h`` of the neighbouring intervals;
* velocity, acceleration and effort limits at every sample, the effort from its own
  RNEA (``pin.rnea``) on the samples' ``q, qd, qdd`` (the stored ``tau`` must agree
  within ``TAU_TOLERANCE``); limits recorded as null are unknown and not checked, limits
  the plan does not record are the robot's;
* the collision samples (see :func:`motion_samples`).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

REST_TOLERANCE = 1e-9  # rad/s
FD_TOLERANCE = 0.02  # of h max|qd| (positions) and h max|qdd| (velocities)
TAU_TOLERANCE = 1e-6  # relative, with 1e-6 N m absolute
LIMIT_SLACK = 1e-9


def limit_array(value, nq: int) -> np.ndarray:
    """A plan's per-joint limit list, None entries (unknown) as inf."""
    if value is None:
        return np.full(nq, np.inf)
    return np.array([np.inf if v is None else float(v) for v in value], dtype=float)


def motion_samples(trajectory: dict, rho: np.ndarray, speed: float, spacing: float):
    """``(times, configs)`` to measure: the samples and, between two, cubic Hermite points
    from their ``q`` and ``qd``, so many that no point of the arm (joint travel bounded by
    ``h (max(|qd_a|, |qd_b|) + h A / 2)``, ``A`` the samples' largest ``|qdd|`` per joint)
    and no obstacle moves more than ``spacing`` between measurements."""
    t, q, qd = trajectory["t"], trajectory["q"], trajectory["qd"]
    peak_acc = np.abs(trajectory["qdd"]).max(axis=0)
    times, configs = [t[:1]], [q[:1]]
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        bound = h * (np.maximum(np.abs(qd[k]), np.abs(qd[k + 1])) + h * peak_acc / 2)
        travel = max(float(bound @ rho), speed * h)
        n = max(1, math.ceil(travel / spacing))
        s = (np.arange(1, n + 1) / n)[:, None]
        h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
        h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
        configs.append(h00 * q[k] + h10 * h * qd[k] + h01 * q[k + 1] + h11 * h * qd[k + 1])
        times.append(t[k] + s[:, 0] * h)
    return np.concatenate(times), np.concatenate(configs)


def check_motion(robot, plan, problems: list[str], checks: dict[str, bool]) -> dict:
    """Check the plan's trajectory (module docstring); the peak fraction of each limit."""
    traj, names = plan.trajectory, robot.joint_names
    t, q, qd, qdd = traj["t"], traj["q"], traj["qd"], traj["qdd"]
    _check_shape(plan, traj, problems, checks)
    _check_consistency(traj, problems, checks)
    limits = plan.document.get("limits", {})
    nq = robot.nq
    # a limit the plan does not record is the robot's; one recorded as null is unknown
    velocity = limit_array(limits.get("velocity", robot.velocity_limit.tolist()), nq)
    acceleration = limit_array(limits.get("acceleration", robot.acceleration_limit.tolist()), nq)
    effort = limit_array(limits.get("effort", robot.effort_limit.tolist()), nq)
    urdf_effort = np.where(robot.model.effortLimit > 0, robot.model.effortLimit, np.inf)
    if np.any(effort > urdf_effort + LIMIT_SLACK):
        problems.append("the plan's effort limits are beyond the URDF's")
    tau = np.array(
        [pin.rnea(robot.model, robot.model.createData(), a, b, c) for a, b, c in zip(q, qd, qdd)]
    ).reshape(len(t), nq)
    checks["trajectory_torques"] = bool(
        np.all(np.abs(tau - traj["tau"]) <= TAU_TOLERANCE * (1 + np.abs(tau)))
    )
    if not checks["trajectory_torques"]:
        problems.append("the trajectory's recorded torques are not RNEA's on its samples")
    fractions = {}
    for name, values, limit, unit in (
        ("velocity", qd, velocity, "rad/s"),
        ("acceleration", qdd, acceleration, "rad/s^2"),
        ("effort", tau, effort, "N m"),
    ):
        known = np.isfinite(limit)
        ratio = np.abs(values[:, known]) / limit[known] if known.any() else np.zeros((1, 0))
        fractions[name] = float(ratio.max()) if ratio.size else math.nan
        over = ratio > 1 + LIMIT_SLACK
        checks[f"trajectory_{name}"] = not over.any()
        if over.any():
            k, j = map(int, np.argwhere(over)[0])
            joint = int(np.flatnonzero(known)[j])
            problems.append(
                f"executed motion at t = {t[k]:.3f} s: joint '{names[joint]}' {name} "
                f"{abs(values[k, joint]):.4f} {unit} exceeds its limit {limit[joint]:.4f} "
                f"(peak {fractions[name]:.3f} of the limit)"
            )
    return fractions


def _check_shape(plan, traj: dict, problems: list[str], checks: dict[str, bool]) -> None:
    t, q, qd = traj["t"], traj["q"], traj["qd"]
    tol = 1e-9
    faults = []
    if abs(t[0]) > tol or np.any(np.diff(t) <= 0) or abs(t[-1] - plan.t[-1]) > 1e-6:
        faults.append("its times do not run from 0 up to the last waypoint's time")
    if not (
        np.allclose(q[0], plan.q[0], atol=tol, rtol=0)
        and np.allclose(q[-1], plan.q[-1], atol=tol, rtol=0)
    ):
        faults.append("it does not start at the first waypoint and end at the last")
    if np.abs(qd[0]).max() > REST_TOLERANCE or np.abs(qd[-1]).max() > REST_TOLERANCE:
        faults.append("it does not start and end at rest")
    checks["trajectory_shape"] = not faults
    problems.extend(f"executed motion: {f}" for f in faults)


def _kink_slack(h: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """``|j_(k-1) - j_(k+1)| h_k^2 / 8`` per interval ``k`` and joint (rad/s): the most the
    trapezoid rule for ``qd`` can err when ``qdd``, linear on each side, bends once inside
    interval ``k`` (jerks ``j`` of the neighbouring intervals; zero beyond the ends)."""
    jerk = np.diff(qdd, axis=0) / h
    padded = np.vstack([np.zeros((1, jerk.shape[1])), jerk, np.zeros((1, jerk.shape[1]))])
    return np.abs(padded[:-2] - padded[2:]) * h**2 / 8


def _check_consistency(traj: dict, problems: list[str], checks: dict[str, bool]) -> None:
    t, q, qd, qdd = traj["t"], traj["q"], traj["qd"], traj["qdd"]
    if len(t) < 2:
        checks["trajectory_consistent"] = True
        return
    h = np.diff(t)[:, None]
    dq = np.diff(q, axis=0) - h * (qd[1:] + qd[:-1]) / 2 + h**2 * (qdd[1:] - qdd[:-1]) / 12
    dv = np.diff(qd, axis=0) - h * (qdd[1:] + qdd[:-1]) / 2
    kink = _kink_slack(h, qdd)
    q_tol = FD_TOLERANCE * h * np.abs(qd).max(axis=0) + h * kink + 1e-9
    v_tol = FD_TOLERANCE * h * np.abs(qdd).max(axis=0) + kink + 1e-9
    bad_q, bad_v = np.abs(dq) > q_tol, np.abs(dv) > v_tol
    checks["trajectory_consistent"] = not (bad_q.any() or bad_v.any())
    for bad, what in ((bad_q, "positions and velocities"), (bad_v, "velocities and accelerations")):
        if bad.any():
            k = int(np.argwhere(bad)[0][0])
            problems.append(
                f"executed motion: {what} disagree between t = {t[k]:.3f} s and "
                f"{t[k + 1]:.3f} s (finite differences, tolerance {FD_TOLERANCE} of h times "
                f"the peak)"
            )
