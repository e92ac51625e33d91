"""Run planners over scenario suites; one row per (scenario, planner, seed), and summaries.

Every plan is scored by the independent validator (:mod:`deplan.validate`):
a run succeeds when the planner says ``reached`` *and* the validator finds the
plan valid.  Energies and path lengths are summarised over successful runs
only (a failed run's energy measures a different motion); times and
evaluations over all runs.
"""

from __future__ import annotations

import json
import logging
import math
import os
import statistics
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np

from deplan.bench import executors, online_contenders
from deplan.bench.contenders import CONTENDERS, contender
from deplan.bench.fair import energy_fields
from deplan.bench.jobs import (
    Job,
    family_of,
    job_fields,
    job_scenario,
    match_done,
    scenario_digest,
)
from deplan.errors import lookup
from deplan.io.plan_file import parse_plan, plan_to_dict
from deplan.numbers import finite_or_none
from deplan.validate import validate_plan

log = logging.getLogger(__name__)


def run_one(job: Job) -> dict:
    """Plan the job's scenario with its planner (the scenario read with the job's seed and
    overrides, :func:`deplan.bench.jobs.job_scenario`), validate it, and return its row."""
    planner_name, seed = job.planner, job.seed
    path, scenario = job_scenario(job)
    plan = contender(planner_name).run(scenario)
    doc = plan_to_dict(plan)
    report = validate_plan(parse_plan(doc, path))
    metrics = report.metrics
    return {
        "scenario": path.name,
        "family": family_of(scenario.name, path),
        "robot": scenario.robot.name,
        "planner": planner_name,
        "seed": seed,
        "status": plan.status,
        # a plan its own check found colliding is not valid, whatever the validator's
        # coarser samples saw
        "valid": report.valid and plan.status != "collision",
        "collision_free": report.checks["collision_free"] and plan.status != "collision",
        "success": plan.status == "reached" and report.valid,
        "goal_error_m": report.goal_error_m,
        "steps": metrics.steps,
        "time_to_goal_s": metrics.duration_s if plan.status == "reached" else None,
        "joint_path_length_rad": metrics.joint_path_length_rad,
        "ee_path_length_m": metrics.ee_path_length_m,
        "min_clearance_m": None if math.isinf(report.min_clearance_m) else report.min_clearance_m,
        "energy_proxy_J": doc["energy_proxy_J"],
        "energy_J": metrics.energy.energy,
        **energy_fields(scenario, plan, metrics),
        "peak_torque_Nm": float(metrics.energy.peak_torque.max(initial=0.0)),
        "duration_s": float(plan.t[-1]) if len(plan.t) else 0.0,
        **{
            f"peak_{name}_fraction": finite_or_none(report.peak_fractions.get(name))
            for name in ("velocity", "acceleration", "effort")
        },
        "planning_time_s": plan.planning_time_s,
        "evaluations": plan.evaluations,
    }


def scenario_files(paths: Iterable[str | Path]) -> list[Path]:
    """The ``.toml`` files named, and those in folders named (sorted)."""
    out: list[Path] = []
    for p in map(Path, paths):
        out += sorted(p.glob("*.toml")) if p.is_dir() else [p]
    return out


#: the row fields that measure wall-clock time: they differ between two runs of one job
#: (everything else in a row is the same for the same scenario, planner and seed, whichever
#: executor ran it, except for planners that are not bit-reproducible, see docs/cluster.md,
#: and the online loop on its wall clock); the online rows' compute per tick among them
TIMING_FIELDS = ("planning_time_s", *online_contenders.TIMING_FIELDS)


def without_timing(row: dict) -> dict:
    """``row`` less its :data:`TIMING_FIELDS`: what two runs of one job agree on."""
    return {k: v for k, v in row.items() if k not in TIMING_FIELDS}


