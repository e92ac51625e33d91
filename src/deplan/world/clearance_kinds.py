"""The names of the clearances every output reports, and how they are written.

One definition, measured twice on purpose -- by the planner (:mod:`deplan.collision.path_check`)
and by the independent validator (:mod:`deplan.validate.world`) -- and named the same in the
plan summary, ``--json``, the plan file, the validator's report, the figures and the viewer:

* **obstacle clearance** -- the smallest signed distance (m) between a robot capsule and an
  obstacle other than the floor;
* **floor clearance** -- the smallest signed distance (m) between the floor and the capsules
  not exempt from it; a capsule with one *resting* end (an end that always lies within the
  safety margin of the floor but never reaches it) is measured by the ball of its radius at
  its other end, a capsule with both ends resting is exempt (``docs/scenario-format.md``,
  ``[world]``);
* **self clearance** -- the smallest signed distance (m) between the two capsules of a
  self-collision pair.

A kind with nothing to measure is ``+inf`` (``null`` in JSON); the *least clearance* is the
smallest of the three, and a motion is collision-free when it stays above 0.
"""

from __future__ import annotations

import math

#: the kinds, in the order outputs list them
KINDS = ("obstacle", "floor", "self")


def describe_clearances(values: dict[str, float]) -> str:
    """``"obstacle clearance 113.8 mm, floor clearance 51.2 mm, self clearance 40.1 mm"`` of
    ``{kind: m}`` (the finite ones, in :data:`KINDS` order), or ``"nothing to clear"``."""
    parts = [
        f"{kind} clearance {values[kind] * 1000:.1f} mm"
        for kind in KINDS
        if kind in values and math.isfinite(values[kind])
    ]
    return ", ".join(parts) or "nothing to clear"


def recorded_clearances(document: dict) -> dict[str, float]:
    """``{kind: m}`` a plan document records: its executed motion's check
    (``trajectory_check``) where it has one, else its waypoint path's
    (``collision_check``); a plan written before the kinds gives ``{"least": m}`` from
    ``min_clearance_m``; ``{}`` when it records none."""
    for key in ("trajectory_check", "collision_check"):
        block = document.get(key)
        if not isinstance(block, dict):
            continue
        found = {
            kind: float(block[f"{kind}_clearance_m"])
            for kind in KINDS
            if isinstance(block.get(f"{kind}_clearance_m"), (int, float))
        }
        if found:
            return found
        least = block.get("min_clearance_m")
        if isinstance(least, (int, float)) and math.isfinite(least):
            return {"least": float(least)}
    return {}


def describe_recorded(document: dict) -> str | None:
    """:func:`describe_clearances` of :func:`recorded_clearances`, ``"least clearance
    X mm"`` for an older plan, None when it records none."""
    found = recorded_clearances(document)
    if not found:
        return None
    if "least" in found:
        return f"least clearance {found['least'] * 1000:.1f} mm"
    return describe_clearances(found)
