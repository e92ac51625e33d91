"""``deplan bench generate|run|report``: scenario suites, planner comparisons, tables and plots.

* ``deplan bench generate OUT [--robots arm3dof,ur5] [--families static,paper,fast,crowded]
  [--count 10] [--seed 0]`` writes seeded scenario files (``--families random-obstacles``
  and ``interceptor`` also take ``--obstacles 1,2,5,10,20,50``, ``--max-speed 0.5``, m/s,
  and ``--radius``, m; ``--families mbm`` converts a MotionBenchMaker archive,
  ``--mbm-archive PATH [--mbm-margin 0.002]``);
* ``deplan bench run SUITE... [--planners deplan,straight] [--seeds 0-9] [--jobs N]
  [--out rows.jsonl] [--executor local|dask] [--scheduler ADDRESS] [--resume]`` runs
  planner x scenario x seed (here, or on a dask cluster), validates every plan, writes one
  row per run and prints the summary; ``--resume`` keeps the rows of an interrupted run;
  the online contenders (``--planners online-greedy,offline-path``,
  :mod:`deplan.bench.online_contenders`) run the closed loop or an offline plan executed
  blindly, and write online rows;
* ``deplan bench report rows.jsonl [--out DIR]`` writes the markdown table and PNG plots
  (for online rows: ``online.md``, success against the obstacle count, and
  ``online_success_vs_n.png``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from rich.console import Console

from deplan.cli.bench_generate import add_generate, generate
from deplan.cli.bench_generate import names as _names
from deplan.cli.common import EXIT_OK, Progress, check_output_dir, check_output_file
from deplan.errors import DeplanError

NAME = "bench"
HELP = "generate scenario suites, compare planners, report"


def seeds(text: str) -> list[int]:
    """``"0-9"``, ``"1,5,7"`` or a count ``"10"`` (= 0-9)."""
    try:
        if "-" in text:
            lo, hi = (int(x) for x in text.split("-", 1))
            values = list(range(lo, hi + 1))
        elif "," in text:
            values = [int(x) for x in _names(text)]
        else:
            values = list(range(int(text)))
    except ValueError:
        raise DeplanError(
            f"--seeds {text!r}: expected a count, a range like 0-9 or a list like 1,5,7"
        ) from None
    if not values and text.strip().isdigit():
        raise DeplanError(f"--seeds {text!r}: a count must be >= 1 (seed 0 alone is 0-0)")
    if not values or min(values) < 0:
        raise DeplanError(f"--seeds {text!r}: expected seeds >= 0")
    return values


def add_arguments(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="bench_command", required=True, parser_class=type(p))
    add_generate(sub)
    r = sub.add_parser("run", help="run planners on scenario files and validate every plan")
    r.add_argument("suite", nargs="+", type=Path, help="scenario files or folders of them")
    r.add_argument(
        "--planners",
        default="deplan,straight",
        help="comma-separated contenders, offline planners or online ones such as "
        "online-greedy,offline-path (an unknown name lists them)",
    )
    r.add_argument("--seeds", default="0-9", help="a count, a range 0-9 or a list 1,5,7")
    r.add_argument(
        "--jobs",
        type=int,
        help="worker processes, here or in a local dask cluster (default: one per CPU)",
    )
    r.add_argument("--max-steps", type=int, help="override every scenario's [planner] max_steps")
    r.add_argument(
        "--duration",
        type=float,
        metavar="SECONDS",
        help="set every scenario's [planner] duration: every planner's motion lasts this long",
    )
    r.add_argument("--out", type=Path, default=Path("bench-rows.jsonl"), help="rows (JSONL)")
    r.add_argument(
        "--executor",
        default="local",
        help="where the jobs run: local (processes here) or dask (a dask cluster; "
        'pip install "deplan[dask]")',
    )
    r.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="with --executor dask: the running scheduler to use, e.g. tcp://host:8786 "
        "(default: start a local cluster of --jobs workers)",
    )
    r.add_argument(
        "--resume",
        action="store_true",
        help="keep the rows of OUT.partial (an interrupted run of this suite) and run the rest",
    )
    o = sub.add_parser("report", help="markdown table and PNG plots from rows")
    o.add_argument("rows", type=Path, nargs="+", help="rows written by deplan bench run")
    o.add_argument(
        "--reference",
        help="planner the others' energies are compared with, run by run (default: the "
        "first; for online rows, offline-path); it applies to the rows of its kind",
    )
    o.add_argument("--out", type=Path, default=Path("bench-report"), help="folder")
    o.add_argument(
        "--wide",
        action="store_true",
        help="print the wide summary (every column, 18) instead of the terminal's narrow "
        "one; summary.md always holds the wide one",
    )


def _check_run_flags(args: argparse.Namespace, planners: list[str], console: Console) -> None:
    """Refuse bad ``run`` flags before any work (and before the partial file is touched)."""
    from deplan.bench import executors, runner

    if args.jobs is not None and args.jobs < 1:
        raise DeplanError(f"--jobs {args.jobs}: expected a number of workers >= 1")
    chosen = executors.executor(args.executor)
    if args.scheduler is not None and not chosen.takes_scheduler:
        raise DeplanError(
            f"--scheduler {args.scheduler}: only with --executor dask "
            f"(the executor is {args.executor})"
        )
    runner.check_planners(planners, args.max_steps, args.duration)
    if args.scheduler is not None and args.jobs is not None:
        console.print(f"--jobs {args.jobs} is not used with --scheduler: its workers run the jobs")


def _done_rows(args: argparse.Namespace, partial: Path, console: Console) -> list[dict]:
    """With ``--resume``, the rows of ``partial`` (rewritten without a line cut short, so
    that new rows start on a line of their own); else none."""
    from deplan.bench import jobs

    if not args.resume:
        return []
    if not partial.is_file():
        console.print(f"--resume: no {partial}; running every job")
        return []
    done = jobs.read_partial(partial)
    partial.write_text("".join(json.dumps(row) + "\n" for row in done))
    return done


def _run_suite(args: argparse.Namespace, console: Console) -> int:
    """``deplan bench run``: rows go to OUT.partial as they come (completion order) and to
    OUT, in job order, at the end."""
    from deplan.bench import runner

    check_output_file("--out", args.out)
    files = runner.scenario_files(args.suite)
    if not files:
        raise DeplanError(f"no scenario files in {', '.join(map(str, args.suite))}")
    planners, seed_list = _names(args.planners), seeds(args.seeds)
    _check_run_flags(args, planners, console)
    jobs = runner.default_jobs() if args.jobs is None else args.jobs
    partial = args.out.with_suffix(args.out.suffix + ".partial")
    done = _done_rows(args, partial, console)
    fresh = [not args.resume]  # without --resume, the first new row starts a new partial file
    total = len(files) * len(planners) * len(seed_list)
    with Progress("bench", getattr(args, "quiet", False), total) as progress:  # on stderr
        finished = [len(done)]
        progress.update("", finished[0])

        def tick(row: dict) -> None:
            with partial.open("w" if fresh[0] else "a") as handle:
                handle.write(json.dumps(row) + "\n")
            fresh[0] = False
            finished[0] += 1
            progress.update(f"{row['planner']} {row['scenario']} {row['status']}", finished[0])

        rows = runner.run_suite(
            files,
            planners,
            seed_list,
            jobs,
            on_row=tick,
            max_steps=args.max_steps,
            duration=args.duration,
            executor=args.executor,
            scheduler=args.scheduler,
            done=done,
        )
    runner.write_rows(rows, args.out)
    partial.unlink(missing_ok=True)
    _print_summaries(rows, console)
    resumed = f" ({len(done)} from {partial.name})" if done else ""
    console.print(f"wrote {len(rows)} rows to {args.out}{resumed}")
    return EXIT_OK


def _print_summaries(rows: list[dict], console: Console) -> None:
    """The offline rows' summary (the first offline planner the reference) and the online
    contenders' report, for the kinds of rows there are."""
    from deplan.bench import online_report, runner, summary_view

    offline, online = online_report.split(rows)
    if offline:
        console.print(summary_view.narrow(runner.summarise(offline)), markup=False)
    if online:
        console.print(online_report.markdown(online), markup=False)


