"""A closed-loop run's ticks as the viewer draws them: where the planner saw and predicted
each obstacle, how far it may have gone since (its reachable set), and when the drawing
changes.  Pure numpy: no meshcat.

A run's plan file (``deplan simulate --out``) holds an ``online`` block (``docs/online.md``)
with, per tick ``k``, its time ``t_k``, the observation's time ``t_obs[k]`` (s) and, per
obstacle ``j``, the observed centre and the centre the planner predicted for ``t_k`` (m).
During tick ``k`` (``t_k <= t < t_(k+1)``; the last tick lasts to the end of the motion) the
obstacle's reachable set since its last observation is its shape at the observed centre
grown by a ball of radius

    growth(t) = max_obstacle_speed (t - t_obs[k]) + noise_bound   (m),

``max_obstacle_speed`` (m/s) and ``noise_bound`` (m) from the block's ``options`` table: a
run without a speed bound has no reachable set (an absent noise bound is 0).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

log = logging.getLogger(__name__)

#: How long before a tick (s) the previous tick's drawing is keyed, so that meshcat's linear
#: interpolation between keys jumps at the tick (a microsecond: no frame falls inside).
JUMP_S = 1e-6


def _array(value: Any, shape_tail: tuple[int, ...]) -> np.ndarray | None:
    """``value`` (nested lists, ``null`` for not a number) as a float array whose shape ends
    in ``shape_tail``, else None."""
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if array.ndim != 1 + len(shape_tail) or array.shape[1:] != shape_tail:
        return None
    return array


def _option(options: Any, key: str) -> float | None:
    """The number ``options[key]`` when it is finite and >= 0, else None."""
    value = options.get(key) if isinstance(options, dict) else None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) and value >= 0 else None


@dataclass(frozen=True, eq=False)
class RunTicks:
    """The ticks of a run's ``online`` block: ``t``, ``t_obs`` (s, ``(K,)``), ``observed``
    (``(J,)``: whether the sensor reads obstacle j; the floor is not read),
    ``observed_centers`` and ``predicted_centers`` (m, ``(K, J, 3)``, NaN where none),
    ``max_speed`` (m/s, None: no reachable set) and ``noise_bound`` (m)."""

    t: np.ndarray
    t_obs: np.ndarray
    observed: np.ndarray
    observed_centers: np.ndarray
    predicted_centers: np.ndarray
    max_speed: float | None
    noise_bound: float

    @classmethod
    def of(cls, document: dict[str, Any]) -> RunTicks | None:
        """The ticks of a plan document's ``online`` block; None when it has none, or one
        that cannot be read (with a warning)."""
        block = document.get("online")
        if not isinstance(block, dict):
            return None
        ticks = block.get("ticks") if isinstance(block.get("ticks"), dict) else {}
        observed = block.get("observed")
        count = len(observed) if isinstance(observed, list) else 0
        t, t_obs = _array(ticks.get("t"), ()), _array(ticks.get("t_obs"), ())
        seen = _array(ticks.get("observed_centers"), (count, 3))
        predicted = _array(ticks.get("predicted_centers"), (count, 3))
        arrays = (t, t_obs, seen, predicted)
        if any(a is None for a in arrays) or len({len(a) for a in arrays}) != 1 or not len(t):
            log.warning("the plan's online block is malformed: its ticks are not drawn")
            return None
        # the certificate's own block (the bounds it used, null when it was off) first
        options = block.get("certificate", block.get("options"))
        return cls(
            t=t,
            t_obs=t_obs,
            observed=np.array([v is True for v in observed]),
            observed_centers=seen,
            predicted_centers=predicted,
            max_speed=_option(options, "max_obstacle_speed"),
            noise_bound=_option(options, "noise_bound") or 0.0,
        )

    def tick_of(self, times: np.ndarray) -> np.ndarray:
        """The tick ``k`` drawn at each of ``times`` (s): the last with ``t_k <= t`` (the
        first before it)."""
        k = np.searchsorted(self.t, np.asarray(times, dtype=float), side="right") - 1
        return np.clip(k, 0, len(self.t) - 1)

    def growth(self, ticks: np.ndarray, times: np.ndarray) -> np.ndarray:
        """``max_speed (t - t_obs[k]) + noise_bound`` (m) at ``times`` (s) during ``ticks``
        (the module docstring); requires a speed bound."""
        assert self.max_speed is not None
        age = np.maximum(np.asarray(times, float) - self.t_obs[np.asarray(ticks)], 0.0)
        return self.max_speed * age + self.noise_bound

    def keys(self, frames_t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(times s, ticks)`` of the animation keys of the drawing over the frames
        ``frames_t``: the start of each tick (or of the frames) and, :data:`JUMP_S` before
        the next one (or at the last frame), its end; between them its centre holds and
        its growth is linear, so meshcat's linear interpolation is exact.  With more ticks
        than frames, the frames themselves (exact at each frame)."""
        frames_t = np.asarray(frames_t, dtype=float)
        start, end = float(frames_t[0]), float(frames_t[-1])
        first = int(self.tick_of(np.array([start]))[0])
        inside = first + np.flatnonzero(self.t[first:] < end)
        if len(frames_t) < 2 or len(inside) > len(frames_t):
            return frames_t, self.tick_of(frames_t)
        times, ticks = [], []
        bounds = np.append(self.t, math.inf)
        for k in inside:
            a, b = max(float(self.t[k]), start), min(float(bounds[k + 1]), end)
            times.append(a)
            times.append(b if b >= end else b - min(JUMP_S, (b - a) / 2.0))
            ticks += [k, k]
        return np.array(times), np.array(ticks, dtype=int)
