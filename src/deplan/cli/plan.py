"""``deplan plan SCENARIO``: plan a scenario, print a summary, write the plan's files.
``deplan plan --moveit-scene S.yaml --moveit-request R.yaml [--robot NAME]`` plans a MoveIt
problem instead (:mod:`deplan.config.moveit_reader`).

Exit status 0 when the goal was reached collision-free, 1 when planning ran but
did not reach it (``not_reached``, ``collision``), 2 when the scenario cannot be
planned (``start_in_collision``, ``goal_unreachable``) or is bad input.

Output paths are checked before planning (:mod:`~deplan.cli.plan_args`, which also
declares the arguments).  The summary is a rich table (:mod:`~deplan.cli.plan_table`);
``--json`` prints one JSON object on stdout instead (:mod:`~deplan.cli.plan_json`);
``-q``/``--quiet`` only the one-line result.  The files asked for are written by
:mod:`~deplan.cli.plan_export`.  On a terminal a progress bar shows the greedy waypoints;
otherwise a short line goes to stderr every few seconds.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from contextlib import ExitStack
from typing import TYPE_CHECKING

from rich.console import Console

from deplan.cli import common, plan_args
from deplan.cli.common import EXIT_BAD_INPUT, EXIT_NOT_REACHED, EXIT_OK, progress_bar

if TYPE_CHECKING:
    from deplan.config.scenario import Scenario
    from deplan.planning.greedy import Waypoint
    from deplan.planning.result import Plan
    from deplan.viewer import LiveViewer

NAME = "plan"
HELP = "plan a scenario file"
QUIET_HELP = "print only the one-line result (and log errors only)"
BAD_INPUT_STATUSES = ("start_in_collision", "goal_unreachable")


add_arguments = plan_args.add_arguments


def run(args: argparse.Namespace, console: Console) -> int:
    plan_args.check_outputs(args)
    if args.json:  # stdout holds the JSON object only; anything else goes to stderr
        console = Console(file=sys.stderr, width=console.width)
    scenario = plan_args.with_overrides(_scenario(args, console), args)
    with ExitStack() as stack:
        viewer, watch = None, None
        if args.view:
            from deplan.cli.live_view import announce, start_viewer, stop_on_sigterm

            stack.enter_context(stop_on_sigterm())
            viewer = start_viewer(args)
            stack.callback(viewer.close)
            watch = viewer.watch(scenario)
            announce(viewer, args, console)
        result = _plan(scenario, args, console, watch)
        return _report(scenario, result, args, console, viewer)


def _scenario(args: argparse.Namespace, console: Console) -> Scenario:
    """The scenario file given, the scenario a plan file records (``--replay``), or the
    MoveIt scene and request (``--moveit-scene``, ``--moveit-request``)."""
    from deplan.config.scenario import load_scenario, scenario_of_plan
    from deplan.errors import ScenarioError
    from deplan.io.plan_reader import read_plan

    moveit = args.moveit_scene is not None or args.moveit_request is not None
    if sum((args.scenario is not None, args.replay is not None, moveit)) != 1:
        raise ScenarioError(
            "give a scenario file, --replay PLAN, or --moveit-scene and --moveit-request "
            "(one of them)"
        )
    if not moveit:
        for flag, value in (("--robot", args.robot), ("--moveit-floor", args.moveit_floor)):
            if value:
                raise ScenarioError(f"{flag} goes with --moveit-scene and --moveit-request")
    if moveit:
        return _moveit_scenario(args, console)
    if args.replay is not None:
        plan_file = read_plan(args.replay)
        return scenario_of_plan(plan_file.document, plan_file.path)
    return load_scenario(args.scenario)


def _moveit_scenario(args: argparse.Namespace, console: Console) -> Scenario:
    """The scenario of ``--moveit-scene`` and ``--moveit-request``; the joints dropped and
    other notes printed (not with ``--quiet``)."""
    from deplan.config.moveit_reader import read_moveit
    from deplan.errors import ScenarioError

    if args.moveit_scene is None or args.moveit_request is None:
        given, other = (
            ("--moveit-scene", "--moveit-request")
            if args.moveit_request is None
            else ("--moveit-request", "--moveit-scene")
        )
        raise ScenarioError(f"{given} needs {other} too (the scene and the request)")
    read = read_moveit(args.moveit_scene, args.moveit_request, args.robot, floor=args.moveit_floor)
    if not args.quiet:
        for note in filter(None, (read.dropped_text(), *read.notes)):
            console.print(f"deplan: note: {note}", markup=False, soft_wrap=True)
    return read.scenario


def _plan(
    scenario: Scenario,
    args: argparse.Namespace,
    console: Console,
    watch: Callable[[Waypoint], None] | None,
) -> Plan:
    """Run the planner; ``watch`` sees each waypoint.  Progress: none with ``--quiet``, a
    rich bar on a terminal, else a line on stderr every few seconds."""
    from deplan.planning import plan as run_planner

    opts = scenario.options
    if args.quiet:
        return run_planner(scenario, on_waypoint=watch)
    if args.json or not console.is_terminal:
        lines = common.ProgressLines("planning")

        def log(wp: Waypoint) -> None:
            lines.update(f"step {wp.index}/{opts.max_steps}, {wp.goal_error * 1000:.1f} mm to go")
            if watch is not None:
                watch(wp)

        return run_planner(scenario, on_waypoint=log, on_progress=lines.update)
    with progress_bar("planning", console) as progress:
        task = progress.add_task("", total=opts.max_steps)

        def report(wp) -> None:
            progress.update(
                task,
                completed=wp.index,
                description=f"step {wp.index}: {wp.goal_error * 1000:.1f} mm to go",
            )
            if watch is not None:
                watch(wp)

        def phase(message: str) -> None:
            progress.update(task, description=message)

        return run_planner(scenario, on_waypoint=report, on_progress=phase)


def _report(
    scenario: Scenario,
    result: Plan,
    args: argparse.Namespace,
    console: Console,
    viewer: LiveViewer | None,
) -> int:
    """Write the plan's files, print the summary, show it in ``viewer``; the exit status."""
    from deplan.cli.plan_export import write_outputs

    margin = scenario.options.cost.safety_margin
    figures = write_outputs(scenario, result, args)
    if args.json:
        from deplan.cli.plan_json import json_result

        print(json.dumps(json_result(result, args), allow_nan=False))
    elif not args.quiet:
        from deplan.cli.plan_table import summary_table

        console.print(summary_table(result))
        for label, path in (("plan", args.out), ("csv", args.csv), ("html", args.html)):
            if path:
                console.print(f"wrote {label}: {path}")
        for path in figures.values():
            console.print(f"wrote figure: {path}", soft_wrap=True)
    line = f"deplan: {result.status}: {result.message}"
    if result.status in BAD_INPUT_STATUSES:
        print(line, file=sys.stderr)
        code = EXIT_BAD_INPUT
    else:
        if not args.json:
            print(line)
        code = EXIT_OK if result.reached else EXIT_NOT_REACHED
    if viewer is not None:
        from deplan.cli.live_view import serve_until_interrupted

        viewer.show_plan(result, margin=margin)
        serve_until_interrupted(viewer, console)
    return code
