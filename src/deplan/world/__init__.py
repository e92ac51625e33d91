"""The world the arm moves in: obstacles and their motion (:mod:`deplan.world.obstacles`)."""

from deplan.world.obstacles import CUBE_TO_SPHERE, Obstacle, ObstacleSet

__all__ = ["CUBE_TO_SPHERE", "Obstacle", "ObstacleSet"]
