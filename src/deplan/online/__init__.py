"""Planning while the world moves: the closed loop of ``deplan simulate``.

:func:`simulate` runs a scenario tick by tick: the planner sees only what a sensor gives
(:mod:`~deplan.online.sensor`), replans within its compute budget from the arm's current
state (:mod:`~deplan.online.loop`), and the run is recorded as the motion the arm executed
(:mod:`~deplan.online.record`).  See ``docs/online.md``.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from deplan.config.online_options import OnlineOptions
from deplan.online.record import OnlineRun

__all__ = ["OnlineOptions", "OnlineRun", "online_options", "simulate"]


def online_options(scenario, overrides: Mapping[str, Any] | None = None) -> OnlineOptions:
    """The scenario's ``[online]`` table (``scenario.online``, a plain dict; none: the
    defaults) with ``overrides`` (None values ignored) applied, validated."""
    table = dict(getattr(scenario, "online", None) or {})
    options = OnlineOptions.from_table(table)
    return options.with_overrides(**dict(overrides or {}))


def simulate(
    scenario,
    options: OnlineOptions | None = None,
    rng: np.random.Generator | None = None,
    on_tick=None,
) -> OnlineRun:
    """Run ``scenario`` in the closed loop and return the record of what the arm executed.

    ``options`` default to the scenario's ``[online]`` table; ``rng`` (the one generator:
    sensor noise and DE) defaults to one seeded from ``[planner] seed``; ``on_tick(k, last)``
    is told after each tick ``k`` (of at most ``last``), for progress.
    """
    from deplan.online.loop import Simulation
    from deplan.online.record import build_run

    options = online_options(scenario) if options is None else options
    rng = np.random.default_rng(scenario.options.seed) if rng is None else rng
    began = time.perf_counter()
    sim = Simulation(scenario, options, rng)
    state = sim.run(on_tick)
    return build_run(sim, state, began, time.perf_counter() - began)
