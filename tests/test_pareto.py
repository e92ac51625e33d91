"""``deplan pareto``: energy against duration for deplan, the straight motion, the paper's loop."""

from __future__ import annotations

import json

import numpy as np
import pytest

import deplan
from deplan.bench.pareto import MOTIONS, durations, markdown, pareto
from deplan.cli import main
from deplan.config.scenario_writer import write_scenario

SCENARIO = {
    "robot": {"name": "arm3dof", "limits": {"acceleration": [3.0, 3.0, 3.0]}},
    "start": {"q_deg": [-60.0, 30.0, 60.0]},
    "goal": {"position": [0.55, 0.35, 0.95]},
    "planner": {
        "seed": 2,
        "max_steps": 400,
        "de": {"population": 12, "generations": 15},
        "path": {"population": 16, "generations": 15, "restarts": 0},
    },
}


@pytest.fixture(scope="module")
def curve():
    return pareto(deplan.Scenario.from_dict(SCENARIO), points=8, stretch=4.0)


@pytest.mark.slow
def test_the_grid_runs_from_the_fastest_duration_to_four_times_it(curve):
    grid = sorted({p.duration_s for p in curve.points})
    assert len(grid) == 8
    assert grid[0] == pytest.approx(curve.fastest_s) and grid[-1] == pytest.approx(4 * grid[0])
    assert {p.motion for p in curve.points} == set(MOTIONS)
    assert all(len(curve.of(m)) == 8 for m in MOTIONS)


def test_slower_is_not_cheaper_in_electrical_energy(curve):
    straight = curve.of("straight")
    assert all(p.energy_J is not None for p in straight)  # within the limits from the fastest
    electrical = [p.electrical_J for p in straight]
    mechanical = [p.mechanical_J for p in straight]
    assert mechanical[-1] < mechanical[0]  # the motors' work falls as the motion slows ...
    assert int(np.argmin(electrical)) < len(electrical) - 1  # ... what the drives draw does not
    assert electrical[-1] > min(electrical)
    reached = [p for p in curve.of("deplan") if p.energy_J is not None]
    assert len(reached) >= 6
    assert curve.energy_model == "electrical"
    assert curve.optimum("deplan").energy_J == min(p.energy_J for p in reached)


def test_the_table_marks_each_optimum(curve):
    table = markdown(curve)
    assert table.count(" *") == sum(curve.optimum(m) is not None for m in MOTIONS)
    assert "| duration (s) | deplan | straight | paper loop |" in table


@pytest.mark.slow
def test_the_command_writes_the_figure_and_tables(tmp_path):
    path = write_scenario(deplan.Scenario.from_dict(SCENARIO), tmp_path / "s.toml")
    out = tmp_path / "pareto"
    assert main(["pareto", str(path), "--out", str(out), "--points", "8"]) == 0
    for name in ("pareto.png", "pareto.md", "pareto.csv", "pareto.json"):
        assert (out / name).is_file()
    doc = json.loads((out / "pareto.json").read_text())
    assert len(doc["points"]) == 24 and doc["optimum"]["straight"] is not None
    assert main(["pareto", str(path), "--out", str(out), "--points", "3"]) == 2


def test_durations_refuse_a_short_grid():
    with pytest.raises(ValueError, match="at least 8"):
        durations(1.0, points=4)
