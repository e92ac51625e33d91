"""What the viewer draws for a plan, as meshcat commands sent to any meshcat visualizer.

The scene, in the plan's world frame (m):

* the robot: its URDF visual geometry (meshes or primitives) when it loads, else
  (or with ``collision=True``) its collision capsules;
* the goal as a green marker (with its tolerance ball when that is larger), and for a
  pose goal its orientation as a small triad (x red, y green, z blue);
* the obstacles, each in its own shape and rotation (:mod:`~deplan.viewer.shapes`),
  drawn twice (in the normal and in the warning colour) so that the warning colour
  can be switched on while the arm is within the safety margin of that obstacle; a
  faint line shows where each moving obstacle goes (through its keyframes);
* the floor (a plane flagged ``is_floor``) as the floor grid at its height, never in
  the warning colour: the links that stand on it touch it;
* the end-effector path as a line with a mark at each waypoint;
* for a closed-loop run (a plan file with an ``online`` block), each observed obstacle
  where the planner predicted it, as a wireframe, and with a speed bound its reachable set
  since the last observation, translucent (:mod:`~deplan.viewer.run_view`);
* an animation (meshcat's ``set_animation``, which gives play/pause/scrub in its
  panel) in which the arm and the obstacles move together at the plan's times; a
  keyframed obstacle has an animation key at each of its key times too, so that
  meshcat's linear interpolation between keys is its motion exactly.

meshcat's orbit camera always looks at the world origin, and Pinocchio's camera
helpers do not work with meshcat 0.3.2, so the scene is framed by moving the
content instead: everything (and the grid and axes) is shifted so that the
centre of the scene sits at the origin, and the camera is placed through the
``/Cameras/default/rotated/<object>`` position property.

This module holds :class:`PlanScene`; the colours are in :mod:`~deplan.viewer.palette`,
the camera and floor in :mod:`~deplan.viewer.framing`, the meshes and materials in
:mod:`~deplan.viewer.shapes`, the obstacles' nodes, routes and animation keys in
:mod:`~deplan.viewer.obstacle_view`, their clearances in
:func:`~deplan.collision.clearance.shape_clearances`, the keyframe and warning times in
:mod:`~deplan.viewer.timeline`, and the ``.dae`` files sent in
parts so that meshcat draws all their materials in :mod:`~deplan.viewer.collada`.
"""

from __future__ import annotations

import logging
import warnings

import numpy as np
import pinocchio as pin

from deplan.backends import make_backend
from deplan.backends.pinocchio_backend import capsule_geometry
from deplan.collision.clearance import shape_clearances
from deplan.robot import Robot
from deplan.viewer.collada import MeshcatVisualizer
from deplan.viewer.framing import (
    Camera,
    floor_grid,
    frame_camera,
)
from deplan.viewer.meshcat_compat import Animation, meshcat, mg
from deplan.viewer.obstacle_view import ObstacleView
from deplan.viewer.palette import PALETTE, Palette, hex_color
from deplan.viewer.run_ticks import RunTicks
from deplan.viewer.run_view import RunView
from deplan.viewer.shapes import capsule_mesh, phong, translation
from deplan.viewer.timeline import (
    ANIMATION_RATE,
    sample_path,
    warning_frames,
)
from deplan.world.obstacle_set import ObstacleSet

__all__ = ["ROOT", "URDF_DEFAULT_COLOR", "PlanScene", "visualizer"]

log = logging.getLogger(__name__)

#: meshcat path (under ``/meshcat``) of everything deplan draws.
ROOT = "deplan"
#: Pinocchio's colour for geometry whose URDF gives none.
URDF_DEFAULT_COLOR = (0.9, 0.9, 0.9, 1.0)


def visualizer(window: object) -> meshcat.Visualizer:
    """A ``meshcat.Visualizer`` that sends its commands to ``window`` (no server of its own)."""
    return meshcat.Visualizer(window=window)


def _capsule_model(robot: Robot) -> pin.GeometryModel:
    """The collision capsules of ``robot`` as a Pinocchio geometry model (to draw them)."""
    geom = pin.GeometryModel()
    for cap in robot.capsules:
        shape, placement = capsule_geometry(cap)
        obj = pin.GeometryObject(cap.name, cap.joint_id, placement, shape)
        geom.addGeometryObject(obj)
    return geom


