"""Plan JSON (deplan.plan/2, and /1 read) and CSV files."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import deplan
from deplan.errors import PlanFileError
from deplan.io.plan_file import FORMAT, read_plan, write_plan_csv, write_plan_json

CONTRACT_KEYS = {
    "format",
    "robot",
    "dt",
    "t",
    "q",
    "goal",
    "goal_tolerance",
    "obstacles",
    "capsules",
    "status",
    "goal_error",
    "planning_time_s",
    "evaluations",
    "history",
}


def test_json_has_the_contract_fields(paper_plan, paper_scenario, tmp_path):
    path = write_plan_json(paper_plan, tmp_path / "plan.json")
    doc = json.loads(path.read_text())
    assert CONTRACT_KEYS <= set(doc)
    assert doc["format"] == FORMAT
    assert set(doc["robot"]) >= {"urdf", "ee_frame", "joint_names"}
    assert doc["robot"]["urdf"] == str(paper_scenario.robot.urdf_path)
    assert doc["robot"]["joint_names"] == ["joint1", "joint2", "joint3"]
    assert doc["t"][0] == 0.0 and len(doc["t"]) == len(doc["q"])
    np.testing.assert_allclose(np.diff(doc["t"]), doc["dt"])
    assert doc["q"][0] == paper_scenario.start.tolist()
    assert doc["goal"] == paper_scenario.goal.tolist()
    assert len(doc["obstacles"]) == 3
    first = doc["obstacles"][0]
    assert first == {
        "shape": "sphere",
        "center": [0.05, 1.0, 0.95],
        "radius": 0.1,
        "velocity": [0.0, -0.3, 0.0],
    }
    assert doc["capsules"][1] == {
        "frame": "link2",
        "a": [0.0, 0.0, 0.0],
        "b": [0.0, 0.0, 0.4318],
        "radius": 0.06,
    }
    assert doc["status"] == "reached"
    assert doc["goal_error"] == pytest.approx(paper_plan.goal_error)
    assert doc["evaluations"] == paper_plan.evaluations
    # the default method's motion comes from the whole-path search, not from greedy steps
    assert doc["method"] == "path" and doc["history"] == []
    assert len(doc["search_history_J"]) == paper_plan.search_history.size > 0
    assert doc["collision_check"]["collision_free"] is True


def test_greedy_plan_has_one_de_history_per_step(paper_greedy_plan, tmp_path):
    doc = json.loads(write_plan_json(paper_greedy_plan, tmp_path / "plan.json").read_text())
    assert doc["method"] == "greedy" and "search_history_J" not in doc
    assert len(doc["history"]) == len(doc["q"]) - 1


def test_read_plan_round_trip(paper_plan, tmp_path):
    path = write_plan_json(paper_plan, tmp_path / "plan.json")
    back = read_plan(path)
    np.testing.assert_array_equal(back.q, paper_plan.q)
    np.testing.assert_array_equal(back.t, paper_plan.t)
    np.testing.assert_array_equal(back.obstacles.centers, paper_plan.obstacles.centers)
    assert back.urdf == paper_plan.urdf and back.ee_frame == "ee"
    assert back.status == "reached"


def test_relative_urdf_is_resolved_from_the_plan_folder(paper_plan, tmp_path):
    doc = json.loads(write_plan_json(paper_plan, tmp_path / "plan.json").read_text())
    (tmp_path / "arm.urdf").write_text(paper_plan.urdf.read_text())
    doc["robot"]["urdf"] = "arm.urdf"
    (tmp_path / "rel.json").write_text(json.dumps(doc))
    assert read_plan(tmp_path / "rel.json").urdf == (tmp_path / "arm.urdf").resolve()


def test_csv_has_time_and_joint_columns(paper_plan, tmp_path):
    path = write_plan_csv(paper_plan, tmp_path / "plan.csv")
    rows = list(csv.reader(path.open()))
    assert rows[0] == ["t_s", "joint1_rad", "joint2_rad", "joint3_rad"]
    data = np.array(rows[1:], dtype=float)
    np.testing.assert_array_equal(data[:, 1:], paper_plan.q)
    np.testing.assert_allclose(data[:, 0], paper_plan.t)


@pytest.mark.parametrize(
    "content, message",
    [
        ("{", "not valid JSON"),
        ('{"format": "other"}', "'format' is not"),
        ('{"format": "deplan.plan/1"}', "missing 'robot'"),
    ],
)
def test_bad_plan_files(tmp_path, content, message):
    path = tmp_path / "bad.json"
    path.write_text(content)
    with pytest.raises(PlanFileError, match=message):
        read_plan(path)


def test_wrong_q_width_is_refused(paper_plan, tmp_path):
    doc = json.loads(write_plan_json(paper_plan, tmp_path / "plan.json").read_text())
    doc["q"] = [row[:2] for row in doc["q"]]
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    with pytest.raises(PlanFileError, match="'q' has shape"):
        read_plan(tmp_path / "bad.json")


def test_missing_plan_file(tmp_path):
    with pytest.raises(PlanFileError, match="not found"):
        read_plan(tmp_path / "none.json")


def test_unreached_plan_is_still_written(paper_scenario, tmp_path):
    p = deplan.plan(paper_scenario.with_options(max_steps=2))
    doc = json.loads(write_plan_json(p, tmp_path / "p.json").read_text())
    assert doc["status"] == "not_reached" and len(doc["q"]) == 3


def test_plan_file_rebuilds_the_planned_robot(tmp_path):
    from conftest import EXAMPLES

    scenario = deplan.load_scenario(EXAMPLES / "panda.toml")
    plan = deplan.plan(scenario.with_options(max_steps=1))
    back = read_plan(write_plan_json(plan, tmp_path / "p.json"))
    robot = back.load_robot()
    assert robot.joint_names == scenario.robot.joint_names  # fingers locked again
    assert robot.self_pairs == scenario.robot.self_pairs
    for a, b in zip(robot.capsules, scenario.robot.capsules):
        np.testing.assert_allclose(a.a_joint, b.a_joint, atol=1e-12)
        assert a.radius == b.radius and a.joint_id == b.joint_id
