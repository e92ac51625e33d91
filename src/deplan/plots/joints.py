"""Joint angles against time, one panel per joint, with the joint limits."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from deplan.io.plan_view import PlanSource, plan_source
from deplan.plots.base import HIGHLIGHT, PlanLike, new_figure


def _limits(source: PlanSource) -> tuple[np.ndarray, np.ndarray] | None:
    """Lower and upper joint limits (rad): the plan's, else its robot's, else None."""
    stored = source.document.get("limits")
    if isinstance(stored, dict):
        lower = source.series("limits", "lower")
        upper = source.series("limits", "upper")
        nq = source.q.shape[1]
        if lower is not None and upper is not None and len(lower) == len(upper) == nq:
            return lower, upper
    robot = source.robot_or_none()
    return None if robot is None else (robot.lower, robot.upper)


def joints_figure(plan: PlanLike) -> Figure:
    """Joint angles against time (deg), one panel per joint, with its limits dashed."""
    source = plan_source(plan)
    nq = source.q.shape[1]
    fig = new_figure(7.0, 1.0 + 1.25 * nq)
    names = list(source.document.get("robot", {}).get("joint_names", [])) or [
        f"joint {j + 1}" for j in range(nq)
    ]
    limits = _limits(source)
    axes = fig.subplots(nq, 1, sharex=True, squeeze=False)[:, 0]
    for j, ax in enumerate(axes):
        angle = np.degrees(source.q[:, j])
        ax.plot(source.t, angle, marker="o", ms=2.5, lw=1.4, color=HIGHLIGHT[0])
        if limits is not None:
            lo, hi = np.degrees(limits[0][j]), np.degrees(limits[1][j])
            for value in (lo, hi):
                ax.axhline(value, color=HIGHLIGHT[2], ls="--", lw=1.0)
            pad = 0.06 * (hi - lo)
            ax.set_ylim(min(lo, angle.min()) - pad, max(hi, angle.max()) + pad)
        ax.set_ylabel(f"{names[j] if j < len(names) else j}\n(deg)", fontsize="small")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time t (s)")
    note = "limits dashed" if limits is not None else "limits unknown (robot not loaded)"
    axes[0].set_title(f"Joint angles against time ({note})")
    return fig
