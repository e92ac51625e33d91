"""A closed-loop run's reachable sets and predictions in meshcat (:mod:`~deplan.viewer.run_ticks`).

For each obstacle the sensor reads (not the floor), in the obstacle's rotation:

* ``<root>/reachable/j`` (only when the run has a speed bound): the shape grown by the
  growth since the last observation (:meth:`~deplan.shape_kinds.base.ShapeKind.grown`),
  at the observed centre, translucent in the obstacle colour;
* ``<root>/predicted/j``: the shape where the planner predicted it at each tick, as a
  wireframe (a ghost).

Each is one object, drawn once; the animation moves it (position, and the reachable set's
scale) with two keys a tick, so the page stays small.  meshcat's scene tree lists
``reachable`` and ``predicted``, each of which can be hidden there.
"""

from __future__ import annotations

import numpy as np

from deplan.shape_kinds.registry import kind_of
from deplan.viewer.meshcat_compat import Animation, meshcat, mg
from deplan.viewer.palette import RGB, Palette
from deplan.viewer.run_ticks import RunTicks
from deplan.viewer.shapes import ghost_material, obstacle_geometry, phong, placement
from deplan.world.obstacle_set import ObstacleSet

#: Opacity of a reachable set (a translucent obstacle colour).
REACH_OPACITY = 0.22
#: Opacity of its legend swatch (on the legend's white, the set's own would hardly show).
LEGEND_OPACITY = 0.5


class RunView:
    """Draws and moves a run's reachable sets and predicted obstacles under ``root``."""

    def __init__(
        self, ticks: RunTicks, obstacles: ObstacleSet, palette: Palette, root: str
    ) -> None:
        self.ticks = ticks
        self.obstacles = obstacles
        self.palette = palette
        self.root = root
        count = len(ticks.observed)
        read = [int(j) for j in np.flatnonzero(~obstacles.is_floor) if j < count]
        #: the obstacles drawn where the planner predicted them (those the sensor reads)
        self.predicted = [j for j in read if ticks.observed[j]]
        #: the obstacles drawn with their reachable sets (none without a speed bound)
        self.reachable = self.predicted if ticks.max_speed is not None else []

    def legend(self) -> list[tuple[RGB, float, str]]:
        """``(colour, opacity, text)`` of each legend entry."""
        pal, items = self.palette, []
        if self.reachable:
            speed, noise = self.ticks.max_speed, self.ticks.noise_bound
            text = f"reachable set since the last observation, at {speed:g} m/s"
            if noise > 0:
                text += f" (+ {noise * 1000:g} mm noise bound)"
            items.append((pal.obstacle, LEGEND_OPACITY, text))
        if self.predicted:
            items.append((pal.predicted, 1.0, "where the planner predicted it (wireframe)"))
        return items

    def draw(self, vis: meshcat.Visualizer, target: np.ndarray) -> None:
        """Each object once (a plane's square centred nearest ``target``, m), shown as at the
        first tick."""
        for group, drawn in (("reachable", self.reachable), ("predicted", self.predicted)):
            for j in drawn:
                geometry, local, material = self._look(j, group == "reachable", target)
                shape = vis[f"{self.root}/{group}/{j}/shape"]
                shape.set_object(geometry, material)
                if not np.array_equal(local, np.eye(4)):
                    shape.set_transform(local)  # after set_object, which resets it
        self.show(vis, float(self.ticks.t[0]))

    def _look(self, j: int, reach: bool, target: np.ndarray):
        """``(geometry, 4x4 transform, material)`` of obstacle ``j``'s reachable set (``reach``)
        or ghost."""
        obstacles = self.obstacles
        kind, dims, cloud = int(obstacles.kinds[j]), obstacles.dims[j], obstacles.cloud(j)
        offset = obstacles.rotations[j].T @ (target - obstacles.centers[j])
        if reach:
            geometry, local = kind_of(kind).reach_geometry(mg, dims, cloud, offset)
            return geometry, local, phong(self.palette.obstacle, REACH_OPACITY)
        geometry, local = obstacle_geometry(kind, dims, offset, cloud)
        return geometry, local, ghost_material(kind, self.palette.predicted, dims)

    def _reach(self, j: int, times: np.ndarray, ticks: np.ndarray):
        """Centres (m) and scales of obstacle ``j``'s reachable set at ``times`` (s) during
        ``ticks``: ``(positions (N, 3), scales (N, 3))``."""
        obstacles = self.obstacles
        kind, dims, cloud = kind_of(int(obstacles.kinds[j])), obstacles.dims[j], obstacles.cloud(j)
        grown = [kind.grown(dims, cloud, float(g)) for g in self.ticks.growth(ticks, times)]
        scales = np.array([s for s, _ in grown]).reshape(-1, 3)
        shifts = np.array([u for _, u in grown]).reshape(-1, 3)
        centres = self.ticks.observed_centers[ticks, j]
        return centres + shifts @ obstacles.rotations[j].T, scales

    def _poses(self, times: np.ndarray, ticks: np.ndarray):
        """``(j, node, positions (N, 3), scales (N, 3) or None, shown (N,))`` of every
        object at ``times`` (s) during ``ticks``."""
        out = []
        finite_obs = np.isfinite(self.ticks.t_obs[ticks])
        for j in self.reachable:
            positions, scales = self._reach(j, times, ticks)
            shown = finite_obs & np.isfinite(positions).all(axis=1) & np.isfinite(scales).all(1)
            out.append((j, f"{self.root}/reachable/{j}", positions, scales, shown))
        for j in self.predicted:
            positions = self.ticks.predicted_centers[ticks, j]
            shown = np.isfinite(positions).all(axis=1)
            out.append((j, f"{self.root}/predicted/{j}", positions, None, shown))
        return out

    def show(self, vis: meshcat.Visualizer, t: float) -> None:
        """Place every object as it is at time ``t`` (s); hide one the tick has no value for."""
        times = np.array([float(t)])
        for j, node, positions, scales, shown in self._poses(times, self.ticks.tick_of(times)):
            # its rotation, which the animation holds, even where it is hidden
            centre = positions[0] if shown[0] else self.obstacles.centers[j]
            T = placement(centre, self.obstacles.rotations[j])
            if scales is not None and shown[0]:
                T[:3, :3] = T[:3, :3] * scales[0][None, :]
            vis[node].set_transform(T)
            vis[node].set_property("visible", bool(shown[0]))

    def animate(
        self, anim: Animation, vis: meshcat.Visualizer, frames_t: np.ndarray, fps: float
    ) -> None:
        """Add every object to ``anim`` (frame k at ``frames_t[k]``, s, ``fps`` a second): keys
        at each tick's start and end (:meth:`RunTicks.keys`) of its position, of a reachable
        set's scale, and of its visibility where some tick has no value for it.  Its rotation
        is constant: :meth:`show` sets it once."""
        times, ticks = self.ticks.keys(frames_t)
        numbers = (times - float(frames_t[0])) * fps
        for _, node, positions, scales, shown in self._poses(times, ticks):
            for n, number in enumerate(numbers):
                frame = anim.at_frame(vis, float(number))[node]
                if shown[n]:  # (the rotation is held: drawn once, by show)
                    frame.set_property("position", "vector3", [float(x) for x in positions[n]])
                    if scales is not None:
                        frame.set_property("scale", "vector3", [float(x) for x in scales[n]])
                if not shown.all() and (n == 0 or shown[n] != shown[n - 1]):
                    frame.set_property("visible", "boolean", bool(shown[n]))
