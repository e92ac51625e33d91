"""The paper's Fig. 5: best cost against DE generation, per waypoint and for the path search."""

from __future__ import annotations

import math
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
    panel with that search's best energy (J) per generation, then per polish
    iteration, and a note on the panel of what the search gained over its best seed
    (:func:`search_note`), or that it gained nothing.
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
        _search_panel(axes[-1], search, minimised_model(source.document))
    fig.suptitle(f"{title}\n{_caption(source)}", fontsize="medium")
    return fig


#: Relative change of the whole-path search's best energy below which it did not improve.
FLAT_RTOL = 1e-9
#: Room left above the search's curve for its note, as a fraction of the curve's span.
NOTE_ROOM = 0.25


def search_note(search: np.ndarray) -> str | None:
    """What the whole-path search did, in words, from its best energy (J) per iteration.

    ``search`` is NaN while nothing was feasible.  The search is flat when its last
    finite value equals its first within :data:`FLAT_RTOL` (relative): "the search
    did not improve on its best seed (58.67 J)"; otherwise "best seed 58.67 J ->
    55.93 J, -4.7 %".  When the seeds were all infeasible the start is the first
    feasible motion found instead of the best seed.  None without a finite value.
    """
    finite = np.flatnonzero(np.isfinite(search))
    if finite.size == 0:
        return None
    first, last = float(search[finite[0]]), float(search[finite[-1]])
    seeded = finite[0] == 0
    start = "best seed" if seeded else f"first feasible motion (iteration {finite[0]})"
    gap = " " if seeded else "\n"
    if math.isclose(last, first, rel_tol=FLAT_RTOL, abs_tol=0.0):
        return f"the search did not improve\non its {start} ({first:.2f} J)"
    change = f", {100.0 * (last - first) / abs(first):+.1f} %" if first != 0 else ""
    return f"{start}{gap}{first:.2f} J -> {last:.2f} J{change}"


def minimised_model(document: dict) -> str:
    """The energy a plan minimised (``metrics.energy_model``: ``electrical`` or
    ``mechanical``; ``mechanical`` in plans written before it was recorded)."""
    metrics = document.get("metrics")
    model = metrics.get("energy_model") if isinstance(metrics, dict) else None
    return model if model in ("electrical", "mechanical") else "mechanical"


def _search_panel(ax: Axes, search: np.ndarray, model: str) -> None:
    """The whole-path search's best energy per iteration (J, of the energy ``model`` it
    minimised), with :func:`search_note` on it."""
    ax.plot(np.arange(len(search)), search, color=HIGHLIGHT[2], lw=2.0)
    ax.set_xlabel("generation, then polish iteration (whole-path search)")
    ax.set_ylabel(f"best feasible motion:\n{model} energy (J, minimised)")
    ax.set_title("whole-path search", fontsize="medium")
    ax.grid(True, alpha=0.3)
    note = search_note(search)
    if note is not None:
        low, high = ax.get_ylim()  # room at the top for the note, above the curve
        ax.set_ylim(low, high + NOTE_ROOM * (high - low))
        ax.text(
            0.97,
            0.96,
            note,
            transform=ax.transAxes,
            ha="right",
            va="top",
            fontsize="small",
            bbox={"boxstyle": "round,pad=0.3", "fc": "white", "ec": "0.7", "alpha": 0.9},
        )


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
