"""When things happen in a plan's animation: keyframe times along the path, and warnings.

The joints move linearly between waypoints (:func:`~deplan.collision.clearance.interpolate_path`),
as the planner and its collision check assume.  Pure numpy: no meshcat.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from deplan.collision.clearance import interpolate_path

#: Keyframes per second of the animation (at least; a whole number per plan step).
ANIMATION_RATE = 30.0
#: Clearance samples per animation frame, to catch short approaches between frames.
WARNING_SUBSAMPLES = 4


def sample_path(t: np.ndarray, q: np.ndarray, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and configurations (rad) of keyframes along waypoints ``q`` at times ``t``.

    Each step gets the same whole number of keyframes, at least ``rate`` per second,
    evenly spaced from ``t[0]`` to ``t[-1]``, so evenly spaced waypoints are keyframes
    (an executed motion's samples, whose last interval may be shorter, are interpolated).
    """
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    if len(t) < 2:
        return t.copy(), q.copy()
    dt = float(np.max(np.diff(t)))
    per_step = max(1, math.ceil(dt * rate - 1e-9))
    steps = len(t) - 1
    frames_t = t[0] + np.arange(steps * per_step + 1) * (t[-1] - t[0]) / (steps * per_step)
    if np.ptp(np.diff(t)) <= 1e-9:  # evenly spaced rows (waypoints): each one a keyframe
        frames_t[::per_step] = t
    return frames_t, interpolate_path(t, q, frames_t)


def warning_frames(
    clearance: Callable[[np.ndarray, np.ndarray], np.ndarray],
    margin: float,
    frames_t: np.ndarray,
    frames_q: np.ndarray,
    t: np.ndarray,
    q: np.ndarray,
) -> np.ndarray:
    """``(K, J)``: whether obstacle j is within ``margin`` (m) during frame interval k.

    ``clearance(Q, times)`` gives the ``(S, J)`` clearances to the obstacles; each
    interval between keyframes ``frames_t`` is checked :data:`WARNING_SUBSAMPLES` times
    along waypoints ``q`` at times ``t``, the last keyframe once.
    """
    K = len(frames_t)
    if K == 1:
        return clearance(frames_q, frames_t) < margin
    steps = np.arange(WARNING_SUBSAMPLES) / WARNING_SUBSAMPLES
    fine_t = (frames_t[:-1, None] + np.diff(frames_t)[:, None] * steps).reshape(-1)
    fine_t = np.append(fine_t, frames_t[-1])
    fine_q = interpolate_path(t, q, fine_t)
    close = clearance(fine_q, fine_t) < margin
    warn = np.zeros((K, close.shape[1]), dtype=bool)
    warn[:-1] = close[:-1].reshape(K - 1, WARNING_SUBSAMPLES, -1).any(axis=1)
    warn[-1] = close[-1]
    return warn
