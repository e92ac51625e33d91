"""The Python API: the names importable from `deplan`, their docstrings, and a plan made,
saved, read back and validated with them alone."""

from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np
import pytest

import deplan
from conftest import EXAMPLES, ROOT
from deplan.config.scenario_writer import scenario_to_dict


@pytest.fixture(scope="module")
def greedy_plan(paper_greedy_plan):
    """A reached greedy plan (conftest: the paper's scenario without acceleration limits;
    examples/paper.toml's greedy motion, slowed to its limits, collides)."""
    return paper_greedy_plan


def test_the_public_names_import_from_deplan():
    from deplan import (  # noqa: F401
        DeplanError,
        Plan,
        PlanFileError,
        Scenario,
        ScenarioError,
        plan,
        read_plan,
        validate,
    )

    assert issubclass(ScenarioError, DeplanError) and issubclass(PlanFileError, DeplanError)
    assert callable(plan) and callable(read_plan) and callable(validate)
    assert callable(Scenario.from_toml) and callable(Scenario.from_dict)
    assert callable(Plan.to_json) and callable(Plan.to_csv)


def test_all_lists_exactly_the_lazy_names():
    assert set(deplan.__all__) == set(deplan._PUBLIC) | {"validate"}
    assert "__version__" not in deplan.__all__ and deplan.__version__
    assert set(deplan.__all__) <= set(dir(deplan))
    with pytest.raises(AttributeError):
        deplan.no_such_name  # noqa: B018


@pytest.mark.parametrize("name", deplan.__all__)
def test_every_public_name_has_a_docstring(name):
    doc = getattr(deplan, name).__doc__
    assert doc and doc.strip(), f"deplan.{name} has no docstring"


@pytest.mark.parametrize("name", ["to_json", "to_csv"])
def test_plan_methods_have_docstrings(name):
    assert getattr(deplan.Plan, name).__doc__


def test_scenario_from_dict_is_from_toml(paper_scenario):
    data = scenario_to_dict(deplan.load_scenario(EXAMPLES / "paper.toml"), EXAMPLES)
    again = deplan.Scenario.from_dict(data, base_dir=EXAMPLES)
    np.testing.assert_array_equal(again.start, paper_scenario.start)
    np.testing.assert_array_equal(again.goal, paper_scenario.goal)
    assert again.options == paper_scenario.options
    assert again.robot.urdf_path == paper_scenario.robot.urdf_path


def test_plan_save_read_validate(greedy_plan, tmp_path):
    assert isinstance(greedy_plan, deplan.Plan) and greedy_plan.reached
    path = greedy_plan.to_json(tmp_path / "plan.json")
    assert path == tmp_path / "plan.json"
    rows = list(csv.reader(greedy_plan.to_csv(tmp_path / "plan.csv").open()))
    assert rows[0][0] == "t_s" and len(rows) == len(greedy_plan.q) + 1
    saved = deplan.read_plan(path)
    assert isinstance(saved, deplan.PlanFile)
    np.testing.assert_array_equal(saved.q, greedy_plan.q)
    for given in (path, str(path), saved):
        report = deplan.validate(given)
        assert isinstance(report, deplan.ValidationReport)
        assert report.valid is True and report.problems == ()


def test_validate_a_plan_in_memory(greedy_plan, tmp_path):
    in_memory = deplan.validate(greedy_plan)
    on_disk = deplan.validate(greedy_plan.to_json(tmp_path / "plan.json"))
    assert in_memory.valid == on_disk.valid
    assert in_memory.samples == on_disk.samples
    assert in_memory.min_clearance_m == pytest.approx(on_disk.min_clearance_m)


def test_validate_reports_problems(greedy_plan, tmp_path):
    import json

    doc = json.loads(greedy_plan.to_json(tmp_path / "plan.json").read_text())
    doc["q"][3][0] += 0.5  # a jump beyond the velocity limit
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    report = deplan.validate(tmp_path / "bad.json")
    assert report.valid is False
    assert report.problems and all("\n" not in p for p in report.problems)
    assert not report.checks["velocity_limits"]


def test_validate_refuses_what_is_not_a_plan(tmp_path):
    with pytest.raises(deplan.PlanFileError, match="expected a Plan, a PlanFile or the path"):
        deplan.validate(42)
    with pytest.raises(deplan.DeplanError, match="plan file not found"):
        deplan.validate(tmp_path / "none.json")


def test_validate_is_callable_before_and_after_its_module_is_imported():
    code = (
        "import deplan\n"
        "first = deplan.validate\n"
        "import deplan.validate as module\n"
        "from deplan.validate import validate_plan\n"
        "assert deplan.validate is module is first and callable(module)\n"
        "from deplan import validate\n"
        "assert validate is module\n"
        "print('ok')"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok"


def test_the_example_script_runs(tmp_path):
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "api.py")],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,  # runs from anywhere
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("status: reached")
    assert "valid: True" in done.stdout
    assert list(tmp_path.iterdir()) == [], "the script writes into a temporary folder only"


def test_the_example_script_is_short_and_uses_only_the_api():
    text = (EXAMPLES / "api.py").read_text()
    assert len(text.splitlines()) <= 40
    imports = [line for line in text.splitlines() if line.startswith(("import ", "from "))]
    assert [line for line in imports if "deplan" in line] == ["import deplan"]


def test_the_api_page_documents_every_name():
    page = (ROOT / "docs" / "api.md").read_text()
    for name in deplan.__all__:
        assert f"`{name}" in page or f"{name}(" in page, f"docs/api.md does not mention {name}"
    readme = ROOT / "README.md"
    assert "(docs/api.md)" in readme.read_text()
    assert len(readme.read_bytes()) <= 8192
