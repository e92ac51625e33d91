"""Planner options (the ``[planner]`` table of a scenario), validated on construction."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from deplan.planning.cost import CostOptions
from deplan.optimize.de import DEOptions
from deplan.errors import ScenarioError
from deplan.planning.whole_path import PathOptions

BACKEND_NAMES = ("analytic", "pinocchio")
METHODS = ("greedy", "path", "rescue")


@dataclass(frozen=True)
class PlannerOptions:
    """How to plan: backend, time step, stopping rule, randomness, DE and cost settings.

    ``dt`` (s) is the time between waypoints (waypoint i is reached at
    ``t_i = i dt``); ``goal_tolerance`` (m) ends planning; ``check_resolution``
    (m) is the sample spacing of the final collision check of the path.
    """

    backend: str = "pinocchio"
    dt: float = 0.1
    max_steps: int = 200
    goal_tolerance: float = 0.01
    seed: int = 0
    check_resolution: float = 0.002
    de: DEOptions = field(default_factory=DEOptions)
    cost: CostOptions = field(default_factory=CostOptions)
    #: "path" (whole-path DE in joules, seeded with the greedy plan; the default: it succeeds
    #: most on the benchmark suites, README "Methods"), "rescue" (greedy, handing over to
    #: the whole-path search when it stalls or is cornered) or "greedy" (the paper's loop).
    method: str = "path"
    path: PathOptions = field(default_factory=PathOptions)
    #: greedy steps without 1 mm of progress towards the goal that count as a stall
    stall_steps: int = 10

    def __post_init__(self) -> None:
        where = "[planner]"
        if self.backend not in BACKEND_NAMES:
            raise ScenarioError(
                f"{where} backend = {self.backend!r}: expected one of "
                f"{', '.join(repr(b) for b in BACKEND_NAMES)}"
            )
        for key, unit in (("dt", "s"), ("goal_tolerance", "m"), ("check_resolution", "m")):
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ScenarioError(f"{where} {key} = {value!r}: expected a number > 0 ({unit})")
        if not (isinstance(self.max_steps, int) and self.max_steps >= 1):
            raise ScenarioError(f"{where} max_steps = {self.max_steps!r}: expected an integer >= 1")
        if self.method not in METHODS:
            raise ScenarioError(
                f"{where} method = {self.method!r}: expected one of "
                f"{', '.join(repr(m) for m in METHODS)}"
            )
        if not (isinstance(self.stall_steps, int) and self.stall_steps >= 1):
            raise ScenarioError(
                f"{where} stall_steps = {self.stall_steps!r}: expected an integer >= 1"
            )
        if not (isinstance(self.seed, int) and self.seed >= 0):
            raise ScenarioError(f"{where} seed = {self.seed!r}: expected an integer >= 0")
