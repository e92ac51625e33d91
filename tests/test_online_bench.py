"""The online benchmark: the contenders (the closed loop, the offline plan executed
blindly), their rows, success against the true motion, the report, and the executors."""

from __future__ import annotations

import argparse
import json
import types
from dataclasses import replace

import numpy as np
import pytest
from rich.console import Console

from conftest import assert_drawn_png
from deplan.bench import online_contenders as oc
from deplan.bench import online_report, runner, suites
from deplan.bench.jobs import Job
from deplan.cli import bench as bench_command
from deplan.config.online_options import PLANNERS
from deplan.config.scenario import load_scenario
from deplan.config.scenario_writer import write_scenario
from deplan.errors import DeplanError
from deplan.motion.trajectory import Trajectory
from deplan.validate.world import CollisionInterval
from deplan.world.motion import Keyframes
from deplan.world.obstacles import Obstacle

CONTENDERS = ["online-greedy", "offline-path"]
#: small settings: a run of either contender takes a second or two; the evaluations clock
#: makes the loop's rows the same on every run
FAST_ONLINE = {"clock": "evaluations", "population": 8, "generations": 4}
FAST_PATH = {"population": 12, "generations": 8, "restarts": 0}


def run_command(*argv: str) -> int:
    parser = argparse.ArgumentParser()
    bench_command.add_arguments(parser)
    return bench_command.run(parser.parse_args(list(argv)), Console(width=250))


def fast(scenario):
    """``scenario`` with the small settings of :data:`FAST_ONLINE` and :data:`FAST_PATH`."""
    path = replace(scenario.options.path, **FAST_PATH)
    return replace(scenario.with_options(path=path), online={**scenario.online, **FAST_ONLINE})


@pytest.fixture(scope="module")
def suite(tmp_path_factory):
    """arm3dof, N = 1 and 2, one scenario each, with small planner settings."""
    folder = tmp_path_factory.mktemp("online-bench") / "suite"
    paths = suites.generate(folder, ["arm3dof"], ["random-obstacles"], 1, 0, obstacle_counts=[1, 2])
    for path in paths:
        write_scenario(fast(load_scenario(path)), path, "a small random-obstacles scenario")
    return folder


@pytest.fixture(scope="module")
def rows(suite):
    """The suite run in this process: the rows every other run must match."""
    return runner.run_suite([suite], CONTENDERS, [0], jobs=1)


def test_the_contenders_follow_the_loops_planners():
    assert list(oc.CONTENDERS) == [f"online-{p}" for p in PLANNERS] + ["offline-path"]
    assert not oc.contender("online-greedy").deterministic  # its wall clock, by default
    assert set(oc.TIMING_FIELDS) <= set(runner.TIMING_FIELDS)


def test_unknown_and_misused_contenders_are_one_line_errors(suite, tmp_path):
    with pytest.raises(DeplanError, match="unknown planner 'online-gredy'.*online-greedy") as e:
        runner.check_planners(["online-gredy"])
    assert all(name in str(e.value) for name in ["offline-path", "straight", "deplan"])
    with pytest.raises(DeplanError, match="unknown planner 'nope'; expected one of: .*offline"):
        run_command("run", str(suite), "--planners", "nope", "--out", str(tmp_path / "r.jsonl"))
    with pytest.raises(DeplanError, match=r"--max-steps 5: online-greedy run to the scenario"):
        runner.check_planners(CONTENDERS, max_steps=5)
    runner.check_planners(["offline-path", "straight"], max_steps=5)  # both take it


def test_rows_name_their_job_and_hold_the_online_measures(rows):
    assert [(r["planner"], r["obstacles"]) for r in rows] == [
        ("online-greedy", 1),
        ("offline-path", 1),
        ("online-greedy", 2),
        ("offline-path", 2),
    ]
    for r in rows:
        assert r["kind"] == "online" and r["robot"] == "arm3dof" and r["seed"] == 0
        assert r["family"] == f"random-obstacles-n{r['obstacles']}"
        assert r["scenario"] == f"arm3dof-{r['family']}-000.toml"
        assert {"scenario_sha256", "max_steps_override"} <= set(r)
        assert r["success"] == (r["reached"] and r["collision_free"])
        assert r["status"] == (
            "collision" if not r["collision_free"] else "reached" if r["reached"] else "not_reached"
        )
        assert (r["collisions_moving"] + r["collisions_at_rest"] > 0) == (not r["collision_free"])
        assert r["deadline_s"] == 30.0 and 0 < r["duration_s"]
        assert r["progress"] <= 1.0 and r["energy_mechanical_J"] > 0
        assert r["energy_electrical_J"] is not None  # arm3dof has drive parameters
        assert r["turn_free"] == (r["duration_s"] <= r["first_turn_s"])
        json.dumps(r, allow_nan=False)  # a JSON row
    loop, blind = rows[0], rows[1]
    assert loop["ticks"] >= 1 and loop["overruns"] == 0
    assert loop["compute_p50_ms"] <= loop["compute_p95_ms"] <= loop["compute_max_ms"]
    assert blind["ticks"] is None and blind["compute_p50_ms"] is None
    for r in rows:
        if r["success"]:
            assert r["progress"] > 0.9 and r["goal_error_m"] <= 0.01


