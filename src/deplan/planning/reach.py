"""Is the goal within the arm's reach?  The closest configuration to a goal point.

A global DE search over the whole joint box for ``min_q ||x_ee(q) - x_goal||``
followed by a damped least-squares (Levenberg-Marquardt) polish, with a
finite-difference Jacobian so it works on any backend.  Used before planning
to say ``goal_unreachable`` instead of searching in vain.
"""

from __future__ import annotations

import numpy as np

from deplan.optimize import de
from deplan.backends.base import Backend

SEARCH = de.DEOptions(population=60, generations=150, cr=0.9, f=0.6)


def closest_configuration(
    backend: Backend,
    goal: np.ndarray,
    rng: np.random.Generator,
    iterations: int = 40,
) -> tuple[np.ndarray, float]:
    """Return ``(q, error)``: the configuration within limits nearest ``goal``, its distance (m)."""
    robot = backend.robot
    goal = np.asarray(goal, dtype=float)
    lower, upper = robot.lower, robot.upper

    def distance(Q: np.ndarray) -> np.ndarray:
        return np.linalg.norm(backend.ee_position(Q) - goal, axis=1)

    result = de.minimize(distance, lower, upper, rng, SEARCH)
    q, err = result.x, result.fun
    step, damping = 1e-7, 1e-6
    eye = np.eye(robot.nq)
    for _ in range(iterations):
        probes = np.vstack([q, q + step * eye])
        x = backend.ee_position(probes)
        residual = x[0] - goal
        jac = (x[1:] - x[0]).T / step  # (3, nq)
        delta = -np.linalg.solve(jac.T @ jac + damping * eye, jac.T @ residual)
        candidate = np.clip(q + delta, lower, upper)
        cand_err = float(distance(candidate[None])[0])
        if cand_err >= err:
            damping *= 10.0
            if damping > 1e6:
                break
            continue
        q, err, damping = candidate, cand_err, max(damping / 10.0, 1e-12)
        if err < 1e-12:
            break
    return q, float(err)
