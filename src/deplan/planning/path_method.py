"""The whole-path method (``method = "path"``, the default): feasible first, then optimal.

1. The feasibility engine (:mod:`deplan.planning.first_motion`) finds a first valid motion;
   from then on the plan is valid, whenever the time limit stops it.
2. The whole-path search (:mod:`deplan.planning.whole_path`), DE over entire motions in
   joules, starts from the engine's motion (with its usual seeds: straight motions to the
   goal's IK branches, detours) and keeps the motion it finds when that one passes every
   check and costs less; the plan records the time to the first valid motion and the best
   energy over time (``Plan.first_valid_s``, ``Plan.energy_over_time``).
3. Only when the engine finds nothing in its time does the earlier flow run in what is
   left: the greedy loop (cut short at a stall) seeds the search (once more with
   :data:`WIDER` times the duration cap when it finds nothing feasible), and the greedy loop
   with rescues (:mod:`deplan.planning.rescue`) is tried last.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from deplan.config.method_options import MAX_RESTARTS, MAX_STRETCH
from deplan.planning.first_motion import first_motion
from deplan.planning.greedy import run_greedy
from deplan.planning.rescue import plan_rescue
from deplan.planning.result import Plan
from deplan.planning.run import Request, Run
from deplan.planning.whole_path import PathProblem, plan_path

#: How much longer the second search (when the first finds nothing feasible) may take.
WIDER = 2.0


def plan_whole_path(request: Request) -> Plan:
    """``method = "path"`` (module docstring)."""
    scenario, backend, budget = request.scenario, request.backend, request.budget
    began = time.perf_counter()
    rng = np.random.default_rng([scenario.options.seed, 2])
    found = first_motion(scenario, backend, rng, budget, began, request.on_progress)
    if found.plan is None:
        return _greedy_first(request)
    first = found.plan
    history = [(found.seconds, first.metrics.planned_energy)]
    best = first
    if not budget.expired():
        improved = _improve(request, first)
        if improved is not None and improved.metrics.planned_energy < best.metrics.planned_energy:
            best = improved
            history.append((time.perf_counter() - began, improved.metrics.planned_energy))
    why = "" if best is not first else "; the energy search found no cheaper valid motion"
    return dataclasses.replace(
        best,
        method="path",
        message=best.message + why,
        evaluations=first.evaluations + (best.evaluations if best is not first else 0),
        planning_time_s=time.perf_counter() - began,
        first_valid_s=found.seconds,
        energy_over_time=np.array(history, dtype=float),
    )


def _improve(request: Request, first: Plan) -> Plan | None:
    """The whole-path search from the engine's motion ``first``: its best motion, checked
    (None when it found nothing valid)."""
    scenario, backend = request.scenario, request.backend
    problem = PathProblem.for_scenario(scenario, backend, scenario.start, 0)
    rng = np.random.default_rng([scenario.options.seed, 0])
    found, evaluations = plan_path(problem, rng, first.q, request.budget, request.on_progress)
    if found is None:
        return None
    run = Run.start(scenario, backend)
    run.on_progress = request.on_progress
    run.q = list(found.q)
    run.search_history = found.history
    run.evaluations = evaluations
    result = run.conclude()
    return result if result.reached else None


def _greedy_first(request: Request) -> Plan:
    """The flow of step 3 (module docstring), when the engine found no valid motion."""
    scenario, backend = request.scenario, request.backend
    on_waypoint, optimizer, budget = request.on_waypoint, request.optimizer, request.budget
    run = Run.start(scenario, backend)
    run.on_progress = request.on_progress
    progress = request.on_progress
    greedy = run_greedy(
        scenario, backend, on_waypoint, optimizer, stop_on_stall=True, budget=budget,
        progress=progress,
    )  # fmt: skip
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
    why = "; the feasibility engine found no valid motion" + why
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
