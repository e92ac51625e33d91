"""Differential Evolution, DE/rand/1/bin (Storn & Price 1997), as the paper uses it.

Knows nothing about robots: it minimises a batched function ``f(X) -> (N,)``
over a box, one call per generation (the paper's Sec. III):

* initialisation: ``x_i ~ U(lower, upper)``, i = 1..N;
* mutation: ``v_i = x_r1 + F (x_r2 - x_r3)`` with r1, r2, r3 distinct and
  different from i;
* binomial crossover: ``u_ij = v_ij`` if ``rand_ij <= CR`` or ``j == j_rand(i)``,
  else ``x_ij``;
* bound repair (not in the paper, whose mutants can leave the box): a trial
  component beyond a bound is put half-way between the target's component and
  that bound, ``u_ij = (x_ij + bound_j) / 2``.  The result is always inside,
  keeps the population's spread, and can approach a bound geometrically,
  which matters here: the best waypoint often lies on the step's bound;
* selection: ``x_i <- u_i`` if ``f(u_i) <= f(x_i)``.

The paper does not give F; deplan uses F = 0.5, Storn and Price's usual choice.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np

from deplan.optimize.options import DEOptions
from deplan.optimize.result import OptimizeResult

__all__ = ["DEOptions", "DEResult", "OptimizeResult", "minimize"]

BatchedFunction = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True, eq=False)
class DEResult(OptimizeResult):
    """Outcome of one DE run: an :class:`~deplan.optimize.result.OptimizeResult` (``nfev``
    counts candidate evaluations, ``N * (generations + 1)``) with the final population and
    its costs."""

    population: np.ndarray | None = None
    costs: np.ndarray | None = None


@numba.njit(cache=True)
def make_trials(pop, uniform, f, cr, lower, upper):
    """One generation's trial vectors: rand/1 mutation, binomial crossover, bound repair.

    ``uniform`` is ``(n, 4 + D)`` of U[0, 1) draws.  Donors r1, r2, r3 are
    sampled without replacement from the n - 1 members other than i: ``a``
    from n - 1 values, ``b`` from n - 2 and ``c`` from n - 3, each shifted past
    the indices already taken and finally past i, so every ordered triple is
    equally likely.  Then ``j_rand`` from the 4th draw and one crossover draw
    per component; out-of-box mutant components are repaired half-way
    towards the bound.  One compiled pass, no temporaries.
    """
    n, dim = pop.shape
    trial = np.empty_like(pop)
    for i in range(n):
        a = int(uniform[i, 0] * (n - 1))
        b = int(uniform[i, 1] * (n - 2))
        c = int(uniform[i, 2] * (n - 3))
        if b >= a:
            b += 1
        lo, hi = min(a, b), max(a, b)
        if c >= lo:
            c += 1
        if c >= hi:
            c += 1
        if a >= i:
            a += 1
        if b >= i:
            b += 1
        if c >= i:
            c += 1
        j_rand = int(uniform[i, 3] * dim)
        for j in range(dim):
            if uniform[i, 4 + j] <= cr or j == j_rand:
                v = pop[a, j] + f * (pop[b, j] - pop[c, j])
                if v < lower[j]:
                    v = 0.5 * (pop[i, j] + lower[j])
                elif v > upper[j]:
                    v = 0.5 * (pop[i, j] + upper[j])
                trial[i, j] = v
            else:
                trial[i, j] = pop[i, j]
    return trial


def accepts_beat(func: Callable) -> bool:
    """Whether ``func`` takes the keyword ``beat``: each trial's target cost, which the
    trial must match or beat (``<=``) to replace it.  Such an objective may return, for a
    trial that cannot, any cost above its target (a lower bound, saving the work of the
    exact one): the selection is the same."""
    try:
        parameters = inspect.signature(func).parameters
    except (TypeError, ValueError):
        return False
    beat = parameters.get("beat")
    return beat is not None and beat.kind in (beat.KEYWORD_ONLY, beat.POSITIONAL_OR_KEYWORD)


def converged(history: np.ndarray, options: DEOptions, ceiling: float = np.inf) -> bool:
    """Whether the best cost ``history`` (one per generation so far) has settled: with
    ``options.stall_generations`` G > 0, the best of G generations ago was feasible (below
    ``ceiling``, an objective's ``feasible_below``: costs from there up rank infeasible
    members) and improved since by at most ``stall_tol`` of itself."""
    G = options.stall_generations
    if G <= 0 or len(history) <= G:
        return False
    before, now = float(history[-1 - G]), float(history[-1])
    return before < ceiling and before - now <= options.stall_tol * abs(before)


def minimize(
    func: BatchedFunction,
    lower: np.ndarray,
    upper: np.ndarray,
    rng: np.random.Generator,
    options: DEOptions | None = None,
    initial: np.ndarray | None = None,
    stop: Callable[[], bool] | None = None,
    on_generation: Callable[[int, float], None] | None = None,
) -> DEResult:
    """Minimise ``func`` over the box ``[lower, upper]`` with DE/rand/1/bin.

    ``func`` takes an ``(N, D)`` array and returns ``(N,)`` costs; one that takes the
    keyword ``beat`` is given the targets' costs with each generation's trials
    (:func:`accepts_beat`).  ``initial``
    optionally replaces the first members of the random initial population.
    ``on_generation(g, best)`` is told each generation's best cost (progress reports).
    ``stop`` is asked after each generation; when it says True the search ends there
    (``history`` is then shorter, ``stopped`` True).  With ``stall_generations`` the search
    also ends once it has converged (:func:`converged`; ``history`` shorter, ``stopped``
    False).  The same ``rng`` state gives the
    same result, bit for bit.
    """
    options = options or DEOptions()
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    if lower.shape != upper.shape or lower.ndim != 1 or np.any(upper < lower):
        raise ValueError(f"bad bounds: lower {lower}, upper {upper}")
    n, dim = options.population, lower.size
    span = upper - lower
    pop = lower + rng.random((n, dim)) * span
    if initial is not None:
        initial = np.clip(np.atleast_2d(np.asarray(initial, dtype=float)), lower, upper)
        pop[: len(initial)] = initial[:n]
    cost = np.asarray(func(pop), dtype=float)
    takes_beat = accepts_beat(func)
    ceiling = float(getattr(func, "feasible_below", np.inf))
    history = np.empty(options.generations + 1)
    history[0] = cost.min()
    done, stopped = options.generations, False
    for g in range(1, options.generations + 1):
        # One draw per generation: 3 donor picks, j_rand, then D crossover draws per member.
        trial = make_trials(pop, rng.random((n, 4 + dim)), options.f, options.cr, lower, upper)
        # the targets' costs, to an objective that can skip work on trials that lose to them
        found = func(trial, beat=cost.copy()) if takes_beat else func(trial)
        trial_cost = np.asarray(found, dtype=float)
        better = trial_cost <= cost
        pop[better] = trial[better]
        cost[better] = trial_cost[better]
        history[g] = cost.min()
        if on_generation is not None:
            on_generation(g, history[g])
        if stop is not None and g < options.generations and stop():
            done, stopped = g, True
            break
        if g < options.generations and converged(history[: g + 1], options, ceiling):
            done = g
            break
    best = int(np.argmin(cost))
    return DEResult(
        x=pop[best].copy(),
        fun=float(cost[best]),
        nfev=n * (done + 1),
        history=history[: done + 1],
        population=pop,
        costs=cost,
        stopped=stopped,
    )
