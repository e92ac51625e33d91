"""The viewer draws a pose goal's orientation: a small triad at the goal, turned to it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import umsgpack

import deplan
from deplan.viewer.offline import goal_rotation, record_plan

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _find(node, name, path=()):
    for key, child in node.children.items():
        if key == name:
            return child, path + (key,)
        found = _find(child, name, path + (key,))
        if found is not None:
            return found
    return None


def test_a_pose_goal_is_drawn_with_its_axes(tmp_path):
    scenario = deplan.load_scenario(EXAMPLES / "static.toml")
    plan = deplan.plan(scenario.with_options(method="greedy", max_steps=2))
    doc = json.loads(plan.to_json(tmp_path / "plan.json").read_text())
    window, _, _ = record_plan(deplan.read_plan(tmp_path / "plan.json"), autoplay=False)
    goal, _ = _find(window.root, "goal")
    assert "orientation" not in goal.children  # a position goal: no triad
    half = np.sqrt(0.5)
    doc["goal_orientation"] = [half, 0.0, 0.0, half]  # 90 deg about x
    (tmp_path / "pose.json").write_text(json.dumps(doc))
    window, _, _ = record_plan(deplan.read_plan(tmp_path / "pose.json"), autoplay=False)
    goal, _ = _find(window.root, "goal")
    assert goal.children["orientation"].object is not None
    matrix = np.array(umsgpack.unpackb(goal.transform)["matrix"]).reshape(4, 4).T
    np.testing.assert_allclose(matrix[:3, :3], goal_rotation(doc), atol=1e-12)
    np.testing.assert_allclose(goal_rotation(doc) @ [0, 1, 0], [0, 0, 1], atol=1e-12)
