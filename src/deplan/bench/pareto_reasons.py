"""Why a duration of ``deplan pareto`` has no deplan plan, in a few words.

A plan that collides (``status = "collision"``) is explained by the obstacle it meets:
at the time of its least clearance (``motion_check`` of the executed motion, else the
waypoints' ``path_check``), the configuration there (the executed motion sampled at the
nearest time, or the waypoints interpolated) is checked against each obstacle at its
centre then and against itself; the nearest is named, numbered from 1 with its shape
(``"collision with obstacle 2 (sphere) at t = 1.23 s, clearance -0.0120 m"``).  Any other
plan without a motion is explained by its own message (a limit it breaks, the goal not
reached), the part after the colon that says why.
"""

from __future__ import annotations

import numpy as np

from deplan.config.scenario import Scenario


def why_no_plan(result, scenario: Scenario) -> str:
    """One line saying why ``result`` (a :class:`~deplan.planning.result.Plan` that is
    not reached) gives no motion (module docstring)."""
    if result.status == "collision":
        named = _collision(result, scenario)
        if named is not None:
            return named
    return _short(result.message)


def _short(message: str) -> str:
    """``message`` without the lead-in before its first colon, when it has one."""
    head, sep, tail = message.partition(": ")
    return tail.strip() if sep and tail.strip() else message.strip()


def _configuration_at(result, t: float) -> np.ndarray:
    """The configuration (rad) of ``result``'s motion at time ``t`` (s): its executed
    motion's nearest sample, else its waypoints interpolated."""
    motion = result.trajectory
    if result.motion_check is not None and motion is not None and len(motion.t):
        return np.asarray(motion.q[int(np.argmin(np.abs(motion.t - t)))], dtype=float)
    Q, dt = np.atleast_2d(result.q), float(result.dt)
    s = np.clip(t / dt, 0.0, len(Q) - 1.0)
    i = min(int(s), len(Q) - 2) if len(Q) > 1 else 0
    if len(Q) == 1:
        return Q[0].copy()
    return Q[i] + (s - i) * (Q[i + 1] - Q[i])


def _collision(result, scenario: Scenario) -> str | None:
    from deplan.planning.run import scenario_backend

    check = result.motion_check if result.motion_check is not None else result.path_check
    if check is None or not np.isfinite(check.time_of_min):
        return None
    t = float(check.time_of_min)
    q = _configuration_at(result, t)[None, None]
    world = scenario.world_obstacles
    backend = scenario_backend(scenario)
    names = [
        "the floor" if f else f"{label} ({shape})"
        for f, label, shape in zip(world.is_floor, world.labels, world.shape_names)
    ]
    clear = [float(v) for v in backend.clearances(q, world.at(t))[0, 0].min(axis=0)]
    own = backend.self_clearances(q)[0, 0]
    if own.size:
        names.append("itself")
        clear.append(float(own.min()))
    if not clear:
        return None
    j = int(np.argmin(clear))
    return f"collision with {names[j]} at t = {t:.2f} s, clearance {clear[j]:.4f} m"