def run_job(tagged: tuple[Job, dict]) -> dict:
    """:func:`run_one` of a job, its row completed with the job's
    :data:`deplan.bench.jobs.JOB_FIELDS` (what a resumed run checks the row against) and
    with None for the :data:`TIMING_FIELDS` its planner does not measure."""
    job, fields = tagged
    row = _row_of(job)
    return {**row, **{k: None for k in TIMING_FIELDS if k not in row}, **fields}


def _row_of(job: Job) -> dict:
    """The row of ``job``: an online contender's (:mod:`deplan.bench.online_contenders`),
    or :func:`run_one`'s."""
    if online_contenders.is_online(job.planner):
        return online_contenders.run_one(job)
    return run_one(job)


def check_planners(
    planners: list[str], max_steps: int | None = None, duration: float | None = None
) -> None:
    """Refuse an unknown planner name (the message lists the offline planners and the
    online contenders), and ``max_steps`` and ``duration`` overrides an online contender
    cannot use."""
    known = {**CONTENDERS, **online_contenders.CONTENDERS}
    for name in planners:
        lookup(known, name, "planner")
    online_contenders.check_overrides(planners, max_steps, duration)


def run_suite(
    paths: Iterable[str | Path],
    planners: list[str],
    seeds: list[int],
    jobs: int = 1,
    on_row: Callable[[dict], None] | None = None,
    max_steps: int | None = None,
    *,
    duration: float | None = None,
    executor: str = "local",
    scheduler: str | None = None,
    done: Iterable[dict] = (),
) -> list[dict]:
    """Every (scenario, planner, seed); rows in job order.  ``max_steps`` and ``duration``
    (s: ``[planner] duration``, every motion lasting that long) override every scenario's.

    ``executor`` (see :mod:`deplan.bench.executors`) runs the jobs, ``jobs`` at a time
    (processes here, or a local dask cluster's workers), or on the dask cluster at
    ``scheduler``.  ``on_row`` gets each new row as it finishes (completion order).
    ``done`` holds the rows of an interrupted run of this suite (a ``.partial`` file's):
    their jobs are not run again, and they take their place in the rows returned."""
    check_planners(planners, max_steps, duration)  # unknown names fail before anything runs
    chosen = executors.executor(executor)
    executors.check_scheduler(chosen, scheduler)
    options = executors.ExecutorOptions(jobs=max(1, jobs), scheduler=scheduler)
    files = [p.absolute() for p in scenario_files(paths)]  # workers may start elsewhere
    digests = {p: scenario_digest(p) for p in files}
    work: list[Job] = [
        Job(str(p), name, s, max_steps, duration) for p in files for name in planners for s in seeds
    ]
    tagged = [(job, job_fields(job, digests[Path(job.scenario)])) for job in work]
    rows = match_done(work, [f["scenario_sha256"] for _, f in tagged], list(done))
    if rows:
        log.info("resuming: %d of %d jobs done already", len(rows), len(work))
    todo = [i for i in range(len(work)) if i not in rows]
    for k, row in chosen.load()(run_job, [tagged[i] for i in todo], options):
        rows[todo[k]] = row
        if on_row:
            on_row(row)
    return [rows[i] for i in range(len(work))]


def write_rows(rows: list[dict], path: str | Path) -> Path:
    path = Path(path)
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    return path


def read_rows(path: str | Path) -> list[dict]:
    return [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]


def _median(values: list[float]) -> float | None:
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def _p95(values: list[float]) -> float | None:
    values = [v for v in values if v is not None]
    return float(np.percentile(values, 95)) if values else None


def planned_energy(row: dict) -> float | None:
    """A row's energy in its own energy model (J): electrical where the row has it."""
    if row.get("energy_model") == "electrical" and row.get("energy_electrical_J") is not None:
        return row["energy_electrical_J"]
    return row.get("energy_mechanical_J", row.get("energy_J"))


