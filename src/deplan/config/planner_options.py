"""Planner options (the ``[planner]`` table of a scenario), validated on construction.

Each field is declared once (:mod:`deplan.schema`); the scenario reader, the scenario
writer, the plan's ``planner`` block, the error messages and the options table of
``docs/scenario-format.md`` all come from these declarations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from deplan import schema
from deplan.config.backends import BACKEND_NAMES
from deplan.config.method_options import CostOptions, PathOptions
from deplan.config.methods import METHOD_NAMES
from deplan.errors import OptionError, checked_arguments
from deplan.optimize.options import DEOptions
from deplan.schema import option, table

METHODS = METHOD_NAMES
#: the shortest time step (s): 0.1 ms, far below any arm controller's period
DT_MIN = 1e-4
#: the longest motion (s) a duration may ask for: an hour
MAX_MOTION = 3600.0


@checked_arguments
@dataclass(frozen=True)
class PlannerOptions:
    """How to plan: method, backend, time step, stopping rule, randomness, DE and cost settings.

    ``dt`` (s) is the time between waypoints (waypoint i is reached at
    ``t_i = i dt``); ``goal_tolerance`` (m) ends planning; ``check_resolution``
    (m) is the sample spacing of the final collision check of the path.
    """

    backend: str = option(
        "kernel", "choice", choices=BACKEND_NAMES,
        doc="`kernel`: any URDF arm, compiled from its Pinocchio model (the default); "
        "`pinocchio`: Pinocchio + Coal per call (the reference); `analytic`: the paper's "
        "closed forms (3-DOF arm, the oracle)",
    )
    dt: float = option(
        0.1, "number", minimum=DT_MIN, maximum=10.0, unit="s",
        doc="time between waypoints (0.1 ms, far below any controller's period, to 10 s, "
        "beyond which a step is no longer a motion sample)",
    )
    max_steps: int = option(
        200, "integer", minimum=1, maximum=100_000,
        doc="most waypoints after the start (100 000: the arrays of a plan stay in memory)",
    )
    goal_tolerance: float = option(
        0.01, "number", minimum=1e-6, maximum=10.0, unit="m",
        doc="the goal is reached within this distance (1 um, below any arm's repeatability, "
        "to 10 m, beyond any arm's reach)",
    )
    seed: int = option(
        0, "integer", minimum=0, maximum=2**63 - 1,
        doc="seed of the one random generator (a 64-bit integer, as plan files store it)",
    )
    check_resolution: float = option(
        0.002, "number", minimum=1e-5, maximum=1.0, unit="m",
        doc="sample spacing of the final path check (10 um, where the samples of a metre "
        "of path stay countable, to 1 m, about an arm's length)",
    )
    de: DEOptions = table(DEOptions, doc="the per-waypoint DE")
    cost: CostOptions = table(CostOptions, doc="the per-waypoint cost")
    method: str = option(
        "path", "choice", choices=METHODS,
        doc="`path` (whole-path DE in joules, the default: it succeeds most on the suites), "
        "`rescue` (greedy, handing over to the whole-path search when stalled or "
        "cornered) or `greedy` (the paper's loop)",
    )
    path: PathOptions = table(PathOptions, doc="the whole-path search")
    time_limit: float = option(
        120.0, "number", above=0.0, maximum=1e6, unit="s",
        doc="planning stops here with its best motion so far, and says so (at most 1e6 s, "
        "about 12 days: in effect no limit)",
    )
    duration: float | None = option(
        None, "number", minimum=DT_MIN, maximum=MAX_MOTION, unit="s", optional=True,
        doc="the executed motion lasts exactly this long, whatever the method (a fixed cycle "
        "time); waypoints are then `duration / ceil(duration / dt)` apart (at most an hour: "
        "no arm motion is planned longer)",
    )
    max_duration: float | None = option(
        None, "number", minimum=DT_MIN, maximum=MAX_MOTION, unit="s", optional=True,
        doc="the executed motion lasts at most this long (not with `duration`; at most an "
        "hour)",
    )
    max_joint_travel: float | None = option(
        None, "number", above=0.0, maximum=1e4, unit="rad", optional=True,
        doc="the most the joints may travel in all (over joints and steps, the sum of abs(dq)): "
        "a constraint of the whole-path search; a plan beyond it is not reached (none: "
        "unbounded; at most 1e4 rad, over a thousand turns of every joint)",
    )
    stall_steps: int = option(
        10, "integer", minimum=1, maximum=100_000,
        doc="greedy steps without 1 mm of progress that are a stall (at most max_steps' "
        "own bound)",
    )

    def __post_init__(self) -> None:
        schema.check(self)
        if self.duration is not None and self.max_duration is not None:
            raise OptionError(
                "duration", self.duration, "no max_duration beside it (give one of the two)"
            )
        steps = self.duration_steps()
        if steps is not None and steps > self.max_steps:
            raise OptionError(
                "duration",
                self.duration,
                f"at most max_steps * dt = {self.max_steps * self.dt:g} s: it needs {steps} "
                f"steps of dt = {self.dt:g} s (raise max_steps or dt)",
            )

    def duration_steps(self) -> int | None:
        """The waypoint steps a fixed ``duration`` takes, ``ceil(duration / dt)``, or None."""
        if self.duration is None:
            return None
        return max(1, math.ceil(self.duration / self.dt - 1e-9))

    def timed(self) -> PlannerOptions:
        """The options the methods plan with: with ``duration``, ``duration_steps()`` steps
        of ``dt = duration / steps`` (so the motion lasts exactly ``duration`` unslowed);
        with ``max_duration``, at most ``floor(max_duration / dt)`` steps."""
        steps = self.duration_steps()
        if steps is not None:
            if self.duration / steps < DT_MIN:
                raise OptionError(
                    "duration", self.duration,
                    f"a multiple of about dt = {self.dt:g} s that leaves steps of at least "
                    f"{DT_MIN:g} s (raise dt)",
                )
            return replace(self, dt=self.duration / steps, max_steps=steps)
        if self.max_duration is not None:
            most = math.floor(self.max_duration / self.dt + 1e-9)
            if most < 1:
                raise OptionError(
                    "max_duration", self.max_duration, f"at least one step, dt = {self.dt:g} s"
                )
            return replace(self, max_steps=min(self.max_steps, most))
        return self
