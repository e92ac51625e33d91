"""The docs stay true to the code: generated tables current, links alive, no tracker talk,
README short, module and function sizes within the house rules."""

from __future__ import annotations

import ast
import re
import subprocess
import sys

import pytest

from conftest import ROOT

DOCS = sorted((ROOT / "docs").glob("*.md"))


def test_the_options_tables_are_generated_from_the_schema():
    script = ROOT / "scripts" / "make_options_doc.py"
    done = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_the_readme_is_short_enough_for_a_newcomer():
    assert len((ROOT / "README.md").read_bytes()) <= 8192


@pytest.mark.parametrize("page", [ROOT / "README.md", *DOCS], ids=lambda p: p.name)
def test_relative_links_point_at_files_that_exist(page):
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text()):
        if "://" in target or target.startswith("mailto:"):
            continue
        assert (page.parent / target).exists(), f"{page.name} links to missing {target}"


@pytest.mark.parametrize("page", [ROOT / "README.md", *DOCS], ids=lambda p: p.name)
def test_no_tracker_language(page):
    text = page.read_text().lower()
    for phrase in ("issue ", "this stop", "this session", "targets of the"):
        assert phrase not in text, f"{page.name} says {phrase!r}"


def _python_files():
    return sorted((ROOT / "src" / "deplan").rglob("*.py"))


def test_no_module_over_400_lines():
    sizes = {str(p.relative_to(ROOT)): len(p.read_text().splitlines()) for p in _python_files()}
    assert not {name: n for name, n in sizes.items() if n > 400}


def test_no_function_over_80_lines():
    long = []
    for path in _python_files():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > 80:
                    long.append(f"{path.relative_to(ROOT)}:{node.name} ({length})")
    assert not long


SCENARIO_FORMAT = ROOT / "docs" / "scenario-format.md"
API = ROOT / "docs" / "api.md"


def test_scenario_format_says_what_the_code_does_with_shapes_and_the_floor():
    text = " ".join(SCENARIO_FORMAT.read_text().split())
    for stale in ("refused by them with a one-line `UnsupportedShapeError`", "recorded but not"):
        assert stale not in text, f"scenario-format.md still says {stale!r}"
    assert "Obstacles are numbered from 1" in text


def test_the_example_names_the_default_backend():
    from deplan.config.planner_options import PlannerOptions

    default = PlannerOptions().backend
    lines = [line for line in SCENARIO_FORMAT.read_text().splitlines() if "default" in line]
    said = [line for line in lines if line.startswith("backend = ")]
    assert said, "the example's [planner] backend line says which backend is the default"
    for line in said:
        assert re.search(rf'"{default}"[^"]*\bthe default\b|"{default}"[^"]*; default', line), line


def test_api_lists_every_error_and_every_plan_attribute_a_user_reads():
    import deplan
    from deplan import errors

    text = API.read_text()
    for name in [n for n in deplan.__all__ if n.endswith("Error")] + ["OptionError"]:
        assert f"| `{name}` |" in text, f"docs/api.md's errors table lacks {name}"
    assert issubclass(errors.OptionError, errors.DeplanError)
    for attribute in (
        "metrics.electrical", "metrics.mechanical", "metrics.minimised", "trajectory",
        "energy_proxy", "path_check", "motion_check", "time_scale", "obstacle_clearance",
        "floor_clearance", "with_options(methd=",
    ):  # fmt: skip
        assert attribute in text, f"docs/api.md does not mention {attribute}"
    assert "writes the waypoints" in text  # to_csv: not "the joint trajectory"
