"""The paper's Fig. 6: end-effector distance to the goal against waypoint, with the tolerance."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from deplan.io.plan_view import plan_source
from deplan.plots.base import HIGHLIGHT, PlanLike, new_figure


def goal_distance_figure(plan: PlanLike) -> Figure:
    """The paper's Fig. 6: distance from the end effector to the goal at each waypoint (m)."""
    source = plan_source(plan)
    fig = new_figure()
    distance = source.series("terms", "goal_distance_m")
    if distance is None or len(distance) != len(source.q):
        distance = np.linalg.norm(source.ee() - source.goal, axis=1)
    ax = fig.add_subplot()
    index = np.arange(len(distance))
    ax.plot(index, distance, marker="o", ms=3.5, lw=1.6, color=HIGHLIGHT[0], label="distance")
    ax.axhline(
        source.goal_tolerance,
        color=HIGHLIGHT[1],
        ls="--",
        lw=1.2,
        label=f"tolerance {source.goal_tolerance * 1000:.0f} mm",
    )
    final = float(distance[-1])
    ax.annotate(
        f"final {final * 1000:.1f} mm",
        xy=(index[-1], final),
        xytext=(-10, 25),
        textcoords="offset points",
        ha="right",
        arrowprops={"arrowstyle": "->", "color": "0.3"},
    )
    ax.set_xlabel("waypoint i")
    ax.set_ylabel("end-effector distance to the goal (m)")
    ax.set_ylim(bottom=0)
    ax.set_xlim(-0.5, max(len(distance) - 0.5, 1))
    dt = source.dt
    top = ax.secondary_xaxis("top", functions=(lambda i: i * dt, lambda t: t / dt))
    top.set_xlabel("time t (s)")
    ax.set_title("Distance to the goal against waypoint (paper Fig. 6)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize="small")
    return fig
