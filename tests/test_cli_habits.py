"""Everyday habits of the command line: --version, bare `deplan`, -v/-q anywhere, output
paths checked before planning, --json, progress lines off a terminal, quick --help."""

from __future__ import annotations

import io
import json
import logging
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

import deplan
from conftest import EXAMPLES
from deplan.cli import build_parser, common, main
from deplan.cli import robots as robots_command

PAPER = str(EXAMPLES / "paper.toml")
HEAVY = ("numba", "matplotlib", "pinocchio", "meshcat")
HEAVY_DEPLAN = ("deplan.planning", "deplan.viewer", "deplan.bench", "deplan.backends")


def _python(code: str, env: dict[str, str] | None = None) -> str:
    result = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, **(env or {})},
    )
    assert result.returncode == 0, result.stderr
    return result.stdout.strip()


def _loaded_modules_after(code: str, env: dict[str, str] | None = None) -> list[str]:
    """Which heavy packages ``code`` leaves in sys.modules (run in a fresh interpreter)."""
    probe = (
        f"{code}\nimport json, sys\n"
        f"heavy = {HEAVY + HEAVY_DEPLAN!r}\n"
        "print(json.dumps(sorted({h for m in sys.modules for h in heavy "
        "if m == h or m.startswith(h + '.')})))"
    )
    return json.loads(_python(probe, env).splitlines()[-1])


# --- --version, bare deplan, -v/-q --------------------------------------------------------


def test_version_prints_the_package_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"deplan {deplan.__version__}"


def test_bare_deplan_prints_usage_to_stdout_and_exits_2(capsys):
    assert main([]) == 2
    captured = capsys.readouterr()
    assert captured.out.startswith("usage: deplan")
    for name in ("plan", "robots", "validate", "bench"):
        assert name in captured.out
    assert captured.err == ""


@pytest.mark.parametrize(
    "argv, verbose, quiet",
    [
        (["robots"], False, False),
        (["-v", "robots"], True, False),
        (["robots", "-v"], True, False),
        (["robots", "--verbose"], True, False),
        (["-q", "robots"], False, True),
        (["robots", "-q"], False, True),
        (["-q", "robots", "ur5"], False, True),  # a flag before is not undone after
        (["-v", "plan", "x.toml"], True, False),
        (["plan", "x.toml", "-q"], False, True),
        (["plan", "x.toml", "--quiet"], False, True),
        (["-q", "plan", "x.toml"], False, True),
        (["validate", "p.json", "--quiet"], False, True),
        (["bench", "generate", "out", "-q"], False, True),
    ],
)
def test_log_flags_before_or_after_the_subcommand(argv, verbose, quiet):
    args = build_parser().parse_args(argv)
    assert (args.verbose, args.quiet) == (verbose, quiet)


@pytest.mark.parametrize(
    "flags, level",
    [([], logging.WARNING), (["-q"], logging.ERROR), (["-v"], logging.DEBUG)],
)
def test_quiet_and_verbose_set_the_log_level(flags, level, monkeypatch):
    seen = {}

    def fake_run(args, console):
        seen["level"] = logging.getLogger().getEffectiveLevel()
        return 0

    before = logging.getLogger().level
    monkeypatch.setattr(robots_command, "run", fake_run)
    assert main(["robots", *flags]) == 0
    assert seen["level"] == level
    assert logging.getLogger().level == before, "main() leaves the log level as it found it"


def test_global_quiet_means_the_one_line_result_for_plan(capsys):
    assert main(["-q", "plan", PAPER, "--method", "greedy", "--max-steps", "2"]) == 1
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and out.startswith("deplan: not_reached")


# --- output paths checked before planning ------------------------------------------------


@pytest.fixture
def no_planning(monkeypatch):
    """Planning fails the test: the checks must refuse before it starts."""
    import deplan.planning

    def refuse(*args, **kwargs):
        raise AssertionError("planning started before the output paths were checked")

    monkeypatch.setattr(deplan.planning, "plan", refuse)


@pytest.mark.parametrize("option", ["--out", "--csv", "--html"])
def test_output_file_in_a_missing_folder_is_refused_before_planning(
    option, tmp_path, capsys, no_planning
):
    target = tmp_path / "missing" / "result.out"
    started = time.perf_counter()
    assert main(["plan", PAPER, option, str(target)]) == 2
    elapsed = time.perf_counter() - started
    err = capsys.readouterr().err
    assert err == f"deplan: error: {option} {target}: folder {target.parent} does not exist\n"
    print(f"refused in {elapsed:.3f} s")  # a bound to read, not to assert


