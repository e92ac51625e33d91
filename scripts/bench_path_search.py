"""Convergence of the whole-path search: its best seed, its result, and a 10x-budget run.

    python scripts/bench_path_search.py SCENARIO.toml [...] [--budget-factor 10]

For each scenario: the greedy plan seeds the search as in ``method = "path"``; the table
gives the best seed's energy, the search's final energy (default settings) and the final
energy of the same search with ``--budget-factor`` times the DE generations, all in J
(the search's own 8-sample energy), with the time each took.  Medians at the bottom.
"""

from __future__ import annotations

import argparse
import dataclasses
import platform
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

import deplan
from deplan.planning.scenario_backend import scenario_backend
from deplan.planning.whole_path import PathProblem, plan_path


def search(scenario, backend, greedy_q, generations: int):
    opts = dataclasses.replace(scenario.options.path, generations=generations)
    problem = PathProblem.for_scenario(scenario.with_options(path=opts), backend, scenario.start, 0)
    began = time.perf_counter()
    found, _ = plan_path(problem, np.random.default_rng([scenario.options.seed, 0]), greedy_q)
    elapsed = time.perf_counter() - began
    if found is None:
        return None, None, elapsed
    return float(found.history[0]), float(found.history[-1]), elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", type=Path, nargs="+")
    parser.add_argument("--budget-factor", type=int, default=10)
    args = parser.parse_args()
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    ).stdout.strip()
    print(f"commit {commit}, {platform.machine()}, Python {platform.python_version()}\n")
    print(
        "| scenario | best seed (J) | search (J) | vs seed | 10x budget (J) | search vs 10x "
        "| s | 10x s |"
    )
    print("|---|---|---|---|---|---|---|---|")
    gains, gaps = [], []
    for path in args.scenarios:
        scenario = deplan.load_scenario(path)
        backend = scenario_backend(scenario)
        greedy = deplan.plan(scenario.with_options(method="greedy"))
        generations = scenario.options.path.generations
        seed, final, took = search(scenario, backend, greedy.q, generations)
        _, long_final, long_took = search(
            scenario, backend, greedy.q, generations * args.budget_factor
        )
        if final is None or long_final is None:
            print(f"| {path.stem} | no feasible motion | | | | | {took:.1f} | {long_took:.1f} |")
            continue
        gain = 100 * (final - seed) / seed if np.isfinite(seed) else float("nan")
        gap = 100 * (final - long_final) / long_final
        gains.append(gain)
        gaps.append(gap)
        print(
            f"| {path.stem} | {seed:.2f} | {final:.2f} | {gain:+.1f} % | {long_final:.2f} | "
            f"{gap:+.1f} % | {took:.1f} | {long_took:.1f} |"
        )
    finite = [g for g in gains if np.isfinite(g)]
    if gaps:
        print(
            f"\nmedian vs best seed {statistics.median(finite) if finite else float('nan'):+.1f} %"
            f", median above the 10x run {statistics.median(gaps):+.1f} %, "
            f"worst {max(gaps):+.1f} % ({len(gaps)} scenarios)"
        )


if __name__ == "__main__":
    main()
