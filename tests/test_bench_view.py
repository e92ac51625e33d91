"""The bench report in a terminal: a narrow default view, the wide one on request; no
energies of different durations compared; the generator keeps obstacles above the floor;
a row its planner found colliding is not valid."""

from __future__ import annotations

from pathlib import Path

import pytest

import deplan
from deplan.bench import runner, suites, summary_view
from deplan.cli import main


def _row(planner, scenario, energy, duration, success=True):
    return {
        "robot": "arm3dof", "family": "paper", "planner": planner, "scenario": scenario,
        "seed": 0, "success": success, "valid": success, "status": "reached",
        "planning_time_s": 1.0, "energy_J": energy, "joint_path_length_rad": 1.0,
        "ee_path_length_m": 1.0, "min_clearance_m": 0.05, "evaluations": 10,
        "duration_s": duration, "straight_energy_J": energy * 1.25,
        "energy_model": "mechanical", "energy_mechanical_J": energy,
    }  # fmt: skip


ROWS = [
    _row("greedy", "a", 100.0, 6.1),
    _row("greedy", "b", 50.0, 2.0),
    _row("path-planner-with-a-long-name", "a", 70.0, 2.4),  # another duration: not paired
    _row("path-planner-with-a-long-name", "b", 40.0, 2.0),
]


def test_the_narrow_view_fits_100_columns_and_the_wide_one_is_asked_for(tmp_path, capsys):
    table = summary_view.narrow(runner.summarise(ROWS))
    assert max(len(line) for line in table.splitlines()) <= summary_view.WIDTH
    assert "-20%" in table  # energy against the straight motion lasting as long
    wide = runner.markdown(runner.summarise(ROWS))
    assert max(len(line) for line in wide.splitlines()) > summary_view.WIDTH
    path = runner.write_rows(ROWS, tmp_path / "rows.jsonl")
    assert main(["bench", "report", str(path), "--out", str(tmp_path / "r")]) == 0
    printed = capsys.readouterr().out
    assert max(len(line) for line in printed.splitlines()) <= summary_view.WIDTH
    assert main(["bench", "report", str(path), "--out", str(tmp_path / "r"), "--wide"]) == 0
    assert "median joint path" in capsys.readouterr().out
    assert "median joint path" in (tmp_path / "r" / "summary.md").read_text()


def test_energies_of_different_durations_are_not_paired():
    by_planner = {s["planner"]: s for s in runner.summarise(ROWS)}
    other = by_planner["path-planner-with-a-long-name"]
    assert other["pairs_with_ref"] == 1  # scenario b only: a lasts 2.4 s against 6.1 s
    assert other["energy_vs_ref"] == pytest.approx(40.0 / 50.0 - 1.0)
    assert "same duration" in runner.markdown(runner.summarise(ROWS))


def test_a_collision_row_is_not_valid(monkeypatch):
    import dataclasses

    from deplan.bench import contenders

    real = contenders.contender

    class Colliding:
        """A contender whose plan its own check found colliding (the rest unchanged)."""

        def __init__(self, name):
            self.found = real(name)

        def run(self, scenario):
            return dataclasses.replace(self.found.run(scenario), status="collision")

    monkeypatch.setattr(runner, "contender", Colliding)
    path = Path(__file__).resolve().parents[1] / "examples" / "static.toml"
    from deplan.bench.jobs import Job

    row = runner.run_one(Job(str(path), "straight", 0))
    assert row["status"] == "collision" and row["valid"] is False and not row["success"]


def test_generated_obstacles_are_above_the_floor(tmp_path):
    paths = suites.generate(tmp_path, ["arm3dof"], ["paper", "crowded"], 3, 2026)
    for path in paths:
        scenario = deplan.load_scenario(path)
        assert scenario.world.floor
        for obstacle in scenario.obstacles:
            assert obstacle.center[2] - obstacle.radius >= scenario.world.floor_height, path