def test_plots_folder_whose_parent_is_missing_is_refused(tmp_path, capsys, no_planning):
    target = tmp_path / "missing" / "figures"
    assert main(["plan", PAPER, "--plots", str(target)]) == 2
    err = capsys.readouterr().err
    assert err == f"deplan: error: --plots {target}: folder {target.parent} does not exist\n"


def test_output_paths_that_are_folders_or_under_files_are_refused(tmp_path, capsys, no_planning):
    a_file = tmp_path / "file.txt"
    a_file.write_text("x")
    assert main(["plan", PAPER, "--out", str(tmp_path)]) == 2
    assert "is a folder; expected a file" in capsys.readouterr().err
    assert main(["plan", PAPER, "--csv", str(a_file / "p.csv")]) == 2
    assert f"{a_file} is not a folder" in capsys.readouterr().err
    assert main(["plan", PAPER, "--plots", str(a_file)]) == 2
    assert "is a file; expected a folder" in capsys.readouterr().err


def test_the_output_check_comes_before_reading_the_scenario(tmp_path, capsys, no_planning):
    target = tmp_path / "missing" / "p.json"
    assert main(["plan", str(tmp_path / "none.toml"), "--out", str(target)]) == 2
    assert "--out" in capsys.readouterr().err


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root may write anywhere")
def test_unwritable_output_folder_is_refused(tmp_path, capsys, no_planning):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        assert main(["plan", PAPER, "--out", str(locked / "p.json")]) == 2
        assert f"folder {locked} is not writable" in capsys.readouterr().err
    finally:
        locked.chmod(0o700)


def test_other_commands_check_their_outputs_too(tmp_path, capsys):
    missing = tmp_path / "missing"
    assert main(["plot", "plan.json", str(missing / "figures")]) == 2
    assert f"folder {missing} does not exist" in capsys.readouterr().err
    assert main(["view", "plan.json", "--html", str(missing / "p.html")]) == 2
    assert f"folder {missing} does not exist" in capsys.readouterr().err
    assert main(["bench", "run", str(tmp_path), "--out", str(missing / "rows.jsonl")]) == 2
    assert f"folder {missing} does not exist" in capsys.readouterr().err


def test_check_helpers_accept_writable_targets(tmp_path):
    common.check_output_file("--out", tmp_path / "new.json")
    common.check_output_file("--out", None)
    common.check_output_dir("--plots", tmp_path / "new-folder")
    common.check_output_dir("--plots", tmp_path)


# --- --json, stdout and stderr -----------------------------------------------------------


def test_plan_json_prints_one_object_and_nothing_else(tmp_path, capsys):
    out, csv_path = tmp_path / "plan.json", tmp_path / "plan.csv"
    argv = ["plan", PAPER, "--method", "greedy", "--json", "--out", str(out)]
    assert main([*argv, "--csv", str(csv_path)]) == 0
    captured = capsys.readouterr()
    result = json.loads(captured.out)  # the whole of stdout is one JSON object
    assert captured.out.count("\n") == 1
    required = {"status", "steps", "goal_error_m", "energy_J", "planning_time_s", "plan_file"}
    assert required <= set(result)
    doc = json.loads(out.read_text())
    assert result["status"] == doc["status"] == "reached"
    assert result["steps"] == len(doc["q"]) - 1
    assert result["goal_error_m"] == pytest.approx(doc["goal_error"])
    assert result["energy_J"] == pytest.approx(doc["metrics"]["energy_J"])
    assert result["planning_time_s"] == pytest.approx(doc["planning_time_s"])
    assert result["plan_file"] == str(out) and result["csv_file"] == str(csv_path)
    assert result["html_file"] is None and result["plots_dir"] is None
    assert "goal error" not in captured.err and "┃" not in captured.out  # no summary table


def test_plan_json_without_out_and_not_reached(capsys):
    assert main(["plan", PAPER, "--method", "greedy", "--max-steps", "2", "--json"]) == 1
    captured = capsys.readouterr()
    result = json.loads(captured.out)
    assert result["status"] == "not_reached" and result["plan_file"] is None
    assert result["steps"] == 2


def test_bad_input_status_with_json_keeps_the_error_on_stderr(capsys, write_scenario):
    from conftest import BASE_SCENARIO

    text = BASE_SCENARIO.replace("position = [0.70, 0.40, 0.88]", "position = [3.0, 0.0, 0.0]")
    assert main(["plan", str(write_scenario(text)), "--json"]) == 2
    captured = capsys.readouterr()
    assert json.loads(captured.out)["status"] == "goal_unreachable"
    assert captured.err.strip().startswith("deplan: goal_unreachable")


