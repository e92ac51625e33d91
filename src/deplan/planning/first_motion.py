"""Feasible first: the engine's first valid motion of a scenario, checked as every plan is.

Attempts of the feasibility engine (:mod:`deplan.planning.feasible.engine`) follow each other
until one's waypoints pass the plan's own checks (:meth:`deplan.planning.run.Run.conclude`:
the goal, the path and the executed spline continuously in time, every limit) or the
time runs out.  Attempt ``k`` may search for ``ATTEMPT_ROUNDS * 2^k`` rounds at most (a
timed search then starts again with a longer horizon and less of the limits used): a
count, not a time, so the same seed gives the same motion on any machine, unless the time
limit stops it first.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from deplan.backends import Backend
from deplan.config.scenario import Scenario
from deplan.planning.budget import Budget
from deplan.planning.feasible.engine import Engine, engine_backend
from deplan.planning.result import Plan
from deplan.planning.run import Run

#: the first attempt's search rounds; each later one doubles them
ATTEMPT_ROUNDS = 2000
#: attempts at most
ATTEMPTS = 12


@dataclass(frozen=True, eq=False)
class FirstMotion:
    """The first valid plan (None when none was found: ``reason`` says what happened), the
    seconds from ``began`` to it, the attempts made, the search rounds and checked states."""

    plan: Plan | None
    seconds: float
    attempts: int
    rounds: int
    samples: int
    reason: str = ""


def first_motion(
    scenario: Scenario,
    backend: Backend,
    rng: np.random.Generator,
    budget: Budget,
    began: float,
    on_progress: Callable[[str], None] | None = None,
) -> FirstMotion:
    """The engine's first valid motion of ``scenario`` (module docstring)."""
    engine = Engine(scenario, engine_backend(scenario, backend))
    rounds = samples = made = 0
    reason = "the time limit came first"
    start_clear = engine.checker.clearance(scenario.start[None], [0.0])[0]
    if start_clear < 0.0:
        return FirstMotion(None, 0.0, 0, 0, 1, "the start is in collision")
    for k in range(ATTEMPTS):
        if budget.expired():
            break
        if on_progress is not None:
            on_progress(f"feasibility engine, attempt {k + 1}")
        attempt = engine.attempt(rng, budget.expired, k, ATTEMPT_ROUNDS * 2**k)
        made += 1
        rounds, samples = rounds + attempt.rounds, samples + attempt.samples
        if attempt.q is None:
            reason = attempt.reason
            if not engine.goals:
                break
            continue
        run = Run.start(scenario, backend)
        run.began = began
        run.q = list(attempt.q)
        run.evaluations = samples
        plan = run.conclude()
        if plan.reached:
            return FirstMotion(plan, time.perf_counter() - began, made, rounds, samples)
        engine.refused += 1
        reason = f"its motion was refused: {plan.message}"
    return FirstMotion(None, time.perf_counter() - began, made, rounds, samples, reason)
