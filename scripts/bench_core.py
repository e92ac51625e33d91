"""Speed of deplan's core: cost evaluations, waypoint solves, whole plans, and scipy's DE.

Prints markdown tables.  Needs the bench extra for the scipy comparison:
``pip install -e ".[bench]"``.  Usage::

    python scripts/bench_core.py [--repeats 5]

Measured on the first waypoint of examples/paper.toml (N = 150, the paper's
DE settings: 100 generations, CR = 0.96, F = 0.5), with the default
``clearance`` obstacle model (sub-stepped capsule-sphere clearance).
"""

from __future__ import annotations

import argparse
import logging
import platform
import statistics
import time
from pathlib import Path

import numpy as np

import deplan
from deplan.backends import make_backend
from deplan.collision.sweep import grid_size
from deplan.optimize import adapters as optimizers
from deplan.optimize import de
from deplan.planning.cost import StepCost
from deplan.planning.greedy import step_bounds

ROOT = Path(__file__).resolve().parents[1]


def best_of(fn, repeats: int) -> float:
    """Median wall time (s) of ``repeats`` calls after one warm-up call."""
    fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def first_step(scenario, backend_name: str):
    obstacles = scenario.obstacle_set
    backend = make_backend(backend_name, scenario.robot, obstacles.radii)
    opts = scenario.options
    cost = StepCost(
        backend,
        obstacles,
        scenario.goal,
        scenario.start,
        0.0,
        opts.dt,
        opts.cost,
        grid_size(scenario.robot, opts.dt, obstacles.max_speed, opts.cost.safety_margin),
    )
    lower, upper = step_bounds(backend, scenario.start, opts.dt)
    return backend, cost, lower, upper


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scenario", type=Path, default=ROOT / "examples" / "paper.toml")
    parser.add_argument(
        "--arms",
        type=Path,
        nargs="*",
        default=[ROOT / "examples" / "ur5.toml", ROOT / "examples" / "panda.toml"],
        help="scenarios of other arms to time on the Pinocchio backend",
    )
    args = parser.parse_args()
    logging.getLogger("numba").setLevel(logging.WARNING)

    scenario = deplan.load_scenario(args.scenario)
    options = scenario.options.de
    n = options.population
    print(
        f"# deplan core benchmark: {args.scenario.name}, N = {n}, "
        f"{options.generations} generations\n"
    )
    print(
        f"machine: {platform.processor() or platform.machine()}, "
        f"Python {platform.python_version()}, "
        f"numpy {np.__version__}\n"
    )
    print("| backend | cost evals/s | ms / waypoint solve | greedy plan (s) | steps | status |")
    print("|---|---:|---:|---:|---:|---:|")
    solve_ms = {}
    for name in ("analytic", "pinocchio"):
        backend, cost, lower, upper = first_step(scenario, name)
        pop = lower + np.random.default_rng(0).random((n, len(lower))) * (upper - lower)
        t_cost = best_of(
            lambda: cost(pop), args.repeats * 20 if name == "analytic" else args.repeats
        )
        t_solve = best_of(
            lambda: de.minimize(cost, lower, upper, np.random.default_rng(1), options), args.repeats
        )
        solve_ms[name] = t_solve * 1e3
        s = scenario.with_options(backend=name, method="greedy")
        plan = deplan.plan(s)
        t_plan = best_of(lambda: deplan.plan(s), 1 if name == "pinocchio" else args.repeats)
        print(
            f"| {name} | {n / t_cost:,.0f} | {t_solve * 1e3:.1f} | {t_plan:.2f} | {plan.steps} | "
            f"{plan.status} |"
        )
    print(
        "\n(clearance model: each evaluation checks the whole motion step, "
        "deplan.collision.sweep)\n"
    )

    print("## Other arms (Pinocchio backend)\n")
    print(
        "| scenario | joints | capsules | self pairs | cost evals/s | ms / waypoint solve | "
        "greedy plan (s) | s / waypoint | steps | status |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for path in args.arms:
        arm_scenario = deplan.load_scenario(path)
        backend, cost, lower, upper = first_step(arm_scenario, "pinocchio")
        size = arm_scenario.options.de.population
        pop = lower + np.random.default_rng(0).random((size, len(lower))) * (upper - lower)
        t_cost = best_of(lambda: cost(pop), args.repeats)
        t_solve = best_of(
            lambda: de.minimize(
                cost, lower, upper, np.random.default_rng(1), arm_scenario.options.de
            ),
            max(1, args.repeats // 2),
        )
        plan = deplan.plan(arm_scenario.with_options(method="greedy"))
        robot = arm_scenario.robot
        print(
            f"| {path.name} | {robot.nq} | {len(robot.capsules)} | {len(robot.self_pairs)} | "
            f"{size / t_cost:,.0f} | {t_solve * 1e3:.0f} | {plan.planning_time_s:.2f} | "
            f"{plan.planning_time_s / max(plan.steps, 1):.2f} | {plan.steps} | {plan.status} |"
        )
    print()

    try:
        import scipy
    except ImportError:
        print('scipy not installed: pip install -e ".[bench]" for the comparison')
        return
    _, cost, lower, upper = first_step(scenario, "analytic")
    ours_once = lambda: de.minimize(cost, lower, upper, np.random.default_rng(1), options)  # noqa: E731
    scipy_once = lambda: optimizers.scipy_de(cost, lower, upper, np.random.default_rng(1), options)  # noqa: E731
    ours_once(), scipy_once()
    ours_t, scipy_t = [], []
    for _ in range(max(args.repeats, 5)):  # interleaved, so machine noise hits both alike
        for fn, bucket in ((ours_once, ours_t), (scipy_once, scipy_t)):
            start = time.perf_counter()
            fn()
            bucket.append(time.perf_counter() - start)
    ours, t_scipy = statistics.median(ours_t), statistics.median(scipy_t)
    res_scipy, res_ours = scipy_once(), ours_once()
    print(f"## Same waypoint problem, analytic cost, scipy {scipy.__version__}\n")
    print("| solver | ms / solve | best cost | evaluations |")
    print("|---|---:|---:|---:|")
    print(f"| deplan DE/rand/1/bin | {ours * 1e3:.1f} | {res_ours.fun:.6f} | {res_ours.nfev:,} |")
    print(
        f"| scipy differential_evolution (rand1bin, vectorized) | {t_scipy * 1e3:.1f} | "
        f"{res_scipy.fun:.6f} | {res_scipy.nfev:,} |"
    )
    ratios = [b / a for a, b in zip(ours_t, scipy_t)]
    print(
        f"\nspeed ratio scipy / deplan (median of {len(ratios)} interleaved pairs): "
        f"{statistics.median(ratios):.1f}x"
    )


if __name__ == "__main__":
    main()
