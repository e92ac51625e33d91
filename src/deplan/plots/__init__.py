"""Figures of a plan as PNG files: the paper's Fig. 5 and Fig. 6, joints, clearance, energy.

Each ``*_figure`` function takes a plan (a :class:`~deplan.planning.result.Plan`, a
:class:`~deplan.io.plan_record.PlanFile` or its :class:`~deplan.io.plan_view.PlanSource`)
and returns a matplotlib ``Figure`` drawn from the plan's data only;
:func:`write_plots` saves them all.  No pyplot: figures are plain
``matplotlib.figure.Figure`` objects rendered with Agg, so nothing global changes and
no display is needed.  One module per figure:

* ``fig5_convergence.png`` (paper Fig. 5, :mod:`~deplan.plots.convergence`): best cost
  against DE generation, for the first, a middle and the last waypoint, every
  waypoint faint behind;
* ``fig6_goal_distance.png`` (paper Fig. 6, :mod:`~deplan.plots.goal_distance`):
  end-effector distance to the goal against waypoint, with the tolerance;
* ``joints.png`` (:mod:`~deplan.plots.joints`): joint angles against time, with the
  joint limits;
* ``clearance.png`` (:mod:`~deplan.plots.clearance`): smallest clearance against time
  (arm to each obstacle, and to itself, sampled between waypoints), with the safety
  margin;
* ``energy.png`` (:mod:`~deplan.plots.energy`): potential-energy change and kinetic
  energy per step, and their running sum.

:mod:`~deplan.plots.base` holds what they share, :mod:`~deplan.plots.writer` writes them.
"""

from __future__ import annotations

from deplan.plots.base import DPI, HIGHLIGHT, MARGIN_COLOR, PlanLike
from deplan.plots.clearance import CLEARANCE_SAMPLES_PER_STEP, clearance_figure, clearance_series
from deplan.plots.convergence import convergence_figure
from deplan.plots.energy import energy_figure
from deplan.plots.goal_distance import goal_distance_figure
from deplan.plots.joints import joints_figure
from deplan.plots.writer import FIGURES, PlotError, write_plots

__all__ = [
    "CLEARANCE_SAMPLES_PER_STEP",
    "DPI",
    "FIGURES",
    "HIGHLIGHT",
    "MARGIN_COLOR",
    "PlanLike",
    "PlotError",
    "clearance_figure",
    "clearance_series",
    "convergence_figure",
    "energy_figure",
    "goal_distance_figure",
    "joints_figure",
    "write_plots",
]
