"""Reading one ``[[obstacle]]`` table of a scenario, and writing one back: the scenario's
side of the one obstacle codec (:mod:`deplan.world.obstacle_codec`, which lists the keys;
each shape's own are its description's, :mod:`deplan.shape_kinds`).

What this side adds: the scenario's typed reader (messages naming the file,
``[obstacle N]``, the key, the value and what was expected), file names relative to the
scenario's folder (a point cloud's ``points_file``), and a key that does not belong to
the shape is an error, never ignored, said in the scenario's words.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NoReturn

from deplan.config.table_reader import TableReader
from deplan.errors import ObstacleError
from deplan.shape_kinds.base import ROTATION_KEYS
from deplan.shape_kinds.registry import DEFAULT_SHAPE, kind_of, shape_problem
from deplan.world.obstacle_codec import (
    KEYFRAME_KEYS,  # noqa: F401  (the scenario's keyframe keys, for callers)
    MOTION_KEYS,
    OBSTACLE_KEYS,
    SHAPE_KEYS,
    obstacle_table,  # noqa: F401  (written back by config.scenario_writer)
    read_entry,
)
from deplan.world.obstacles import Obstacle


class ObstacleTable(TableReader):
    """A scenario's obstacle table as an entry reader of :mod:`deplan.world.obstacle_codec`."""

    def __init__(self, source: str, table: str, data: Any, allowed: set[str], folder: Path) -> None:
        super().__init__(source, table, data, allowed)
        self.folder = folder

    def subtable(self, key: str, allowed: set[str]) -> ObstacleTable:
        return ObstacleTable(
            self.source, f"{self.table}.{key}", self.data[key], allowed, self.folder
        )

    def refuse(self, message: str) -> NoReturn:
        self.fail(f"[{self.table}] {message}")
        raise AssertionError  # not reached: fail raises


def _foreign_key_message(shape: str, key: str) -> str:
    """Why ``key`` does not belong in a table of ``shape``."""
    kind = kind_of(shape)
    if key in ROTATION_KEYS:
        return f"{key}{kind.unrotated}"
    if key == "cube_edge":
        return (
            f"cube_edge is the paper's sphere round a cube (R = sqrt(3)/2 edge); a {shape} "
            f'does not take it (a real cube is shape = "box", size = [edge, edge, edge])'
        )
    return f"{key} does not belong to a {shape}; a {shape} takes {kind.takes}"


def read_obstacle(source: str, index: int, data: Any, folder: Path | str = ".") -> Obstacle:
    """The obstacle of the ``index``-th (from 0) ``[[obstacle]]`` table of ``source`` (file
    names relative to ``folder``); raises :class:`~deplan.errors.ScenarioError` naming
    ``[obstacle N]``, the key, the value and what was expected."""
    where = f"obstacle {index + 1}"
    table = ObstacleTable(source, where, data, OBSTACLE_KEYS, Path(folder))
    shape = table.data.get("shape", DEFAULT_SHAPE)
    problem = shape_problem(shape)
    if problem is not None:
        table.refuse(problem)
    foreign = sorted(set(table.data) - SHAPE_KEYS[shape] - {"shape", "center", *MOTION_KEYS})
    if foreign:
        table.refuse(_foreign_key_message(shape, foreign[0]))
    try:
        return read_entry(table)
    except ObstacleError as exc:
        table.refuse(exc.problem)
