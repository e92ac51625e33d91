"""The planning time limit (``[planner] time_limit``): a deadline every method checks.

Searches stop at the deadline and keep their best so far; the plan then says so
(``Plan.time_limit_hit``) and its status is what that best motion earns (``reached``
only for a valid arrival).  Runs that hit the limit are not reproducible bit for bit:
where they stop depends on the machine.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass


@dataclass(eq=False)
class Budget:
    """A deadline on ``time.perf_counter()`` (s) for ``limit`` seconds of planning, and
    whether anything was stopped by it."""

    limit: float = math.inf
    deadline: float = math.inf
    hit: bool = False

    @classmethod
    def start(cls, limit: float) -> Budget:
        """A budget of ``limit`` seconds from now."""
        return cls(limit, time.perf_counter() + limit)

    def expired(self) -> bool:
        """Whether the deadline has passed (and so, from now on, :attr:`hit`)."""
        if not self.hit and time.perf_counter() >= self.deadline:
            self.hit = True
        return self.hit
