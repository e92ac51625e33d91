"""Energy names: every output names the electrical, mechanical and the paper's proxy energy
the same way, says which one the plan minimised, and leads with it."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib
import pytest

import deplan

matplotlib.use("Agg")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def quick_plan():
    scenario = deplan.load_scenario(EXAMPLES / "paper.toml")
    return deplan.plan(scenario.with_options(method="greedy", max_steps=6))


def test_metrics_name_the_minimised_energy(quick_plan):
    metrics = quick_plan.metrics
    assert metrics.minimised == "electrical"  # the paper arm has drives: the default
    assert metrics.mechanical is metrics.energy
    assert metrics.planned_energy == metrics.electrical.energy
    proxy = quick_plan.potential_change.sum() + quick_plan.kinetic.sum()
    assert quick_plan.energy_proxy == pytest.approx(proxy)
    block = metrics.as_dict()
    assert list(block).index("energy_minimised") < list(block).index("energy_mechanical_J")
    assert block["energy_minimised"] == "electrical"
    assert block["energy_minimised_J"] == block["energy_electrical_J"]
    assert block["energy_J"] == block["energy_mechanical_J"]  # the old key, still mechanical


def test_json_leads_with_the_minimised_energy(quick_plan):
    from deplan.cli.plan_json import json_result

    args = argparse.Namespace(out=None, csv=None, html=None, plots=None)
    result = json_result(quick_plan, args)
    keys = [k for k in result if k.startswith("energy")]
    assert keys[:2] == ["energy_minimised", "energy_minimised_J"]
    assert result["energy_minimised"] == "electrical"
    assert result["energy_minimised_J"] == pytest.approx(quick_plan.metrics.electrical.energy)
    assert result["energy_electrical_J"] == pytest.approx(quick_plan.metrics.electrical.energy)
    assert result["energy_mechanical_J"] == pytest.approx(quick_plan.metrics.energy.energy)
    assert result["energy_proxy_J"] == pytest.approx(quick_plan.energy_proxy)
    json.dumps(result)


def test_summary_leads_with_the_minimised_energy(quick_plan):
    from deplan.cli.motion_rows import energy_rows

    rows = energy_rows(quick_plan)
    assert rows[0][0].startswith("electrical energy") and rows[0][0].endswith(", minimised")
    assert rows[1][0].startswith("mechanical energy") and "minimised" not in rows[1][0]


def test_figures_say_which_energy_is_minimised(quick_plan, tmp_path):
    import numpy as np
    from matplotlib.figure import Figure

    from deplan.plots.convergence import _search_panel, minimised_model
    from deplan.plots.energy import energy_figure

    doc = json.loads(quick_plan.to_json(tmp_path / "plan.json").read_text())
    assert minimised_model(doc) == "electrical"
    ax = Figure().add_subplot()
    _search_panel(ax, np.array([3.0, 2.0, 1.5]), minimised_model(doc))
    assert "electrical energy (J, minimised)" in ax.get_ylabel()  # was "mechanical energy (J)"
    fig = energy_figure(deplan.read_plan(tmp_path / "plan.json"))
    top, bottom = fig.axes[:2]
    assert "minimised its electrical energy" in top.get_title()
    labels = bottom.get_legend_handles_labels()[1]
    drawn = [label for label in labels if "energy (" in label]
    assert drawn[0].startswith("electrical energy") and drawn[0].endswith("minimised")
    assert any(label.startswith("the paper's proxy") for label in labels)
