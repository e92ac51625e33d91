"""Clearance against time: sampled between waypoints, with the plan's own check and the margin.

The samples come from :mod:`deplan.collision.clearance` (joints linear between
waypoints, obstacles along their motions: constant velocity or keyframes).  The arm's
capsules come from the ``pinocchio`` backend, which loads any URDF arm; their distances
to obstacles of every shape (sphere, box, capsule, cylinder, plane) from
:func:`deplan.kernel.shape_distance.clearances`, and to the arm itself from the backend.
The curves leave the floor out (the links that stand on it touch it); the title gives
the plan's own check by kind -- obstacle, floor and self clearance, the names and
definitions of :mod:`deplan.world.clearance_kinds` that every output uses.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.transforms import offset_copy

from deplan.backends import make_backend
from deplan.collision.clearance import interpolate_path, self_clearance, shape_clearances
from deplan.io.plan_view import PlanSource, plan_source
from deplan.plots.base import HIGHLIGHT, MARGIN_COLOR, PlanLike, empty_figure, new_figure
from deplan.world.clearance_kinds import describe_recorded

#: Clearance samples per step for the clearance figure (between the waypoints).
CLEARANCE_SAMPLES_PER_STEP = 20
#: Metres to millimetres, the unit of the figure.
MM = 1000.0


def clearance_series(
    source: PlanSource, samples_per_step: int = CLEARANCE_SAMPLES_PER_STEP
) -> dict[str, Any] | None:
    """Clearances (m) sampled along the path, joints moving linearly between waypoints.

    Returns ``{"t": (S,), "min": (S,), "obstacles": (S, J), "self": (S,), "labels": [J]}``
    (``self`` is +inf without self-collision pairs; ``labels`` name the obstacles, as
    ``"obstacle 1 (box)"``), or None when the robot cannot be loaded.  The obstacles are
    the plan's, of any shape, without the floor.
    """
    robot = source.robot_or_none()
    if robot is None:
        return None
    t = source.t
    steps = max(len(t) - 1, 0)
    times = np.linspace(t[0], t[-1], steps * samples_per_step + 1) if steps else np.array([t[0]])
    Q = interpolate_path(t, source.q, times)
    # The backend gives the capsules' segments and the self-collision pairs; it knows no
    # obstacle, whose clearances (every shape) come from the shape kernel.
    backend = make_backend("pinocchio", robot, np.zeros(0))
    world = source.obstacles.without_floor()
    obstacles = shape_clearances(backend, Q, times, world)
    self_ = self_clearance(backend, Q)
    lowest = np.minimum(obstacles.min(axis=1, initial=np.inf), self_)
    labels = list(world.labels)
    if not world.all_spheres:
        labels = [f"{label} ({name})" for label, name in zip(labels, world.shape_names)]
    return {"t": times, "min": lowest, "obstacles": obstacles, "self": self_, "labels": labels}


def clearance_figure(plan: PlanLike, *, margin: float | None = None) -> Figure:
    """Smallest clearance against time (mm), with the safety margin and contact lines.

    The curves are sampled between waypoints (:data:`CLEARANCE_SAMPLES_PER_STEP` a
    step): the smallest over everything (wide grey), to each obstacle and to the
    arm itself.  The plan's own collision check gives the per-step minima (a bar over
    each step; a dot for the start) and the smallest clearance it found (a cross, with
    its value).  The margin and contact lines are labelled on the lines, not in the
    legend; every label is placed from the final axis limits, so it stays inside the
    axes whatever the data.
    """
    source = plan_source(plan)
    margin = source.margin if margin is None else margin
    fig = new_figure()
    title = "Clearance against time"
    series = clearance_series(source)
    check = source.document.get("collision_check")
    check = check if isinstance(check, dict) else {}
    step_min = source.series("collision_check", "step_clearance_m")
    has_pairs = series is not None and np.isfinite(series["min"]).any()
    has_steps = step_min is not None and np.isfinite(step_min).any()
    if not has_pairs and not has_steps:
        return empty_figure(
            fig, title, "nothing to be clear of: no obstacles and no self-collision pairs"
        )
    ax = fig.add_subplot()
    if series is not None:
        _draw_samples(ax, series)
    if has_steps:
        assert step_min is not None
        _draw_step_minima(ax, source.t, step_min)
    lowest = _draw_plan_minimum(ax, check)
    labelled = _draw_margin_and_contact(ax, margin)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("clearance (mm)")
    recorded = describe_recorded(source.document)
    ax.set_title(
        title if recorded is None else f"{title}\nthe plan's check: {recorded}", fontsize="medium"
    )
    ax.grid(True, alpha=0.3)
    handles = [h for h in ax.get_legend_handles_labels()[0] if h not in labelled]
    ax.legend(handles=handles, loc="best", fontsize="x-small", ncol=2)
    # Last, once every curve is in: the labels go where the limits put their lines.
    _label_lines(ax, labelled)
    if lowest is not None:
        _annotate_minimum(ax, *lowest)
    return fig


def _draw_samples(ax: Axes, series: dict[str, np.ndarray]) -> None:
    """The sampled curves of :func:`clearance_series`: smallest, per obstacle, to itself."""
    marker = "o" if len(series["t"]) == 1 else None  # a lone sample shows as a dot
    ax.plot(
        series["t"],
        series["min"] * MM,
        lw=6,
        marker=marker,
        color="0.2",
        alpha=0.25,
        label="smallest",
    )
    for j in range(series["obstacles"].shape[1]):
        ax.plot(
            series["t"],
            series["obstacles"][:, j] * MM,
            lw=1.0,
            marker=marker,
            label=f"to {series['labels'][j]}",
        )
    if np.isfinite(series["self"]).any():
        ax.plot(
            series["t"],
            series["self"] * MM,
            lw=1.0,
            ls=":",
            marker=marker,
            color="0.4",
            label="to itself",
        )


def _draw_step_minima(ax: Axes, t: np.ndarray, step_min: np.ndarray) -> None:
    """The plan's check per step: a dot at the start, a bar over each step after."""
    ax.plot([t[0]], [step_min[0] * MM], marker="o", ms=3.5, color="black", ls="none")
    if len(t) > 1:
        ax.hlines(step_min[1:] * MM, t[:-1], t[1:], color="black", lw=1.0, alpha=0.6)
    ax.plot([], [], color="black", lw=1.0, alpha=0.6, label="per-step minimum (plan's check)")


