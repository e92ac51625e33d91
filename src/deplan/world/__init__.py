"""The world the arm moves in: obstacles of several shapes, their motion, and the floor.

:mod:`~deplan.shape_kinds` (one description per shape and the registry listing them),
:mod:`~deplan.shape_kinds.orientation` (rotations), :mod:`~deplan.world.motion` (static,
velocity, keyframes), :mod:`~deplan.world.obstacles` (:class:`Obstacle`),
:mod:`~deplan.world.obstacle_codec` (scenario tables and plan entries, one codec),
:mod:`~deplan.world.obstacle_set` (the arrays), :mod:`~deplan.world.floor` (:class:`World`).
"""

from deplan.world.floor import World
from deplan.world.motion import MAX_SPEED, Keyframes
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import CUBE_TO_SPHERE, Obstacle

__all__ = ["CUBE_TO_SPHERE", "MAX_SPEED", "Keyframes", "Obstacle", "ObstacleSet", "World"]
