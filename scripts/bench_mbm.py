"""MotionBenchMaker through the feasibility engine: success (the independent validator) and
time to the first valid motion per family.

    deplan bench generate OUT --families mbm --robots panda --mbm-archive problems.tar.bz2
    python scripts/bench_mbm.py OUT [--per-family 10] [--method feasible] [--time-limit 10]

Runs the first ``--per-family`` converted problems of each family (``*-mbm-<family>-*.toml``)
and prints one table row per family.
"""

from __future__ import annotations

import argparse
import collections
import re
from pathlib import Path

import numpy as np

import deplan


def p(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--per-family", type=int, default=10)
    parser.add_argument("--method", default="feasible")
    parser.add_argument("--time-limit", type=float, default=10.0)
    args = parser.parse_args()
    families = collections.defaultdict(list)
    for path in sorted(args.folder.glob("*-mbm-*.toml")):
        family = re.sub(r"-\d+$", "", path.stem.split("-mbm-", 1)[1])
        if len(families[family]) < args.per_family:
            families[family].append(path)
    print("| family | valid | first valid p50 (ms) | p95 (ms) | planning p50 (s) |")
    print("|---|---|---|---|---|")
    for family, paths in families.items():
        ok, firsts, times = 0, [], []
        for path in paths:
            scenario = deplan.load_scenario(path)
            options = {"method": args.method, "time_limit": args.time_limit}
            plan = deplan.plan(scenario.with_options(**options))
            times.append(plan.planning_time_s)
            if plan.reached and deplan.validate(plan).valid:
                ok += 1
                firsts.append(1000 * plan.first_valid_s)
        print(f"| {family} | {ok}/{len(paths)} | {p(firsts, 50):.0f} | {p(firsts, 95):.0f} | "
              f"{p(times, 50):.2f} |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
