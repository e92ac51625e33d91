"""``deplan simulate SCENARIO``: plan while the world moves, tick by tick (docs/online.md)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from rich.console import Console
from rich.table import Table

from deplan.cli.common import EXIT_NOT_REACHED, EXIT_OK, Progress, check_output_file

NAME = "simulate"
HELP = "run a scenario in the closed loop: observe, predict, replan, execute"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", type=Path, help="scenario TOML (obstacles' true motion)")
    p.add_argument("--out", type=Path, metavar="FILE", help="write the run as a plan JSON")
    p.add_argument("--html", type=Path, metavar="FILE", help="write the run as offline HTML")
    p.add_argument("--replan-period", type=float, metavar="S", help="tick period (s)")
    p.add_argument("--noise-m", type=float, metavar="M", help="observed centres' noise std (m)")
    p.add_argument("--noise-mps", type=float, metavar="MPS", help="velocities' noise std (m/s)")
    p.add_argument("--latency", type=float, metavar="S", help="age of each reading (s)")
    p.add_argument(
        "--planner",
        help="override [online] planner: greedy (the default), path, rescue or rrt-connect",
    )
    p.add_argument("--predictor", help="constant-velocity or static")
    p.add_argument("--clock", help="wall (measured compute) or evaluations (deterministic)")
    p.add_argument("--seed", type=int, help="override [planner] seed")
    p.add_argument(
        "--max-obstacle-speed", type=float, metavar="MPS",
        help="the speed no obstacle exceeds (m/s): the safety certificate's assumption",
    )  # fmt: skip
    p.add_argument(
        "--noise-bound", type=float, metavar="M",
        help="the most an observed centre is off (m): the certificate's assumption",
    )  # fmt: skip
    p.add_argument(
        "--no-certify", dest="certify", action="store_false", default=None,
        help="no safety certificate: adopt proposals on the prediction alone",
    )  # fmt: skip


def _ms(seconds: float) -> str:
    return f"{seconds * 1000:.1f} ms"


def _certificate_row(s: dict) -> str:
    """The certificate's bounds and whether the run kept within them."""
    if not s["certified"]:
        return "off (--no-certify)"
    held = "held" if s["within_assumptions"] else "NOT held"
    return (
        f"obstacles <= {s['max_obstacle_speed_mps']:g} m/s (fastest "
        f"{s['obstacle_top_speed_mps']:.3g}), noise <= {s['noise_bound_m'] * 1000:g} mm: {held}"
    )


def summary_table(run) -> Table:
    s, o = run.summary, run.options
    table = Table(show_header=False)
    clearance = s["min_clearance_m"]
    rows = (
        ("status", run.plan.status),
        ("planner / predictor", f"{o.planner} / {o.predictor}"),
        ("ticks (period)", f"{s['ticks']} ({o.replan_period:g} s, budget {o.tick_budget:g} s)"),
        ("overruns", str(s["overruns"])),
        (
            "compute per tick p50 / p95 / max",
            f"{_ms(s['compute_p50_s'])} / {_ms(s['compute_p95_s'])} / {_ms(s['compute_max_s'])} "
            f"({o.clock} clock)",
        ),
        ("planner statuses", ", ".join(f"{k} {v}" for k, v in s["statuses"].items())),
        ("collisions moving / at rest", f"{s['collisions_moving']} / {s['collisions_at_rest']}"),
        ("safety certificate", _certificate_row(s)),
        (
            "min clearance (true motion)",
            "none" if not math.isfinite(clearance) else f"{clearance * 1000:.1f} mm",
        ),
        ("goal error", f"{s['goal_error_m'] * 1000:.2f} mm"),
        ("duration", f"{s['duration_s']:.2f} s"),
        ("mechanical energy (executed)", f"{s['energy_J']:.3f} J"),
    )
    for key, value in rows:
        table.add_row(key, value)
    return table


def run(args: argparse.Namespace, console: Console) -> int:
    from deplan.config.scenario import load_scenario
    from deplan.online import online_options, simulate

    check_output_file("--out", args.out)
    check_output_file("--html", args.html)
    scenario = load_scenario(args.scenario)
    if args.seed is not None:
        scenario = scenario.with_options(seed=args.seed)
    options = online_options(
        scenario,
        {
            "replan_period": args.replan_period,
            "noise_m": args.noise_m,
            "noise_mps": args.noise_mps,
            "latency": args.latency,
            "planner": args.planner,
            "predictor": args.predictor,
            "clock": args.clock,
            "max_obstacle_speed": args.max_obstacle_speed,
            "noise_bound": args.noise_bound,
            "certify": args.certify,
        },
    )
    with Progress("simulate", args.quiet) as progress:  # on stderr; none with -q

        def tick(k: int, last: int) -> None:
            t = (k + 1) * options.replan_period
            progress.update(f"tick {k + 1} of at most {last + 1} (t = {t:.1f} s)")

        result = simulate(scenario, options, on_tick=tick)
    if args.out:
        result.to_json(args.out)
    if args.html:
        from deplan.io.plan_view import plan_source
        from deplan.online.record import online_block
        from deplan.viewer import write_html

        name = scenario.name or args.scenario.stem
        margin = scenario.options.cost.safety_margin
        source = plan_source(result.plan)  # with the online block: predictions, reachable sets
        source.document["online"] = online_block(result)
        write_html(source, args.html, margin=margin, name=name)
    if not args.quiet:
        console.print(summary_table(result))
        for label, path in (("run", args.out), ("html", args.html)):
            if path:
                console.print(f"wrote {label}: {path}")
    print(f"deplan: {result.plan.status}: {result.plan.message}")
    return EXIT_OK if result.success else EXIT_NOT_REACHED
