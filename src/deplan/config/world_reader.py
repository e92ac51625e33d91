"""Reading the ``[world]`` table: the floor, on by default for arms known by name.

``floor`` (true or false) and ``floor_height`` (m, the plane ``z = floor_height`` of the
world frame).  Without ``floor`` the floor is on for a robot loaded by a known name
(``[robot] name = ...``, the paper's ``arm3dof`` included: they stand on a floor at
z = 0) and off for a robot loaded from a URDF file (whose mounting deplan cannot know).
``floor_height`` with the floor off would say nothing, and is refused.
"""

from __future__ import annotations

from typing import Any

from deplan.config.table_reader import TableReader
from deplan.errors import shown
from deplan.robot import known as robots
from deplan.world.floor import BASE_HEIGHT, World, floor_problem

WORLD_KEYS = {"floor", "floor_height"}


def default_world(robot: Any) -> World:
    """The world of a scenario without ``[world]``: the floor at z = 0 for a robot loaded
    by a known name, no floor for a robot loaded from its own URDF file."""
    return World(floor=robots.known_name_of(robot) is not None)


def base_height(robot: Any) -> float:
    """Height (m) of ``robot``'s base: its root frame's origin, the world origin (0)."""
    return BASE_HEIGHT


def read_world(source: str, data: Any, robot: Any) -> World:
    """The ``[world]`` table (``data``, None when absent) of a scenario of ``robot``."""
    default = default_world(robot)
    if data is None:
        return default
    table = TableReader(source, "world", data, WORLD_KEYS)
    floor = table.data.get("floor", default.floor)
    height = table.data.get("floor_height", default.floor_height)
    problem = floor_problem(floor, height, base_height(robot))
    if problem is not None:
        table.fail(problem)
    if not floor and table.has("floor_height"):
        why = "floor = false" if table.has("floor") else "no floor, the default for a URDF file"
        table.fail(
            f"[world] floor_height = {shown(height)} with {why}: expected floor = true with it, "
            f"or no floor_height"
        )
    return World(floor=floor, floor_height=height)


def world_table(world: World) -> dict[str, Any]:
    """``world`` as the ``[world]`` table (``floor_height`` only with the floor on)."""
    out: dict[str, Any] = {"floor": world.floor}
    if world.floor:
        out["floor_height"] = world.floor_height
    return out
