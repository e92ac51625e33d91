"""What the planner sees of the obstacles at each tick, and what it predicts from it.

The obstacles' true motion is the scenario's (constant velocities or keyframes:
:class:`~deplan.world.obstacle_set.ObstacleSet`).  At tick time ``t_k`` the sensor reports,
for every obstacle but the floor (which is known), the centre and velocity it had at
``t_obs = max(0, t_k - latency)`` -- the reading is ``latency`` seconds old, and there is no
reading before the run starts -- each component with Gaussian noise of standard deviation
``noise_m`` (m) and ``noise_mps`` (m/s), drawn from the run's one generator.

Predictors turn the latest observation into centres at future times ``t``:

* ``constant-velocity``: ``c(t) = c_obs + (t - t_obs) v_obs``;
* ``static``: ``c(t) = c_obs``.

The floor and obstacles without a reading keep their true motion (the floor is static).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from deplan.config.online_options import PREDICTORS
from deplan.world.obstacle_set import ObstacleSet


def true_velocities(obstacles: ObstacleSet, t: float) -> np.ndarray:
    """The obstacles' velocities (m/s) at time ``t`` (s), ``(J, 3)``: the constant velocity,
    or the slope of the keyframe segment ``t`` lies in (zero before the first key and from
    the last key on; at a key, the segment that starts there)."""
    velocity = obstacles.velocities.copy()
    keyed = np.flatnonzero(obstacles.key_count > 0)
    for j in keyed:
        n = int(obstacles.key_count[j])
        times, centers = obstacles.key_t[j, :n], obstacles.key_centers[j, :n]
        k = int(np.searchsorted(times, t, side="right")) - 1
        if 0 <= k < n - 1:
            velocity[j] = (centers[k + 1] - centers[k]) / (times[k + 1] - times[k])
        else:
            velocity[j] = 0.0
    return velocity


@dataclass(frozen=True, eq=False)
class Observation:
    """One sensor reading: taken at tick time ``t`` (s) of the obstacles as they were at
    ``t_obs`` (s); ``centers`` (m) and ``velocities`` (m/s) ``(J, 3)`` for every obstacle
    (``seen`` false for the floor, whose rows are its true values)."""

    t: float
    t_obs: float
    centers: np.ndarray
    velocities: np.ndarray
    seen: np.ndarray


class Sensor:
    """Readings of the true ``obstacles`` with ``noise_m``, ``noise_mps`` and ``latency``."""

    def __init__(
        self, obstacles: ObstacleSet, noise_m: float, noise_mps: float, latency: float
    ) -> None:
        self.obstacles = obstacles
        self.noise_m, self.noise_mps, self.latency = noise_m, noise_mps, latency
        self.seen = ~obstacles.is_floor

    def observe(self, t: float, rng: np.random.Generator) -> Observation:
        t_obs = max(0.0, t - self.latency)
        centers = self.obstacles.at(t_obs)[0]
        velocities = true_velocities(self.obstacles, t_obs)
        J, seen = len(centers), self.seen
        noise_c = rng.standard_normal((J, 3)) * self.noise_m
        noise_v = rng.standard_normal((J, 3)) * self.noise_mps
        centers = centers + np.where(seen[:, None], noise_c, 0.0)
        velocities = velocities + np.where(seen[:, None], noise_v, 0.0)
        return Observation(t, t_obs, centers, velocities, seen)


class Predictor:
    """Centres ``(S, J, 3)`` at future times from the latest :class:`Observation` (module
    docstring); obstacles not seen (the floor) follow their true motion."""

    def __init__(self, obstacles: ObstacleSet, kind: str) -> None:
        if kind not in PREDICTORS:
            raise ValueError(f"predictor {kind!r}: expected one of {PREDICTORS}")
        self.obstacles, self.kind = obstacles, kind
        self.observation: Observation | None = None

    def update(self, observation: Observation) -> None:
        self.observation = observation

    def at(self, times: np.ndarray) -> np.ndarray:
        times = np.atleast_1d(np.asarray(times, dtype=float))
        obs = self.observation
        if obs is None:
            return self.obstacles.at(times)
        centers = np.broadcast_to(obs.centers, (len(times), *obs.centers.shape))
        if self.kind == "constant-velocity":
            centers = centers + (times - obs.t_obs)[:, None, None] * obs.velocities[None]
        else:
            centers = centers.copy()
        unseen = ~obs.seen
        if unseen.any():
            centers[:, unseen] = self.obstacles.at(times)[:, unseen]
        return centers
