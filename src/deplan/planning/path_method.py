"""The whole-path method (``method = "path"``, the default).

The greedy loop runs first (cut short at a stall: its first steps are what help) and
seeds the whole-path search (:mod:`deplan.planning.whole_path`), DE over entire
motions in joules (when it finds nothing feasible, once more with :data:`WIDER` times
the duration cap and one more restart); the cheaper valid plan of the two is kept, and when neither
reaches the goal the greedy loop with rescues (:mod:`deplan.planning.rescue`) is
tried last.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from deplan.config.method_options import MAX_RESTARTS, MAX_STRETCH
from deplan.planning.greedy import run_greedy
from deplan.planning.rescue import plan_rescue
from deplan.planning.result import Plan
from deplan.planning.run import Request, Run
from deplan.planning.whole_path import PathProblem, plan_path

#: How much longer the second search (when the first finds nothing feasible) may take.
WIDER = 2.0


def plan_whole_path(request: Request) -> Plan:
    """``method = "path"`` (module docstring)."""
    scenario, backend = request.scenario, request.backend
    on_waypoint, optimizer, budget = request.on_waypoint, request.optimizer, request.budget
    run = Run.start(scenario, backend)
    run.on_progress = request.on_progress
    # the greedy plan seeds the search (and stays the answer when nothing better is found);
    # a stalled one is cut short, its first steps are what help
    progress = request.on_progress
    greedy = run_greedy(
        scenario,
        backend,
        on_waypoint,
        optimizer,
        stop_on_stall=True,
        budget=budget,
        progress=progress,
    )
    if greedy.status in ("goal_unreachable", "start_in_collision"):
        return greedy
    opts = scenario.options
    problem = PathProblem.for_scenario(scenario, backend, scenario.start, 0)
    rng = np.random.default_rng([opts.seed, 0])
    found, evaluations = plan_path(problem, rng, greedy.q, budget, progress)
    if found is None and not budget.expired():
        # nothing feasible: once more, with twice the time to get there and one more
        # restart (an obstacle may have to pass first, or the way round is long)
        problem.options = dataclasses.replace(
            problem.options,
            max_stretch=min(WIDER * problem.options.max_stretch, MAX_STRETCH),
            restarts=min(problem.options.restarts + 1, MAX_RESTARTS),
        )
        found, more = plan_path(
            problem, np.random.default_rng([opts.seed, 1]), greedy.q, budget, progress
        )
        evaluations += more
    run.evaluations = greedy.evaluations + evaluations
    # the saving is only worth showing against a greedy plan that got there
    greedy_energy = greedy.metrics.planned_energy if greedy.reached else None
    if found is not None:
        run.q = list(found.q)
        run.search_history = found.history
        result = run.conclude()
        cheaper = greedy_energy is None or result.metrics.planned_energy <= greedy_energy
        if result.reached and cheaper:
            return dataclasses.replace(result, method="path", greedy_energy=greedy_energy)
        if result.reached:
            why = "; the greedy plan is kept: it costs less than the best whole-path motion found"
        else:
            why = f"; the whole-path motion was refused ({result.message}): the greedy plan is kept"
    else:
        why = "; the whole-path search found no valid motion: the greedy plan is kept"
    if not greedy.reached and not budget.expired():
        # last resort: the greedy loop with rescues, which may search from further on
        # (its greedy steps replay those already shown: no callback for them)
        rescued = plan_rescue(Request(scenario, backend, None, optimizer, budget, progress))
        if rescued.reached:
            return dataclasses.replace(
                rescued,
                method="path",
                evaluations=run.evaluations + rescued.evaluations,
                planning_time_s=time.perf_counter() - run.began,
            )
    return dataclasses.replace(
        greedy,
        method="path",
        message=greedy.message + why,
        greedy_energy=greedy_energy,
        evaluations=run.evaluations,
        planning_time_s=time.perf_counter() - run.began,
    )
