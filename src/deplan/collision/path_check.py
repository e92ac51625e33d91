"""A collision check of a whole joint path, continuous in time up to a stated resolution.

Between waypoints ``q_{i-1}`` (at ``t_{i-1}``) and ``q_i`` (at ``t_i``) the joints
move linearly and each obstacle moves on its line.  Each step is sampled
finely enough that no point of the arm moves by more than ``resolution``
relative to any obstacle between two samples (``Robot.motion_radius`` bounds
the arm's motion).  The signed clearance then cannot dip more than
``resolution / 2`` below the smaller of two neighbouring samples, so
``min_sampled - resolution / 2 > 0`` proves the motion collision-free.

The smallest clearance is also split by what the arm clears -- obstacle, floor and self
clearance, defined in :mod:`deplan.world.clearance_kinds` (the validator measures the same
quantities on its own); ``min_clearance`` is the smallest of the three.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from deplan.backends.base import Backend
from deplan.world.clearance_kinds import describe_clearances
from deplan.world.obstacle_set import ObstacleSet


@dataclass(frozen=True, eq=False)
class PathCheck:
    """Result of :func:`check_path`; clearances in m, times in s.

    ``step_clearance[i]`` is the smallest sampled clearance over step i
    (``q_{i-1} -> q_i``); ``step_clearance[0]`` is the start configuration's.
    """

    min_clearance: float
    time_of_min: float
    lower_bound: float
    resolution: float
    samples: int
    step_clearance: np.ndarray
    obstacle_clearance: float = math.inf
    floor_clearance: float = math.inf
    self_clearance: float = math.inf

    @property
    def collision_free(self) -> bool:
        return self.lower_bound > 0.0

    @property
    def kinds(self) -> dict[str, float]:
        """``{"obstacle": m, "floor": m, "self": m}`` (:mod:`deplan.world.clearance_kinds`)."""
        return {
            "obstacle": self.obstacle_clearance,
            "floor": self.floor_clearance,
            "self": self.self_clearance,
        }

    def describe(self) -> str:
        """``"obstacle clearance 113.8 mm, floor clearance 51.2 mm, self clearance 40.1 mm"``
        (the kinds measured), or ``"nothing to clear"``."""
        return describe_clearances(self.kinds)


def check_path(
    backend: Backend,
    Q: np.ndarray,
    dt: float,
    obstacles: ObstacleSet,
    resolution: float = 0.002,
) -> PathCheck:
    """Check the motion through waypoints ``Q`` ``(M, nq)``, at ``t_i = i dt``, for collisions."""
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    rho = backend.robot.motion_radius()
    speed = obstacles.max_speed
    samples_q, samples_t, owner = [Q[:1]], [np.zeros(1)], [np.zeros(1, dtype=int)]
    for i in range(1, len(Q)):
        travel = float(np.abs(Q[i] - Q[i - 1]) @ rho) + speed * dt
        k = max(1, math.ceil(travel / resolution))
        tau = np.arange(1, k + 1) / k
        samples_q.append(Q[i - 1] + tau[:, None] * (Q[i] - Q[i - 1]))
        samples_t.append((i - 1 + tau) * dt)
        owner.append(np.full(k, i))
    q_all = np.concatenate(samples_q)
    t_all = np.concatenate(samples_t)
    step_of = np.concatenate(owner)
    return _measured(backend, obstacles, q_all, t_all, step_of, len(Q), resolution)


def check_timed(
    backend: Backend,
    t: np.ndarray,
    qd: np.ndarray,
    acc_peak: np.ndarray,
    evaluate,
    obstacles: ObstacleSet,
    resolution: float,
    knots: np.ndarray,
) -> PathCheck:
    """Check a smooth timed motion for collisions: ``t`` ``(N,)`` sample times (s) with
    velocities ``qd`` ``(N, nq)``, ``acc_peak`` ``(nq,)`` a bound on ``|qdd|`` over the whole
    motion, ``evaluate(times) -> q`` its positions.

    Between samples ``t_k`` and ``t_{k+1}`` (``h`` apart) a joint's speed is at most
    ``max(|qd_k|, |qd_{k+1}|) + h acc_peak / 2``, so its travel is at most ``h`` times that;
    each interval is split so that no point of the arm (``Robot.motion_radius``) and no
    obstacle moves more than ``resolution`` between samples, and the clearance bound is
    that of :func:`check_path`.  ``step_clearance[i]`` covers ``(knots[i-1], knots[i]]``.
    """
    t = np.asarray(t, dtype=float)
    rho = backend.robot.motion_radius()
    h = np.diff(t)
    speed = np.maximum(np.abs(qd[:-1]), np.abs(qd[1:])) + h[:, None] * acc_peak / 2
    travel = (speed * h[:, None]) @ rho + obstacles.max_speed * h
    counts = np.maximum(1, np.ceil(travel / resolution).astype(int))
    start = np.repeat(t[:-1], counts)
    within = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts) + 1
    times = np.concatenate(
        [t[:1], start + within / np.repeat(counts, counts) * np.repeat(h, counts)]
    )
    q_all = evaluate(times)
    step_of = np.clip(np.searchsorted(knots, times - 1e-12, side="left"), 0, len(knots) - 1)
    return _measured(backend, obstacles, q_all, times, step_of, len(knots), resolution)


def _measured(
    backend: Backend,
    obstacles: ObstacleSet,
    q_all: np.ndarray,
    times: np.ndarray,
    step_of: np.ndarray,
    steps: int,
    resolution: float,
) -> PathCheck:
    """The :class:`PathCheck` of the samples ``q_all`` at ``times`` (sample k belongs to
    step ``step_of[k]`` of ``steps``), their clearances measured in one backend call."""
    centres = obstacles.at(times)
    clearance, kinds = _clearances(backend, obstacles, q_all, centres)
    step_clearance = np.full(steps, np.inf)
    np.minimum.at(step_clearance, step_of, clearance)
    k_min = int(np.argmin(clearance))
    lowest = float(clearance[k_min])
    return PathCheck(
        min_clearance=lowest,
        time_of_min=float(times[k_min]),
        lower_bound=lowest - resolution / 2.0,
        resolution=resolution,
        samples=len(times),
        step_clearance=step_clearance,
        **kinds,
    )


def _clearances(
    backend: Backend, obstacles: ObstacleSet, q_all: np.ndarray, centres: np.ndarray
) -> tuple[np.ndarray, dict[str, float]]:
    """The smallest clearance of each sample (m, ``(S,)``) -- the minimum of every obstacle
    pair and every self pair, which is ``backend.min_clearance`` bit for bit (the kernel's
    fused minimum is defined so) -- and the smallest obstacle, floor and self clearance over
    all samples (m, the module's notes: keys ``obstacle_clearance``, ``floor_clearance``,
    ``self_clearance``), from one pass over the pairs."""
    out = dict.fromkeys(("obstacle_clearance", "floor_clearance", "self_clearance"), math.inf)
    S = len(q_all)
    if not S or not backend.robot.capsules:
        return backend.min_clearance(q_all[:, None, :], centres)[:, 0], out
    lowest = np.full(S, np.inf)
    if len(obstacles):
        pairs = backend.clearances(q_all[:, None, :], centres)[:, 0]  # (S, C, J)
        for key, columns in (
            ("obstacle_clearance", ~obstacles.is_floor),
            ("floor_clearance", obstacles.is_floor),
        ):
            if columns.any():
                part = pairs[:, :, columns].min(axis=(1, 2))
                out[key] = float(part.min())
                lowest = np.minimum(lowest, part)
    own = backend.self_clearances(q_all[:, None, :])[:, 0]
    if own.size:
        part = own.min(axis=1)
        out["self_clearance"] = float(part.min())
        lowest = np.minimum(lowest, part)
    return lowest, out
