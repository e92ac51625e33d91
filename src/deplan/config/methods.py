"""The planning methods deplan knows: ``[planner] method``, ``deplan plan --method`` and the
bench all read this table.

A method is a function ``(request: deplan.planning.run.Request) -> Plan``; adding
one is a new module in :mod:`deplan.planning` and one entry here.  Entries name their
module as text, so that configuration can list the methods without importing them.
"""

from __future__ import annotations

from deplan.registry import Entry, Registry

METHODS = Registry(
    "planning method",
    (
        Entry("greedy", "deplan.planning.greedy:plan_greedy", "the paper's per-waypoint loop"),
        Entry(
            "path",
            "deplan.planning.path_method:plan_whole_path",
            "whole-path DE in joules, seeded with the greedy plan (the default)",
        ),
        Entry(
            "feasible",
            "deplan.planning.feasible_method:plan_feasible",
            "the feasibility engine's first valid motion (space-time RRT-Connect) as it is",
        ),
        Entry(
            "rescue",
            "deplan.planning.rescue:plan_rescue",
            "greedy, handing over to the whole-path search when it stalls or is cornered",
        ),
    ),
)
METHOD_NAMES = METHODS.names
#: ``[planner.cost] energy``: ``auto`` is ``electrical`` when the arm has drive parameters
#: (every known arm, or ``[robot.drive]``), else ``mechanical`` (here, so that the command
#: line can offer the choices without importing the robot layer)
ENERGY_MODELS = ("auto", "electrical", "mechanical")
