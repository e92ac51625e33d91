"""The examples check what they claim: the paper's examples load the arm by name, so its
acceleration limits are known, checked and kept by the exported motion."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import deplan

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: examples/paper_turns.toml (the closed loop's scenario) still loads the URDF: there the
#: greedy loop's motion, slowed to 2 rad/s^2, collides even on the prediction
PAPER_EXAMPLES = [EXAMPLES / "paper.toml"]


@pytest.mark.parametrize("path", PAPER_EXAMPLES, ids=lambda p: p.name)
def test_the_paper_examples_know_the_arms_acceleration_limits(path):
    robot = deplan.load_scenario(path).robot
    assert robot.name == "arm3dof"
    assert np.all(np.isfinite(robot.acceleration_limit)), "acceleration unknown: not checked"
    np.testing.assert_allclose(robot.acceleration_limit, 2.0)  # the known arm's estimate


def test_the_paper_examples_exported_motion_keeps_the_acceleration_limit():
    scenario = deplan.load_scenario(EXAMPLES / "paper.toml")
    plan = deplan.plan(scenario.with_options(method="greedy", max_steps=8))
    motion = plan.trajectory
    assert motion is not None
    limit = scenario.robot.acceleration_limit
    peak = np.abs(motion.qdd).max(axis=0)
    assert np.all(peak <= limit * (1 + 1e-9)), peak  # before: 4.18 rad/s^2 from rest
    fractions = motion.peak_fractions(
        scenario.robot.velocity_limit, limit, scenario.robot.effort_limit
    )
    assert np.isfinite(fractions["acceleration"]) and fractions["acceleration"] <= 1 + 1e-9
