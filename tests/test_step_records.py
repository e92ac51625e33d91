"""A run's per-step records: named terms in, the plan's terms out (and its JSON's)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from deplan.io.plan_writer import plan_to_dict
from deplan.planning.scenario_backend import scenario_backend
from deplan.planning.step_records import StepRecords


class _Backend:
    """P(q) = sum(q) J and K(q, v) = sum(v^2) J: energies easy to check by hand."""

    def potential_energy(self, Q):
        return np.asarray(Q).sum(axis=1)

    def kinetic_energy(self, Q, V):
        return (np.asarray(V) ** 2).sum(axis=1)


def _terms(potential_change, kinetic, obstacle, cost):
    """One row of a step cost's terms."""
    return SimpleNamespace(
        potential_change=np.array([potential_change]),
        kinetic=np.array([kinetic]),
        obstacle=np.array([obstacle]),
        cost=np.array([cost]),
    )


def test_records_add_cut_and_complete():
    records = StepRecords()
    records.add(_terms(1.0, 2.0, 3.0, 4.0), np.array([9.0]))
    records.add(_terms(5.0, 6.0, 7.0, 8.0), np.array([10.0]))
    assert len(records) == 2
    assert (records.potential_change, records.kinetic) == ([1.0, 5.0], [2.0, 6.0])
    assert (records.obstacle, records.cost) == ([3.0, 7.0], [4.0, 8.0])
    records.cut(1)
    assert len(records) == 1 and len(records.history) == 1 and records.cost == [4.0]
    Q = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.3]])  # two steps, one recorded
    records.complete(_Backend(), Q, dt=0.1)
    np.testing.assert_allclose(records.potential_change, [0.1, 0.3])
    np.testing.assert_allclose(records.kinetic, [1.0, 9.0])
    assert records.obstacle[0] == 3.0 and np.isnan(records.obstacle[1])
    assert records.cost[0] == 4.0 and np.isnan(records.cost[1])
    assert len(records.history) == 1  # the history is the greedy steps' only


def test_a_greedy_plan_reports_its_records_as_terms(paper_greedy_plan):
    plan = paper_greedy_plan
    steps = len(plan.q) - 1
    for values in (plan.potential_change, plan.kinetic, plan.obstacle_term, plan.cost):
        assert len(values) == steps
    assert np.all(np.isfinite(plan.cost)) and len(plan.history) == steps
    # the greedy cost's energies are those of each step
    backend = scenario_backend(plan.scenario)
    expected = StepRecords()
    expected.complete(backend, plan.q, plan.dt)
    np.testing.assert_allclose(plan.potential_change, expected.potential_change, atol=1e-9)
    terms = plan_to_dict(plan)["terms"]  # the plan JSON's keys are unchanged
    assert set(terms) == {"potential_change_J", "kinetic_J", "goal_distance_m", "obstacle", "cost"}
    np.testing.assert_allclose(terms["kinetic_J"], plan.kinetic)
    np.testing.assert_allclose(terms["cost"], plan.cost)