def _paired_energy(group: list[dict], reference: dict[tuple, dict]) -> tuple[float | None, int]:
    """Median of ``E / E_ref - 1`` (each in its energy model) over the runs (scenario, seed)
    where both this planner and the reference planner succeeded with motions of the same
    duration (:func:`same_duration`), and how many such pairs there were: energies of
    motions of different durations are not compared (``deplan bench run --duration``
    makes them equal)."""
    ratios = []
    for r in group:
        ref = reference.get((r["scenario"], r["seed"]))
        if r["success"] and ref is not None and ref["success"] and same_duration(r, ref):
            mine, theirs = planned_energy(r), planned_energy(ref)
            if mine is not None and theirs and theirs > 0:
                ratios.append(mine / theirs - 1.0)
    return (statistics.median(ratios) if ratios else None), len(ratios)


def same_duration(row: dict, other: dict, tolerance: float = 1e-3) -> bool:
    """Whether two rows' motions last as long, within ``tolerance`` s (false when either
    duration is unknown)."""
    a, b = row.get("duration_s"), other.get("duration_s")
    return a is not None and b is not None and abs(a - b) <= tolerance


def _vs_straight(good: list[dict], clear_only: bool = False) -> list[float]:
    """``E / E_straight - 1`` of the successful runs: each against the straight joint motion
    to its own end configuration lasting as long (the same-duration reference); with
    ``clear_only`` only where that straight motion is itself a valid plan (within the
    limits, clear of the obstacles by the safety margin: ``straight_clear``)."""
    return [
        planned_energy(r) / r["straight_energy_J"] - 1.0
        for r in good
        if r.get("straight_energy_J")
        and planned_energy(r) is not None
        and (r.get("straight_clear") or not clear_only)
    ]


def _energy_model(rows: list[dict]) -> str | None:
    models = {r.get("energy_model", "mechanical") for r in rows}
    return models.pop() if len(models) == 1 else ("mixed" if models else None)


def summarise(rows: list[dict], reference: str | None = None) -> list[dict]:
    """One summary per (robot, family, planner), in first-seen order.

    ``reference`` (default: the first planner in the rows) is the planner every other one's
    energy is compared with, run by run on the runs both got right (``energy_vs_ref``)."""
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault((row["robot"], row["family"], row["planner"]), []).append(row)
    reference = reference or (rows[0]["planner"] if rows else None)
    out = []
    for (robot, family, planner), group in groups.items():
        good = [r for r in group if r["success"]]
        ref_rows = {
            (r["scenario"], r["seed"]): r for r in groups.get((robot, family, reference), [])
        }
        vs_ref, pairs = _paired_energy(group, ref_rows)
        out.append(
            {
                "robot": robot,
                "family": family,
                "planner": planner,
                "runs": len(group),
                "success_pct": 100.0 * len(good) / len(group),
                "collisions": sum(
                    r["status"] == "collision" or (not r["valid"] and r["status"] != "not_reached")
                    for r in group
                ),
                "median_time_s": _median([r["planning_time_s"] for r in group]),
                "p95_time_s": _p95([r["planning_time_s"] for r in group]),
                "median_energy_J": _median([r["energy_J"] for r in good]),
                "energy_model": _energy_model(good),
                "median_electrical_J": _median([r.get("energy_electrical_J") for r in good]),
                "median_mechanical_J": _median(
                    [r.get("energy_mechanical_J", r["energy_J"]) for r in good]
                ),
                "energy_vs_straight": _median(_vs_straight(good)),
                "energy_vs_clear_straight": _median(_vs_straight(good, True)),
                "worst_vs_clear_straight": max(_vs_straight(good, True), default=None),
                "clear_straight_runs": len(_vs_straight(good, True)),
                "median_duration_s": _median(
                    [r.get("duration_s") for r in good if r.get("duration_s") is not None]
                ),
                "median_path_rad": _median([r["joint_path_length_rad"] for r in good]),
                "median_ee_path_m": _median([r["ee_path_length_m"] for r in good]),
                "min_clearance_m": min(
                    (r["min_clearance_m"] for r in group if r["min_clearance_m"] is not None),
                    default=None,
                ),
                "median_evaluations": _median([r["evaluations"] for r in group]),
                **{
                    f"max_peak_{name}_fraction": max(
                        (
                            r[f"peak_{name}_fraction"]
                            for r in group
                            if r.get(f"peak_{name}_fraction") is not None
                        ),
                        default=None,
                    )
                    for name in ("velocity", "acceleration", "effort")
                },
                "reference": reference,
                "energy_vs_ref": None if planner == reference else vs_ref,
                "pairs_with_ref": pairs,
            }
        )
    return out


