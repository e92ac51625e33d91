"""Progress of long commands (pareto, bench, simulate, warmup) goes to stderr: a rich bar
on a terminal, short lines otherwise, nothing with -q (cli/common.Progress)."""

from __future__ import annotations

from deplan.cli import common
from deplan.cli.warmup import problems


def test_progress_writes_counted_lines_to_stderr_off_a_terminal(monkeypatch, capsys):
    monkeypatch.setattr(common, "PROGRESS_INTERVAL_S", 0.0)
    with common.Progress("pareto", total=3) as progress:
        progress.update("duration 1/3: 0.90 s", 1)
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith("deplan: pareto: 1/3 duration 1/3: 0.90 s (")


def test_quiet_progress_writes_nothing(monkeypatch, capsys):
    monkeypatch.setattr(common, "PROGRESS_INTERVAL_S", 0.0)
    with common.Progress("bench", quiet=True, total=2) as progress:
        progress.update("row", 1)
    assert capsys.readouterr() == ("", "")


def test_warmup_plans_the_arms_the_examples_use():
    names = [name for name, _ in problems()]
    assert names == [
        "paper arm, analytic backend",
        "paper arm from its URDF",
        "paper arm, kernel backend",
        "UR5, kernel backend",
    ]
    shapes = {o.get("shape", "sphere") for _, t in problems() for o in t["obstacle"]}
    assert shapes == {"sphere", "box", "capsule", "cylinder"}
