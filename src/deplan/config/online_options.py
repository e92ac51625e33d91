"""Options of the closed loop (``deplan simulate``, the ``[online]`` table), validated once.

Each field is declared with :func:`deplan.schema.option`: kind, unit, bounds and doc in one
place; :meth:`OnlineOptions.from_table` reads a plain table (unknown keys and bad values are
one-line :class:`~deplan.errors.OptionError` messages naming ``[online]``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

from deplan import schema
from deplan.errors import checked_arguments
from deplan.registry import Entry, Registry
from deplan.schema import option

#: the longest simulated time (s) an option may ask for: an hour
MAX_MOTION = 3600.0
#: the most ticks a horizon holds (each candidate is sampled at every tick of it) and a
#: run lasts (the record keeps every tick)
MAX_HORIZON_TICKS, MAX_RUN_TICKS = 1000, 100_000

#: The planners of the loop, each a class built with the
#: :class:`~deplan.online.loop.Simulation` and asked ``propose(k)`` at every tick (the
#: :class:`~deplan.online.loop.Planner` interface); a new planner is one module and one entry.
PLANNERS = Registry(
    "online planner",
    (
        Entry("greedy", "deplan.online.greedy_step:GreedyPlanner", "the paper's step"),
        Entry("path", "deplan.online.path_step:PathPlanner", "DE over the motion ahead"),
        Entry("rescue", "deplan.online.rescue_step:RescuePlanner", "greedy, path when stalled"),
        Entry("rrt-connect", "deplan.online.rrt_step:RrtPlanner", "OMPL, each tick"),
        Entry("feasible", "deplan.online.feasible_step:FeasiblePlanner", "the engine, each tick"),
    ),
)
#: How observations are carried forward in time (:class:`deplan.online.sensor.Predictor`).
PREDICTORS = ("constant-velocity", "static")
CLOCKS = ("wall", "evaluations")


@checked_arguments
@dataclass(frozen=True)
class OnlineOptions:
    """How the loop runs: tick period, sensor, predictor, planner, compute budget, deadline.

    Every ``replan_period`` seconds the planner reads the sensor and plans the motion from
    the tick after; a plan that takes longer than ``budget`` (s; None: the replan period)
    is dropped and the arm keeps its previous motion.  ``clock = "wall"`` measures compute
    with ``time.perf_counter``; ``"evaluations"`` charges ``evaluation_cost`` seconds per
    candidate evaluation instead (deterministic, for tests and reproducible runs).
    """

    replan_period: float = option(
        0.1, "number", minimum=1e-3, maximum=10.0, unit="s",
        doc="time between replans (a tick; 1 ms, a fast controller's period, to 10 s)",
    )
    noise_m: float = option(
        0.0, "number", minimum=0.0, maximum=10.0, unit="m",
        doc="std of the observed centres' noise, per axis (at most 10 m, beyond a workcell)",
    )
    noise_mps: float = option(
        0.0, "number", minimum=0.0, maximum=100.0, unit="m/s",
        doc="std of the observed velocities' noise (at most 100 m/s, the obstacles' speed bound)",
    )
    latency: float = option(
        0.0, "number", minimum=0.0, maximum=10.0, unit="s",
        doc="age of a reading when the planner gets it (at most 10 s, a replan period's "
        "bound)",
    )
    certify: bool = option(
        True,
        "boolean",
        doc="adopt only proposals whose brake keeps the safety margin from every obstacle's "
        "reachable set (the safety certificate, docs/online.md); false: the prediction alone",
    )
    max_obstacle_speed: float = option(
        0.5, "number", minimum=0.0, maximum=100.0, unit="m/s",
        doc="the speed no obstacle exceeds: the certificate's assumption (at most 100 m/s)",
    )
    noise_bound: float | None = option(
        None, "number", minimum=0.0, maximum=10.0, optional=True, unit="m",
        doc="the most an observed centre is off (derived: 5 noise_m; at most 10 m)",
    )
    predictor: str = option(
        "constant-velocity",
        "choice",
        choices=PREDICTORS,
        doc="how observations are carried forward in time",
    )
    planner: str = option(
        "greedy",
        "choice",
        choices=tuple(PLANNERS),
        doc="`greedy` (the paper's step, one control point a tick, then a brake to rest; the "
        "default: on the random-obstacles benchmark it succeeded most and met the compute "
        "target, docs/benchmarks.md), `path` (DE over the motion within `horizon`), `rescue` "
        "(greedy, `path` when greedy stalls or is cornered: up to 24 % less energy, but its "
        "wall-clock-budgeted search varies with the machine's load), `rrt-connect` (OMPL, "
        "each tick) or `feasible` (the space-time feasibility engine, each tick)",
    )
    horizon: float = option(
        1.5,
        "number",
        minimum=1e-3,
        maximum=MAX_MOTION,
        unit="s",
        doc="receding horizon of `path` and `rescue`: the motion planned ahead, to rest "
        "(1 ms to an hour)",
    )
    budget: float | None = option(
        None,
        "number",
        above=0.0,
        maximum=60.0,
        optional=True,
        unit="s",
        doc="compute allowed per tick (derived: the replan period; at most a minute)",
    )
    deadline: float = option(
        30.0, "number", above=0.0, maximum=MAX_MOTION, unit="s",
        doc="the goal must be reached at rest by then (at most an hour of simulated time)",
    )
    clock: str = option("wall", "choice", choices=CLOCKS, doc="how compute time is measured")
    evaluation_cost: float = option(
        2e-6,
        "number",
        minimum=1e-9,
        maximum=10.0,
        unit="s",
        doc="compute charged per candidate evaluation by the `evaluations` clock (1 ns, "
        "faster than any evaluation, to 10 s)",
    )
    population: int = option(
        24, "integer", minimum=4, maximum=10_000, doc="DE members (at most 10 000 a tick)"
    )
    generations: int = option(
        12, "integer", minimum=1, maximum=10_000, doc="DE generations (at most 10 000 a tick)"
    )
    samples_per_tick: int = option(
        3, "integer", minimum=1, maximum=100, doc="collision samples per tick of a candidate"
    )
    path_population: int = option(
        12, "integer", minimum=4, maximum=10_000, doc="DE members of `path`, per tick"
    )
    path_generations: int = option(
        8, "integer", minimum=1, maximum=10_000, doc="DE generations of `path`, per tick"
    )
    path_vias: int = option(
        2, "integer", minimum=1, maximum=20, doc="via configurations of a `path` candidate"
    )
    stall_ticks: int = option(
        5,
        "integer",
        minimum=1,
        maximum=10_000,
        unit="ticks",
        doc="`rescue`: ticks without 1 mm of progress before the `path` step takes over",
    )
    ramp_ticks: float = option(
        3.0,
        "number",
        minimum=1.0,
        maximum=10_000.0,
        unit="ticks",
        doc="without an acceleration limit, ticks to reach full speed (at most 10 000)",
    )

    def __post_init__(self) -> None:
        schema.check(self)
        for name, most in (("horizon", MAX_HORIZON_TICKS), ("deadline", MAX_RUN_TICKS)):
            value = getattr(self, name)
            if value / self.replan_period > most:
                raise schema.OptionError(
                    name, value,
                    f"at most {most} ticks of replan_period = {self.replan_period:g} s, "
                    f"{most * self.replan_period:g} s (raise replan_period)",
                )

    @property
    def reach_noise(self) -> float:
        """The certificate's noise bound (m): ``noise_bound``, or 5 ``noise_m`` (a 3-D
        Gaussian error of per-axis std ``noise_m`` exceeds it with probability 1.5e-5)."""
        return 5.0 * self.noise_m if self.noise_bound is None else self.noise_bound

    @property
    def tick_budget(self) -> float:
        """Compute allowed per tick (s)."""
        return self.replan_period if self.budget is None else self.budget

    @classmethod
    def from_table(cls, data: Mapping[str, Any], where: str = "[online]") -> OnlineOptions:
        """Options from a plain table (a scenario's ``[online]``)."""
        return schema.from_table(cls, dict(data), where)

    def with_overrides(self, **changes: Any) -> OnlineOptions:
        """A copy with the given fields changed (None values ignored), validated again."""
        values = {k: v for k, v in changes.items() if v is not None}
        for key, value in values.items():
            spec = schema.specs(self).get(key)
            if spec is not None and spec.kind == "number" and isinstance(value, int):
                values[key] = float(value)
        try:
            return replace(self, **values)
        except TypeError as exc:
            raise schema.OptionError(None, None, f"known options ({exc})") from None

    def as_table(self) -> dict[str, Any]:
        return schema.to_table(self)
