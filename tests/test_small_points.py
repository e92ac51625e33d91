"""Smaller points of everyday use: "did you mean" for scenario key typos, a q_deg hint for
degrees given as q, an out-of-reach message that says "from the goal"."""

from __future__ import annotations

import pytest

import deplan
from conftest import BASE_SCENARIO
from deplan.errors import ScenarioError


@pytest.mark.parametrize(
    "old, new, hint",
    [
        ('ee_frame = "ee"', 'ee_frme = "ee"', "did you mean 'ee_frame'?"),
        ("[start]\nq_deg", "[start]\nqdeg", "did you mean 'q_deg'?"),
        ("position = [0.70", "positon = [0.70", "did you mean 'position'?"),
        ("[[obstacle]]", "[[obstacles]]", "did you mean 'obstacle'?"),
        ("radius = 0.10", "raduis = 0.10", "did you mean 'radius'?"),
    ],
)
def test_a_key_typo_says_did_you_mean(write_scenario, old, new, hint):
    text = BASE_SCENARIO.replace(old, new, 1)
    assert text != BASE_SCENARIO
    with pytest.raises(ScenarioError) as caught:
        deplan.load_scenario(write_scenario(text))
    assert hint in str(caught.value) and "\n" not in str(caught.value)


def test_degrees_given_as_q_get_a_q_deg_hint(write_scenario):
    text = BASE_SCENARIO.replace("q_deg = [-60.0, 30.0, 60.0]", "q = [-60.0, 30.0, 60.0]")
    with pytest.raises(ScenarioError, match=r"look like degrees: write q_deg = \[-60, 30, 60\]"):
        deplan.load_scenario(write_scenario(text))
    # radians out of range that are no degrees either get no hint
    text = BASE_SCENARIO.replace("q_deg = [-60.0, 30.0, 60.0]", "q = [-600.0, 30.0, 60.0]")
    with pytest.raises(ScenarioError) as caught:
        deplan.load_scenario(write_scenario(text))
    assert "q_deg" not in str(caught.value)


def test_out_of_reach_says_from_the_goal(write_scenario):
    text = BASE_SCENARIO.replace("position = [0.70, 0.40, 0.88]", "position = [3.0, 0.0, 0.0]")
    plan = deplan.plan(deplan.load_scenario(write_scenario(text)))
    assert plan.status == "goal_unreachable"
    assert "m from the goal (tolerance" in plan.message