@pytest.mark.slow
def test_the_local_process_pool_gives_the_same_rows_and_the_report(suite, rows, tmp_path):
    out = tmp_path / "rows.jsonl"
    planners = ",".join(CONTENDERS)
    assert run_command("run", str(suite), "--planners", planners, "--seeds", "1", "--jobs",
                       "2", "--out", str(out)) == 0  # fmt: skip
    pooled = runner.read_rows(out)
    assert [runner.without_timing(r) for r in pooled] == [runner.without_timing(r) for r in rows]
    report = tmp_path / "report"
    assert run_command("report", str(out), "--out", str(report)) == 0
    text = (report / "online.md").read_text()
    assert "| robot | contender | N = 1 | N = 2 |" in text
    assert "| arm3dof | offline-path |" in text and "turn-free pairs with offline-path" in text
    assert_drawn_png(report / "online_success_vs_n.png")
    assert not (report / "summary.md").exists()  # no offline rows


def test_a_resumed_run_keeps_the_online_rows_it_has(suite, rows, tmp_path):
    out = tmp_path / "rows.jsonl"
    partial = tmp_path / "rows.jsonl.partial"
    partial.write_text("".join(json.dumps(r) + "\n" for r in rows[:3]))
    argv = ["run", str(suite), "--planners", ",".join(CONTENDERS), "--seeds", "1"]
    assert run_command(*argv, "--jobs", "1", "--out", str(out), "--resume") == 0
    resumed = runner.read_rows(out)
    assert resumed[:3] == rows[:3]
    assert runner.without_timing(resumed[3]) == runner.without_timing(rows[3])


def test_the_blind_offline_plan_collides_with_an_obstacle_that_turns(suite, tmp_path):
    """An obstacle above the arm drifts away (what the plan at t = 0 predicts), then turns
    at t = 0.5 s and settles on the goal: the plan reaches the goal on its prediction, and
    collides there on the true motion, while moving."""
    base = load_scenario(next(suite.glob("*-n1-000.toml")))
    far = np.array([0.0, 0.0, 2.6])
    course = Keyframes(
        t=[0.0, 0.5, 1.0, 35.0],
        center=[far, far + [0.0, 0.0, 0.05], base.goal, base.goal],
    )
    path = tmp_path / "turning.toml"
    write_scenario(replace(base, obstacles=(Obstacle(radius=0.05, keyframes=course),)), path)
    row = oc.run_one(Job(str(path), "offline-path", 0))
    assert row["planner_status"] == "reached"  # on the prediction
    assert row["status"] == "collision" and not row["success"] and row["reached"]
    assert row["collisions_moving"] >= 1 and row["collisions_at_rest"] == 0
    assert row["first_turn_s"] == 0.5 and not row["turn_free"]
    assert any("collision from t =" in p for p in row["problems"])


def test_the_prediction_at_t0_follows_the_first_keyframe_segment(suite):
    scenario = load_scenario(next(suite.glob("*-n2-000.toml")))
    predicted = oc.predicted_scenario(scenario, oc.online_options(scenario))
    for true, seen in zip(scenario.obstacles, predicted.obstacles):
        keys = true.keyframes
        slope = (keys.center[1] - keys.center[0]) / (keys.t[1] - keys.t[0])
        assert seen.keyframes is None and seen.radius == true.radius
        np.testing.assert_allclose(seen.center, keys.center[0])
        np.testing.assert_allclose(seen.velocity, slope, atol=1e-12)
    assert oc.first_turn(scenario) == min(o.keyframes.t[1] for o in scenario.obstacles)


def test_collisions_split_by_whether_the_arm_moved_when_each_began():
    t = np.linspace(0.0, 2.0, 21)
    qd = np.zeros((21, 2))
    qd[:10, 0] = 0.5  # moving until t = 0.9 s, at rest from t = 1.0 s
    motion = Trajectory(10.0, t, np.zeros((21, 2)), qd, np.zeros((21, 2)), np.zeros((21, 2)))

    def found(*starts):
        hits = [CollisionInterval(s, s + 0.05, -0.01, ("pair",)) for s in starts]
        return types.SimpleNamespace(collisions=tuple(hits))

    assert oc.collision_split(found(0.3, 1.5, 1.8), motion) == {
        "collisions_moving": 1,
        "collisions_at_rest": 2,
    }
    assert oc.collision_split(found(), motion) == {"collisions_moving": 0, "collisions_at_rest": 0}


def _row(planner, scenario, success, turn_free, electrical, n=1):
    return {
        "kind": "online", "robot": "arm3dof", "planner": planner, "scenario": scenario,
        "seed": 0, "obstacles": n, "success": success, "turn_free": turn_free,
        "energy_electrical_J": electrical, "energy_mechanical_J": electrical / 2,
    }  # fmt: skip


def test_energies_are_paired_on_runs_no_turn_touched():
    rows = [
        _row("offline-path", "a", True, True, 10.0),
        _row("online-greedy", "a", True, True, 12.0),  # a pair: 1.2
        _row("offline-path", "b", True, False, 10.0),
        _row("online-greedy", "b", True, True, 30.0),  # the offline run saw a turn
        _row("offline-path", "c", True, True, 10.0),
        _row("online-greedy", "c", False, True, 5.0),  # failed
        _row("offline-path", "d", True, True, 20.0),
        _row("online-greedy", "d", True, True, 28.0),  # a pair: 1.4
    ]
    (pair,) = online_report.paired_energy(rows)
    assert pair["planner"] == "online-greedy" and pair["pairs"] == 2
    assert pair["electrical_ratio"] == pytest.approx(1.3)
    assert pair["mechanical_ratio"] == pytest.approx(1.3)
    offline, online = online_report.split(rows + [{"planner": "straight"}])
    assert offline == [{"planner": "straight"}] and online == rows
