"""DE/rand/1/bin: known optima, determinism, operators, validation."""

from __future__ import annotations

import numpy as np
import pytest

from deplan.errors import ScenarioError
from deplan.optimize.de import DEOptions, make_trials, minimize


def sphere(X):
    return (X**2).sum(axis=1)


def rosenbrock(X):
    return (100.0 * (X[:, 1:] - X[:, :-1] ** 2) ** 2 + (1.0 - X[:, :-1]) ** 2).sum(axis=1)


def rastrigin(X):
    return 10.0 * X.shape[1] + (X**2 - 10.0 * np.cos(2.0 * np.pi * X)).sum(axis=1)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sphere_5d(seed):
    """Budget: 50 members x 200 generations; optimum 0 at the origin, reached to 1e-12."""
    r = minimize(
        sphere,
        np.full(5, -5.0),
        np.full(5, 5.0),
        np.random.default_rng(seed),
        DEOptions(population=50, generations=200, cr=0.9, f=0.5),
    )
    assert r.fun < 1e-12
    assert np.abs(r.x).max() < 1e-6


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rosenbrock_2d(seed):
    """Budget: 40 members x 300 generations; optimum 0 at (1, 1), reached to 1e-10."""
    r = minimize(
        rosenbrock,
        np.full(2, -2.0),
        np.full(2, 2.0),
        np.random.default_rng(seed),
        DEOptions(population=40, generations=300, cr=0.9, f=0.5),
    )
    assert r.fun < 1e-10
    np.testing.assert_allclose(r.x, [1.0, 1.0], atol=1e-5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rastrigin_3d(seed):
    """Budget: 60 members x 400 generations, CR = 0.1 (separable); global optimum 0 at 0."""
    r = minimize(
        rastrigin,
        np.full(3, -5.12),
        np.full(3, 5.12),
        np.random.default_rng(seed),
        DEOptions(population=60, generations=400, cr=0.1, f=0.5),
    )
    assert r.fun < 1e-10
    assert np.abs(r.x).max() < 1e-6


def test_paper_settings_find_rastrigin_basin():
    """The paper's settings (150 x 100, CR = 0.96) land in the global basin (|x| < 0.05)."""
    for seed in range(3):
        r = minimize(rastrigin, np.full(3, -5.12), np.full(3, 5.12), np.random.default_rng(seed))
        assert np.abs(r.x).max() < 0.05 and r.fun < 0.5


def test_same_seed_same_result_bit_for_bit():
    runs = [
        minimize(rosenbrock, np.full(3, -2.0), np.full(3, 2.0), np.random.default_rng(7))
        for _ in range(2)
    ]
    assert runs[0].x.tobytes() == runs[1].x.tobytes()
    assert runs[0].history.tobytes() == runs[1].history.tobytes()
    other = minimize(rosenbrock, np.full(3, -2.0), np.full(3, 2.0), np.random.default_rng(8))
    assert other.history.tobytes() != runs[0].history.tobytes()


def test_history_and_evaluation_count():
    calls = []

    def f(X):
        calls.append(len(X))
        return sphere(X)

    opts = DEOptions(population=20, generations=30)
    r = minimize(f, -np.ones(2), np.ones(2), np.random.default_rng(0), opts)
    assert calls == [20] * 31, "one batched call per generation plus the initial population"
    assert r.nfev == 20 * 31
    assert len(r.history) == 31
    assert np.all(np.diff(r.history) <= 0)
    assert r.history[-1] == r.fun


def test_population_never_leaves_the_box():
    lower, upper = np.array([0.0, -1.0, 2.0]), np.array([0.1, 1.0, 2.5])

    def f(X):
        assert np.all(X >= lower) and np.all(X <= upper)
        return -X.sum(axis=1)  # optimum on the upper corner

    r = minimize(f, lower, upper, np.random.default_rng(1), DEOptions(population=30, f=1.5))
    np.testing.assert_allclose(r.x, upper, atol=1e-6)


def test_repair_puts_components_half_way_to_the_bound():
    """F = 2 with far-apart donors pushes the mutant out of the box on both sides."""
    pop = np.array([[0.2, 0.5], [0.0, 0.0], [1.0, 1.0], [0.0, 0.0], [1.0, 1.0]])
    # member 0: donors a=1 (pick 0), b=2 (pick 1 -> 1, shifted past a -> 2), c=3; all past i=0.
    uniform = np.zeros((5, 6))
    uniform[0, :4] = [0.0, 0.0, 0.0, 0.0]
    trial = make_trials(pop, uniform, 2.0, 1.0, np.zeros(2), np.ones(2))
    # v = x1 + 2 (x2 - x3) = (2, 2): above the upper bound -> half-way from the target to 1
    np.testing.assert_allclose(trial[0], [0.6, 0.75])
    pop[2] = [-1.0, -1.0]
    trial = make_trials(pop, uniform, 2.0, 1.0, np.zeros(2), np.ones(2))
    np.testing.assert_allclose(trial[0], [0.1, 0.25])  # v = (-2, -2): half-way to 0


def reference_trials(pop, uniform, f, cr, lower, upper):
    """The operators written with numpy, independently of the compiled kernel."""
    n, dim = pop.shape
    a = (uniform[:, 0] * (n - 1)).astype(int)
    b = (uniform[:, 1] * (n - 2)).astype(int)
    c = (uniform[:, 2] * (n - 3)).astype(int)
    b += b >= a
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    c += c >= lo
    c += c >= hi
    donors = np.stack([a, b, c], axis=1)
    donors += donors >= np.arange(n)[:, None]
    mutant = pop[donors[:, 0]] + f * (pop[donors[:, 1]] - pop[donors[:, 2]])
    cross = uniform[:, 4:] <= cr
    cross[np.arange(n), (uniform[:, 3] * dim).astype(int)] = True
    trial = np.where(cross, mutant, pop)
    trial = np.where(trial < lower, 0.5 * (pop + lower), trial)
    trial = np.where(trial > upper, 0.5 * (pop + upper), trial)
    return trial, donors


def test_kernel_matches_numpy_reference():
    rng = np.random.default_rng(4)
    pop = rng.random((30, 5))
    for _ in range(50):
        uniform = rng.random((30, 9))
        expected, _ = reference_trials(pop, uniform, 0.8, 0.7, np.zeros(5), np.ones(5))
        np.testing.assert_array_equal(
            make_trials(pop, uniform, 0.8, 0.7, np.zeros(5), np.ones(5)), expected
        )


def test_selection_accepts_equal_cost():
    """Greedy selection with <=: on a flat function every trial replaces its target."""
    seen = []

    def flat(X):
        seen.append(X.copy())
        return np.zeros(len(X))

    r = minimize(
        flat,
        -np.ones(2),
        np.ones(2),
        np.random.default_rng(3),
        DEOptions(population=10, generations=1, cr=1.0),
    )
    np.testing.assert_array_equal(r.population, seen[1])


def test_donors_are_distinct_and_not_self():
    rng = np.random.default_rng(0)
    counts = np.zeros(8)
    pop = np.zeros((8, 1))
    for _ in range(2000):
        _, d = reference_trials(pop, rng.random((8, 5)), 0.5, 1.0, -np.ones(1), np.ones(1))
        assert np.all(d != np.arange(8)[:, None])
        assert np.all((d[:, 0] != d[:, 1]) & (d[:, 1] != d[:, 2]) & (d[:, 0] != d[:, 2]))
        assert d.min() >= 0 and d.max() < 8
        counts += np.bincount(d.ravel(), minlength=8)
    frequency = counts / counts.sum()
    np.testing.assert_allclose(frequency, 1 / 8, atol=0.01)


def test_kernel_donors_are_distinct_and_not_self():
    """Feed the kernel one-hot populations: the mutant reveals which donors it used."""
    n = 6
    pop = np.eye(n) * np.array([1.0, 10.0, 100.0, 1000.0, 10000.0, 100000.0])
    rng = np.random.default_rng(1)
    for _ in range(500):
        uniform = rng.random((n, 4 + n))
        uniform[:, 4:] = 0.0  # take every mutant component
        trial = make_trials(pop, uniform, 1.0, 1.0, np.full(n, -1e9), np.full(n, 1e9))
        for i in range(n):
            used = np.flatnonzero(trial[i])
            # v = x_r1 + (x_r2 - x_r3): three distinct non-zero columns, none of them i
            assert len(used) == 3 and i not in used


def test_crossover_takes_at_least_one_mutant_component():
    """With CR = 0 only j_rand comes from the mutant: each trial differs from its target once."""
    seen = []

    def f(X):
        seen.append(X.copy())
        return sphere(X)

    minimize(
        f,
        -np.ones(4),
        np.ones(4),
        np.random.default_rng(2),
        DEOptions(population=12, generations=1, cr=0.0),
    )
    changed = (seen[1] != seen[0]).sum(axis=1)
    assert np.all(changed == 1)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"population": 3}, "population"),
        ({"population": 0}, "population"),
        ({"generations": 0}, "generations"),
        ({"cr": 1.5}, "cr"),
        ({"f": 0.0}, "f"),
    ],
)
def test_bad_options_are_refused(kwargs, match):
    with pytest.raises(ScenarioError, match=match):
        DEOptions(**kwargs)


