"""``method = "feasible"``: the feasibility engine's first valid motion, as it is.

No energy search: the plan is the first motion the engine finds that passes every check
(:mod:`deplan.planning.first_motion`); when it finds none in the time limit the plan is
``not_reached`` (or what the pre-checks say: the goal out of reach, the start in
collision), with the reason.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from deplan.planning.first_motion import first_motion
from deplan.planning.result import Plan
from deplan.planning.run import Request, Run


def plan_feasible(request: Request) -> Plan:
    """``method = "feasible"`` (module docstring)."""
    scenario, backend = request.scenario, request.backend
    run = Run.start(scenario, backend)
    rng = np.random.default_rng([scenario.options.seed, 2])
    found = first_motion(scenario, backend, rng, request.budget, run.began, request.on_progress)
    if found.plan is not None:
        return dataclasses.replace(found.plan, method="feasible", first_valid_s=found.seconds)
    stopped = run.precheck(rng)
    if stopped is not None:
        return dataclasses.replace(stopped, method="feasible")
    run.evaluations = found.samples
    plan = run.finish(
        "not_reached",
        f"the feasibility engine found no valid motion in {found.attempts} attempts "
        f"({found.rounds} search rounds): {found.reason}",
    )
    return dataclasses.replace(plan, method="feasible")