def _visual_model(robot: Robot) -> pin.GeometryModel | None:
    """The URDF's visual geometry for ``robot.model``, or None when it has none or fails."""
    try:
        geom = pin.buildGeomFromUrdf(
            robot.model,
            str(robot.urdf_path),
            pin.GeometryType.VISUAL,
            package_dirs=[str(d) for d in robot.package_dirs],
        )
    except (ValueError, RuntimeError) as exc:
        log.warning("visual meshes of %s not loaded (%s); drawing its capsules", robot.name, exc)
        return None
    if len(geom.geometryObjects) == 0:
        return None
    return geom


#: length (m) of the axes drawn at a pose goal
GOAL_TRIAD = 0.1


class PlanScene:
    """Draws one robot, goal and obstacle set into meshcat visualizers, and animates a path.

    ``obstacles`` may hold the floor (a plane flagged ``is_floor``): it is drawn as the
    floor grid at its height.  ``margin`` (m) is the safety margin: an obstacle (other
    than the floor) is drawn in the warning colour while the arm is closer to it than
    that.  ``collision`` draws the collision capsules instead of the URDF's visual
    geometry.  ``run_ticks`` (a closed-loop run's) adds its predictions and reachable sets.
    """

    def __init__(
        self,
        robot: Robot,
        obstacles: ObstacleSet,
        goal: np.ndarray,
        goal_tolerance: float,
        margin: float,
        *,
        collision: bool = False,
        palette: Palette = PALETTE,
        goal_rotation: np.ndarray | None = None,
        run_ticks: RunTicks | None = None,
    ) -> None:
        self.robot = robot
        #: the goal's orientation (3x3, world from end effector) for a pose goal, else None
        self.goal_rotation = None if goal_rotation is None else np.asarray(goal_rotation, float)
        self.obstacles = obstacles
        self.goal = np.asarray(goal, dtype=float)
        self.goal_tolerance = float(goal_tolerance)
        self.margin = float(margin)
        self.palette = palette
        visual = None if collision else _visual_model(robot)
        self.shows_capsules = visual is None
        self.geometry = _capsule_model(robot) if visual is None else visual
        self.model = robot.model
        self.data = robot.model.createData()
        self.geometry_data = pin.GeometryData(self.geometry)
        # The backend gives the capsules' segments (and knows no obstacle): the clearances
        # to obstacles of every shape come from collision.clearance.shape_clearances.
        self.backend = make_backend("pinocchio", robot, np.zeros(0))
        #: The obstacles' nodes: each shape, its route, its warning colour, its keys.
        self.obstacle_view = ObstacleView(obstacles, palette, ROOT)
        #: Indices of the obstacles drawn as obstacles (all but the floor).
        self.drawn = self.obstacle_view.drawn
        #: Height (m) of the floor plane, None when the obstacles hold no floor.
        self.floor_height = self.obstacle_view.floor_height
        #: A closed-loop run's predictions and reachable sets, None for a plan.
        self.run_view = None if run_ticks is None else RunView(run_ticks, obstacles, palette, ROOT)
        self.camera: Camera | None = None
        self.offset = np.zeros(3)
        self._floor: np.ndarray | None = None
        self._nodes: list[str] = []
        self._scales: list[np.ndarray] = []
        #: Whether some robot geometry is drawn in the palette's robot colour.
        self.robot_colored = self.shows_capsules

    # -- geometry -------------------------------------------------------------------------

    def _robot_placements(self, q: np.ndarray) -> list[np.ndarray]:
        """World placement (4x4, no mesh scale) of each geometry object at ``q``."""
        pin.forwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        pin.updateGeometryPlacements(self.model, self.data, self.geometry, self.geometry_data)
        return [m.homogeneous.copy() for m in self.geometry_data.oMg]

    def _capsule_balls(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Capsule end points ``(K, 3)`` over configurations ``Q`` and their radii ``(K,)``."""
        A, B = self.backend.segments(np.asarray(Q, dtype=float)[:, None, :])
        radii = np.array([c.radius for c in self.robot.capsules])
        points = np.concatenate([A.reshape(-1, 3), B.reshape(-1, 3)])
        return points, np.tile(radii, 2 * A.shape[0])

    def obstacle_clearance(self, Q: np.ndarray, times: np.ndarray) -> np.ndarray:
        """Signed distance (m) from the arm at ``Q[s]`` to each obstacle at ``times[s]``: (S, J)
        (the floor's column included; it never warns)."""
        return shape_clearances(self.backend, Q, times, self.obstacles)

    def frame(self, Q: np.ndarray, duration: float, ee: np.ndarray | None = None) -> Camera:
        """Choose the camera (and the scene shift) to show the arm over ``Q`` and the rest."""
        points, radii = self._capsule_balls(Q)
        parts = [(points, radii), (self.goal[None], np.array([max(self.goal_tolerance, 0.02)]))]
        parts.append(self.obstacle_view.framing(duration))  # a plane is infinite: not framed
        if ee is not None and len(ee):
            parts.append((np.asarray(ee, dtype=float), np.zeros(len(ee))))
        points = np.concatenate([p for p, _ in parts])
        radii = np.concatenate([r for _, r in parts])
        self.camera = frame_camera(points, radii)
        self.offset = -self.camera.target
        self._floor = floor_grid(points, radii, height=self.floor_height or 0.0)
        return self.camera

    # -- drawing --------------------------------------------------------------------------

    def draw(self, vis: meshcat.Visualizer, q: np.ndarray, duration: float = 0.0) -> None:
        """Send the whole static scene: robot at ``q``, obstacles at t = 0, goal, camera.

        ``duration`` (s) is how long the obstacles will be shown moving (their lines).
        The camera is framed on the first call only, so a live view does not jump.
        """
        if self.camera is None:
            self.frame(np.asarray(q, dtype=float)[None], duration)
        assert self.camera is not None
        pal = self.palette
        vis["/Background"].set_property("top_color", list(pal.background_top))
        vis["/Background"].set_property("bottom_color", list(pal.background_bottom))
        shift = translation(self.offset)
        # meshcat's 20 m grid is replaced by a floor sized to the scene, 10 cm squares.
        vis["/Grid"].set_property("visible", False)
        vis["/Axes"].set_transform(shift)
        vis[ROOT].set_transform(shift)
        if self._floor is not None:
            vis[f"{ROOT}/floor"].set_object(
                mg.LineSegments(
                    mg.PointsGeometry(self._floor.T.astype(np.float32)),
                    mg.LineBasicMaterial(color=hex_color(pal.floor)),
                )
            )
        relative = self.camera.position - self.camera.target
        # The camera's parent is rotated from three.js's y-up to z-up: (x, y, z) -> (x, z, -y).
        camera = vis["/Cameras/default/rotated/<object>"]
        camera.set_property("fov", float(self.camera.fov_deg))
        camera.set_property(
            "position", [float(relative[0]), float(relative[2]), float(-relative[1])]
        )
        self._draw_robot(vis)
        self._draw_goal(vis)
        self.obstacle_view.draw(vis, self.camera.target, duration)
        if self.run_view is not None:
            self.run_view.draw(vis, self.camera.target)
        self.show(vis, q, 0.0)

    def _draw_robot(self, vis: meshcat.Visualizer) -> None:
        geom = self.geometry
        self._scales = [np.asarray(o.meshScale, dtype=float) for o in geom.geometryObjects]
        if self.shows_capsules:
            material = phong(self.palette.robot)
            self._nodes = []
            for obj in geom.geometryObjects:
                node = f"{ROOT}/robot/capsules/{obj.name}"
                shape = obj.geometry
                vis[node].set_object(
                    capsule_mesh(2.0 * getattr(shape, "halfLength", 0.0), shape.radius), material
                )
                self._nodes.append(node)
            return
        for obj in geom.geometryObjects:
            own_colors = obj.meshPath.lower().endswith(".dae") and not obj.overrideMaterial
            if not own_colors and tuple(float(c) for c in obj.meshColor) == URDF_DEFAULT_COLOR:
                obj.meshColor = np.array([*self.palette.robot, 1.0])
                self.robot_colored = True
        viz = MeshcatVisualizer(self.model, None, geom)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            viz.initViewer(viewer=vis)
            viz.loadViewerModel(rootNodeName=f"{ROOT}/robot")
        for warning in caught:
            if "get_image" not in str(warning.message):
                log.warning("robot geometry: %s", warning.message)
        self._nodes = [
            viz.getViewerNodeName(o, pin.GeometryType.VISUAL) for o in geom.geometryObjects
        ]

    def _draw_goal(self, vis: meshcat.Visualizer) -> None:
        pal = self.palette
        node = vis[f"{ROOT}/goal"]
        node["marker"].set_object(mg.Sphere(0.02), phong(pal.goal))
        if self.goal_tolerance > 0.02:
            node["tolerance"].set_object(mg.Sphere(self.goal_tolerance), phong(pal.goal, 0.3))
        placement = translation(self.goal)
        if self.goal_rotation is not None:  # a pose goal: its axes, x red, y green, z blue
            node["orientation"].set_object(mg.triad(GOAL_TRIAD))
            placement[:3, :3] = self.goal_rotation
        node.set_transform(placement)

    def draw_obstacle_paths(self, vis: meshcat.Visualizer, duration: float) -> None:
        """A line along each moving obstacle's route from t = 0 to ``duration`` (s): straight
        for a constant velocity, through its keyframes for a keyframed one."""
        self.obstacle_view.draw_paths(vis, duration)

    def draw_plan(
        self,
        vis: meshcat.Visualizer,
        t: np.ndarray,
        q: np.ndarray,
        ee: np.ndarray,
        *,
        play: bool = True,
        static: bool = True,
    ) -> None:
        """A whole plan: the scene at the start (unless ``static`` is False: already drawn),
        the end-effector path, the obstacles' routes and the animation (playing if ``play``)."""
        duration = float(t[-1] - t[0]) if len(t) else 0.0
        if static:
            if self.camera is None:
                self.frame(q, duration, ee)
            self.draw(vis, q[0], duration)
        else:
            self.draw_obstacle_paths(vis, duration)
            self.show(vis, q[0], 0.0)
        self.draw_path(vis, ee)
        vis.set_animation(self.animation(vis, t, q), play=play, repetitions=1)

    def draw_path(self, vis: meshcat.Visualizer, ee: np.ndarray) -> None:
        """The end-effector path ``ee`` (M, 3) (m): a line and a mark at each waypoint."""
        ee = np.asarray(ee, dtype=np.float32).reshape(-1, 3)
        if len(ee) == 0:
            return
        pal = self.palette
        node = vis[f"{ROOT}/ee_path"]
        if len(ee) >= 2:
            node["line"].set_object(
                mg.Line(mg.PointsGeometry(ee.T), mg.LineBasicMaterial(color=hex_color(pal.path)))
            )
        colors = np.tile(np.array(pal.path, dtype=np.float32)[:, None], (1, len(ee)))
        node["waypoints"].set_object(
            mg.Points(mg.PointsGeometry(ee.T, color=colors), mg.PointsMaterial(size=0.022))
        )

    def show(self, vis: meshcat.Visualizer, q: np.ndarray, t: float) -> None:
        """Place the arm at ``q`` (rad) and the obstacles where they are at time ``t`` (s)."""
        for node, scale, T in zip(self._nodes, self._scales, self._robot_placements(q)):
            vis[node].set_transform(T @ np.diag([*scale, 1.0]))
        if len(self.obstacles) == 0:
            return
        clearance = self.obstacle_clearance(np.asarray(q, dtype=float)[None], np.array([t]))[0]
        self.obstacle_view.show(vis, t, clearance < self.margin)

    # -- animation ------------------------------------------------------------------------

    def animation(self, vis: meshcat.Visualizer, t: np.ndarray, q: np.ndarray) -> Animation:
        """Keyframes of the arm and the obstacles moving along ``q`` at times ``t``: the
        executed motion's samples (:meth:`PlanSource.motion`, 125 Hz by default), or an
        older plan's waypoints.

        The joints move linearly between the rows given; animation frames come at least
        :data:`ANIMATION_RATE` times a second and a whole number of times per row
        interval, evenly spaced, so the animation plays in real time (and hits every
        row when they are evenly spaced, as waypoints are).

        The obstacles are placed at every frame where they are then
        (:meth:`ObstacleSet.at`).  meshcat (three.js) interpolates linearly between an
        object's animation keys, which is exact for a constant velocity; a keyframed
        obstacle turns at its key times, so each key time within the motion that is not
        a frame gets an animation key of its own, at its fractional frame (three.js's
        keys may fall at any time): between two consecutive animation keys every
        obstacle then moves in a straight line at constant speed, and the linear
        interpolation is its motion exactly.

        An obstacle shows its warning colour over each frame interval in which the arm
        comes within the margin of it (checked :data:`WARNING_SUBSAMPLES` times a frame).
        """
        t = np.asarray(t, dtype=float)
        q = np.asarray(q, dtype=float)
        frames_t, frames_q = sample_path(t, q, ANIMATION_RATE)
        steps = max(len(t) - 1, 1)
        per_step = (len(frames_t) - 1) // steps if len(t) > 1 else 1
        span = float(t[-1] - t[0]) if len(t) > 1 else 0.0
        fps = (len(frames_t) - 1) / span if span > 0 else float(per_step)
        anim = Animation(default_framerate=fps)
        for k, qk in enumerate(frames_q):
            frame = anim.at_frame(vis, k)
            for node, T in zip(self._nodes, self._robot_placements(qk)):
                frame[node].set_transform(T)
        warn = warning_frames(self.obstacle_clearance, self.margin, frames_t, frames_q, t, q)
        self.obstacle_view.animate(anim, vis, frames_t, fps, warn & ~self.obstacles.is_floor)
        if self.run_view is not None:
            self.run_view.animate(anim, vis, frames_t, fps)
        return anim
