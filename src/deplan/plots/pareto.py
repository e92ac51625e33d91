"""Energy against motion duration (``deplan pareto``, :mod:`deplan.bench.pareto`)."""

from __future__ import annotations

import math

from matplotlib.figure import Figure

from deplan.plots.base import HIGHLIGHT, new_figure

STYLES = {
    "deplan": ("o-", HIGHLIGHT[0]),
    "straight": ("s--", HIGHLIGHT[1]),
    "paper loop": ("^:", HIGHLIGHT[2]),
}


def pareto_figure(curve) -> Figure:
    """Each motion's energy (J, the curve's energy model) against its duration (s), its
    energy-optimal duration circled, gaps where there is no such motion; the fastest
    duration and deplan's own plan marked; each duration without a deplan plan crossed at
    the foot of the axes, numbered, and its reason written under the figure."""
    fig = new_figure()
    ax = fig.add_subplot()
    for motion, (style, colour) in STYLES.items():
        points = curve.of(motion)
        if all(p.energy_J is None for p in points):
            continue
        energies = [math.nan if p.energy_J is None else p.energy_J for p in points]
        ax.plot(  # a gap where there is no such motion
            [p.duration_s for p in points],
            energies,
            style,
            color=colour,
            label=motion,
            markersize=4,
        )
        best = curve.optimum(motion)
        ax.plot(
            best.duration_s,
            best.energy_J,
            "o",
            markersize=11,
            markerfacecolor="none",
            color=colour,
        )
    ax.axvline(curve.fastest_s, color="gray", linewidth=0.8, linestyle="--")
    ax.plot(
        curve.free_duration_s,
        curve.free_energy_J,
        "*",
        color="black",
        markersize=10,
        label="deplan, duration free",
    )
    _mark_missing(ax, curve)
    ax.set_xlabel("motion duration, s")
    ax.set_ylabel(f"{curve.energy_model} energy, J")
    ax.set_title(f"energy against duration: {curve.robot}, {curve.scenario} (circles: optima)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _mark_missing(ax, curve) -> None:
    """Cross and number deplan's durations without a plan; their reasons below the axes."""
    missing = [p for p in curve.of("deplan") if p.energy_J is None]
    if not missing:
        return
    colour = STYLES["deplan"][1]
    transform = ax.get_xaxis_transform()  # x in data, y in axes fractions
    notes = []
    for n, point in enumerate(sorted(missing, key=lambda p: p.duration_s), start=1):
        ax.plot(point.duration_s, 0.03, "x", color=colour, transform=transform, markersize=7)
        ax.annotate(
            str(n),
            (point.duration_s, 0.06),
            xycoords=transform,
            ha="center",
            fontsize=7,
            color=colour,
        )
        reason = point.reason or point.status
        notes.append(f"{n}: {point.duration_s:.2f} s, {reason[:110]}")
    ax.text(  # below the axes, inside the constrained layout's box
        0.0,
        -0.16,
        "no deplan plan at (x):\n" + "\n".join(notes),
        fontsize=6,
        va="top",
        ha="left",
        color="dimgray",
        transform=ax.transAxes,
    )
