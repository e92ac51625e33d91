"""What every figure shares: the plans it accepts, its size and colours, the empty figure.

No pyplot: figures are plain ``matplotlib.figure.Figure`` objects rendered with Agg,
so nothing global changes and no display is needed.
"""

from __future__ import annotations

from matplotlib.figure import Figure

from deplan.io.plan_record import PlanFile
from deplan.io.plan_view import PlanSource
from deplan.planning.result import Plan

#: Resolution of the written figures (dots per inch).
DPI = 110
#: Colours of the highlighted curves: first, second and third (also warnings, contact).
HIGHLIGHT = ("#1f77b4", "#2ca02c", "#d62728")
#: Colour of the safety-margin line.
MARGIN_COLOR = "#ff7f0e"

#: What a ``*_figure`` function accepts: a plan in memory, a plan file, or the view of either.
PlanLike = Plan | PlanFile | PlanSource


def new_figure(width: float = 7.0, height: float = 4.2) -> Figure:
    """An empty figure of ``width`` x ``height`` inches at :data:`DPI`, laid out by matplotlib."""
    return Figure(figsize=(width, height), dpi=DPI, layout="constrained")


def empty_figure(fig: Figure, title: str, message: str) -> Figure:
    """``fig`` with one axis-less panel titled ``title`` that says ``message`` (no data)."""
    ax = fig.add_subplot()
    ax.set_title(title)
    ax.text(0.5, 0.5, message, ha="center", va="center", transform=ax.transAxes)
    ax.set_axis_off()
    return fig
