"""``deplan pareto SCENARIO --out DIR``: energy against motion duration for deplan's plan,
the straight joint motion and the paper's loop (:mod:`deplan.bench.pareto`): a PNG, the
table (markdown, CSV) and the points (JSON) in DIR."""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

from rich.console import Console

from deplan.cli.common import EXIT_OK, Progress, check_output_dir

NAME = "pareto"
HELP = "energy against motion duration: deplan, the straight joint motion, the paper's loop"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", type=Path, help="scenario TOML file")
    p.add_argument("--out", type=Path, required=True, help="folder for the figure and tables")
    p.add_argument("--points", type=int, default=10, help="durations on the grid (>= 8)")
    p.add_argument(
        "--stretch",
        type=float,
        default=4.0,
        help="the longest duration, in multiples of the fastest (default 4)",
    )
    p.add_argument("--seed", type=int, help="override [planner] seed")


def run(args: argparse.Namespace, console: Console) -> int:
    from deplan.bench.pareto import check_grid, markdown, pareto
    from deplan.config.scenario import load_scenario
    from deplan.plots.pareto import pareto_figure

    check_grid(args.points, args.stretch)
    check_output_dir("--out", args.out)
    scenario = load_scenario(args.scenario)
    if args.seed is not None:
        scenario = scenario.with_options(seed=args.seed)
    with Progress("pareto", args.quiet) as progress:  # on stderr; none with -q
        curve = pareto(scenario, args.points, args.stretch, progress.update)
    args.out.mkdir(parents=True, exist_ok=True)
    table = markdown(curve)
    (args.out / "pareto.md").write_text(table)
    rows = curve.rows()
    with (args.out / "pareto.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    summary = {
        "scenario": curve.scenario,
        "robot": curve.robot,
        "energy_model": curve.energy_model,
        "fastest_s": curve.fastest_s,
        "free_duration_s": curve.free_duration_s,
        "free_energy_J": curve.free_energy_J,
        "optimum": {
            m: None if curve.optimum(m) is None else curve.optimum(m).duration_s
            for m in ("deplan", "straight", "paper loop")
        },
        "points": rows,
    }
    (args.out / "pareto.json").write_text(json.dumps(summary, indent=1))
    pareto_figure(curve).savefig(args.out / "pareto.png")
    console.print(table, markup=False, soft_wrap=True)
    console.print(f"wrote {args.out / 'pareto.png'}, pareto.md, pareto.csv, pareto.json")
    return EXIT_OK