def test_errors_go_to_stderr_and_results_to_stdout(tmp_path, capsys):
    assert main(["validate", str(tmp_path / "none.json")]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.startswith("deplan: error: plan file not found")


# --- progress off a terminal ---------------------------------------------------------------


def test_progress_lines_are_rate_limited():
    ticks = iter([0.0, 1.0, 4.9, 5.0, 6.0, 10.1, 10.2])
    stream = io.StringIO()
    lines = common.ProgressLines("planning", 5.0, stream, clock=lambda: next(ticks))
    written = [lines.update(f"step {k}") for k in range(1, 7)]
    assert written == [False, False, True, False, True, False]
    assert stream.getvalue().splitlines() == [
        "deplan: planning: step 3 (5 s)",
        "deplan: planning: step 5 (10 s)",
    ]


def test_plan_off_a_terminal_prints_progress_lines_to_stderr(monkeypatch, capsys):
    monkeypatch.setattr(common, "PROGRESS_INTERVAL_S", 0.0)  # a line per greedy waypoint
    assert main(["plan", PAPER, "--method", "greedy", "--max-steps", "3"]) == 1
    captured = capsys.readouterr()
    progress = [line for line in captured.err.splitlines() if line.startswith("deplan: planning")]
    assert [line.split(",")[0].split(" (")[0] for line in progress] == [
        "deplan: planning: step 1/3",
        "deplan: planning: step 2/3",
        "deplan: planning: step 3/3",
        "deplan: planning: final collision check",
    ]
    assert "mm to go" in progress[0]
    assert "deplan: planning" not in captured.out and "━" not in captured.out  # no rich bar


def test_quiet_plan_prints_no_progress(monkeypatch, capsys):
    monkeypatch.setattr(common, "PROGRESS_INTERVAL_S", 0.0)
    assert main(["plan", PAPER, "--method", "greedy", "--max-steps", "2", "-q"]) == 1
    assert "deplan: planning" not in capsys.readouterr().err


# --- a quick --help: heavy modules load lazily ----------------------------------------------


def test_importing_the_cli_loads_no_heavy_module():
    code = (
        "import deplan.cli, sys; print(sorted(m for m in sys.modules "
        "if m.split('.')[0] in ('numba','matplotlib','pinocchio','meshcat')))"
    )
    assert _python(code) == "[]"
    assert _loaded_modules_after("import deplan.cli") == []


def test_help_loads_no_heavy_module_and_is_quick():
    code = (
        "import contextlib, io\nfrom deplan.cli import main\n"
        "for argv in (['--help'], ['plan', '--help'], ['bench', 'run', '--help']):\n"
        "    with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
        "        main(argv)"
    )
    assert _loaded_modules_after(code) == []
    script = Path(sys.executable).parent / "deplan"
    started = time.perf_counter()
    result = subprocess.run([str(script), "--help"], capture_output=True, text=True, timeout=60)
    print(f"deplan --help: {time.perf_counter() - started:.3f} s")  # a bound to read
    assert result.returncode == 0 and result.stdout.startswith("usage: deplan")


def test_robots_lists_the_arms_without_pinocchio_or_meshes(tmp_path):
    cache = tmp_path / "cache"
    code = (
        "import contextlib, io\nfrom deplan.cli import main\n"
        "out = io.StringIO()\n"
        "with contextlib.redirect_stdout(out):\n"
        "    assert main(['robots']) == 0\n"
        "assert 'arm3dof' in out.getvalue() and 'xarm7' in out.getvalue()"
    )
    assert _loaded_modules_after(code, {"DEPLAN_CACHE_DIR": str(cache)}) == []
    assert not cache.exists() or not any(cache.iterdir()), "no capsule was fitted"


def test_import_deplan_is_lazy_but_the_names_resolve():
    assert _loaded_modules_after("import deplan") == []
    out = _python("from deplan import plan, Scenario, read_plan, DeplanError; print(plan.__name__)")
    assert out == "plan"


def test_cli_choices_match_the_registries():
    from deplan.config.backends import BACKEND_NAMES
    from deplan.config.methods import METHOD_NAMES

    assert common.backend_names() == BACKEND_NAMES
    assert common.method_names() == METHOD_NAMES


def test_listed_joint_counts_match_the_loaded_arms(known_arms):
    from deplan.robot import known

    for name in ("arm3dof", "ur5", "panda", "so100"):
        assert known.joint_count(name) == known_arms(name).nq, name
