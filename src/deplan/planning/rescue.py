"""Greedy with rescue (``method = "rescue"``): the paper's loop, handing over to the
whole-path search (:mod:`deplan.planning.whole_path`) when it stalls or is cornered --
from its last waypoint, then from half-way back, then from the start (at most
``RESCUE_ATTEMPTS`` searches)."""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from deplan.backends import Backend
from deplan.config.scenario import Scenario
from deplan.planning.budget import Budget
from deplan.planning.greedy import run_greedy
from deplan.planning.result import Plan
from deplan.planning.run import Request, Run
from deplan.planning.whole_path import PathProblem, plan_path

log = logging.getLogger(__name__)

#: Whole-path searches a rescued greedy loop may try.
RESCUE_ATTEMPTS = 3
#: Waypoints of the loop before the search's start that its limit check runs through
#: (the executed spline couples neighbouring waypoints; their influence decays ~0.27x a knot).
PREFIX_WAYPOINTS = 4


@dataclass(frozen=True, eq=False)
class WholePathRescue:
    """The :class:`~deplan.planning.greedy.Rescuer` of ``method = "rescue"``."""

    scenario: Scenario
    backend: Backend
    budget: Budget = field(default_factory=Budget)
    attempts: int = RESCUE_ATTEMPTS
    progress: Callable[[str], None] | None = None

    def __call__(self, run: Run, number: int, why: str) -> int | None:
        """Rescue ``number`` (1, 2, ...) of a greedy loop that is ``why``: the whole-path search
        from its last waypoint, then (when that fails) from half-way back, then from the start
        -- the loop's last steps may be what trapped it.  On success the run's path is
        cut there and the motion found appended; returns the step it starts from, or None."""
        scenario, backend = self.scenario, self.backend
        q = run.q
        last = len(q) - 1
        step = round(last * (1.0 - (number - 1) / max(self.attempts - 1, 1)))
        log.info("greedy loop %s at step %d: whole-path search from step %d", why, last, step)
        problem = PathProblem.for_scenario(scenario, backend, q[step], step)
        prefix = q[max(0, step - PREFIX_WAYPOINTS) : step]
        problem.prefix = np.array(prefix, dtype=float).reshape(-1, scenario.robot.nq)
        rng = np.random.default_rng([scenario.options.seed, last, step])
        if self.progress is not None:
            self.progress(f"greedy loop {why}: whole-path search from step {step}")
        found, evaluations = plan_path(problem, rng, budget=self.budget, progress=self.progress)
        run.evaluations += evaluations
        if found is None:
            return None
        del q[step + 1 :]
        run.records.cut(step)
        q.extend(found.q[1:])
        run.search_history = found.history
        return step


def plan_rescue(request: Request) -> Plan:
    """``method = "rescue"``: the greedy loop with :class:`WholePathRescue`."""
    scenario, backend, budget = request.scenario, request.backend, request.budget
    rescuer = WholePathRescue(scenario, backend, budget, progress=request.on_progress)
    return run_greedy(
        scenario,
        backend,
        request.on_waypoint,
        request.optimizer,
        rescuer=rescuer,
        budget=budget,
        progress=request.on_progress,
    )
