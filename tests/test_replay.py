"""Plans record what made them (``scenario`` and ``planner`` blocks) and replay bit for bit."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

import deplan
from conftest import EXAMPLES
from deplan import cli, schema
from deplan.config.planner_options import PlannerOptions
from deplan.config.scenario import scenario_of_plan
from deplan.errors import ScenarioError


def _plan_to(tmp_path, scenario, name="plan.json"):
    out = tmp_path / "made" / name
    out.parent.mkdir(parents=True, exist_ok=True)
    return deplan.plan(scenario), out


@pytest.mark.parametrize(
    "example, changes",
    [
        ("paper.toml", {"method": "greedy"}),
        ("paper.toml", {}),  # the default method
        ("ur5.toml", {"method": "greedy", "max_steps": 3}),  # a robot known by name
    ],
)
@pytest.mark.slow
def test_replay_from_a_copy_in_another_folder_is_bit_for_bit(tmp_path, example, changes):
    scenario = deplan.load_scenario(EXAMPLES / example)
    if changes:
        scenario = scenario.with_options(**changes)
    plan, out = _plan_to(tmp_path, scenario)
    deplan.write_plan_json(plan, out)
    elsewhere = tmp_path / "moved" / "deeper" / "copy.json"
    elsewhere.parent.mkdir(parents=True)
    shutil.copy(out, elsewhere)
    again_path = tmp_path / "again.json"
    code = cli.main(["plan", "--replay", str(elsewhere), "--out", str(again_path), "--quiet"])
    assert code == (0 if plan.reached else 1)
    again = json.loads(again_path.read_text())
    assert np.array_equal(np.array(again["q"]), plan.q)
    assert again["planner"] == json.loads(out.read_text())["planner"]


def test_the_plan_records_every_option_and_the_version(tmp_path, paper_scenario):
    scenario = paper_scenario.with_options(method="greedy", max_steps=2)
    plan, out = _plan_to(tmp_path, scenario)
    deplan.write_plan_json(plan, out)
    doc = json.loads(out.read_text())
    planner = dict(doc["planner"])
    assert planner.pop("deplan_version") == deplan.__version__
    assert planner == schema.to_table(scenario.options)
    assert schema.from_table(PlannerOptions, planner, "[planner]") == scenario.options
    block = doc["scenario"]
    assert block["robot"].get("name") == "arm3dof"  # the example loads the arm by name
    from conftest import PAPER_URDF

    by_file = deplan.load_scenario(PAPER_URDF).with_options(method="greedy", max_steps=2)
    plan, out = _plan_to(tmp_path, by_file)
    deplan.write_plan_json(plan, out)
    robot = json.loads(out.read_text())["scenario"]["robot"]
    assert robot["urdf"].endswith("arm3dof.urdf")
    assert not robot["urdf"].startswith("/"), "relative to the plan file"
    assert block["start"]["q"] == scenario.start.tolist()
    assert [o["radius"] for o in block["obstacle"]] == [o.radius for o in scenario.obstacles]


def test_a_known_arm_is_recorded_by_name(tmp_path, known_arms):
    scenario = deplan.load_scenario(EXAMPLES / "ur5.toml").with_options(
        method="greedy", max_steps=1
    )
    plan, out = _plan_to(tmp_path, scenario)
    deplan.write_plan_json(plan, out)
    assert json.loads(out.read_text())["scenario"]["robot"] == {"name": "ur5"}


def test_a_plan_without_the_blocks_is_refused_clearly(tmp_path, paper_scenario):
    plan, out = _plan_to(tmp_path, paper_scenario.with_options(method="greedy", max_steps=1))
    deplan.write_plan_json(plan, out)
    doc = json.loads(out.read_text())
    del doc["scenario"], doc["planner"]
    with pytest.raises(ScenarioError, match="no 'scenario' and 'planner' blocks"):
        scenario_of_plan(doc, out)


def test_replay_needs_exactly_one_source(tmp_path, capsys):
    assert cli.main(["plan"]) == 2
    assert "give a scenario file, --replay PLAN" in capsys.readouterr().err
    assert cli.main(["plan", str(EXAMPLES / "paper.toml"), "--replay", "x.json"]) == 2


def test_scenario_from_dict_matches_the_toml_reader(paper_scenario):
    from deplan.config.scenario_writer import scenario_to_dict

    data = scenario_to_dict(paper_scenario, EXAMPLES)
    again = deplan.Scenario.from_dict(data, base_dir=EXAMPLES)
    assert again.options == paper_scenario.options
    assert np.array_equal(again.start, paper_scenario.start)
    assert again.robot.urdf_path == paper_scenario.robot.urdf_path
    with pytest.raises(ScenarioError, match=r"\[planner.de\] population = 2"):
        deplan.Scenario.from_dict({**data, "planner": {"de": {"population": 2}}}, EXAMPLES)
