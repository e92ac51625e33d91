"""Benchmark suites, contenders, runs and reports."""

from __future__ import annotations

import argparse

import numpy as np
import pytest
from rich.console import Console

import deplan
from deplan.backends import make_backend
from deplan.bench import runner, suites
from deplan.bench.contenders import CONTENDERS, follow
from deplan.cli import bench as bench_command
from deplan.errors import DeplanError
from deplan.planning.ik import closest_configuration, ik_solutions


def run_command(*argv: str) -> int:
    parser = argparse.ArgumentParser()
    bench_command.add_arguments(parser)
    return bench_command.run(parser.parse_args(list(argv)), Console(width=250))


def test_generate_is_seeded(tmp_path):
    a = suites.generate(tmp_path / "a", ["arm3dof"], ["paper", "static"], 2, seed=5)
    b = suites.generate(tmp_path / "b", ["arm3dof"], ["paper"], 2, seed=5)
    c = suites.generate(tmp_path / "c", ["arm3dof"], ["paper"], 2, seed=6)
    assert [p.read_text() for p in a[:2]] == [p.read_text() for p in b]
    assert a[0].read_text() != c[0].read_text()
    assert [p.name for p in a] == [
        "arm3dof-paper-000.toml",
        "arm3dof-paper-001.toml",
        "arm3dof-static-000.toml",
        "arm3dof-static-001.toml",
    ]


@pytest.mark.parametrize("family", list(suites.DEFAULT_FAMILIES))
def test_generated_scenarios_meet_their_rules(tmp_path, family):
    fam = suites.FAMILIES[family]
    for path in suites.generate(tmp_path, ["arm3dof"], [family], 3, seed=1):
        s = deplan.load_scenario(path)
        assert s.name.startswith(family) and len(s.obstacles) == fam.obstacles
        speeds = np.linalg.norm(s.obstacle_set.velocities, axis=1)
        if fam.blocker_radius is not None:  # the crossing obstacle stands still
            assert speeds[0] == 0.0
            assert fam.blocker_radius[0] <= s.obstacles[0].radius <= fam.blocker_radius[1]
            speeds = speeds[1:]
        assert np.all((speeds >= fam.speed[0] - 1e-12) & (speeds <= fam.speed[1] + 1e-12))
        backend = make_backend("pinocchio", s.robot, s.obstacle_set.radii)
        # free start
        start = backend.min_clearance(s.start[None, None], s.obstacle_set.at(0.0))[0, 0]
        assert start >= fam.start_clearance
        # reachable goal
        _, error = closest_configuration(backend, s.goal, np.random.default_rng(0))
        assert error < 1e-6
        if family == "static":  # some goal pose keeps the margin from the (still) obstacles
            poses = ik_solutions(s.robot, s.goal, s.start, np.random.default_rng(0), restarts=20)
            clear = [
                backend.min_clearance(q[None, None], s.obstacle_set.at(0.0))[0, 0] for q in poses
            ]
            assert max(clear) >= fam.goal_pose_clearance
        # an obstacle crosses the straight end-effector route while the arm moves
        ee0 = backend.ee_position(s.start[None])[0]
        times = np.linspace(0.0, 15.0, 3001)
        centres = s.obstacle_set.at(times)
        route = s.goal - ee0
        u = np.clip((centres - ee0) @ route / (route @ route), 0.0, 1.0)
        gap = np.linalg.norm(centres - (ee0 + u[..., None] * route), axis=2)
        assert (gap < s.obstacle_set.radii).any()


def test_unknown_family_robot_and_planner(tmp_path):
    with pytest.raises(DeplanError, match="unknown scenario family 'wild'"):
        suites.generate(tmp_path, ["arm3dof"], ["wild"], 1, 0)
    with pytest.raises(DeplanError, match="unknown suite robot 'r2d2'"):
        suites.generate(tmp_path, ["r2d2"], ["paper"], 1, 0)
    with pytest.raises(DeplanError, match="unknown planner 'magic'"):
        runner.run_suite([tmp_path], ["magic"], [0])


