"""Greedy with rescue in the loop (``planner = "rescue"``), as the offline ``rescue`` method
(:mod:`deplan.planning.rescue`): the greedy step every tick, and the whole-path step
(:mod:`deplan.online.path_step`) at the ticks where greedy is

* **stalled**: the committed motion's goal distance ``D(C_(k+3))`` (m) has not come
  ``STALL_PROGRESS`` closer than its best for ``stall_ticks`` ticks, or
* **cornered**: its proposal's predicted clearance is below the safety margin (the loop
  would brake).

The path step then runs with the greedy proposal among its seeds (it is computed once) and
proposes the cheaper of the two under its cost; greedy takes over again at the first tick
that is neither.
"""

from __future__ import annotations

import logging

from deplan.online.greedy_step import GreedyPlanner, Proposal
from deplan.online.path_step import PathPlanner
from deplan.planning.greedy import STALL_PROGRESS

log = logging.getLogger(__name__)


class _Reuse:
    """A greedy planner that answers with a proposal already made."""

    def __init__(self, proposal: Proposal) -> None:
        self.proposal = proposal

    def propose(self, k: int) -> Proposal:
        return self.proposal


class RescuePlanner:
    """``planner = "rescue"`` (module docstring)."""

    def __init__(self, sim) -> None:
        self.sim = sim
        self.greedy = GreedyPlanner(sim)
        self.path = PathPlanner(sim)
        self.best, self.progress_at = float("inf"), 0
        self.rescues = 0
        #: a greedy arrival is final (its proposal is one point and a brake); a path one is
        #: not (it is planned up to a horizon ahead): the loop replans until the arm rests
        self.final_on_arrival = True

    def why(self, k: int, proposal: Proposal) -> str | None:
        """``"stalled"``, ``"cornered"`` or None at tick ``k`` (module docstring)."""
        sim = self.sim
        distance = float(sim.goal_cost(sim.state.points[k + 3][None])[0])
        if distance < self.best - STALL_PROGRESS:
            self.best, self.progress_at = distance, k
        if min(proposal.clearance, proposal.certified) < sim.scenario.options.cost.safety_margin:
            return "cornered"
        if k - self.progress_at >= sim.options.stall_ticks:
            return "stalled"
        return None

    def propose(self, k: int) -> Proposal:
        greedy = self.greedy.propose(k)
        why = self.why(k, greedy)
        self.final_on_arrival = why is None
        if why is None:
            return greedy
        self.rescues += 1
        log.debug("online rescue at tick %d: greedy %s", k, why)
        self.path.greedy = _Reuse(greedy)
        return self.path.propose(k)
