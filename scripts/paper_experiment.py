"""The paper's experiment, redone: success rate on seeded random scenarios of its kind.

The paper reports "average almost 98.72 % accuracy to reach the goal point
with error less than 0.1" for its 3-DOF arm among 3 moving obstacles, in
relative units.  We take the upper-arm length L2 as that unit (0.1 L2 =
4.3 cm) and also report the 1 cm criterion; a run counts only if the path is
collision-free under the continuous check (deplan.collision.path_check), whatever
obstacle model drove the search.  Scenarios: deplan.bench.scenario_gen, family
"paper" (3 spheres of radius 5-15 cm at 5-25 cm/s, one crossing the
straight end-effector route while the arm moves).

Usage::

    python scripts/paper_experiment.py [--scenarios 100] [--seed 2026] [--jobs 2]
        [--methods path,rescue,greedy] [--models clearance,paper,paper-basic]

Prints a markdown table; ``--rows FILE`` writes one JSON line per run.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import platform
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import deplan
from deplan.bench.scenario_gen import PAPER, random_scenario
from deplan.config.planner_options import PlannerOptions
from deplan.planning.cost import OBSTACLE_MODELS
from deplan.robot import load_robot

ROOT = Path(__file__).resolve().parents[1]
URDF = ROOT / "urdf" / "arm3dof.urdf"
LIMIT_TOLERANCE = 1e-3  # rad: a joint this close to its limit at the end is "pinned"


def run_one(args: tuple[int, int, str, int, str]) -> dict:
    index, seed, model, max_steps, method = args
    logging.getLogger("numba").setLevel(logging.WARNING)
    robot = load_robot(URDF, "ee")
    rng = np.random.default_rng([seed, index])
    options = PlannerOptions(backend="analytic", max_steps=max_steps, seed=index, method=method)
    scenario = random_scenario(robot, rng, PAPER, options)
    scenario = scenario.with_options(cost=dataclasses.replace(options.cost, obstacle_model=model))
    plan = deplan.plan(scenario)
    free = plan.path_check is not None and plan.path_check.collision_free
    pinned = bool(
        np.any(np.minimum(plan.q[-1] - robot.lower, robot.upper - plan.q[-1]) < LIMIT_TOLERANCE)
    )
    return {
        "scenario": index,
        "model": model,
        "method": method,
        "status": plan.status,
        "goal_error_m": plan.goal_error,
        "collision_free": free,
        "pinned_at_limit": pinned,
        "steps": plan.steps,
        "planning_time_s": plan.planning_time_s,
        "min_clearance_m": None if plan.path_check is None else plan.path_check.min_clearance,
    }


def summarise(rows: list[dict], unit: float) -> list[str]:
    lines = [
        "| method / obstacle model | success, error < 0.1 L2 (4.3 cm) | success, error <= 1 cm | "
        "collisions | stalled (not reached, no collision) | of which a joint pinned at a limit | "
        "median steps (successes) | median planning time (s) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for method, model in dict.fromkeys((r["method"], r["model"]) for r in rows):
        mine = [r for r in rows if r["model"] == model and r["method"] == method]
        n = len(mine)
        paper_ok = [r for r in mine if r["collision_free"] and r["goal_error_m"] < 0.1 * unit]
        cm_ok = [r for r in mine if r["status"] == "reached"]
        collided = [r for r in mine if not r["collision_free"]]
        stalled = [r for r in mine if r["status"] == "not_reached"]
        pinned = [r for r in stalled if r["pinned_at_limit"]]
        steps = statistics.median([r["steps"] for r in cm_ok]) if cm_ok else float("nan")
        t = statistics.median([r["planning_time_s"] for r in mine])
        lines.append(
            f"| {method} / {model} | {100 * len(paper_ok) / n:.1f} % ({len(paper_ok)}/{n}) | "
            f"{100 * len(cm_ok) / n:.1f} % | {len(collided)} | {len(stalled)} | {len(pinned)} | "
            f"{steps:.0f} | {t:.2f} |"
        )
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", type=int, default=100)
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--max-steps", type=int, default=150)
    parser.add_argument("--rows", type=Path, help="write one JSON line per run here")
    parser.add_argument(
        "--methods",
        default=PlannerOptions().method,
        help="planner methods, comma separated: path (the default), rescue, greedy",
    )
    parser.add_argument(
        "--models", default=",".join(OBSTACLE_MODELS), help="obstacle models, comma separated"
    )
    args = parser.parse_args()

    methods = [m for m in args.methods.split(",") if m]
    models = [m for m in args.models.split(",") if m]
    jobs = [
        (i, args.seed, model, args.max_steps, method)
        for i in range(args.scenarios)
        for method in methods
        for model in models
    ]
    began = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        rows = list(pool.map(run_one, jobs, chunksize=4))
    elapsed = time.perf_counter() - began
    if args.rows:
        args.rows.write_text("".join(json.dumps(r) + "\n" for r in rows))
    unit = 0.4318  # L2 of urdf/arm3dof.urdf, the paper's length unit here
    print(f"# Paper experiment: {args.scenarios} random 'paper' scenarios, seed {args.seed}\n")
    print("\n".join(summarise(rows, unit)))
    print(
        f"\nThe paper reports 98.72 % (error < 0.1). Analytic backend, DE 150 x 100, "
        f"CR 0.96, F 0.5; {len(rows)} plans in {elapsed:.0f} s with {args.jobs} jobs on "
        f"{platform.machine()} / Python {platform.python_version()}."
    )


if __name__ == "__main__":
    main()
