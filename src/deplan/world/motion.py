"""How obstacles move: static, at a constant velocity, or along keyframes.

An obstacle translates only (its rotation is fixed).  Its centre at time t (s) is

* static: ``c(t) = c``;
* constant velocity ``v`` (m/s): ``c(t) = c + t v`` (the paper's model, any t);
* keyframes ``(t_k, c_k)``, ``k = 0 .. K-1``, ``t_0 = 0 < t_1 < ... < t_{K-1}``: linear
  between keys, ``c(t) = (1 - a) c_k + a c_{k+1}`` with ``a = (t - t_k) / (t_{k+1} - t_k)``
  for ``t_k <= t <= t_{k+1}``; held at ``c_0`` before 0 and at ``c_{K-1}`` after the
  last key.  Its speed bound is that of the fastest segment,
  ``max_k |c_{k+1} - c_k| / (t_{k+1} - t_k)``.

:func:`keyframe_centers` evaluates many keyframed obstacles at many times at once, from
the padded arrays :class:`~deplan.world.obstacle_set.ObstacleSet` keeps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from deplan.errors import ObstacleError
from deplan.shape_kinds.values import floats, shown_value

#: Fastest obstacle accepted (m/s): beyond it a scenario is a typo, not a moving obstacle.
MAX_SPEED = 100.0


def speed_problem(velocity: np.ndarray, key: str = "velocity") -> str | None:
    """``velocity = ...: a speed of ... m/s; expected at most 100 m/s``, or None."""
    speed = float(np.linalg.norm(velocity))
    if speed > MAX_SPEED:
        return (
            f"{key} = {shown_value(velocity)}: a speed of {speed:.6g} m/s; expected at most "
            f"{MAX_SPEED:g} m/s"
        )
    return None


def _times_problem(t: np.ndarray | None, value: object) -> str | None:
    if t is None or t.ndim != 1:
        return f"keyframes.t = {shown_value(value)}: expected a list of times (s)"
    if len(t) < 2:
        return f"keyframes.t = {shown_value(value)}: expected at least 2 keys (times in s)"
    if not np.all(np.isfinite(t)):
        return f"keyframes.t = {shown_value(value)}: expected finite times (s)"
    if t[0] != 0.0:
        return f"keyframes.t = {shown_value(value)}: expected the first time to be exactly 0 (s)"
    later = np.diff(t) > 0
    if not later.all():
        k = int(np.argmin(later)) + 1
        return (
            f"keyframes.t = {shown_value(value)}: expected strictly increasing times (s); "
            f"t[{k}] = {t[k]:g} is not after t[{k - 1}] = {t[k - 1]:g}"
        )
    return None


def _centers_problem(centers: np.ndarray | None, value: object, count: int) -> str | None:
    if centers is None or centers.ndim != 2 or centers.shape[1] != 3:
        if isinstance(value, (list, tuple)):
            for k, item in enumerate(value):
                vector = floats(item)
                if vector is None or vector.shape != (3,):
                    return (
                        f"keyframes.center[{k}] = {shown_value(item)}: expected a list of 3 "
                        f"numbers (m)"
                    )
        return f"keyframes.center = {shown_value(value)}: expected a list of 3-vectors (m)"
    if len(centers) != count:
        return (
            f"keyframes.center has {len(centers)} entries; expected {count}, one 3-vector per "
            f"time of keyframes.t (m)"
        )
    if not np.all(np.isfinite(centers)):
        return f"keyframes.center = {shown_value(value)}: expected finite numbers (m)"
    return None


def segment_speeds(t: np.ndarray, centers: np.ndarray) -> np.ndarray:
    """Speed (m/s) of each keyframe segment, ``|c_{k+1} - c_k| / (t_{k+1} - t_k)``, ``(K-1,)``."""
    return np.linalg.norm(np.diff(centers, axis=0), axis=1) / np.diff(t)


def keyframes_problem(t: object, center: object) -> str | None:
    """What is wrong with keyframes of times ``t`` (s) and centres ``center`` (m), as one
    line naming ``keyframes.t`` or ``keyframes.center``, or None: at least 2 finite times,
    the first exactly 0, strictly increasing; one finite 3-vector per time; no segment
    faster than :data:`MAX_SPEED`."""
    times = floats(t)
    problem = _times_problem(times, t)
    if problem is None:
        problem = _centers_problem(floats(center), center, len(times))
    if problem is not None:
        return problem
    centers = floats(center)
    speeds = segment_speeds(times, centers)
    k = int(np.argmax(speeds))
    if speeds[k] > MAX_SPEED:
        return (
            f"keyframes: a speed of {speeds[k]:.6g} m/s between t = {times[k]:g} and "
            f"{times[k + 1]:g} s; expected at most {MAX_SPEED:g} m/s"
        )
    return None


@dataclass(frozen=True, eq=False)
class Keyframes:
    """A course through centres ``center`` (m, ``(K, 3)``) reached at times ``t`` (s,
    ``(K,)``): linear between keys, held after the last (see the module's notes).

    Checked on construction (:func:`keyframes_problem`): a bad value raises
    :class:`~deplan.errors.ObstacleError` naming ``keyframes.t`` or ``keyframes.center``.
    """

    t: np.ndarray
    center: np.ndarray

    def __post_init__(self) -> None:
        problem = keyframes_problem(self.t, self.center)
        if problem is not None:
            raise ObstacleError(problem)
        object.__setattr__(self, "t", np.array(self.t, dtype=float))
        object.__setattr__(self, "center", np.array(self.center, dtype=float))

    @property
    def count(self) -> int:
        return len(self.t)

    @property
    def duration(self) -> float:
        """Time of the last key (s); the centre is held from then on."""
        return float(self.t[-1])

    @property
    def max_speed(self) -> float:
        """Speed of the fastest segment (m/s)."""
        return float(segment_speeds(self.t, self.center).max())

    def at(self, times: np.ndarray | float) -> np.ndarray:
        """Centres at each time, ``(S, 3)``."""
        times = np.atleast_1d(np.asarray(times, dtype=float)).ravel()
        count = np.array([self.count])
        return keyframe_centers(self.t[None], self.center[None], count, times)[:, 0]


def keyframe_centers(
    key_t: np.ndarray, key_centers: np.ndarray, key_count: np.ndarray, times: np.ndarray
) -> np.ndarray:
    """Centres ``(S, R, 3)`` of R keyframed obstacles at S ``times`` (s).

    ``key_t`` ``(R, K)`` and ``key_centers`` ``(R, K, 3)`` hold each obstacle's
    ``key_count[r] >= 2`` keys first; entries beyond them are padding (any finite values
    whose times are not below the last key's).  The segment of time t is the number of
    keys after the first reached by t, kept within ``[0, count - 2]``; its fraction
    ``a`` is clipped to ``[0, 1]``, which holds the end centres outside ``[0, t_last]``.
    ``(1 - a) c_k + a c_{k+1}`` gives the keys' centres exactly at their times.
    """
    times = np.asarray(times, dtype=float).reshape(-1)
    rows = np.arange(len(key_t))[None, :]
    count = np.asarray(key_count)[None, :]
    reached = (key_t[None, :, 1:] <= times[:, None, None]).sum(axis=2)  # (S, R)
    segment = np.clip(reached, 0, count - 2)
    t0, t1 = key_t[rows, segment], key_t[rows, segment + 1]
    a = np.clip((times[:, None] - t0) / (t1 - t0), 0.0, 1.0)[..., None]
    return (1.0 - a) * key_centers[rows, segment] + a * key_centers[rows, segment + 1]


def padded_keyframes(
    courses: list[Keyframes | None], centers: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``key_t (J, K)``, ``key_centers (J, K, 3)``, ``key_count (J,)`` of J obstacles, K the
    most keys of any (1 when none has keyframes).  Rows beyond an obstacle's keys repeat its
    last key; an obstacle without keyframes has ``key_count`` 0, times 0 and its
    ``centers`` row (t = 0) as every key."""
    J = len(courses)
    K = max([c.count for c in courses if c is not None], default=1)
    key_t = np.zeros((J, K))
    key_centers = np.repeat(np.asarray(centers, dtype=float).reshape(J, 1, 3), K, axis=1)
    key_count = np.zeros(J, dtype=np.int64)
    for j, course in enumerate(courses):
        if course is None:
            continue
        n = course.count
        key_t[j, :n], key_t[j, n:] = course.t, course.t[-1]
        key_centers[j, :n], key_centers[j, n:] = course.center, course.center[-1]
        key_count[j] = n
    return key_t, key_centers, key_count


def keyed_max_speed(key_t: np.ndarray, key_centers: np.ndarray, key_count: np.ndarray) -> float:
    """Fastest keyframe segment (m/s) of the padded arrays; 0 when none has keyframes."""
    keyed = key_count > 0
    if not keyed.any():
        return 0.0
    t, c, n = key_t[keyed], key_centers[keyed], key_count[keyed]
    steps = np.linalg.norm(np.diff(c, axis=1), axis=2)  # (R, K-1)
    spans = np.diff(t, axis=1)
    real = np.arange(spans.shape[1])[None, :] < (n[:, None] - 1)
    return float(np.where(real, steps / np.where(real, spans, 1.0), 0.0).max())
