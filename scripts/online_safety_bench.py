"""Collisions while moving, success and compute of the closed loop with its safety certificate.

    python scripts/online_safety_bench.py --mode safety --out DIR [--jobs 2] [--limit-min M]
        [--first K]
    python scripts/online_safety_bench.py --mode compute --out DIR
    python scripts/online_safety_bench.py --mode safety|compute --out DIR --report

Generates the scenarios into ``DIR/scenarios`` (``random-obstacles`` and ``interceptor``
families of ``deplan bench generate``, suite seed 0; each file's ``[online]
max_obstacle_speed`` is the family's speed bound, so the certificate's assumption holds)
and runs each in the closed loop (``deplan.simulate``, the scenario's ``[online]`` table).

``--mode safety`` (deterministic: ``clock = "evaluations"``, ``--jobs`` processes) runs
:data:`GRID` and prints, per arm, family, obstacle count N, speed bound, radius and
planner: runs, successes, collisions while moving, runs hit at rest (and their collisions),
runs where the arm never left its start, runs within the certificate's assumptions
(obstacles never faster than the bound), overruns, and the medians over the successes of
the time to goal (s) and of the executed mechanical and electrical energy (J); then the
total of runs within the bound and their collisions while moving (the certificate's claim:
none). A collision while moving within the bound is a certificate bug: its scenario and run
record (``run.to_json``) are saved under ``DIR/bugs``.

``--mode compute`` (``clock = "wall"``, one process; a short warm-up run per arm and
planner first, so that compiling is not counted) prints the compute per tick (ms, p50 /
p95 / max over all ticks that planned) and the overruns at the default 0.1 s period, for
greedy and rescue on :data:`COMPUTE_ARMS`, ``random-obstacles`` N = 10 at 0.5 m/s, 5 cm.

Per-run rows go to ``DIR/safety.jsonl`` or ``DIR/compute.jsonl``; a run already there is
not run again (so an interrupted mode resumes), and ``--report`` re-prints the tables
from them.  Wall-clock figures depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import json
import logging
import shutil
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from online_bench import electrical_energy  # scripts/ is the script's own folder

from deplan.bench import suites
from deplan.config.planner_options import PlannerOptions
from deplan.config.scenario import load_scenario
from deplan.config.scenario_writer import write_scenario
from deplan.online import online_options, simulate
from deplan.robot.loading import load_known

#: the suite seed of every generated scenario (``deplan bench generate --seed``)
SEED = 0
#: arms beyond ``deplan bench generate``'s suite arms, drawn here with the same rules
EXTRA_ARMS = ("xarm7",)
ARMS = (*suites.SUITE_ROBOTS, *EXTRA_ARMS)
COMPUTE_ARMS = ("arm3dof", "ur5", "panda", "xarm7")
RO, IC = "random-obstacles", "interceptor"


@dataclass(frozen=True)
class Cell:
    """A set of runs: ``count`` scenarios (k = 0 .. count - 1) of one family, N, speed
    bound (m/s) and radius (m) on one arm, each run by every planner of ``planners``."""

    arm: str
    family: str
    n: int
    speed: float
    radius: float
    planners: tuple[str, ...]
    count: int


def _grid() -> list[Cell]:
    both, greedy = ("greedy", "rescue"), ("greedy",)
    cells = []
    # seeds of random N = 10, interceptor N = 5, interceptor N = 10, each curve point; the
    # curve's Ns (a ur5 run at N = 50 that does not arrive costs about 10 minutes here)
    for arm, main, inter, inter10, curve, ns in (
        ("arm3dof", 20, 15, 5, 3, (1, 10, 20, 50)),
        ("ur5", 2, 2, 0, 1, (1, 10, 20)),
    ):
        cells.append(Cell(arm, RO, 10, 0.5, 0.05, both, main))
        cells.append(Cell(arm, IC, 5, 0.5, 0.05, both, inter))
        if inter10:
            cells.append(Cell(arm, IC, 10, 0.5, 0.05, both, inter10))
        for n in ns:
            cells += [Cell(arm, RO, n, v, 0.05, greedy, curve) for v in (0.5, 1.6)]
        cells += [Cell(arm, RO, n, 1.6, 0.01, greedy, curve) for n in ns]
    for arm in ("panda", "xarm7"):
        cells += [Cell(arm, RO, 10, 0.5, 0.05, greedy, 1), Cell(arm, IC, 5, 0.5, 0.05, greedy, 1)]
    return cells


#: the safety mode's runs, sized to about 45 minutes with 2 processes on a shared 2-core VM
#: (a ur5, panda or xarm7 run that does not arrive costs 1.5-5 minutes there)
GRID = _grid()


def tasks(cells: list[Cell]) -> list[tuple]:
    """Every run ``(arm, family, n, speed, radius, planner, k)`` of ``cells`` once, seed
    by seed (k first), so that a run cut short by ``--limit-min`` covers every cell."""
    seen: dict[tuple, None] = {}
    for k in range(max(c.count for c in cells)):
        for c in cells:
            for planner in c.planners:
                if k < c.count:
                    seen.setdefault((c.arm, c.family, c.n, c.speed, c.radius, planner, k))
    return list(seen)


def scenario_path(out: Path, arm, family, n, speed, radius, k) -> Path:
    """Where scenario ``k`` of a cell lies: ``deplan bench generate``'s file name, in a folder
    per speed bound and radius."""
    return out / "scenarios" / f"v{speed:g}-r{radius:g}" / f"{arm}-{family}-n{n}-{k:03d}.toml"


def generate(out: Path, todo: list[tuple]) -> None:
    """Write the scenario files ``todo`` needs that are not there yet: the suite arms' with
    :func:`deplan.bench.suites.generate` (the files ``deplan bench generate FOLDER --families
    F --robots ARM --obstacles N --max-speed V --radius R --count C --seed 0`` writes), the
    :data:`EXTRA_ARMS`' by the same rules with the arm's index in :data:`ARMS`."""
    sets: dict[tuple, int] = {}
    for arm, family, n, speed, radius, _, k in todo:
        if not scenario_path(out, arm, family, n, speed, radius, k).exists():
            key = (arm, family, n, speed, radius)
            sets[key] = max(sets.get(key, 0), k + 1)
    for (arm, family, n, speed, radius), count in sets.items():
        folder = scenario_path(out, arm, family, n, speed, radius, 0).parent
        if arm in suites.SUITE_ROBOTS:
            suites.generate(folder, [arm], [family], count, SEED, 150, [n], speed, radius)
        else:
            _generate_extra(folder, arm, family, n, speed, radius, count)


def _generate_extra(folder: Path, arm, family, n, speed, radius, count) -> None:
    robot = load_known(arm)[1]
    [(label, _, fam)] = suites.variants(family, [n], speed, radius)
    f, r = list(suites.FAMILIES).index(family), ARMS.index(arm)
    folder.mkdir(parents=True, exist_ok=True)
    for k in range(count):
        rng = np.random.default_rng([SEED, r, f, n, k])
        options = PlannerOptions(backend="kernel", max_steps=150, seed=k)
        scenario = replace(suites.draw(robot, rng, fam, options), name=f"{label}-{k:03d}")
        text = f"{arm}, family {label}, seed {SEED}, scenario {k}; "
        write_scenario(scenario, folder / f"{arm}-{label}-{k:03d}.toml",
                       text + fam.description(robot, options))  # fmt: skip


def run_one(task: tuple, out: str, clock: str) -> dict:
    """Run one task in the closed loop and return its row; a collision while moving within
    the certificate's assumptions saves the scenario and the run under ``out/bugs``."""
    arm, family, n, speed, radius, planner, k = task
    path = scenario_path(Path(out), *task[:5], k)
    scenario = load_scenario(path)
    run = simulate(scenario, online_options(scenario, {"clock": clock, "planner": planner}))
    s = run.summary
    row = dict(zip(("arm", "family", "n", "speed", "radius", "planner", "k"), task))
    row |= {key: s[key] for key in (
        "success", "arrived", "collisions_moving", "collisions_at_rest", "within_assumptions",
        "obstacle_top_speed_mps", "max_obstacle_speed_mps", "overruns", "ticks", "duration_s",
        "energy_J", "min_clearance_m", "goal_error_m", "statuses", "simulation_time_s",
    )}  # fmt: skip
    electrical = electrical_energy(run)
    row["energy_electrical_J"] = None if np.isnan(electrical) else electrical
    row["compute_ms"] = [round(t.compute_s * 1000, 3) for t in run.ticks if t.evaluations > 0]
    row["scenario"] = str(path)
    if s["within_assumptions"] and s["collisions_moving"]:
        bugs = Path(out) / "bugs"
        bugs.mkdir(exist_ok=True)
        shutil.copy(path, bugs / path.name)
        name = f"{path.stem}-v{speed:g}-r{radius:g}-{planner}.json"
        row["bug_run"] = str(run.to_json(bugs / name))
        logging.error("COLLISION WHILE MOVING within the bound: %s %s", path, planner)
    return row


