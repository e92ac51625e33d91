"""Planning: a scenario in, a :class:`~deplan.planning.result.Plan` out.

* :mod:`~deplan.config.methods` -- the methods (``greedy``, ``path``, ``rescue``);
* :mod:`~deplan.planning.greedy`, :mod:`~deplan.planning.path_method`,
  :mod:`~deplan.planning.rescue` -- one module per method;
* :mod:`~deplan.planning.whole_path` -- the whole-path search they share;
* :mod:`~deplan.planning.cost` -- the paper's per-waypoint cost;
* :mod:`~deplan.planning.ik` -- inverse kinematics and the reachability check;
* :mod:`~deplan.planning.run` -- pre-checks, final check and the plan of a run;
* :mod:`~deplan.planning.step_records` -- the greedy cost's terms of each step;
* :mod:`~deplan.planning.scenario_backend` -- a scenario's backend, built and checked,
  and what a plan reads from it (also used by the online loop).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import TYPE_CHECKING

from deplan.config.methods import METHODS

if TYPE_CHECKING:
    from deplan.backends import Backend
    from deplan.config.scenario import Scenario
    from deplan.planning.greedy import WaypointCallback, WaypointOptimizer
    from deplan.planning.result import Plan
    from deplan.planning.run import Request


def plan(
    scenario: Scenario,
    backend: Backend | None = None,
    on_waypoint: WaypointCallback | None = None,
    optimizer: WaypointOptimizer | None = None,
    on_progress: Callable[[str], None] | None = None,
    method: Callable[[Request], Plan] | None = None,
) -> Plan:
    """Plan ``scenario`` with its options; ``backend`` overrides the one the options name
    (built for ``scenario.world_obstacles``:
    :func:`deplan.planning.scenario_backend.scenario_backend`).

    Planning stops at ``[planner] time_limit`` (s) with the best motion found so far; the
    plan then says so (``time_limit_hit``).  ``[planner] method`` picks the method
    (:data:`~deplan.config.methods.METHODS`):
    ``path`` (the default), ``rescue`` or ``greedy``.  ``on_waypoint`` is called after
    each greedy waypoint and ``on_progress`` with a few words on the other phases (the
    whole-path search's generations, the final check); ``optimizer`` picks each greedy
    waypoint (deplan's DE/rand/1/bin by default) -- the benchmark swaps in other
    optimisers with the same evaluation budget.  ``[planner] duration`` fixes how long the
    executed motion lasts, ``max_duration`` bounds it (:meth:`PlannerOptions.timed`).
    ``method`` replaces ``[planner] method`` by a planning function of the methods' one
    shape, ``(Request) -> Plan`` (the benchmark's own planners, :mod:`deplan.bench.contenders`).
    """
    from deplan.optimize import de
    from deplan.planning.budget import Budget
    from deplan.planning.run import Request
    from deplan.planning.scenario_backend import check_backend, scenario_backend

    if backend is None:
        backend = scenario_backend(scenario)
    check_backend(scenario, backend)
    if method is None:
        method = METHODS.load(scenario.options.method)
    budget = Budget.start(scenario.options.time_limit)
    # a fixed or bounded duration sets the methods' step (the plan records the scenario)
    timed = dataclasses.replace(scenario, options=scenario.options.timed())
    request = Request(timed, backend, on_waypoint, optimizer or de.minimize, budget, on_progress)
    result = dataclasses.replace(method(request), scenario=scenario)
    if budget.hit:
        limit = f"; planning stopped at the time limit ({budget.limit:g} s) with its best so far"
        result = dataclasses.replace(result, time_limit_hit=True, message=result.message + limit)
    return result
