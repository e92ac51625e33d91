"""Every figure of a plan written as a PNG file into one folder (:func:`write_plots`)."""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

from matplotlib.figure import Figure

from deplan.errors import DeplanError
from deplan.io.plan_view import plan_source
from deplan.plots.base import PlanLike
from deplan.plots.clearance import clearance_figure
from deplan.plots.convergence import convergence_figure
from deplan.plots.energy import energy_figure
from deplan.plots.goal_distance import goal_distance_figure
from deplan.plots.joints import joints_figure

# The package's name, as log lines have always shown it.
log = logging.getLogger("deplan.plots")


class PlotError(DeplanError):
    """A figure cannot be drawn or written."""


#: File name and figure function of each figure :func:`write_plots` writes.
FIGURES: dict[str, Callable[..., Figure]] = {
    "fig5_convergence.png": convergence_figure,
    "fig6_goal_distance.png": goal_distance_figure,
    "joints.png": joints_figure,
    "clearance.png": clearance_figure,
    "energy.png": energy_figure,
}


def write_plots(
    plan: PlanLike, directory: str | Path, *, margin: float | None = None
) -> dict[str, Path]:
    """Write every figure of :data:`FIGURES` into ``directory`` (made if missing).

    ``margin`` (m) overrides the plan's safety margin.  Returns name -> path.
    """
    source = plan_source(plan)
    directory = Path(directory)
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PlotError(f"cannot make the figure folder {directory}: {exc.strerror}") from None
    if not directory.is_dir():
        raise PlotError(f"{directory} is not a folder")
    written = {}
    for name, make in FIGURES.items():
        fig = make(source, margin=margin) if make is clearance_figure else make(source)
        path = directory / name
        try:
            fig.savefig(path, format="png", metadata={"Software": None})
        except OSError as exc:
            raise PlotError(f"cannot write {path}: {exc.strerror}") from None
        written[name] = path
        log.debug("wrote %s", path)
    return written
