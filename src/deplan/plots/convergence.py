"""The paper's Fig. 5: best cost against DE generation, per waypoint and for the path search."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from deplan.io.plan_view import PlanSource, plan_source
from deplan.plots.base import HIGHLIGHT, PlanLike, empty_figure, new_figure


def _caption(source: PlanSource) -> str:
    return f"{source.name}: {source.status}, {source.steps} steps ({source.duration:.2f} s)"


def _middle(n: int) -> int:
    """The middle one of waypoints 1..n."""
    return (n + 1) // 2


def _numbers(values: Iterable) -> np.ndarray:
    """``values`` as floats (None as NaN), or an empty array when they are not numbers."""
    try:
        return np.array([np.nan if v is None else v for v in values], dtype=float)
    except (TypeError, ValueError):
        return np.array([])


def convergence_figure(plan: PlanLike) -> Figure:
    """The paper's Fig. 5: best cost after each DE generation, per waypoint.

    Left, the best cost itself (log scale when every cost is > 0); middle, the same
    rescaled from 1 (first generation) to 0 (last), which shows how fast each
    solve converged whatever its cost.  The first, a middle and the last waypoint
    are drawn in colour; every waypoint is drawn faint behind them.  A plan whose
    motion comes from the whole-path search (methods ``path`` and ``rescue``) gets a
    panel with that search's best energy (J) per generation.
    """
    source = plan_source(plan)
    title = "Best cost against DE generation (paper Fig. 5)"
    history = source.document.get("history")
    rows = [_numbers(h) for h in history] if isinstance(history, list) else []
    if all(len(r) == 0 for r in rows):
        rows = []
    search = source.document.get("search_history_J")
    search = _numbers(search) if isinstance(search, list) else np.array([])
    panels = (2 if rows else 0) + (1 if np.isfinite(search).any() else 0)
    fig = new_figure(4.5 * max(panels, 2), 4.2)
    if panels == 0:
        return empty_figure(fig, title, "no DE history in this plan (no waypoint was planned)")
    axes = list(np.atleast_1d(fig.subplots(1, panels)))
    if rows:
        _waypoint_panels(source, rows, axes[0], axes[1])
    if np.isfinite(search).any():
        ax = axes[-1]
        ax.plot(np.arange(len(search)), search, color=HIGHLIGHT[2], lw=2.0)
        ax.set_xlabel("DE generation (whole-path search)")
        ax.set_ylabel("best feasible motion: mechanical energy (J)")
        ax.set_title("whole-path search", fontsize="medium")
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{title}\n{_caption(source)}", fontsize="medium")
    return fig


def _waypoint_panels(source: PlanSource, rows: list[np.ndarray], raw: Axes, scaled: Axes) -> None:
    """Each waypoint's best cost per generation: as is on ``raw``, rescaled on ``scaled``."""
    n = len(rows)
    chosen = sorted({1, _middle(n), n})

    def rescale(r: np.ndarray) -> np.ndarray:
        span = r[0] - r[-1] if len(r) else 0.0
        if not np.isfinite(span) or span <= 0:
            return np.zeros_like(r)
        return (r - r[-1]) / span

    for ax, transform in ((raw, lambda r: r), (scaled, rescale)):
        for r in rows:
            ax.plot(np.arange(len(r)), transform(r), color="0.6", alpha=0.35, lw=0.8)
        for color, i in zip(HIGHLIGHT, chosen):
            r = rows[i - 1]
            label = f"waypoint {i} (t = {i * source.dt:.2f} s)"
            ax.plot(np.arange(len(r)), transform(r), color=color, lw=2.0, label=label)
        ax.set_xlabel("DE generation")
        ax.grid(True, which="both", alpha=0.3)
    finite = np.concatenate([r[np.isfinite(r)] for r in rows])
    if finite.size and finite.min() > 0:
        raw.set_yscale("log")
    raw.plot([], [], color="0.6", alpha=0.6, lw=0.8, label=f"all {n} greedy waypoints")
    raw.set_ylabel("best cost F (dimensionless)")
    raw.legend(loc="best", fontsize="small")
    scaled.set_ylabel("(F - F_last) / (F_first - F_last)")
    scaled.set_ylim(-0.05, 1.05)