@pytest.mark.slow
def test_tiny_suite_end_to_end(tmp_path):
    """2 scenarios x 2 planners x 2 seeds: generate, run (validated), report."""
    assert (
        run_command(
            "generate",
            str(tmp_path / "suite"),
            "--families",
            "paper",
            "--count",
            "2",
            "--seed",
            "3",
        )
        == 0
    )
    rows_path = tmp_path / "rows.jsonl"
    assert (
        run_command(
            "run",
            str(tmp_path / "suite"),
            "--planners",
            "deplan,straight",
            "--seeds",
            "2",
            "--jobs",
            "1",
            "--out",
            str(rows_path),
        )
        == 0
    )
    rows = runner.read_rows(rows_path)
    assert len(rows) == 8
    assert {(r["planner"], r["seed"]) for r in rows} == {
        (p, s) for p in ("deplan", "straight") for s in (0, 1)
    }
    for row in rows:
        assert row["success"] == (row["status"] == "reached" and row["valid"])
        assert row["energy_J"] >= 0 and row["evaluations"] > 0
    # same inputs, same rows (the DE planner and the straight line are deterministic)
    again = runner.run_suite([tmp_path / "suite"], ["deplan"], [0])
    first = [r for r in rows if r["planner"] == "deplan" and r["seed"] == 0]
    for a, b in zip(again, first):
        assert a["energy_J"] == b["energy_J"] and a["steps"] == b["steps"]
    assert run_command("report", str(rows_path), "--out", str(tmp_path / "report")) == 0
    table = (tmp_path / "report" / "summary.md").read_text()
    assert "| arm3dof | paper | deplan | 4 |" in table
    assert "| arm3dof | paper | straight | 4 |" in table
    for png in ("energy_vs_success.png", "planning_time.png"):
        assert (tmp_path / "report" / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _row(planner, scenario, seed, success, energy):
    return {
        "robot": "arm3dof", "family": "paper", "planner": planner, "scenario": scenario,
        "seed": seed, "success": success, "valid": success, "status": "reached",
        "planning_time_s": 1.0, "energy_J": energy, "joint_path_length_rad": 1.0,
        "ee_path_length_m": 1.0, "min_clearance_m": 0.05, "evaluations": 10,
    }  # fmt: skip


def test_energy_is_compared_run_by_run_with_the_reference(tmp_path):
    rows = [
        _row("greedy", "a", 0, True, 100.0),
        _row("greedy", "b", 0, True, 50.0),
        _row("greedy", "c", 0, False, 10.0),  # a failure pairs with nothing
        _row("path", "a", 0, True, 70.0),
        _row("path", "b", 0, True, 40.0),
        _row("path", "c", 0, True, 5.0),
    ]
    by_planner = {s["planner"]: s for s in runner.summarise(rows)}
    assert by_planner["greedy"]["energy_vs_ref"] is None
    assert by_planner["path"]["pairs_with_ref"] == 2
    assert by_planner["path"]["energy_vs_ref"] == pytest.approx((-0.3 - 0.2) / 2)
    assert "| -25 % (2) |" in runner.markdown(runner.summarise(rows))
    flipped = {s["planner"]: s for s in runner.summarise(rows, "path")}
    assert flipped["greedy"]["energy_vs_ref"] == pytest.approx((100 / 70 + 50 / 40) / 2 - 1)
    path = runner.write_rows(rows, tmp_path / "rows.jsonl")
    out = str(tmp_path / "report")
    assert run_command("report", str(path), "--reference", "path", "--out", out) == 0
    assert "energy vs path" in (tmp_path / "report" / "summary.md").read_text()
    with pytest.raises(DeplanError, match="--reference 'astar': no rows of that planner"):
        run_command("report", str(path), "--reference", "astar", "--out", out)


def test_seed_lists():
    assert bench_command.seeds("3") == [0, 1, 2]
    assert bench_command.seeds("2-4") == [2, 3, 4]
    assert bench_command.seeds("1,5") == [1, 5]
    with pytest.raises(DeplanError, match="--seeds"):
        bench_command.seeds("x")


def test_follow_respects_the_velocity_limits():
    step = np.array([0.1, 0.2])
    out = follow(np.zeros(2), [np.array([0.35, 0.1]), np.array([0.35, 0.9])], step, 100)
    moves = np.abs(np.diff(np.vstack([np.zeros(2), out]), axis=0))
    assert np.all(moves <= step + 1e-12)
    np.testing.assert_allclose(out[-1], [0.35, 0.9])
    assert len(follow(np.zeros(2), [np.array([1.0, 0.0])], step, 3)) == 3


@pytest.mark.parametrize(
    "name, status, waypoints, energy",
    [("straight", "reached", 17, 60.344), ("random", "not_reached", 41, 89.950)],
)
def test_contenders_plan_the_paper_example(name, status, waypoints, energy):
    """The straight line reaches the goal in 16 steps; the seeded random walk uses its 40
    steps without reaching it (recorded numbers, J)."""
    plan = CONTENDERS[name].run(
        deplan.load_scenario(__import__("conftest").EXAMPLES / "paper.toml").with_options(
            max_steps=40
        )
    )
    assert (plan.status, len(plan.q)) == (status, waypoints)
    assert plan.metrics.energy.energy == pytest.approx(energy, rel=1e-3)


@pytest.mark.parametrize("name", ["de-paper", "de-paper-basic", "random"])
def test_per_waypoint_contenders_run_the_greedy_loop(name):
    """They compare per-waypoint choices, so they must not get the whole-path search too,
    whatever the scenario's method."""
    scenario = deplan.load_scenario(__import__("conftest").EXAMPLES / "paper.toml")
    plan = CONTENDERS[name].run(scenario.with_options(method="path", max_steps=3))
    assert plan.method == "greedy" and len(plan.history) == plan.steps == 3


@pytest.mark.slow
def test_optional_contenders_run_when_installed():
    pytest.importorskip("pymoo")
    pytest.importorskip("cma")
    pytest.importorskip("ompl")
    s = deplan.load_scenario(__import__("conftest").EXAMPLES / "static.toml").with_options(
        max_steps=2
    )
    for name in ("scipy-de", "ga", "pso", "cmaes", "rrt-connect"):
        plan = CONTENDERS[name].run(s)
        assert plan.steps >= 1, name
