"""The greedy cost's terms of each step of a run, as the plan reports them.

One entry per step i >= 1 (the move from waypoint i - 1 to i): the potential-energy change
``|P(q_i) - P(q_{i-1})|`` (J), the kinetic energy ``K(q_i, (q_i - q_{i-1}) / dt)`` (J), the
obstacle term and the step's cost (:class:`~deplan.planning.cost.StepCost`), and the
optimiser's history of that step.  They become the plan's ``potential_change``,
``kinetic``, ``obstacle_term``, ``cost`` and ``history`` (the plan JSON's ``terms``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from deplan.backends import Backend
from deplan.planning.scenario_backend import step_energies


@dataclass
class StepRecords:
    """Per-step terms of a run, appended by the greedy loop (:meth:`add`)."""

    #: ``|P(q_i) - P(q_{i-1})|`` per step (J)
    potential_change: list[float] = field(default_factory=list)
    #: ``K(q_i, (q_i - q_{i-1}) / dt)`` per step (J)
    kinetic: list[float] = field(default_factory=list)
    #: the step cost's obstacle term (NaN for steps not taken by the greedy cost)
    obstacle: list[float] = field(default_factory=list)
    #: the step's cost (NaN for steps not taken by the greedy cost)
    cost: list[float] = field(default_factory=list)
    #: the optimiser's best cost per generation, one array per greedy step
    history: list[np.ndarray] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.potential_change)

    def add(self, terms, history: np.ndarray) -> None:
        """Append one greedy step: ``terms`` are the step cost's terms of the step taken
        (:meth:`~deplan.planning.cost.StepCost.terms` of one row: ``potential_change``,
        ``kinetic``, ``obstacle``, ``cost``), ``history`` the optimiser's."""
        self.potential_change.append(float(terms.potential_change[0]))
        self.kinetic.append(float(terms.kinetic[0]))
        self.obstacle.append(float(terms.obstacle[0]))
        self.cost.append(float(terms.cost[0]))
        self.history.append(history)

    def cut(self, step: int) -> None:
        """Keep the first ``step`` entries (the path was cut at waypoint ``step``)."""
        for values in (self.potential_change, self.kinetic, self.obstacle, self.cost):
            del values[step:]
        del self.history[step:]

    def complete(self, backend: Backend, Q: np.ndarray, dt: float) -> None:
        """When waypoints ``Q`` have more steps than the records (a planner took steps
        without the greedy cost), recompute both energies of every step on ``backend`` and
        pad the obstacle term and the cost with NaN; the history stays as it is."""
        missing = len(Q) - 1 - len(self)
        if missing <= 0:
            return
        potential_change, kinetic = step_energies(backend, Q, dt)
        self.potential_change, self.kinetic = list(potential_change), list(kinetic)
        self.obstacle = self.obstacle + [float("nan")] * missing
        self.cost = self.cost + [float("nan")] * missing