def _fmt(value, spec: str, unit: str = "") -> str:
    return "–" if value is None else f"{value:{spec}}{unit}"


def _peaks(summary: dict) -> str:
    """``v / a / effort``: each limit's largest peak fraction over the group's runs."""
    return " / ".join(
        _fmt(summary.get(f"max_peak_{name}_fraction"), ".2f")
        for name in ("velocity", "acceleration", "effort")
    )


def markdown(summary: list[dict]) -> str:
    """The summary as a markdown table.  Energies are medians over the successful runs,
    electrical and mechanical, with the median duration beside them.  "vs straight, same
    duration" is the median of each run's energy (its energy model) against the straight
    joint motion to its own end configuration lasting as long; "energy vs REF" the median,
    over the runs both got right with motions of the same duration, of each run's energy
    against the reference planner's on the same scenario and seed (with the number of such
    runs; ``deplan bench run --duration`` makes every duration equal).  This is the wide
    table (``deplan bench report --wide``); :func:`deplan.bench.summary_view.narrow` is
    the terminal's.  "where clear" counts only the runs whose
    straight motion is a valid plan itself (``straight_clear``)."""
    reference = summary[0]["reference"] if summary else "?"
    lines = [
        "| robot | family | planner | runs | success | collisions | median time (s) | "
        "p95 time (s) | median electrical (J) | median mechanical (J) | median duration (s) | "
        "vs straight, same duration: all / where clear / worst where clear (runs) | "
        "energy vs " + str(reference) + ", same duration (paired runs) | "
        "median joint path (rad) | median EE path (m) | min clearance (mm) | "
        "median evaluations | max peak fraction v / a / effort |",
        "|---|---|---|" + "---:|" * 15,
    ]
    for s in summary:
        clearance = None if s["min_clearance_m"] is None else s["min_clearance_m"] * 1000
        vs = s["energy_vs_ref"]
        paired = "–" if vs is None else f"{100 * vs:+.0f} % ({s['pairs_with_ref']})"
        straight = (
            " / ".join(
                "–" if s.get(key) is None else f"{100 * s[key]:+.0f} %"
                for key in (
                    "energy_vs_straight",
                    "energy_vs_clear_straight",
                    "worst_vs_clear_straight",
                )
            )
            + f" ({s.get('clear_straight_runs', 0)})"
        )
        mechanical = s.get("median_mechanical_J", s["median_energy_J"])
        lines.append(
            f"| {s['robot']} | {s['family']} | {s['planner']} | {s['runs']} | "
            f"{s['success_pct']:.0f} % | {s['collisions']} | {_fmt(s['median_time_s'], '.2f')} | "
            f"{_fmt(s['p95_time_s'], '.2f')} | {_fmt(s.get('median_electrical_J'), '.1f')} | "
            f"{_fmt(mechanical, '.1f')} | {_fmt(s.get('median_duration_s'), '.2f')} | "
            f"{straight} | {paired} | "
            f"{_fmt(s['median_path_rad'], '.2f')} | {_fmt(s['median_ee_path_m'], '.2f')} | "
            f"{_fmt(clearance, '.0f')} | {_fmt(s['median_evaluations'], ',.0f')} | "
            f"{_peaks(s)} |"
        )
    return "\n".join(lines) + "\n"


def default_jobs() -> int:
    return max(1, (os.cpu_count() or 1))
