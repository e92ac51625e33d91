"""Compass search: a deterministic local refinement of a point over a box (batched).

From ``x`` with cost ``f``, each iteration evaluates the ``2 D`` points
``x +- step * span_i * e_i`` in one batched call (``span = upper - lower``); it moves
to the best of them when that improves on ``f``, and otherwise halves ``step``.  It
stops when ``step`` falls below ``min_step``, after ``max_evaluations``, or when
``stop()`` says so.  (Kolda, Lewis & Torczon 2003 review the method and its
convergence on smooth functions; on the whole-path search's ranked, piecewise
objective it is a cheap polish of DE's best, used after the global search.)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from deplan.optimize.result import OptimizeResult


def refine(
    func: Callable[[np.ndarray], np.ndarray],
    x: np.ndarray,
    f: float,
    lower: np.ndarray,
    upper: np.ndarray,
    step: float = 0.05,
    min_step: float = 1e-3,
    max_evaluations: int = 4000,
    stop: Callable[[], bool] | None = None,
    on_iteration: Callable[[int, float], None] | None = None,
) -> OptimizeResult:
    """Refine ``x`` (cost ``f``) by compass search; ``history[k]`` is the best cost after
    iteration k (``history[0] = f``), also told to ``on_iteration(k, best)``."""
    x = np.asarray(x, dtype=float).copy()
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    directions = np.vstack([np.diag(upper - lower), -np.diag(upper - lower)])
    history, evaluations, stopped = [float(f)], 0, False
    while step >= min_step and evaluations + len(directions) <= max_evaluations:
        if stop is not None and stop():
            stopped = True
            break
        trial = np.clip(x + step * directions, lower, upper)
        cost = np.asarray(func(trial), dtype=float)
        evaluations += len(trial)
        k = int(np.argmin(cost))
        if cost[k] < f:
            x, f = trial[k], float(cost[k])
        else:
            step /= 2.0
        history.append(f)
        if on_iteration is not None:
            on_iteration(len(history) - 1, f)
    return OptimizeResult(x, float(f), evaluations, np.array(history), stopped)
