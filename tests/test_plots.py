"""Figures: valid PNG files whose data are the plan's (paper Fig. 5 and 6, joints, clearance,
energy), from a plan file and from a plan in memory alike."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from PIL import Image

import deplan
from deplan import cli
from deplan.io.plan_file import write_plan_json
from deplan.plots import (
    FIGURES,
    clearance_figure,
    convergence_figure,
    energy_figure,
    goal_distance_figure,
    joints_figure,
    write_plots,
)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def plan_path(paper_plan, tmp_path_factory) -> Path:
    return write_plan_json(paper_plan, tmp_path_factory.mktemp("plots") / "paper.json")


@pytest.fixture(scope="module")
def plan_file(plan_path):
    return deplan.read_plan(plan_path)


def _lines_with_label(ax, label_start: str):
    return [line for line in ax.lines if str(line.get_label()).startswith(label_start)]


def test_write_plots_gives_valid_small_pngs(plan_file, tmp_path):
    written = write_plots(plan_file, tmp_path / "figures")
    assert sorted(written) == sorted(FIGURES)
    for path in written.values():
        data = path.read_bytes()
        assert data[:8] == PNG_MAGIC
        assert len(data) < 300_000
        with Image.open(path) as image:
            image.verify()
        with Image.open(path) as image:
            assert image.width >= 600 and image.height >= 400


def test_fig6_ends_at_the_plans_goal_error(plan_file):
    fig = goal_distance_figure(plan_file)
    ax = fig.axes[0]
    (curve,) = _lines_with_label(ax, "distance")
    y = np.asarray(curve.get_ydata())
    assert len(y) == len(plan_file.q)
    assert y[-1] == pytest.approx(plan_file.goal_error, abs=1e-12)
    np.testing.assert_allclose(y, plan_file.document["terms"]["goal_distance_m"])
    np.testing.assert_array_equal(curve.get_xdata(), np.arange(len(plan_file.q)))
    (tolerance,) = _lines_with_label(ax, "tolerance")
    assert tolerance.get_ydata()[0] == pytest.approx(plan_file.goal_tolerance)
    assert "(m)" in ax.get_ylabel() and ax.get_xlabel() == "waypoint i"


@pytest.fixture(scope="module")
def greedy_file(paper_greedy_plan, tmp_path_factory):
    path = tmp_path_factory.mktemp("plots") / "greedy.json"
    return deplan.read_plan(write_plan_json(paper_greedy_plan, path))


def test_fig5_shows_the_whole_path_search_of_a_path_plan(plan_file, paper_plan):
    assert plan_file.document["method"] == "path"
    search = np.array([np.nan if v is None else v for v in plan_file.document["search_history_J"]])
    fig = convergence_figure(plan_file)
    (curve,) = fig.axes[-1].lines
    np.testing.assert_allclose(curve.get_ydata(), search)
    assert "energy (J" in fig.axes[-1].get_ylabel()
    feasible = search[np.isfinite(search)]
    assert np.all(np.diff(feasible) <= 0)  # DE keeps its best
    # the search's last best is the plan's motion, its energy on a coarser grid
    assert feasible[-1] == pytest.approx(paper_plan.metrics.planned_energy, rel=0.05)


def test_fig5_highlights_first_middle_last_over_every_waypoint(greedy_file):
    plan_file = greedy_file
    history = plan_file.document["history"]
    n = len(history)
    fig = convergence_figure(plan_file)
    raw = fig.axes[0]
    for i in (1, (n + 1) // 2, n):
        (line,) = _lines_with_label(raw, f"waypoint {i} ")
        np.testing.assert_allclose(line.get_ydata(), history[i - 1])
        np.testing.assert_array_equal(line.get_xdata(), np.arange(len(history[i - 1])))
    faint = [line for line in raw.lines if str(line.get_label()).startswith("_")]
    assert len(faint) == n  # every waypoint, faint
    assert raw.get_xlabel() == "DE generation" and "cost" in raw.get_ylabel()
    # The rescaled panel runs from 1 to 0 for every waypoint that improved.
    for line in fig.axes[1].lines:
        y = np.asarray(line.get_ydata())
        assert y[-1] == pytest.approx(0.0) and y[0] in (pytest.approx(1.0), pytest.approx(0.0))


def _texts(ax) -> list[str]:
    """The words of each text artist on ``ax``, line breaks as spaces."""
    return [" ".join(text.get_text().split()) for text in ax.texts]


def _with_search_history(plan_path: Path, folder: Path, history: list) -> deplan.PlanFile:
    doc = json.loads(plan_path.read_text())
    doc["search_history_J"] = history
    path = folder / "search.json"
    path.write_text(json.dumps(doc))
    return deplan.read_plan(path)


def _assert_texts_inside_their_axes(fig) -> None:
    """Every text artist (and legend) of every axes lies inside that axes once drawn."""
    FigureCanvasAgg(fig)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        box = ax.get_window_extent(renderer)
        inside = [text for text in ax.texts if text.get_visible()]
        inside += [ax.get_legend()] if ax.get_legend() is not None else []
        for artist in inside:
            extent = artist.get_window_extent(renderer)
            assert extent.x0 >= box.x0 - 0.5 and extent.x1 <= box.x1 + 0.5, (artist, box)
            assert extent.y0 >= box.y0 - 0.5 and extent.y1 <= box.y1 + 0.5, (artist, box)


@pytest.mark.parametrize("leading_nan", [0, 3])
def test_fig5_says_so_when_the_search_did_not_improve(plan_path, tmp_path, leading_nan):
    seed = 58.67337790266067
    history = [None] * leading_nan + [seed] * 20 + [seed * (1 + 1e-12)] * 5
    fig = convergence_figure(_with_search_history(plan_path, tmp_path, history))
    search = fig.axes[-1]
    (note,) = _texts(search)
    start = "best seed" if leading_nan == 0 else f"first feasible motion (iteration {leading_nan})"
    assert note == f"the search did not improve on its {start} (58.67 J)"
    (curve,) = search.lines
    assert np.count_nonzero(np.isfinite(curve.get_ydata())) == 25  # the flat line, still drawn
    _assert_texts_inside_their_axes(fig)


def test_fig5_gives_what_the_search_gained_over_its_best_seed(plan_file, plan_path, tmp_path):
    history = plan_file.document["search_history_J"]
    first, last = history[0], history[-1]
    assert last < first * (1 - 1e-6)  # the paper's search improves on its seed
    (note,) = _texts(convergence_figure(plan_file).axes[-1])
    change = 100 * (last - first) / first
    assert note == f"best seed {first:.2f} J -> {last:.2f} J, {change:+.1f} %"
    assert note == "best seed 147.64 J -> 145.80 J, -1.2 %"  # this scenario's numbers
    late = [None] * 4 + [60.0] * 10 + [45.0]
    fig = convergence_figure(_with_search_history(plan_path, tmp_path, late))
    assert _texts(fig.axes[-1]) == [
        "first feasible motion (iteration 4) 60.00 J -> 45.00 J, -25.0 %"
    ]
    _assert_texts_inside_their_axes(fig)


def test_fig5_note_of_a_plan_in_memory_and_none_without_a_search(paper_plan, greedy_file):
    flat = dataclasses.replace(paper_plan, search_history=np.full(12, 58.67))
    (note,) = _texts(convergence_figure(flat).axes[-1])
    assert note == "the search did not improve on its best seed (58.67 J)"
    improved = dataclasses.replace(paper_plan, search_history=np.array([np.nan, 10.0, 9.0]))
    (note,) = _texts(convergence_figure(improved).axes[-1])
    assert note == "first feasible motion (iteration 1) 10.00 J -> 9.00 J, -10.0 %"
    fig = convergence_figure(greedy_file)  # no whole-path search: no note
    assert all(_texts(ax) == [] for ax in fig.axes)


def test_joint_angles_in_degrees_with_their_limits(plan_file):
    fig = joints_figure(plan_file)
    limits = plan_file.document["limits"]
    assert len(fig.axes) == len(plan_file.joint_names)
    for j, ax in enumerate(fig.axes):
        curve = ax.lines[0]
        np.testing.assert_allclose(curve.get_xdata(), plan_file.t)
        np.testing.assert_allclose(curve.get_ydata(), np.degrees(plan_file.q[:, j]))
        levels = sorted(line.get_ydata()[0] for line in ax.lines[1:])
        np.testing.assert_allclose(
            levels, np.degrees([limits["lower"][j], limits["upper"][j]]), atol=1e-9
        )
        assert "(deg)" in ax.get_ylabel()
    assert fig.axes[-1].get_xlabel() == "time t (s)"


def test_clearance_curve_matches_the_plans_check(plan_file):
    margin = plan_file.document.get("safety_margin_m", 0.05)
    fig = clearance_figure(plan_file)
    ax = fig.axes[0]
    (smallest,) = _lines_with_label(ax, "smallest")
    y = np.asarray(smallest.get_ydata())
    check = plan_file.document["collision_check"]
    # Sampled every ~5 ms of the motion: within a millimetre of the certified minimum.
    assert y.min() / 1000 == pytest.approx(check["min_clearance_m"], abs=1e-3)
    assert y.min() / 1000 >= check["lower_bound_m"]
    (margin_line,) = _lines_with_label(ax, "safety margin")
    assert margin_line.get_ydata()[0] == pytest.approx(margin * 1000)
    assert len(_lines_with_label(ax, "to obstacle")) == len(plan_file.obstacles)
    assert ax.get_ylabel() == "clearance (mm)" and ax.get_xlabel() == "time t (s)"
    assert smallest.get_xdata()[-1] == pytest.approx(plan_file.t[-1])


def _clearance_case(plan_path: Path, folder: Path, case: str) -> deplan.PlanFile:
    """The paper's plan file, its check's minimum (or its obstacles) moved for ``case``."""
    doc = json.loads(plan_path.read_text())
    check = doc["collision_check"]
    t = doc["t"]
    if case in ("start", "end"):
        check["time_of_min_s"] = t[0] if case == "start" else t[-1]
        check["min_clearance_m"] = check["step_clearance_m"][0 if case == "start" else -1]
    elif case == "in collision at the end":
        check.update(time_of_min_s=t[-1], min_clearance_m=-0.04)
    elif case == "huge range":  # one obstacle 100 m away, another at the arm
        doc["obstacles"][0]["center"] = [100.0, 0.0, 0.0]
        check["step_clearance_m"][-1] = 2000.0
        check.update(time_of_min_s=t[-1], min_clearance_m=1e-4)
    path = folder / f"{case.replace(' ', '_')}.json"
    path.write_text(json.dumps(doc))
    return deplan.read_plan(path)


@pytest.mark.parametrize(
    "case, margin",
    [
        ("as planned", None),
        ("start", None),
        ("end", None),
        ("in collision at the end", None),
        ("huge range", None),
        ("end", 5.0),  # the margin line above every curve
    ],
)
def test_clearance_labels_stay_inside_the_axes(plan_path, tmp_path, case, margin):
    plan = _clearance_case(plan_path, tmp_path, case)
    fig = clearance_figure(plan, margin=margin)
    ax = fig.axes[0]
    texts = _texts(ax)
    check = plan.document["collision_check"]
    lowest, when = check["min_clearance_m"], check["time_of_min_s"]
    expected_margin = plan.document["safety_margin_m"] if margin is None else margin
    assert f"safety margin {expected_margin * 1000:.0f} mm" in texts and "contact" in texts
    assert f"least {lowest * 1000:.1f} mm at t = {when:.2f} s" in texts
    labels = ax.get_legend().get_texts()
    assert not any(label.get_text() in ("contact",) for label in labels)  # on the lines instead
    _assert_texts_inside_their_axes(fig)
    if case == "huge range":
        assert ax.get_ylim()[1] > 50_000  # the far obstacle's curve, 100 m away, is drawn


def test_energy_bars_are_the_plans_terms(plan_file):
    fig = energy_figure(plan_file)
    top, bottom = fig.axes[:2]
    dP = plan_file.document["terms"]["potential_change_J"]
    K = plan_file.document["terms"]["kinetic_J"]
    bars = [patch.get_height() for patch in top.patches]
    np.testing.assert_allclose(bars, list(dP) + list(K))
    (total,) = _lines_with_label(bottom, "the paper's proxy")
    assert total.get_ydata()[-1] == pytest.approx(sum(dP) + sum(K))
    assert "(J)" in top.get_ylabel()


def test_plan_in_memory_gives_the_same_figures(paper_plan, plan_file):
    from_file = goal_distance_figure(plan_file).axes[0].lines[0].get_ydata()
    in_memory = goal_distance_figure(paper_plan).axes[0].lines[0].get_ydata()
    np.testing.assert_allclose(in_memory, from_file)
    assert in_memory[-1] == pytest.approx(paper_plan.goal_error)


def test_plan_without_steps_still_gives_figures(plan_path, tmp_path):
    doc = json.loads(plan_path.read_text())
    doc.update(
        q=doc["q"][:1],
        t=[0.0],
        history=[],
        ee=doc["ee"][:1],
        status="start_in_collision",
        terms={k: (v[:1] if k == "goal_distance_m" else []) for k, v in doc["terms"].items()},
    )
    doc["collision_check"]["step_clearance_m"] = doc["collision_check"]["step_clearance_m"][:1]
    path = tmp_path / "start.json"
    path.write_text(json.dumps(doc))
    written = write_plots(deplan.read_plan(path), tmp_path / "figures")
    assert all(p.read_bytes()[:8] == PNG_MAGIC for p in written.values())


def test_plot_command(plan_path, tmp_path, capsys):
    folder = tmp_path / "out"
    assert cli.main(["plot", str(plan_path), str(folder)]) == 0
    assert sorted(p.name for p in folder.glob("*.png")) == sorted(FIGURES)
    assert capsys.readouterr().out.count("wrote figure:") == len(FIGURES)


def test_plot_command_bad_input_is_one_line_exit_2(plan_path, tmp_path, capsys):
    assert cli.main(["plot", str(tmp_path / "missing.json"), str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("deplan: error:")
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert cli.main(["plot", str(plan_path), str(blocker / "sub")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not a folder" in err[0]  # checked before any work
