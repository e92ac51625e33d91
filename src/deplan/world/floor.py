"""The world around the obstacles: the floor the robot stands on.

The floor is the plane ``z = floor_height`` (m) of the world frame (the robot's root
frame), the solid below it: ``z <= floor_height``.  In the obstacle arrays it is a static
plane with normal +z flagged ``is_floor``
(:meth:`~deplan.world.obstacle_set.ObstacleSet.with_floor`), so that checks can exempt
the links that stand on it.
"""

from __future__ import annotations

from dataclasses import dataclass

from deplan.errors import ScenarioError, checked_arguments, shown
from deplan.schema import is_finite

#: Height (m) of the robot's base: the origin of its root frame, which is the world frame.
BASE_HEIGHT = 0.0
#: How far (m) the floor may lie above the base before it is refused (rounding only).
FLOOR_ABOVE_BASE_TOLERANCE = 1e-9


def floor_problem(
    floor: object, floor_height: object, base_height: float = BASE_HEIGHT
) -> str | None:
    """What is wrong with a floor of these values, as ``[world] key = value: expected ...``
    (one line), or None: ``floor`` true or false, ``floor_height`` (m) a finite number at
    most ``base_height`` (m) when the floor is on (a floor above the base would cut the
    robot's mounting)."""
    if not isinstance(floor, bool):
        return f"[world] floor = {shown(floor)}: expected true or false"
    if isinstance(floor_height, bool) or not isinstance(floor_height, (int, float)):
        return f"[world] floor_height = {shown(floor_height)}: expected a number (m)"
    if not is_finite(floor_height):
        return f"[world] floor_height = {shown(floor_height)}: expected a finite number (m)"
    if floor and floor_height > base_height + FLOOR_ABOVE_BASE_TOLERANCE:
        return (
            f"[world] floor_height = {shown(floor_height)}: the floor would be above the "
            f"robot's base (its root frame, at z = {base_height:g} m); expected at most "
            f"{base_height:g} (m)"
        )
    return None


@checked_arguments
@dataclass(frozen=True)
class World:
    """What surrounds the obstacles: ``floor`` (whether the floor plane is there) at
    ``floor_height`` (m, world z).  Checked on construction (:func:`floor_problem`, against
    a base at z = 0); raises :class:`~deplan.errors.ScenarioError`."""

    floor: bool = False
    floor_height: float = 0.0

    def __post_init__(self) -> None:
        problem = floor_problem(self.floor, self.floor_height)
        if problem is not None:
            raise ScenarioError(f"World: {problem}")
        object.__setattr__(self, "floor_height", float(self.floor_height))
