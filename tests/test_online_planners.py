"""The planners of the closed loop (``[online] planner``): greedy, path, rescue, rrt-connect.
Runs use the deterministic evaluations clock (rrt-connect's OMPL included: seeded, stopped
by a count of validity checks)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import deplan
from conftest import EXAMPLES
from deplan.config.online_options import PLANNERS
from deplan.config.scenario import load_scenario
from deplan.errors import DeplanError, OptionError
from deplan.online import OnlineOptions, bspline, simulate
from deplan.online.loop import planner_class

#: examples/paper_turns.toml's period (its [online] table)
CLOCKED = OnlineOptions(clock="evaluations", replan_period=0.05)


def _ompl_missing() -> bool:
    try:
        import ompl.geometric  # noqa: F401
    except ImportError:
        return True
    return False


@pytest.fixture(scope="module")
def turns():
    return load_scenario(EXAMPLES / "paper_turns.toml")


@pytest.fixture(scope="module")
def runs(turns):
    found = {}
    for name in ("greedy", "path", "rescue"):
        found[name] = simulate(turns, dataclasses.replace(CLOCKED, planner=name))
    return found


def _problems(run) -> list[str]:
    """What the validator finds wrong with a run's record, beyond the stated mechanical
    energy, which the record integrates on its own samples (a 1e-5 relative difference)."""
    report = deplan.validate(run.plan)
    return [p for p in report.problems if "energy_mechanical_J" not in p]


def _assert_reaches_within_limits(run) -> None:
    s = run.summary
    assert run.success and s["arrived"], s
    assert s["collisions_moving"] == s["collisions_at_rest"] == 0
    assert _problems(run) == []
    traj, robot = run.trajectory, run.scenario.robot
    assert np.all(np.abs(traj.qd) <= robot.velocity_limit + 1e-9)
    period = run.options.replan_period
    accel = bspline.step_change(robot, period, run.options.ramp_ticks) / period**2
    assert np.all(np.abs(traj.qdd) <= accel + 1e-9)
    assert np.all(traj.q >= robot.lower - 1e-12) and np.all(traj.q <= robot.upper + 1e-12)
    np.testing.assert_allclose(traj.qd[[0, -1]], 0.0)


@pytest.mark.parametrize("name", ["greedy", "path", "rescue"])
def test_each_planner_reaches_the_goal_among_moving_obstacles(runs, name):
    run = runs[name]
    _assert_reaches_within_limits(run)
    assert run.plan.method == f"online-{name}"


@pytest.mark.skipif(_ompl_missing(), reason="rrt-connect needs OMPL (pip install -e .[bench])")
def test_rrt_connect_reaches_the_goal_among_moving_obstacles(turns):
    # with the evaluations clock OMPL's solve stops after a number of validity checks (here
    # 0.05 s / 10 us = 5000 a tick) and its generator is seeded per tick: the run is the
    # same every time, bit for bit
    # without the certificate: the contender runs its paths at the velocity limits, and near
    # an obstacle the certificate refuses such motions (its brake is too long)
    options = OnlineOptions(
        planner="rrt-connect", clock="evaluations", evaluation_cost=1e-5, certify=False
    )
    run = simulate(turns, options)
    _assert_reaches_within_limits(run)
    again = simulate(turns, options)
    np.testing.assert_array_equal(again.points, run.points)
    assert [t.evaluations for t in again.ticks] == [t.evaluations for t in run.ticks]


def test_the_feasibility_engine_replans_each_tick_and_reaches_the_goal(turns):
    # the space-time engine on the prediction, warm-started from the path it follows; its
    # search is capped by rounds, so the run is the same every time
    options = dataclasses.replace(CLOCKED, planner="feasible")
    run = simulate(turns, options)
    _assert_reaches_within_limits(run)
    assert run.plan.method == "online-feasible"
    again = simulate(turns, options)
    np.testing.assert_array_equal(again.points, run.points)
    # most ticks follow the kept path: they check what is left of it and search nothing
    checks = np.array([t.evaluations for t in run.ticks])
    assert np.median(checks) < 0.5 * checks[0]


def test_the_path_planner_spends_no_more_energy_than_greedy_on_static_obstacles(turns):
    # the same scenario with every obstacle standing where it is at t = 0
    still = tuple(
        dataclasses.replace(o, keyframes=None, center=c, velocity=np.zeros(3))
        for o, c in zip(turns.obstacles, turns.obstacle_set.at(0.0)[0])
    )
    static = dataclasses.replace(turns, obstacles=still)
    found = {
        name: simulate(static, dataclasses.replace(CLOCKED, planner=name))
        for name in ("greedy", "path")
    }
    assert all(run.success for run in found.values())
    # both reach at rest; the path planner's executed motion costs less energy (J) and
    # takes no more than a second longer
    greedy, path = found["greedy"].summary, found["path"].summary
    assert path["energy_J"] <= greedy["energy_J"]
    assert path["duration_s"] <= greedy["duration_s"] + 1.0


def test_the_registry_names_every_planner_and_rejects_an_unknown_one():
    assert tuple(PLANNERS) == ("greedy", "path", "rescue", "rrt-connect", "feasible")
    for name in ("greedy", "path", "rescue"):
        assert callable(planner_class(name).propose)
    with pytest.raises(OptionError, match="greedy', 'path', 'rescue', 'rrt-connect'"):
        OnlineOptions(planner="a-star")
    with pytest.raises(DeplanError, match="unknown online planner 'a-star'.*greedy, path"):
        planner_class("a-star")


@pytest.mark.parametrize("name", ["path", "rescue"])
def test_path_and_rescue_runs_are_deterministic_by_seed(turns, runs, name):
    options = dataclasses.replace(CLOCKED, planner=name)
    again = simulate(turns, options)
    np.testing.assert_array_equal(again.points, runs[name].points)
    other = simulate(turns, options, rng=np.random.default_rng(7))
    assert not np.array_equal(other.points, runs[name].points)
