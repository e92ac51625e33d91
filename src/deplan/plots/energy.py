"""Energy per step: potential-energy change and kinetic energy, and their running sum (the
paper's proxy), beside the plan's electrical and mechanical energy over its duration, the
one the plan minimised first and marked."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from deplan.io.plan_view import plan_source
from deplan.plots.base import HIGHLIGHT, PlanLike, empty_figure, new_figure


def energy_figure(plan: PlanLike) -> Figure:
    """Potential-energy change |dP| and kinetic energy K per step (J), and their running sum."""
    source = plan_source(plan)
    fig = new_figure(7.0, 5.2)
    title = "Energy terms per step"
    dP = source.series("terms", "potential_change_J")
    K = source.series("terms", "kinetic_J")
    if dP is None or K is None or len(dP) == 0 or len(dP) != len(K):
        return empty_figure(fig, title, "no energy terms in this plan (no step was planned)")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    step = np.arange(1, len(dP) + 1)
    width = 0.4
    top.bar(
        step - width / 2, dP, width, color=HIGHLIGHT[0], label=f"|dP|, sum {np.nansum(dP):.2f} J"
    )
    top.bar(step + width / 2, K, width, color=HIGHLIGHT[1], label=f"K, sum {np.nansum(K):.2f} J")
    top.set_ylabel("energy per step (J)")
    top.set_title(title)
    top.grid(True, axis="y", alpha=0.3)
    top.legend(loc="upper right", fontsize="small")
    total = np.nancumsum(dP + K)
    bottom.plot(
        step, total, marker="o", ms=3, color="black", label="the paper's proxy sum |dP| + sum K"
    )
    metrics = source.document.get("metrics")
    metrics = metrics if isinstance(metrics, dict) else {}
    over = metrics.get("duration_s")
    over = f" over {over:.2f} s" if isinstance(over, (int, float)) else ""
    minimised = metrics.get("energy_model")
    lines = [
        ("electrical", ":", "electrical energy (drives)"),
        ("mechanical", "--", "mechanical energy (spline)"),
    ]
    lines.sort(key=lambda line: line[0] != minimised)  # the minimised one leads
    for model, style, what in lines:
        energy = metrics.get(
            f"energy_{model}_J", metrics.get("energy_J") if model == "mechanical" else None
        )
        if isinstance(energy, (int, float)):
            tag = ", minimised" if model == minimised else ""
            bottom.axhline(
                energy,
                color="black" if tag else "0.5",
                ls=style,
                lw=1.4 if tag else 1.0,
                label=f"{what} {energy:.2f} J{over}{tag}",
            )
    if minimised in ("electrical", "mechanical"):
        top.set_title(f"{title} (the plan minimised its {minimised} energy)")
    bottom.set_xlabel("step i (from waypoint i-1 to i)")
    bottom.set_ylabel("running sum (J)")
    bottom.grid(True, alpha=0.3)
    bottom.legend(loc="lower right", fontsize="small")
    return fig