def test_an_objective_taking_beat_gets_the_targets_costs_and_the_same_result():
    """``beat`` is each trial's target cost; an objective may answer a losing trial with any
    cost above it: the search is the same, bit for bit."""
    from deplan.optimize.de import accepts_beat

    def sphere(X):
        return (X**2).sum(axis=1)

    seen = []

    def lazy(X, beat=None):
        exact = sphere(X)
        if beat is None:
            return exact
        seen.append(beat.copy())
        return np.where(exact <= beat, exact, beat + 1.0)  # a bound above the target

    assert accepts_beat(lazy) and not accepts_beat(sphere) and not accepts_beat(len)
    options = DEOptions(population=12, generations=15)
    lo, hi = -np.ones(3), np.ones(3)
    a = minimize(sphere, lo, hi, np.random.default_rng(5), options)
    b = minimize(lazy, lo, hi, np.random.default_rng(5), options)
    assert len(seen) == options.generations
    assert np.array_equal(a.x, b.x) and np.array_equal(a.population, b.population)
    assert np.array_equal(a.history, b.history)


def test_the_convergence_stop_ends_a_settled_search_and_waits_while_infeasible():
    from deplan.optimize.de import converged

    options = DEOptions(population=8, generations=200, stall_generations=10, stall_tol=1e-3)

    def flat(X):
        return np.ones(len(X))

    result = minimize(flat, -np.ones(2), np.ones(2), np.random.default_rng(0), options)
    assert len(result.history) == 11 and not result.stopped  # generation 10, then stop
    assert result.nfev == 8 * 11

    class Infeasible:
        feasible_below = 1e9

        def __call__(self, X):
            return np.full(len(X), 2e9)

    result = minimize(Infeasible(), -np.ones(2), np.ones(2), np.random.default_rng(0), options)
    assert len(result.history) == 201  # never converged: nothing feasible yet
    history = np.array([10.0] * 5 + [9.995] * 10)
    assert converged(history, options) and not converged(history[:10], options)
    assert not converged(np.array([10.0] * 5 + [9.9] * 10), options)  # still improving
    off = DEOptions(population=8, generations=5)
    assert off.stall_generations == 0 and not converged(np.ones(50), off)
