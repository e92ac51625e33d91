"""Speed of deplan's core: waypoint solves per backend and arm, default plans, scipy's DE.

Prints markdown tables (paste them into docs/benchmarks.md with the command, commit,
date and machine this prints).  Needs the bench extra for the scipy comparison:
``pip install -e ".[bench]"``.  Usage::

    python scripts/bench_core.py [--repeats 5]

A *waypoint solve* is one DE run on the first step of a scenario at the paper's settings
(N = 150, 100 generations, CR = 0.96, F = 0.5: 15,150 evaluations) with the default
``clearance`` obstacle model (each evaluation sweeps the whole motion step).  Times are
medians of ``--repeats`` runs after a warm-up; the scipy ratio is the median of
interleaved pairs, so machine noise hits both alike.
"""

from __future__ import annotations

import argparse
import datetime
import logging
import platform
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

import deplan
from deplan.backends.sweep import grid_size
from deplan.optimize import adapters, de
from deplan.planning.cost import StepCost
from deplan.planning.greedy import step_bounds
from deplan.planning.scenario_backend import scenario_backend

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
#: (example, backends timed on it)
SOLVES = (
    ("paper.toml", ("analytic", "kernel", "pinocchio")),
    ("ur5.toml", ("kernel", "pinocchio")),
    ("panda.toml", ("kernel", "pinocchio")),
)


def median_time(fn, repeats: int) -> float:
    """Median wall time (s) of ``repeats`` calls after one warm-up call."""
    fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def first_step(scenario, backend_name: str):
    """The cost and box of the scenario's first waypoint solve on ``backend_name``."""
    obstacles, opts = scenario.world_obstacles, scenario.options
    backend = scenario_backend(scenario, backend_name)
    grid = grid_size(scenario.robot, opts.dt, obstacles.max_speed, opts.cost.safety_margin)
    cost = StepCost(
        backend, obstacles, scenario.goal, scenario.start, 0.0, opts.dt, opts.cost, grid
    )
    lower, upper = step_bounds(backend, scenario.start, opts.dt)
    return cost, lower, upper


def solve_table(repeats: int) -> None:
    print("## Waypoint solve and greedy plan, per arm and backend\n")
    print(
        "| scenario | backend | cost evals/s | ms / waypoint solve | greedy plan (s) | "
        "steps | s / waypoint | x real time | status |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---|")
    for example, backends in SOLVES:
        scenario = deplan.load_scenario(EXAMPLES / example)
        options = scenario.options.de
        for name in backends:
            cost, lower, upper = first_step(scenario, name)
            pop = lower + np.random.default_rng(0).random((options.population, len(lower))) * (
                upper - lower
            )
            slow = name == "pinocchio" and example != "paper.toml"
            t_cost = median_time(lambda: cost(pop), repeats)
            t_solve = median_time(
                lambda: de.minimize(cost, lower, upper, np.random.default_rng(1), options),
                1 if slow else repeats,
            )
            greedy = scenario.with_options(backend=name, method="greedy")
            plan = deplan.plan(greedy)
            per_waypoint = plan.planning_time_s / max(plan.steps, 1)
            print(
                f"| {example} | {name} | {options.population / t_cost:,.0f} | "
                f"{t_solve * 1e3:.1f} | {plan.planning_time_s:.2f} | {plan.steps} | "
                f"{per_waypoint:.3f} | {scenario.options.dt / per_waypoint:.1f} | {plan.status} |"
            )
    print()


def default_plans_table() -> None:
    print("## Default plans of the examples (their own method and backend)\n")
    print("| scenario | method | backend | planning (s) | steps | energy (J) | status |")
    print("|---|---|---|---:|---:|---:|---|")
    for path in sorted(EXAMPLES.glob("*.toml")):
        scenario = deplan.load_scenario(path)
        plan = deplan.plan(scenario)
        energy = plan.metrics.energy.energy if plan.metrics is not None else float("nan")
        print(
            f"| {path.name} | {plan.method} | {plan.backend} | {plan.planning_time_s:.2f} | "
            f"{plan.steps} | {energy:.2f} | {plan.status} |"
        )
    print()


def scipy_table(repeats: int) -> None:
    try:
        import scipy
    except ImportError:
        print('scipy not installed: pip install -e ".[bench]" for the comparison')
        return
    scenario = deplan.load_scenario(EXAMPLES / "paper.toml")
    options = scenario.options.de
    cost, lower, upper = first_step(scenario, "analytic")

    def ours():
        return de.minimize(cost, lower, upper, np.random.default_rng(1), options)

    def theirs():
        return adapters.scipy_de(cost, lower, upper, np.random.default_rng(1), options)

    ours(), theirs()
    ours_t, scipy_t = [], []
    for _ in range(max(repeats, 5)):  # interleaved
        for fn, bucket in ((ours, ours_t), (theirs, scipy_t)):
            start = time.perf_counter()
            fn()
            bucket.append(time.perf_counter() - start)
    mine, other = ours(), theirs()
    print(f"## Same waypoint problem (paper arm, analytic cost), scipy {scipy.__version__}\n")
    print("| solver | ms / solve | best cost | evaluations |")
    print("|---|---:|---:|---:|")
    print(
        f"| deplan DE/rand/1/bin | {statistics.median(ours_t) * 1e3:.1f} | {mine.fun:.6f} | "
        f"{mine.nfev:,} |"
    )
    print(
        f"| scipy differential_evolution (rand1bin, vectorized) | "
        f"{statistics.median(scipy_t) * 1e3:.1f} | {other.fun:.6f} | {other.nfev:,} |"
    )
    ratios = [b / a for a, b in zip(ours_t, scipy_t)]
    print(f"\nscipy / deplan: {statistics.median(ratios):.1f}x (median of {len(ratios)} pairs)\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    logging.getLogger("numba").setLevel(logging.WARNING)
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT
    ).stdout.strip()
    print(
        f"# deplan core benchmark\n\ncommit {commit}, {datetime.date.today()}, "
        f"{platform.machine()} ({platform.processor() or 'cpu'}), Python "
        f"{platform.python_version()}, numpy {np.__version__}\n"
    )
    solve_table(args.repeats)
    default_plans_table()
    scipy_table(args.repeats)


if __name__ == "__main__":
    main()
