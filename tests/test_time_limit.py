"""``[planner] time_limit``: planning stops at the deadline with its best so far, and says so."""

from __future__ import annotations

import json

import numpy as np
import pytest

import deplan
from conftest import EXAMPLES
from deplan import cli
from deplan.optimize.de import DEOptions, minimize
from deplan.planning.budget import Budget


def test_de_stops_when_asked_and_counts_what_it_spent():
    calls = []

    def stop() -> bool:
        calls.append(1)
        return len(calls) >= 3

    result = minimize(
        lambda X: (X**2).sum(axis=1),
        -np.ones(2),
        np.ones(2),
        np.random.default_rng(0),
        DEOptions(population=10, generations=50),
        stop=stop,
    )
    assert result.stopped
    assert len(result.history) == 4  # the initial population and 3 generations
    assert result.nfev == 10 * 4


def test_an_expired_budget_stays_hit():
    budget = Budget.start(0.0)
    assert budget.expired() and budget.hit
    assert not Budget().expired()


@pytest.mark.parametrize("method", ["greedy", "rescue"])
def test_a_greedy_plan_out_of_time_is_honest(paper_scenario, method):
    plan = deplan.plan(paper_scenario.with_options(method=method, time_limit=1e-9))
    assert plan.time_limit_hit
    assert "time limit" in plan.message
    assert plan.status == "not_reached"  # no step was taken: the start is far from the goal
    assert plan.steps == 0


def test_the_path_method_out_of_time_keeps_its_best_seed(paper_scenario):
    """The whole-path search still scores its seeds (one generation) and keeps the best:
    here a valid arrival, so the plan is reached -- and says it was cut short."""
    plan = deplan.plan(paper_scenario.with_options(time_limit=1e-9))
    assert plan.time_limit_hit and "time limit" in plan.message
    assert plan.status == "reached"
    assert plan.search_history is not None and len(plan.search_history) == 2


@pytest.mark.slow
def test_a_generous_limit_changes_nothing(paper_scenario):
    quick = paper_scenario.with_options(method="greedy")
    plan = deplan.plan(quick)
    assert not plan.time_limit_hit
    again = deplan.plan(quick.with_options(time_limit=1e6))
    assert np.array_equal(plan.q, again.q)


def test_cli_time_limit_is_recorded(tmp_path):
    out = tmp_path / "plan.json"
    argv = ["plan", str(EXAMPLES / "paper.toml"), "--method", "greedy", "--time-limit", "1e-9"]
    argv += ["--out", str(out)]
    assert cli.main([*argv, "--quiet"]) == 1
    doc = json.loads(out.read_text())
    assert doc["time_limit_hit"] is True
    assert doc["planner"]["time_limit"] == 1e-9


@pytest.mark.slow
def test_progress_covers_the_search_and_the_final_check(paper_scenario):
    """``on_progress`` hears of the whole-path search's generations, its polish and the
    final check (the greedy steps go to ``on_waypoint``)."""
    heard: list[str] = []
    deplan.plan(paper_scenario.with_options(time_limit=1e6), on_progress=heard.append)
    assert any(m.startswith("whole-path search, generation 1/") for m in heard)
    assert any("polishing the best motion" in m for m in heard)
    assert heard[-1] == "final collision check"
    assert any(" J" in m for m in heard if m.startswith("whole-path search"))


@pytest.mark.slow
def test_piped_plan_progress_mentions_the_search(tmp_path, capsys, monkeypatch):
    from deplan.cli import common

    monkeypatch.setattr(common, "PROGRESS_INTERVAL_S", 0.0)
    out = tmp_path / "plan.json"
    assert cli.main(["plan", str(EXAMPLES / "paper.toml"), "--out", str(out), "--json"]) == 0
    err = capsys.readouterr().err
    assert "whole-path search, generation" in err and "final collision check" in err
