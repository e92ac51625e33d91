"""Feasible first, measured: per family and arm, the feasibility engine's success and time
to the first valid motion, and the default method's planning time and energy.

    python scripts/bench_feasible.py [--count 5] [--path-count 2] [--seed 2026] [--robots ur5]

Scenarios: the bench's generated families (``deplan.bench.suites.generate``: static, paper,
fast, crowded, blocker, table, shelf) on arm3dof, UR5 and Panda, and ``cells`` -- UR5 static
cells with a wall, a shelf board over the goal, a window in a wall, and a moving gate
(``tests/test_feasible.py``'s), their goals shifted per seed.  Success is the independent
validator's verdict.  Prints one table; run on an idle machine (a first run also compiles).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import deplan
from deplan.bench.suites import generate

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_feasible import GATE, SHELF, WALL, WINDOW  # noqa: E402

FAMILIES = ("static", "paper", "fast", "crowded", "blocker", "table", "shelf")
ROBOTS = ("arm3dof", "ur5", "panda")


def cells(count: int, seed: int) -> list:
    """The UR5 cells, the goal moved up to 5 cm per scenario."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        for base in (WALL, SHELF, WINDOW, GATE):
            goal = base.goal + rng.uniform(-0.05, 0.05, 3) * np.array([1, 1, 0.4])
            spec = {"position": goal.tolist()}
            out.append(deplan.Scenario.from_dict({**_doc(base), "goal": spec}))
    return out


def _doc(scenario) -> dict:
    from deplan.config.scenario_writer import scenario_to_dict

    return scenario_to_dict(scenario, ".")


def percentile(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else float("nan")


def measure(scenarios: list, method: str) -> dict:
    times, firsts, energies, evaluations, ok = [], [], [], [], 0
    for scenario in scenarios:
        began = time.perf_counter()
        plan = deplan.plan(scenario.with_options(method=method))
        times.append(time.perf_counter() - began)
        valid = plan.reached and deplan.validate(plan).valid
        ok += valid
        if valid:
            firsts.append(plan.first_valid_s)
            energies.append(plan.metrics.planned_energy)
            evaluations.append(plan.evaluations)
    return {
        "n": len(scenarios), "ok": ok, "first": firsts, "time": times,
        "energy": energies, "evaluations": evaluations,
    }  # fmt: skip


def row(label: str, method: str, m: dict) -> str:
    ms = [1000 * f for f in m["first"] if f is not None]
    energy = statistics.median(m["energy"]) if m["energy"] else float("nan")
    evals = statistics.median(m["evaluations"]) if m["evaluations"] else float("nan")
    return (
        f"| {label} | {method} | {m['ok']}/{m['n']} | {percentile(ms, 50):.0f} | "
        f"{percentile(ms, 95):.0f} | {percentile(m['time'], 50):.2f} | "
        f"{percentile(m['time'], 95):.2f} | {evals:.0f} | {energy:.2f} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=5)
    parser.add_argument("--path-count", type=int, default=2)
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--robots", default=",".join(ROBOTS), help="comma-separated")
    parser.add_argument("--no-cells", action="store_true", help="leave the UR5 cells out")
    args = parser.parse_args()
    deplan.plan(WALL)  # compile outside the figures
    print("| family / arm | method | valid | first valid p50 (ms) | p95 (ms) | planning p50 (s) "
          "| p95 (s) | evaluations p50 | energy p50 (J) |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for robot in args.robots.split(","):
            for fam in FAMILIES:
                label = f"{fam} / {robot}"
                try:
                    paths = generate(folder, [robot], [fam], args.count, args.seed)
                except RuntimeError as exc:  # the generator found no scenario of the kind
                    print(f"| {label} | - | not generated: {exc} | | | | | | |", flush=True)
                    continue
                scenarios = [deplan.load_scenario(p) for p in paths]
                print(row(label, "feasible", measure(scenarios, "feasible")), flush=True)
                if args.path_count:
                    some = scenarios[: args.path_count]
                    print(row(label, "path", measure(some, "path")), flush=True)
    if args.no_cells:
        return
    group = cells(args.count, args.seed)
    print(row("cells / ur5", "feasible", measure(group, "feasible")), flush=True)
    if args.path_count:
        print(row("cells / ur5", "path", measure(group[: 4 * args.path_count], "path")))


if __name__ == "__main__":
    main()
