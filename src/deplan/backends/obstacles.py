"""What every backend keeps of its obstacles: the static shapes and the pairs it checks.

A backend is built for one robot (C capsules) and one set of J obstacles
(:class:`~deplan.world.obstacle_set.ObstacleSet`, or -- for old callers -- a 1-D array of
sphere radii, m).  It keeps the shapes, which never change (``kinds``, ``dims``,
``rotations``), and ``checked (C, J)``: whether the pair (capsule c, obstacle j) is
checked at all.  Every pair is checked except those of the floor with the capsules
exempt from it (:func:`deplan.robot.floor_contact.floor_exempt`: a link standing on the
floor); an unchecked pair has clearance ``+inf`` in every backend call.  ``ends (C, J)``
says what of a capsule meets an obstacle: its segment, or -- for a floor pair whose
other end rests (:func:`deplan.robot.floor_contact.floor_ends`) -- only the ball of its
radius at one end.  The centres change with time and come with each call
(``obstacles.at(times)``, ``(S, J, 3)``).
"""

from __future__ import annotations

import numpy as np

from deplan.config.method_options import CostOptions
from deplan.kernel.obstacles import ShapeTable
from deplan.kernel.points_distance import PointClouds
from deplan.robot import Robot
from deplan.robot.floor_contact import floor_ends, floor_exempt
from deplan.world.obstacle_set import ObstacleSet

#: the floor-exemption margin (m) when a backend is built without one: the default
#: safety margin of ``[planner.cost]``
DEFAULT_FLOOR_MARGIN = CostOptions().safety_margin


def obstacle_set(obstacles: ObstacleSet | np.ndarray) -> ObstacleSet:
    """``obstacles`` as an :class:`ObstacleSet`: a set as it is; a 1-D array of radii (m) as
    static spheres at the origin (their centres come with each call anyway)."""
    if isinstance(obstacles, ObstacleSet):
        return obstacles
    radii = np.asarray(obstacles, dtype=float).reshape(-1)
    return ObstacleSet(np.zeros((len(radii), 3)), np.zeros((len(radii), 3)), radii)


def checked_pairs(
    robot: Robot, obstacles: ObstacleSet, floor_margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """``checked (C, J)`` bool: every pair but those of a floor plane (``is_floor``, height
    its centre's z, m) with the capsules exempt from it at ``floor_margin`` (m); and
    ``ends (C, J)`` int8: SEGMENT, or END_A / END_B for the floor pairs checked by one end."""
    shape = (len(robot.capsules), len(obstacles))
    checked, ends = np.ones(shape, dtype=bool), np.zeros(shape, dtype=np.int8)
    for j in np.flatnonzero(obstacles.is_floor):
        height = float(obstacles.centers[j, 2])
        checked[floor_exempt(robot, height, floor_margin), j] = False
        ends[:, j] = floor_ends(robot, height, floor_margin)
    return checked, ends


class HeldObstacles:
    """The obstacle attributes every backend has (set by :meth:`_hold_obstacles`):

    * ``obstacles`` -- the :class:`ObstacleSet` the backend was built for;
    * ``kinds (J,)``, ``dims (J, 3)``, ``rotations (J, 3, 3)`` -- its shapes;
    * ``checked (C, J)`` -- the pairs checked, ``ends (C, J)`` -- by what (module docstring);
    * ``shape_table`` -- the same as the compiled kernels read it (with the trees of its
      point clouds, built once here).
    """

    obstacles: ObstacleSet
    kinds: np.ndarray
    dims: np.ndarray
    rotations: np.ndarray
    checked: np.ndarray
    ends: np.ndarray
    shape_table: ShapeTable

    def _hold_obstacles(
        self, robot: Robot, obstacles: ObstacleSet | np.ndarray, floor_margin: float | None
    ) -> None:
        margin = DEFAULT_FLOOR_MARGIN if floor_margin is None else float(floor_margin)
        self.obstacles = obstacle_set(obstacles)
        self.kinds = self.obstacles.kinds
        self.dims = self.obstacles.dims
        self.rotations = self.obstacles.rotations
        self.checked, self.ends = checked_pairs(robot, self.obstacles, margin)
        clouds = PointClouds.of(self.obstacles)
        self.shape_table = ShapeTable(
            self.kinds, self.rotations, self.dims, self.checked, self.ends, clouds
        )

    @property
    def obstacle_count(self) -> int:
        return len(self.kinds)