def read_rows(path: Path) -> list[dict]:
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def key_of(row: dict) -> tuple:
    return tuple(row[k] for k in ("arm", "family", "n", "speed", "radius", "planner", "k"))


def run_safety(out: Path, jobs: int, limit_min: float | None, first: int | None) -> None:
    """Run :data:`GRID`'s tasks (only seeds k < ``first`` when given) not yet in
    ``out/safety.jsonl`` on ``jobs`` processes, streaming rows to it; no new task starts
    after ``limit_min`` minutes."""
    rows_path = out / "safety.jsonl"
    done = {key_of(r) for r in read_rows(rows_path)}
    todo = [t for t in tasks(GRID) if t not in done and (first is None or t[-1] < first)]
    generate(out, todo)
    began, pending = time.perf_counter(), set()
    print(f"{len(todo)} runs to do ({len(done)} done)", flush=True)
    with ProcessPoolExecutor(max_workers=jobs) as pool, rows_path.open("a") as sink:
        while todo or pending:
            late = limit_min is not None and time.perf_counter() - began > 60 * limit_min
            while todo and len(pending) < jobs and not late:
                pending.add(pool.submit(run_one, todo.pop(0), str(out), "evaluations"))
            if not pending:
                break
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                row = future.result()
                sink.write(json.dumps(row) + "\n")
                sink.flush()
                print(f"{time.perf_counter() - began:7.0f} s  {_brief(row)}", flush=True)
    if todo:
        print(f"stopped at the time limit: {len(todo)} runs not started", flush=True)


