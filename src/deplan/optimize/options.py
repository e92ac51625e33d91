"""Settings of DE/rand/1/bin (:mod:`deplan.optimize.de`), validated on construction."""

from __future__ import annotations

from dataclasses import dataclass

from deplan import schema
from deplan.errors import checked_arguments
from deplan.schema import option


@checked_arguments
@dataclass(frozen=True)
class DEOptions:
    """DE/rand/1/bin settings; defaults are the paper's Table II (and F = 0.5, which the paper
    does not give: Storn and Price's usual choice)."""

    population: int = option(
        150, "integer", minimum=4, maximum=100_000,
        hint="(DE/rand/1 needs three other members)",
        doc="members per generation (the paper's N; at most 100 000, a generation's "
        "candidates held in memory at once)",
    )
    generations: int = option(
        100, "integer", minimum=1, maximum=100_000,
        doc="generations per solve (Maxit; at most 100 000, beyond any useful search)",
    )
    cr: float = option(0.96, "number", minimum=0.0, maximum=1.0, doc="crossover probability CR")
    f: float = option(0.5, "number", above=0.0, maximum=2.0, doc="mutation scale factor F")
    stall_generations: int = option(
        0, "integer", minimum=0, maximum=100_000,
        doc="stop when the best feasible cost improved by at most `stall_tol` (relative) "
        "over this many generations (0: run every generation)",
    )
    stall_tol: float = option(
        1e-4, "number", minimum=0.0, maximum=1.0,
        doc="the relative improvement of the convergence stop (`stall_generations`)",
    )

    def __post_init__(self) -> None:
        schema.check(self)
