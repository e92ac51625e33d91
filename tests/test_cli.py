"""The deplan command line: outputs, exit codes, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import BASE_SCENARIO, EXAMPLES
from deplan.cli import main


def test_plan_paper_example_writes_outputs(tmp_path, capsys):
    out, csv_path = tmp_path / "plan.json", tmp_path / "plan.csv"
    code = main(["plan", str(EXAMPLES / "paper.toml"), "--out", str(out), "--csv", str(csv_path)])
    assert code == 0
    printed = capsys.readouterr().out
    for words in (
        "status",
        "goal error",
        "sum |dP|",
        "sum K",
        "clearances",
        "planning time",
        "evaluations",
    ):
        assert words in printed
    assert "deplan: reached" in printed
    doc = json.loads(out.read_text())
    assert doc["status"] == "reached"
    assert csv_path.read_text().startswith("t_s,joint1_rad")


def test_console_script_entry_point(tmp_path):
    """The `deplan` console script installed next to this Python runs a plan."""
    script = Path(sys.executable).parent / "deplan"
    assert script.exists(), f"console script missing: {script} (install with pip install -e .)"
    result = subprocess.run(
        [str(script), "plan", str(EXAMPLES / "static.toml"), "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().startswith("deplan: reached")


def test_overrides_are_applied(tmp_path, capsys):
    out = tmp_path / "p.json"
    code = main(
        [
            "plan",
            str(EXAMPLES / "paper.toml"),
            "--backend",
            "pinocchio",
            "--seed",
            "5",
            "--max-steps",
            "2",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert code == 1
    doc = json.loads(out.read_text())
    assert (doc["backend"], doc["seed"], len(doc["q"])) == ("pinocchio", 5, 3)
    assert capsys.readouterr().out.startswith("deplan: not_reached")


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


def test_bad_input_exits_2_with_one_line(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(BASE_SCENARIO.replace("{urdf}", "nowhere.urdf"))
    assert main(["plan", str(path)]) == 2
    assert "URDF not found" in one_line_error(capsys)


def test_missing_scenario_exits_2(tmp_path, capsys):
    assert main(["plan", str(tmp_path / "none.toml")]) == 2
    assert "scenario file not found" in one_line_error(capsys)


def test_unreachable_goal_exits_2(tmp_path, capsys, write_scenario):
    path = write_scenario(
        BASE_SCENARIO.replace("position = [0.70, 0.40, 0.88]", "position = [3.0, 0.0, 0.0]")
    )
    assert main(["plan", str(path), "--quiet"]) == 2
    assert "goal_unreachable" in one_line_error(capsys)


def test_start_in_collision_exits_2(capsys, write_scenario):
    text = BASE_SCENARIO.replace("center = [0.05, 1.00, 0.95]", "center = [0.0, 0.0, 0.5]")
    assert main(["plan", str(write_scenario(text)), "--quiet"]) == 2
    assert "start_in_collision" in one_line_error(capsys)


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", "--replay"],
        ["plan", "x.toml", "--backend", "gpu"],
        ["fly"],
        ["plan", "x.toml", "--seed", "abc"],
    ],
)
def test_usage_errors_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    assert one_line_error(capsys).startswith("deplan: error:")


def test_robots_lists_the_known_arms(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    for name, joints in (("ur5", "6"), ("panda", "7"), ("so100", "5")):
        line = next(row for row in out.splitlines() if f" {name} " in row)
        assert f" {joints} " in line


def test_robots_shows_capsules(capsys):
    assert main(["robots", "ur5", "--capsules"]) == 0
    out = capsys.readouterr().out
    assert "upper_arm_link" in out and "fitted-collision" in out and "14 self-collision" in out


def test_robots_unknown_name_exits_2(capsys):
    assert main(["robots", "kinova"]) == 2
    assert "expected one of: arm3dof, ur3" in one_line_error(capsys)


def test_validate_exit_codes(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", str(EXAMPLES / "paper.toml"), "--out", str(out), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["validate", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "valid" in printed and "mechanical energy" in printed and "obstacle clearance" in printed
    doc = json.loads(out.read_text())
    doc["q"][5][0] += 0.5  # a jump beyond the velocity limit
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    assert main(["validate", str(bad), "--quiet"]) == 1
    assert "invalid" in capsys.readouterr().out
    assert main(["validate", str(tmp_path / "none.json")]) == 2
    assert "plan file not found" in one_line_error(capsys)


def test_bench_generate_from_the_command_line(tmp_path, capsys):
    assert main(["bench", "generate", str(tmp_path), "--families", "paper", "--count", "1"]) == 0
    assert (tmp_path / "arm3dof-paper-000.toml").is_file()
    assert main(["bench", "generate", str(tmp_path), "--families", "nope"]) == 2
    assert "unknown scenario family 'nope'" in one_line_error(capsys)
