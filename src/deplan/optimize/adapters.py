"""Per-waypoint optimisers that stand in for deplan's DE, with the same evaluation budget.

Each takes ``(func, lower, upper, rng, de_options)`` -- ``func`` a batched cost
``(N, D) -> (N,)`` -- and returns a :class:`deplan.optimize.result.OptimizeResult` whose ``history``
is the best cost after each batch.  The budget is deplan's:
``population * (generations + 1)`` candidate evaluations.  The contender
libraries (scipy, pymoo, cma) come with ``pip install -e ".[bench]"``.
"""

from __future__ import annotations

import numpy as np

from deplan.errors import DeplanError
from deplan.optimize import de
from deplan.optimize.result import OptimizeResult


def _budget(options: de.DEOptions) -> int:
    return options.population * (options.generations + 1)


def _result(best_x: np.ndarray, best_f: float, nfev: int, history: list[float]) -> OptimizeResult:
    hist = np.minimum.accumulate(np.asarray(history, dtype=float))
    return OptimizeResult(
        x=np.asarray(best_x, dtype=float), fun=float(best_f), nfev=nfev, history=hist
    )


def _need(module: str):
    try:
        return __import__(module)
    except ImportError:
        raise DeplanError(f'this contender needs {module}: pip install -e ".[bench]"') from None


def random_search(func, lower, upper, rng, options: de.DEOptions) -> de.DEResult:
    """Uniform samples in the box, one batch of ``population`` per generation."""
    best_x, best_f, history, nfev = None, np.inf, [], 0
    for _ in range(options.generations + 1):
        X = lower + rng.random((options.population, len(lower))) * (upper - lower)
        f = np.asarray(func(X), dtype=float)
        nfev += len(X)
        k = int(np.argmin(f))
        if f[k] < best_f:
            best_x, best_f = X[k].copy(), float(f[k])
        history.append(best_f)
    return _result(best_x, best_f, nfev, history)


def scipy_de(func, lower, upper, rng, options: de.DEOptions) -> de.DEResult:
    """``scipy.optimize.differential_evolution``, rand1bin, vectorised, same N, G, F, CR."""
    _need("scipy")
    from scipy.optimize import differential_evolution

    dim = len(lower)
    history: list[float] = []

    def batched(x: np.ndarray) -> np.ndarray:
        f = np.asarray(func(np.atleast_2d(x.T)), dtype=float)
        history.append(float(f.min()) if not history else min(history[-1], float(f.min())))
        return f

    degenerate = upper <= lower
    lo, hi = lower.copy(), upper.copy()
    hi[degenerate] = lo[degenerate] + 1e-12  # scipy refuses zero-width bounds
    res = differential_evolution(
        batched,
        list(zip(lo, hi)),
        strategy="rand1bin",
        popsize=max(1, options.population // dim),
        maxiter=options.generations,
        mutation=options.f,
        recombination=options.cr,
        tol=0.0,
        atol=0.0,
        polish=False,
        init="random",
        updating="deferred",
        vectorized=True,
        rng=np.random.default_rng(rng.integers(2**63)),
    )
    x = np.clip(res.x, lower, upper)
    return _result(
        x, float(func(x[None])[0]), options.population * (options.generations + 1), history
    )


def _pymoo(algorithm_name: str):
    def run(func, lower, upper, rng, options: de.DEOptions) -> de.DEResult:
        _need("pymoo")
        from pymoo.core.problem import Problem
        from pymoo.optimize import minimize as pymoo_minimize
        from pymoo.termination import get_termination

        if algorithm_name == "ga":
            from pymoo.algorithms.soo.nonconvex.ga import GA as Algorithm
        else:
            from pymoo.algorithms.soo.nonconvex.pso import PSO as Algorithm
        history: list[float] = []

        class WaypointProblem(Problem):
            def __init__(self) -> None:
                hi = np.where(upper > lower, upper, lower + 1e-12)
                super().__init__(n_var=len(lower), n_obj=1, xl=lower, xu=hi)

            def _evaluate(self, X, out, *args, **kwargs):
                f = np.asarray(func(np.clip(X, lower, upper)), dtype=float)
                history.append(float(f.min()))
                out["F"] = f[:, None]

        res = pymoo_minimize(
            WaypointProblem(),
            Algorithm(pop_size=options.population),
            get_termination("n_eval", _budget(options)),
            seed=int(rng.integers(2**31)),
            verbose=False,
        )
        x = np.clip(np.asarray(res.X, dtype=float).reshape(-1), lower, upper)
        return _result(x, float(np.asarray(res.F).reshape(-1)[0]), _budget(options), history)

    run.__name__ = f"pymoo_{algorithm_name}"
    run.__doc__ = f"pymoo's {algorithm_name.upper()} with population N and the same budget."
    return run


pymoo_ga = _pymoo("ga")
pymoo_pso = _pymoo("pso")


def cma_es(func, lower, upper, rng, options: de.DEOptions) -> de.DEResult:
    """CMA-ES from ``cma``: starts at the box centre, step a quarter of the box, bounded,
    ``popsize`` = N, asked and told in batches until the budget is spent."""
    cma = _need("cma")
    span = np.maximum(upper - lower, 1e-12)
    x0 = (lower + upper) / 2
    es = cma.CMAEvolutionStrategy(
        x0,
        0.25,
        {
            "bounds": [lower, lower + span],
            "popsize": options.population,
            "maxfevals": _budget(options),
            "seed": int(rng.integers(1, 2**31)),
            "verbose": -9,
            "CMA_stds": span,
        },
    )
    best_x, best_f, history, nfev = x0, np.inf, [], 0
    while nfev < _budget(options):
        X = np.clip(np.array(es.ask()), lower, upper)
        f = np.asarray(func(X), dtype=float)
        nfev += len(X)
        es.tell(list(X), f.tolist())
        k = int(np.argmin(f))
        if f[k] < best_f:
            best_x, best_f = X[k].copy(), float(f[k])
        history.append(best_f)
    return _result(best_x, best_f, nfev, history)
