"""Portable plans: a plan finds its robot by name when it is a known arm, else by the URDF
path relative to the plan file, else by the absolute path; when none loads it says what
it tried.  The paper's 3-DOF arm is a known arm, ``arm3dof``, shipped in the package."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

import deplan
from conftest import ARM_URDF, BASE_SCENARIO, EXAMPLES
from deplan.cli import main
from deplan.io.plan_file import read_plan
from deplan.optimize.options import DEOptions
from deplan.robot import known
from deplan.robot.loading import load_known
from deplan.robot.model import PAPER_ARM_URDF


@pytest.fixture(scope="module")
def ur5_plan():
    """The UR5 example, planned quickly (greedy, a small DE)."""
    scenario = deplan.load_scenario(EXAMPLES / "ur5.toml")
    plan = deplan.plan(scenario.with_options(method="greedy", de=DEOptions(40, 30)))
    assert plan.reached, plan.message
    return plan


def _write(doc: dict, path):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc))
    return path


# --- the paper's arm by name ----------------------------------------------------------------


def test_arm3dof_is_a_known_arm_shipped_in_the_package():
    arm, urdf, srdf = known.resolve("arm3dof")
    assert urdf == PAPER_ARM_URDF and srdf is None
    assert known.package_dirs(arm) == []
    _, robot = load_known("arm3dof")
    assert robot.nq == 3 and robot.ee_frame == "ee" and robot.name == "arm3dof"
    assert known.known_name_of(robot) == "arm3dof"


def test_a_scenario_can_name_the_paper_arm(write_scenario):
    text = BASE_SCENARIO.replace('urdf = "{urdf}"\nee_frame = "ee"', 'name = "arm3dof"')
    scenario = deplan.load_scenario(write_scenario(text))
    assert scenario.robot.urdf_path == PAPER_ARM_URDF and scenario.robot.ee_frame == "ee"
    assert scenario.robot.package_dirs == ()


def test_known_name_needs_the_known_file(paper_scenario):
    # the examples give the arm by the repository's urdf/arm3dof.urdf: not "by name"
    assert paper_scenario.robot.name == "arm3dof"
    assert known.known_name_of(paper_scenario.robot) is None


# --- what a plan records ----------------------------------------------------------------------


def test_a_known_arms_plan_records_its_name(ur5_plan, tmp_path):
    doc = json.loads(ur5_plan.to_json(tmp_path / "plan.json").read_text())
    robot = doc["robot"]
    assert robot["known_arm"] == "ur5"
    assert robot["urdf"] == str(ur5_plan.urdf)  # the contract key stays absolute
    refs = read_plan(tmp_path / "plan.json").robot_refs
    assert [r.name for r in refs][:1] == ["ur5"]


def test_a_urdf_plan_records_its_path_relative_to_the_plan(paper_greedy_plan, tmp_path):
    folder = tmp_path / "plans" / "today"
    folder.mkdir(parents=True)
    doc = json.loads(paper_greedy_plan.to_json(folder / "plan.json").read_text())
    assert doc["robot"]["known_arm"] is None
    relative = doc["robot"]["relative"]["urdf"]
    assert not relative.startswith("/")
    assert (folder / relative).resolve() == ARM_URDF.resolve()


# --- loading a moved plan ---------------------------------------------------------------------


def test_a_ur5_plan_copied_elsewhere_with_a_fake_urdf_loads_by_name(ur5_plan, tmp_path, capsys):
    doc = json.loads(ur5_plan.to_json(tmp_path / "plan.json").read_text())
    doc["robot"]["urdf"] = "/nowhere/at/all/ur5_robot.urdf"
    doc["robot"]["package_dirs"] = ["/nowhere/at/all"]
    doc["robot"]["srdf"] = "/nowhere/at/all/ur5.srdf"
    doc["robot"]["relative"] = {"urdf": "gone.urdf", "package_dirs": ["gone"], "srdf": None}
    copy = _write(doc, tmp_path / "elsewhere" / "deep" / "plan.json")
    robot = read_plan(copy).load_robot()
    assert robot.name == "ur5" and robot.joint_names == ur5_plan.joint_names
    assert robot.urdf_path == known.resolve("ur5")[1]
    capsys.readouterr()
    assert main(["validate", str(copy)]) == 0
    assert capsys.readouterr().out.strip().endswith(": valid")


def test_a_plan_moved_with_its_urdf_loads_by_the_relative_path(tmp_path, write_scenario):
    source = tmp_path / "project"
    (source / "urdf").mkdir(parents=True)
    shutil.copy(ARM_URDF, source / "urdf" / "arm.urdf")
    scenario_path = write_scenario(BASE_SCENARIO, urdf=source / "urdf" / "arm.urdf")
    plan = deplan.plan(deplan.load_scenario(scenario_path).with_options(max_steps=2))
    (source / "plans").mkdir()
    plan.to_json(source / "plans" / "plan.json")
    moved = tmp_path / "moved"
    shutil.move(source, moved)  # the absolute path in the plan is gone now
    plan_file = read_plan(moved / "plans" / "plan.json")
    assert not plan_file.urdf.exists()
    robot = plan_file.load_robot()
    assert robot.urdf_path == (moved / "urdf" / "arm.urdf").resolve()
    np.testing.assert_array_equal(robot.lower, plan.robot.lower)


def test_a_robot_that_loads_nowhere_says_what_was_tried(ur5_plan, tmp_path):
    doc = json.loads(ur5_plan.to_json(tmp_path / "plan.json").read_text())
    doc["robot"].update(known_arm=None, urdf="/nowhere/ur5.urdf")
    doc["robot"]["relative"]["urdf"] = "gone/ur5.urdf"
    path = _write(doc, tmp_path / "copy" / "plan.json")
    with pytest.raises(deplan.PlanFileError) as info:
        read_plan(path).load_robot()
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: the plan's robot does not load; tried ")
    assert "URDF gone/ur5.urdf relative to the plan: URDF not found" in message
    assert "URDF /nowhere/ur5.urdf: URDF not found" in message


def test_a_known_arm_whose_joints_differ_falls_through(ur5_plan, tmp_path):
    doc = json.loads(ur5_plan.to_json(tmp_path / "plan.json").read_text())
    doc["robot"]["known_arm"] = "ur10"  # a UR10 has the UR5's joint names: still loads
    ok = read_plan(_write(doc, tmp_path / "a" / "plan.json")).load_robot()
    assert ok.name == "ur10"
    doc["robot"]["known_arm"] = "panda"  # different joints: the next way is taken
    robot = read_plan(_write(doc, tmp_path / "b" / "plan.json")).load_robot()
    assert robot.urdf_path == ur5_plan.urdf


def test_older_plans_without_known_arm_find_known_arms_by_name(ur5_plan, tmp_path):
    doc = json.loads(ur5_plan.to_json(tmp_path / "plan.json").read_text())
    del doc["robot"]["known_arm"], doc["robot"]["relative"]
    refs = read_plan(_write(doc, tmp_path / "old" / "plan.json")).robot_refs
    assert [r.name for r in refs] == ["ur5", None]
    doc["robot"]["urdf"] = "/somewhere/else/ur5.urdf"  # not the known file: not by name
    refs = read_plan(_write(doc, tmp_path / "other" / "plan.json")).robot_refs
    assert [r.name for r in refs] == [None]


def test_a_moved_ur5_plan_replays(ur5_plan, tmp_path):
    from deplan.config.scenario import scenario_of_plan

    doc = json.loads(ur5_plan.to_json(tmp_path / "plan.json").read_text())
    doc["robot"]["urdf"] = "/nowhere/ur5_robot.urdf"
    path = _write(doc, tmp_path / "moved" / "plan.json")
    again = scenario_of_plan(json.loads(path.read_text()), path)
    assert again.robot.name == "ur5"
    np.testing.assert_array_equal(again.start, ur5_plan.start)
