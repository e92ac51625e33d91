"""The obstacles of a scene in meshcat: each shape drawn in its rotation, its route, where it
is at a time, when it shows the warning colour, and its animation keys.

Each obstacle ``j`` (but the floor) is the node ``<root>/obstacles/j``, placed by
``T(c(t)) R`` (centre and world-from-local rotation), with two children drawn as its
shape (:func:`~deplan.viewer.shapes.obstacle_geometry`): ``normal`` and ``warning``, in
the obstacle and the warning colour; one of them is visible at a time.  A moving
obstacle's route is the line ``<root>/obstacle_paths/j``.  The floor (a plane flagged
``is_floor``) is not drawn here: the scene's floor grid sits at its height.
"""

from __future__ import annotations

import numpy as np

from deplan.viewer.meshcat_compat import Animation, meshcat, mg
from deplan.viewer.palette import Palette, hex_color
from deplan.viewer.shapes import bounding_radius, obstacle_geometry, obstacle_material, placement
from deplan.world.obstacle_set import ObstacleSet

#: Two times (s) closer than this in frames are the same animation key.
SAME_FRAME = 1e-9


class ObstacleView:
    """Draws and moves ``obstacles`` under the meshcat path ``root``, in ``palette``'s colours."""

    def __init__(self, obstacles: ObstacleSet, palette: Palette, root: str) -> None:
        self.obstacles = obstacles
        self.palette = palette
        self.root = root
        floors = np.flatnonzero(obstacles.is_floor)
        #: Indices of the obstacles drawn as obstacles (all but the floor).
        self.drawn = np.flatnonzero(~obstacles.is_floor)
        #: Height (m) of the floor plane, None when the obstacles hold no floor.
        self.floor_height = float(obstacles.centers[floors[0], 2]) if len(floors) else None
        self._warning = np.zeros(len(obstacles), dtype=bool)

    def route_times(self, j: int, duration: float) -> np.ndarray:
        """Times (s) where obstacle ``j``'s route may bend within ``[0, duration]``: both
        ends, and its key times in between."""
        keys = self.obstacles.key_t[j, : int(self.obstacles.key_count[j])]
        inside = keys[(keys > 0.0) & (keys < duration)]
        return np.unique(np.concatenate([[0.0], inside, [max(duration, 0.0)]]))

    def framing(self, duration: float) -> tuple[np.ndarray, np.ndarray]:
        """Balls ``(points (K, 3), radii (K,))`` (m) that hold every obstacle but the planes
        (infinite) along its route over ``[0, duration]`` (s), for the camera."""
        points, radii = [np.zeros((0, 3))], [np.zeros(0)]
        for j in self.drawn:
            obstacles = self.obstacles
            radius = bounding_radius(int(obstacles.kinds[j]), obstacles.dims[j], obstacles.cloud(j))
            if np.isfinite(radius):
                centres = self.obstacles.at(self.route_times(j, duration))[:, j]
                points.append(centres)
                radii.append(np.full(len(centres), radius))
        return np.concatenate(points), np.concatenate(radii)

    def _node(self, j: int) -> str:
        return f"{self.root}/obstacles/{j}"

    def draw(self, vis: meshcat.Visualizer, target: np.ndarray, duration: float) -> None:
        """Each obstacle (but the floor) as its shape, twice: in the normal colour, and in
        the warning colour (hidden); a plane's square is centred on the point of the
        plane nearest to ``target`` (m, the scene's centre).  Then the routes."""
        pal, obstacles = self.palette, self.obstacles
        for j in self.drawn:
            kind, dims = int(obstacles.kinds[j]), obstacles.dims[j]
            offset = obstacles.rotations[j].T @ (target - obstacles.centers[j])
            node = vis[self._node(j)]
            for name, color, visible in (
                ("normal", pal.obstacle, True),
                ("warning", pal.warning, False),
            ):
                geometry, local = obstacle_geometry(kind, dims, offset, obstacles.cloud(j))
                node[name].set_object(geometry, obstacle_material(kind, color, dims))
                if not np.array_equal(local, np.eye(4)):
                    node[name].set_transform(local)  # after set_object, which resets it
                node[name].set_property("visible", visible)
        self._warning = np.zeros(len(obstacles), dtype=bool)
        self.draw_paths(vis, duration)

    def draw_paths(self, vis: meshcat.Visualizer, duration: float) -> None:
        """A line along each moving obstacle's route from t = 0 to ``duration`` (s): straight
        for a constant velocity, through its keyframes for a keyframed one."""
        if duration <= 0:
            return
        color = hex_color(self.palette.obstacle)
        for j in self.drawn:
            route = self.obstacles.at(self.route_times(j, duration))[:, j]
            if np.linalg.norm(route - route[0], axis=1).max() > 1e-6:
                vis[f"{self.root}/obstacle_paths/{j}"].set_object(
                    mg.Line(
                        mg.PointsGeometry(route.astype(np.float32).T),
                        mg.LineBasicMaterial(color=color),
                    )
                )

    def place(self, vis: object, j: int, centre: np.ndarray) -> None:
        """Put obstacle ``j``'s node at ``centre`` (m) in its rotation (``vis``: a visualizer
        or an animation frame)."""
        vis[self._node(j)].set_transform(placement(centre, self.obstacles.rotations[j]))

    def show(self, vis: meshcat.Visualizer, t: float, close: np.ndarray) -> None:
        """Place the obstacles where they are at time ``t`` (s), each in the warning colour
        where ``close`` ``(J,)`` (never the floor)."""
        centres = self.obstacles.at(t)[0]
        for j in self.drawn:
            self.place(vis, j, centres[j])
        warn = np.asarray(close, dtype=bool) & ~self.obstacles.is_floor
        for j in np.flatnonzero(warn != self._warning):
            vis[f"{self._node(j)}/warning"].set_property("visible", bool(warn[j]))
            vis[f"{self._node(j)}/normal"].set_property("visible", not warn[j])
        self._warning = warn

    def animate(
        self,
        anim: Animation,
        vis: meshcat.Visualizer,
        frames_t: np.ndarray,
        fps: float,
        warn: np.ndarray,
    ) -> None:
        """Add the obstacles to ``anim``: at frame k (time ``frames_t[k]``, s) each where it
        is then, its colours from ``warn[k]`` ``(K, J)``; and a key at each key time of a
        keyframed obstacle that falls between frames (:meth:`turns`), at its fractional
        frame number, so that the linear interpolation between keys is its motion."""
        centres = self.obstacles.at(frames_t)
        last = len(frames_t) - 1
        for k in range(len(frames_t)):
            frame = anim.at_frame(vis, k)
            for j in self.drawn:
                self.place(frame, j, centres[k, j])
                # Boolean tracks are discrete: a key where the state changes is enough.
                if k in (0, last) or warn[k, j] != warn[k - 1, j]:
                    node = frame[self._node(j)]
                    node["warning"].set_property("visible", "boolean", bool(warn[k, j]))
                    node["normal"].set_property("visible", "boolean", not warn[k, j])
        for number, time, j in self.turns(frames_t, fps):
            self.place(anim.at_frame(vis, number), j, self.obstacles.at(time)[0, j])

    def turns(self, frames_t: np.ndarray, fps: float) -> list[tuple[float, float, int]]:
        """``(frame number, time s, obstacle)`` of each key time of a keyframed obstacle
        strictly within the frames ``frames_t`` (frame k at ``k / fps`` s from the first)
        that is not a frame (within :data:`SAME_FRAME` of one)."""
        if len(frames_t) < 2:
            return []
        start, end = float(frames_t[0]), float(frames_t[-1])
        out = []
        for j in self.drawn:
            keys = self.obstacles.key_t[j, : int(self.obstacles.key_count[j])]
            for time in np.unique(keys[(keys > start) & (keys < end)]):
                number = (float(time) - start) * fps
                if abs(number - round(number)) > SAME_FRAME:
                    out.append((number, float(time), int(j)))
        return out