def _brief(row: dict) -> str:
    cell = f"{row['arm']} {row['family']} n{row['n']} v{row['speed']:g} r{row['radius']:g}"
    return (
        f"{cell} {row['planner']} k{row['k']}: success {row['success']}, collisions "
        f"{row['collisions_moving']}/{row['collisions_at_rest']}, within "
        f"{row['within_assumptions']}, {row['duration_s']:.1f} s, "
        f"{row['simulation_time_s']:.0f} s compute"
    )


def run_compute(out: Path, seeds: int) -> None:
    """The compute mode: per arm a warm-up run of each planner (2 s of simulated time, not
    recorded), then ``seeds`` runs of each planner, on the wall clock, one process."""
    rows_path = out / "compute.jsonl"
    done = {key_of(r) for r in read_rows(rows_path)}
    for arm in COMPUTE_ARMS:
        todo = [(arm, RO, 10, 0.5, 0.05, p, k) for p in ("greedy", "rescue") for k in range(seeds)]
        todo = [t for t in todo if t not in done]
        if not todo:
            continue
        generate(out, todo)
        for planner in ("greedy", "rescue"):
            scenario = load_scenario(scenario_path(out, arm, RO, 10, 0.5, 0.05, 0))
            warm = {"clock": "wall", "planner": planner, "deadline": 2.0}
            simulate(scenario, online_options(scenario, warm))
        for task in todo:
            row = run_one(task, str(out), "wall")
            with rows_path.open("a") as sink:
                sink.write(json.dumps(row) + "\n")
            print(_brief(row), flush=True)


def _median(values) -> str:
    values = [v for v in values if v is not None]
    return f"{np.median(values):.1f}" if values else "–"


