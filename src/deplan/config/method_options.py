"""Options of the planning methods: the cost (``[planner.cost]``) and the whole-path search
(``[planner.path]``), validated on construction from one declaration per field
(:mod:`deplan.schema`).  Data only: nothing here imports an algorithm."""

from __future__ import annotations

from dataclasses import dataclass

from deplan import schema
from deplan.config.methods import ENERGY_MODELS
from deplan.errors import checked_arguments
from deplan.optimize.options import DEOptions
from deplan.robot import GRAVITY, Robot
from deplan.schema import option

OBSTACLE_MODELS = ("clearance", "paper", "paper-basic")
#: the largest cost weight: the terms are normalised to about 1, and a weight beyond 1e6
#: leaves the others below the rounding of the sum
MAX_WEIGHT = 1e6
WEIGHT_WHY = " (at most 1e6: the terms are about 1, beyond that the others vanish)"
#: the derived ``[planner.path] max_stretch`` of each energy model
MECHANICAL_STRETCH, ELECTRICAL_STRETCH = 2.0, 4.0
#: the bounds of ``max_stretch`` (a motion a thousand times slower than the fastest is no
#: motion) and of ``restarts`` (a thousand searches); a retry widening them stays within
MAX_STRETCH, MAX_RESTARTS = 1000.0, 1000
#: the whole-path search's convergence stop: DE ends when its best valid energy improved by
#: at most STALL_TOL (relative) over STALL_GENERATIONS generations.  Conservative: 30
#: generations cost 16 % on examples/paper_turns.toml and 9 % on a generated paper scenario
#: (their DE is flat for 30 generations, then improves); 60 left every plan tried the same
STALL_GENERATIONS, STALL_TOL = 60, 1e-4


@checked_arguments
@dataclass(frozen=True)
class CostOptions:
    """Weights and obstacle model of the per-waypoint cost (:mod:`deplan.planning.cost`)."""

    obstacle_model: str = option(
        "clearance", "choice", choices=OBSTACLE_MODELS,
        doc="obstacle term: sound signed clearance, or the paper's two models",
    )
    w_potential: float = option(
        1.0, "number", minimum=0.0, maximum=MAX_WEIGHT, doc="weight of |dP|" + WEIGHT_WHY
    )
    w_kinetic: float = option(
        1.0, "number", minimum=0.0, maximum=MAX_WEIGHT, doc="weight of K" + WEIGHT_WHY
    )
    w_distance: float = option(
        1.0, "number", minimum=0.0, maximum=MAX_WEIGHT,
        doc="weight of the goal distance" + WEIGHT_WHY,
    )
    normalize: bool = option(True, "boolean", doc="divide energies by E = m g L, lengths by L")
    penalty: float = option(
        1.0e4, "number", minimum=0.0, maximum=1e12,
        doc="the paper's n_f, added for a (threatened) collision (at most 1e12: beyond, the "
        "cost's other terms vanish in its rounding)",
    )
    safety_margin: float = option(
        0.05, "number", minimum=1e-4, maximum=10.0, unit="m",
        doc="margin m of the clearance model and of the paper's thresholds (0.1 mm, finer "
        "than any arm's geometry, which keeps the sweep's time grid countable, to 10 m, "
        "beyond any arm's reach)",
    )
    energy: str = option(
        "auto", "choice", choices=ENERGY_MODELS,
        doc="the energy a plan is costed and compared with: `electrical` (what the drives "
        "draw, copper losses included: holding still costs, so slower is not always "
        "cheaper), `mechanical` (the motors' work), or `auto` (the default: electrical when "
        "the arm has drive parameters, else mechanical)",
    )
    energy_scale: float | None = option(
        None, "number", minimum=1e-6, maximum=1e9, unit="J", optional=True,
        doc="E; derived: m g L when normalising, 1 J otherwise (1 uJ to 1 GJ, far around "
        "any arm's m g L)",
    )
    length_scale: float | None = option(
        None, "number", minimum=1e-4, maximum=1e3, unit="m", optional=True,
        doc="L; derived: the arm length when normalising, 1 m otherwise (0.1 mm to 1 km, far "
        "around any arm's length)",
    )

    def __post_init__(self) -> None:
        schema.check(self)

    def scales(self, robot: Robot) -> tuple[float, float]:
        """``(E, L)``: the energy (J) and length (m) that divide the cost's terms."""
        if self.normalize:
            length = self.length_scale or robot.arm_length
            energy = self.energy_scale or robot.moving_mass * GRAVITY * length
        else:
            length = self.length_scale or 1.0
            energy = self.energy_scale or 1.0
        return energy, length


@checked_arguments
@dataclass(frozen=True)
class PathOptions:
    """Settings of the whole-path search (:mod:`deplan.planning.whole_path`)."""

    via_points: int = option(
        3, "integer", minimum=1, maximum=50,
        doc="via configurations K of a motion (at most 50: a DE member's genes stay few)",
    )
    population: int = option(
        60, "integer", minimum=4, maximum=100_000, doc="DE members (as `[planner.de]`)"
    )
    generations: int = option(
        120, "integer", minimum=1, maximum=100_000, doc="DE generations (as `[planner.de]`)"
    )
    cr: float = option(0.9, "number", minimum=0.0, maximum=1.0, doc="DE crossover probability")
    f: float = option(0.6, "number", above=0.0, maximum=2.0, doc="DE scale factor")
    max_stretch: float | None = option(
        None, "number", minimum=1.0, maximum=MAX_STRETCH, optional=True,
        doc="duration cap, in multiples of the fastest straight motion to the end; derived: "
        "2 for the mechanical energy (slower is always cheaper, the cap sets the duration), "
        "4 for the electrical (its own minimum sets the duration); at most 1000",
    )
    samples_per_step: int = option(
        3, "integer", minimum=1, maximum=1000,
        doc="clearance samples per step (at most 1000: finer than any obstacle's motion)",
    )
    energy_samples: int = option(
        8, "integer", minimum=2, maximum=1000,
        doc="RNEA samples per step (2, the trapezoid's ends, to 1000)",
    )
    restarts: int = option(
        1, "integer", minimum=0, maximum=MAX_RESTARTS,
        doc="searches after the first when it finds no valid motion (at most 1000)",
    )
    stall_generations: int = option(
        STALL_GENERATIONS, "integer", minimum=0, maximum=100_000,
        doc="stop DE when its best valid motion's energy improved by at most `stall_tol` "
        "(relative) over this many generations (0: every generation)",
    )
    stall_tol: float = option(
        STALL_TOL, "number", minimum=0.0, maximum=1.0,
        doc="the relative energy improvement of the convergence stop (`stall_generations`)",
    )

    def __post_init__(self) -> None:
        schema.check(self)

    def stretch_for(self, energy_model: str) -> float:
        """``max_stretch``, or its derived value for ``energy_model`` (the field's doc)."""
        if self.max_stretch is not None:
            return self.max_stretch
        return ELECTRICAL_STRETCH if energy_model == "electrical" else MECHANICAL_STRETCH

    def de_options(self) -> DEOptions:
        return DEOptions(
            self.population, self.generations, self.cr, self.f,
            self.stall_generations, self.stall_tol,
        )