def _draw_plan_minimum(ax: Axes, check: dict[str, Any]) -> tuple[float, float] | None:
    """A cross at the smallest clearance the plan's check found, when it recorded one.

    Returns its (time s, clearance m), or None when the check recorded none.
    """
    lowest, when = check.get("min_clearance_m"), check.get("time_of_min_s")
    numbers = all(isinstance(v, (int, float)) and np.isfinite(v) for v in (lowest, when))
    if not numbers:
        return None
    ax.plot([when], [lowest * MM], marker="x", ms=9, mew=2, color=HIGHLIGHT[2], ls="none")
    return float(when), float(lowest)


def _draw_margin_and_contact(ax: Axes, margin: float) -> list[Line2D]:
    """Horizontal lines at the safety ``margin`` (m) and at contact (0); returns both."""
    margin_line = ax.axhline(
        margin * MM,
        color=MARGIN_COLOR,
        ls="--",
        lw=1.4,
        label=f"safety margin {margin * 1000:.0f} mm",
    )
    contact_line = ax.axhline(0.0, color=HIGHLIGHT[2], lw=1.0, label="contact")
    return [margin_line, contact_line]


def _axes_fraction(ax: Axes, x: float, y: float) -> tuple[float, float]:
    """Where data point (``x``, ``y``) lies in ``ax`` (0..1 each way, clipped to the axes)."""
    ax.autoscale_view()
    fx, fy = (ax.transScale + ax.transLimits).transform((x, y))
    return float(np.clip(fx, 0.0, 1.0)), float(np.clip(fy, 0.0, 1.0))


def _label_lines(ax: Axes, lines: list[Line2D]) -> None:
    """Each horizontal line's label on it: the first at the left, the next in the middle.

    Placed in axes coordinates, the labels stay inside the axes whatever the data: above
    their line, or below it when it runs near the top.
    """
    for line, (x, ha) in zip(lines, ((0.01, "left"), (0.5, "center"))):
        _, fy = _axes_fraction(ax, 0.0, float(line.get_ydata()[0]))
        above = fy < 0.9
        shift = offset_copy(ax.transAxes, fig=ax.figure, y=2 if above else -2, units="points")
        ax.text(
            x,
            fy,
            str(line.get_label()),
            transform=shift,
            ha=ha,
            va="bottom" if above else "top",
            fontsize="x-small",
            color=line.get_color(),
        )


def _annotate_minimum(ax: Axes, when: float, lowest: float) -> None:
    """The smallest clearance in words beside its cross, on the side with room for it."""
    fx, fy = _axes_fraction(ax, when, lowest * MM)
    right, up = fx < 0.5, fy < 0.5
    ax.annotate(
        f"least {lowest * 1000:.1f} mm at t = {when:.2f} s",
        xy=(when, lowest * MM),
        xytext=(fx + (0.02 if right else -0.02), fy + (0.05 if up else -0.05)),
        textcoords="axes fraction",
        ha="left" if right else "right",
        va="bottom" if up else "top",
        fontsize="small",
    )