def safety_table(rows: list[dict]) -> str:
    """The safety mode's table (markdown) and its closing line."""
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault(key_of(row)[:6], []).append(row)
    lines = [
        "| arm | family | N | v max (m/s) | radius (m) | planner | runs | success | "
        "collisions moving | hit at rest: runs (collisions) | never moved | within bound | "
        "overruns | time to goal (s) | energy mech. (J) | energy elec. (J) |",
        "|---|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    order = {arm: i for i, arm in enumerate(ARMS)}
    for key in sorted(groups, key=lambda g: (order[g[0]], g[1] != RO, g[3], -g[4], g[2], g[5])):
        group = groups[key]
        wins = [r for r in group if r["success"]]
        arm, family, n, speed, radius, planner = key
        lines.append(
            f"| {arm} | {family} | {n} | {speed:g} | {radius:g} | {planner} | {len(group)} | "
            f"{len(wins)} ({100 * len(wins) / len(group):.0f} %) | "
            f"{sum(r['collisions_moving'] for r in group)} | "
            f"{sum(r['collisions_at_rest'] > 0 for r in group)} "
            f"({sum(r['collisions_at_rest'] for r in group)}) | "
            f"{sum(r['duration_s'] == 0 for r in group)} | "
            f"{sum(r['within_assumptions'] for r in group)} | "
            f"{sum(r['overruns'] for r in group)} | "
            f"{_median(r['duration_s'] for r in wins)} | "
            f"{_median(r['energy_J'] for r in wins)} | "
            f"{_median(r['energy_electrical_J'] for r in wins)} |"
        )
    within = [r for r in rows if r["within_assumptions"]]
    moving = sum(r["collisions_moving"] for r in within)
    inter = [r for r in within if r["family"] == IC]
    lines += ["", (
        f"Within the bound: {len(within)} of {len(rows)} runs ({len(inter)} interceptor); "
        f"collisions while moving among them: {moving} "
        f"(interceptor: {sum(r['collisions_moving'] for r in inter)})."
    )]  # fmt: skip
    bugs = [r["bug_run"] for r in rows if r.get("bug_run")]
    if bugs:
        lines += ["", "Certificate bugs (collision while moving within the bound):", *bugs]
    return "\n".join(lines)


def compute_table(rows: list[dict]) -> str:
    """The compute mode's table (markdown): per arm and planner, over all its runs' ticks."""
    lines = [
        "| arm | planner | runs | ticks planned | p50 (ms) | p95 (ms) | max (ms) | overruns "
        "| success |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for arm in COMPUTE_ARMS:
        for planner in ("greedy", "rescue"):
            group = [r for r in rows if r["arm"] == arm and r["planner"] == planner]
            if not group:
                continue
            ms = np.array([t for r in group for t in r["compute_ms"]] or [0.0])
            lines.append(
                f"| {arm} | {planner} | {len(group)} | {len(ms)} | "
                f"{np.percentile(ms, 50):.1f} | {np.percentile(ms, 95):.1f} | {ms.max():.1f} | "
                f"{sum(r['overruns'] for r in group)} | {sum(r['success'] for r in group)} |"
            )
    return "\n".join(lines)


def sizes() -> str:
    """The sizes of :data:`GRID`: runs per cell, for the report."""
    return "\n".join(
        f"{c.arm} {c.family} N={c.n} v={c.speed:g} r={c.radius:g} "
        f"{'+'.join(c.planners)}: {c.count} seeds" for c in GRID
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", choices=("safety", "compute"), required=True)
    parser.add_argument("--out", type=Path, required=True, help="folder of scenarios and rows")
    parser.add_argument("--jobs", type=int, default=2, help="safety: processes (at most 2)")
    parser.add_argument("--limit-min", type=float, help="safety: start no run after this")
    parser.add_argument("--first", type=int, help="safety: only seeds k < FIRST (sizing)")
    parser.add_argument("--seeds", type=int, default=3, help="compute: runs per arm, planner")
    parser.add_argument("--report", action="store_true", help="only print the tables")
    parser.add_argument("--sizes", action="store_true", help="print the grid's sizes")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    if args.sizes:
        print(sizes(), f"\n{len(tasks(GRID))} runs", sep="")
        return
    args.out.mkdir(parents=True, exist_ok=True)
    if args.mode == "safety":
        if not args.report:
            run_safety(args.out, min(args.jobs, 2), args.limit_min, args.first)
        print(safety_table(read_rows(args.out / "safety.jsonl")))
    else:
        if not args.report:
            run_compute(args.out, args.seeds)
        print(compute_table(read_rows(args.out / "compute.jsonl")))


if __name__ == "__main__":
    main()