def _write_reports(rows: list[dict], args: argparse.Namespace, console: Console) -> None:
    """``deplan bench report``'s files: the offline summary and plots for offline rows, the
    online report for the online contenders' rows; ``--reference`` applies to its kind."""
    from deplan.bench import online_report, runner, summary_view
    from deplan.bench import report as figures

    offline, online = online_report.split(rows)
    written = []
    if offline:
        names = {r["planner"] for r in offline}
        reference = args.reference if args.reference in names else None
        summary = runner.summarise(offline, reference)
        (args.out / "summary.md").write_text(runner.markdown(summary))
        figures.energy_vs_success(summary, args.out / "energy_vs_success.png")
        figures.planning_time_boxes(offline, args.out / "planning_time.png")
        table = runner.markdown(summary) if args.wide else summary_view.narrow(summary)
        console.print(table, markup=False)
        written += ["summary.md", "energy_vs_success.png", "planning_time.png"]
    if online:
        names = {r["planner"] for r in online}
        reference = args.reference if args.reference in names else online_report.REFERENCE
        paths = online_report.write_report(online, args.out, reference)
        console.print(online_report.markdown(online, reference), markup=False)
        written += [p.name for p in paths]
    console.print(f"wrote {', '.join(written)} to {args.out}")


def run(args: argparse.Namespace, console: Console) -> int:
    from deplan.bench import runner

    if args.bench_command == "generate":
        return generate(args, console)
    if args.bench_command == "run":
        return _run_suite(args, console)
    rows = []
    for path in args.rows:
        if not path.is_file():
            raise DeplanError(f"rows file not found: {path}")
        rows += runner.read_rows(path)
    if not rows:
        raise DeplanError(f"no rows in {', '.join(map(str, args.rows))}")
    names = list(dict.fromkeys(r["planner"] for r in rows))
    check_output_dir("--out", args.out)
    if args.reference is not None and args.reference not in names:
        raise DeplanError(
            f"--reference {args.reference!r}: no rows of that planner (the rows have "
            f"{', '.join(names)})"
        )
    args.out.mkdir(parents=True, exist_ok=True)
    _write_reports(rows, args, console)
    return EXIT_OK
