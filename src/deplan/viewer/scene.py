"""What the viewer draws for a plan, as meshcat commands sent to any meshcat visualizer.

The scene, in the plan's world frame (m):

* the robot: its URDF visual geometry (meshes or primitives) when it loads, else
  (or with ``collision=True``) its collision capsules;
* the goal as a green marker (with its tolerance ball when that is larger);
* the obstacles, each drawn twice (a normal and a warning sphere) so that the
  warning colour can be switched on while the arm is within the safety margin
  of that obstacle; a faint line shows where each moving obstacle goes;
* the end-effector path as a line with a mark at each waypoint;
* an animation (meshcat's ``set_animation``, which gives play/pause/scrub in its
  panel) in which the arm and the obstacles move together at the plan's times.

meshcat's orbit camera always looks at the world origin, and Pinocchio's camera
helpers do not work with meshcat 0.3.2, so the scene is framed by moving the
content instead: everything (and the grid and axes) is shifted so that the
centre of the scene sits at the origin, and the camera is placed through the
``/Cameras/default/rotated/<object>`` position property.
"""

from __future__ import annotations

import logging
import math
import warnings
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from deplan.backends.pinocchio_backend import PinocchioBackend, capsule_geometry
from deplan.robot import Robot
from deplan.world.obstacles import ObstacleSet

with warnings.catch_warnings():
    # meshcat 0.3.2 imports zmq.eventloop.ioloop, deprecated since pyzmq 17: not ours to fix.
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat
    import meshcat.geometry as mg
    from meshcat.animation import Animation
    from pinocchio.visualize import MeshcatVisualizer

log = logging.getLogger(__name__)

RGB = tuple[float, float, float]

#: meshcat path (under ``/meshcat``) of everything deplan draws.
ROOT = "deplan"
#: Vertical field of view of the camera (deg); meshcat's default 75 deg distorts the edges.
CAMERA_FOV_DEG = 45.0
#: Viewing direction of the initial camera: elevation above the horizon (deg).
CAMERA_ELEVATION_DEG = 22.0
#: Keyframes per second of the animation (at least; a whole number per plan step).
ANIMATION_RATE = 30.0
#: Clearance samples per animation frame, to catch short approaches between frames.
WARNING_SUBSAMPLES = 4
#: Pinocchio's colour for geometry whose URDF gives none.
URDF_DEFAULT_COLOR = (0.9, 0.9, 0.9, 1.0)


@dataclass(frozen=True)
class Palette:
    """Colours of the scene (RGB in [0, 1])."""

    robot: RGB = (0.30, 0.42, 0.62)
    obstacle: RGB = (0.96, 0.58, 0.10)
    warning: RGB = (0.86, 0.06, 0.06)
    goal: RGB = (0.10, 0.72, 0.25)
    path: RGB = (0.55, 0.12, 0.70)
    floor: RGB = (0.62, 0.64, 0.68)
    background_top: RGB = (0.99, 0.99, 0.99)
    background_bottom: RGB = (0.76, 0.79, 0.84)


PALETTE = Palette()


def visualizer(window: object) -> meshcat.Visualizer:
    """A ``meshcat.Visualizer`` that sends its commands to ``window`` (no server of its own)."""
    return meshcat.Visualizer(window=window)


def hex_color(rgb: RGB) -> int:
    """``0xRRGGBB`` of an RGB triple in [0, 1]."""
    r, g, b = (max(0, min(255, round(255 * c))) for c in rgb)
    return (r << 16) | (g << 8) | b


@dataclass(frozen=True)
class Camera:
    """The initial camera, in the plan's world frame (m): looks from ``position`` at ``target``."""

    position: np.ndarray
    target: np.ndarray
    fov_deg: float = CAMERA_FOV_DEG
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)


def frame_camera(points: np.ndarray, radii: np.ndarray) -> Camera:
    """A camera that sees every ball (``points`` (N, 3), ``radii`` (N,), m) whole.

    It looks at the centre of their bounding box, horizontally across the
    scene's widest horizontal spread (so a reach from left to right is seen
    side-on), from :data:`CAMERA_ELEVATION_DEG` above, far enough that the
    bounding sphere fits the vertical field of view.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    lo = (points - radii[:, None]).min(axis=0)
    hi = (points + radii[:, None]).max(axis=0)
    centre = 0.5 * (lo + hi)
    radius = float(np.max(np.linalg.norm(points - centre, axis=1) + radii))
    radius = max(radius, 0.1)
    xy = points[:, :2] - centre[:2]
    spread = xy.T @ xy
    if np.allclose(spread, 0.0):
        side = np.array([1.0, -1.0]) / math.sqrt(2.0)
    else:
        _, vectors = np.linalg.eigh(spread)
        major = vectors[:, -1]
        side = np.array([major[1], -major[0]])  # horizontal, across the widest spread
        # Look from the side of the world origin (the robot's base), so the arm reaches
        # across the picture rather than away from the viewer; ties towards -y.
        if side @ (-centre[:2]) < -1e-9 or (abs(side @ centre[:2]) <= 1e-9 and side[1] > 0):
            side = -side
    elevation = math.radians(CAMERA_ELEVATION_DEG)
    direction = np.array(
        [side[0] * math.cos(elevation), side[1] * math.cos(elevation), math.sin(elevation)]
    )
    distance = 1.0 * radius / math.sin(math.radians(CAMERA_FOV_DEG) / 2.0)
    return Camera(position=centre + distance * direction, target=centre)


def capsule_mesh(length: float, radius: float, segments: int = 24) -> mg.TriangularMeshGeometry:
    """A capsule along z, centred on the origin: a cylinder of ``length`` capped by half
    spheres of ``radius`` (m), as triangles (``segments`` around, ``segments / 4`` per cap)."""
    rings = max(2, segments // 4)
    # Latitudes from the bottom pole to the top one; the equator is doubled for the cylinder.
    lat = np.concatenate(
        [
            np.linspace(-np.pi / 2, 0.0, rings + 1),
            np.linspace(0.0, np.pi / 2, rings + 1),
        ]
    )
    shift = np.concatenate([np.full(rings + 1, -length / 2), np.full(rings + 1, length / 2)])
    lon = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring_r = radius * np.cos(lat)[:, None]
    z = np.repeat((radius * np.sin(lat) + shift)[:, None], segments, axis=1)
    vertices = np.stack(
        [ring_r * np.cos(lon)[None, :], ring_r * np.sin(lon)[None, :], z], axis=-1
    ).reshape(-1, 3)
    faces = []
    n = segments
    for i in range(len(lat) - 1):
        for j in range(n):
            a, b = i * n + j, i * n + (j + 1) % n
            c, d = a + n, b + n
            faces += [(a, b, d), (a, d, c)]
    return mg.TriangularMeshGeometry(vertices.astype(np.float32), np.array(faces, dtype=np.uint32))


def floor_grid(points: np.ndarray, radii: np.ndarray, spacing: float = 0.1) -> np.ndarray:
    """Segment ends ``(2 L, 3)`` of a square grid on z = 0 under the balls and the origin (m).

    The grid covers their horizontal extent plus one square, in ``spacing`` squares
    (made coarser, by factors of 5, while it would need more than 60 lines a side).
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    lo = np.minimum((points[:, :2] - radii[:, None]).min(axis=0), 0.0)
    hi = np.maximum((points[:, :2] + radii[:, None]).max(axis=0), 0.0)
    while (hi - lo).max() / spacing > 60:
        spacing *= 5
    lo = (np.floor(lo / spacing) - 1) * spacing
    hi = (np.ceil(hi / spacing) + 1) * spacing
    xs = np.arange(round((hi[0] - lo[0]) / spacing) + 1) * spacing + lo[0]
    ys = np.arange(round((hi[1] - lo[1]) / spacing) + 1) * spacing + lo[1]
    ends = [((x, lo[1], 0.0), (x, hi[1], 0.0)) for x in xs]
    ends += [((lo[0], y, 0.0), (hi[0], y, 0.0)) for y in ys]
    return np.array(ends, dtype=float).reshape(-1, 3)


def _translation(offset: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = offset
    return T


def _phong(rgb: RGB, opacity: float = 1.0) -> mg.MeshPhongMaterial:
    return mg.MeshPhongMaterial(color=hex_color(rgb), opacity=opacity, transparent=opacity < 1.0)


def _capsule_model(robot: Robot) -> pin.GeometryModel:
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


class PlanScene:
    """Draws one robot, goal and obstacle set into meshcat visualizers, and animates a path.

    ``margin`` (m) is the safety margin: an obstacle is drawn in the warning colour
    while the arm is closer to it than that.  ``collision`` draws the collision
    capsules instead of the URDF's visual geometry.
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
    ) -> None:
        self.robot = robot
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
        self.backend = PinocchioBackend(robot, obstacles.radii)
        self.camera: Camera | None = None
        self.offset = np.zeros(3)
        self._floor: np.ndarray | None = None
        self._nodes: list[str] = []
        self._scales: list[np.ndarray] = []
        #: Whether some robot geometry is drawn in the palette's robot colour.
        self.robot_colored = self.shows_capsules
        self._warning: np.ndarray = np.zeros(len(obstacles), dtype=bool)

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
        """Signed distance (m) from the arm at ``Q[s]`` to each obstacle at ``times[s]``: (S, J)."""
        if len(self.obstacles) == 0 or len(self.robot.capsules) == 0:
            return np.full((len(Q), len(self.obstacles)), np.inf)
        Q = np.asarray(Q, dtype=float)
        pairs = self.backend.clearances(Q[:, None, :], self.obstacles.at(times))
        return pairs[:, 0].min(axis=1)

    def frame(self, Q: np.ndarray, duration: float, ee: np.ndarray | None = None) -> Camera:
        """Choose the camera (and the scene shift) to show the arm over ``Q`` and the rest."""
        points, radii = self._capsule_balls(Q)
        parts = [(points, radii), (self.goal[None], np.array([max(self.goal_tolerance, 0.02)]))]
        if len(self.obstacles):
            for t in (0.0, duration):
                parts.append((self.obstacles.at(t)[0], self.obstacles.radii))
        if ee is not None and len(ee):
            parts.append((np.asarray(ee, dtype=float), np.zeros(len(ee))))
        points = np.concatenate([p for p, _ in parts])
        radii = np.concatenate([r for _, r in parts])
        self.camera = frame_camera(points, radii)
        self.offset = -self.camera.target
        self._floor = floor_grid(points, radii)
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
        shift = _translation(self.offset)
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
        self._draw_obstacles(vis, duration)
        self.show(vis, q, 0.0)

    def _draw_robot(self, vis: meshcat.Visualizer) -> None:
        geom = self.geometry
        self._scales = [np.asarray(o.meshScale, dtype=float) for o in geom.geometryObjects]
        if self.shows_capsules:
            material = _phong(self.palette.robot)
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
        node["marker"].set_object(mg.Sphere(0.02), _phong(pal.goal))
        if self.goal_tolerance > 0.02:
            node["tolerance"].set_object(mg.Sphere(self.goal_tolerance), _phong(pal.goal, 0.3))
        node.set_transform(_translation(self.goal))

    def _draw_obstacles(self, vis: meshcat.Visualizer, duration: float) -> None:
        pal = self.palette
        obstacles = self.obstacles
        for j in range(len(obstacles)):
            node = vis[f"{ROOT}/obstacles/{j}"]
            radius = float(obstacles.radii[j])
            node["normal"].set_object(mg.Sphere(radius), _phong(pal.obstacle))
            # A hair larger, so that it covers the normal sphere when both show.
            node["warning"].set_object(mg.Sphere(radius * 1.002), _phong(pal.warning))
            node["warning"].set_property("visible", False)
        self._warning = np.zeros(len(obstacles), dtype=bool)
        self.draw_obstacle_paths(vis, duration)

    def draw_obstacle_paths(self, vis: meshcat.Visualizer, duration: float) -> None:
        """A line along each moving obstacle's route from t = 0 to ``duration`` (s)."""
        if duration <= 0:
            return
        color = hex_color(self.palette.obstacle)
        for j, (start, end) in enumerate(
            zip(self.obstacles.at(0.0)[0], self.obstacles.at(duration)[0])
        ):
            if np.linalg.norm(end - start) > 1e-6:
                line = np.array([start, end], dtype=np.float32).T
                vis[f"{ROOT}/obstacle_paths/{j}"].set_object(
                    mg.Line(mg.PointsGeometry(line), mg.LineBasicMaterial(color=color))
                )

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
        centres = self.obstacles.at(t)[0]
        for j, centre in enumerate(centres):
            vis[f"{ROOT}/obstacles/{j}"].set_transform(_translation(centre))
        warn = self.obstacle_clearance(np.asarray(q, dtype=float)[None], np.array([t]))[0]
        warn = warn < self.margin
        for j in np.flatnonzero(warn != self._warning):
            vis[f"{ROOT}/obstacles/{j}/warning"].set_property("visible", bool(warn[j]))
        self._warning = warn

    # -- animation ------------------------------------------------------------------------

    def animation(self, vis: meshcat.Visualizer, t: np.ndarray, q: np.ndarray) -> Animation:
        """Keyframes of the arm and the obstacles moving along waypoints ``q`` at times ``t``.

        The joints move linearly between waypoints, as the planner and its collision
        check assume; keyframes come at least :data:`ANIMATION_RATE` times a second and
        a whole number of times per step, so the animation plays in real time and hits
        every waypoint.  The obstacles' keyframes are their true positions (they move
        in straight lines, so meshcat's interpolation is exact between keyframes).
        An obstacle shows its warning colour over each frame interval in which the arm
        comes within the margin of it (checked :data:`WARNING_SUBSAMPLES` times a frame).
        """
        t = np.asarray(t, dtype=float)
        q = np.asarray(q, dtype=float)
        frames_t, frames_q = sample_path(t, q, ANIMATION_RATE)
        steps = max(len(t) - 1, 1)
        per_step = (len(frames_t) - 1) // steps if len(t) > 1 else 1
        dt = float(t[1] - t[0]) if len(t) > 1 else 1.0
        fps = per_step / dt
        anim = Animation(default_framerate=fps)
        centres = self.obstacles.at(frames_t)
        warn = self._warnings(frames_t, frames_q, t, q)
        last = len(frames_t) - 1
        for k, qk in enumerate(frames_q):
            frame = anim.at_frame(vis, k)
            for node, T in zip(self._nodes, self._robot_placements(qk)):
                frame[node].set_transform(T)
            for j in range(len(self.obstacles)):
                frame[f"{ROOT}/obstacles/{j}"].set_transform(_translation(centres[k, j]))
                # Boolean tracks are discrete: a key where the state changes is enough.
                if k in (0, last) or warn[k, j] != warn[k - 1, j]:
                    frame[f"{ROOT}/obstacles/{j}/warning"].set_property(
                        "visible", "boolean", bool(warn[k, j])
                    )
        return anim

    def _warnings(
        self, frames_t: np.ndarray, frames_q: np.ndarray, t: np.ndarray, q: np.ndarray
    ) -> np.ndarray:
        """``(K, J)``: whether obstacle j is within the margin during frame interval k."""
        K = len(frames_t)
        if K == 1:
            return self.obstacle_clearance(frames_q, frames_t) < self.margin
        steps = np.arange(WARNING_SUBSAMPLES) / WARNING_SUBSAMPLES
        fine_t = (frames_t[:-1, None] + np.diff(frames_t)[:, None] * steps).reshape(-1)
        fine_t = np.append(fine_t, frames_t[-1])
        fine_q = interpolate_path(t, q, fine_t)
        close = self.obstacle_clearance(fine_q, fine_t) < self.margin
        warn = np.zeros((K, close.shape[1]), dtype=bool)
        warn[:-1] = close[:-1].reshape(K - 1, WARNING_SUBSAMPLES, -1).any(axis=1)
        warn[-1] = close[-1]
        return warn


def sample_path(t: np.ndarray, q: np.ndarray, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and configurations (rad) of keyframes along waypoints ``q`` at times ``t``.

    Each step gets the same whole number of keyframes, at least ``rate`` per second,
    so every waypoint is a keyframe.
    """
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    if len(t) < 2:
        return t.copy(), q.copy()
    dt = float(np.max(np.diff(t)))
    per_step = max(1, math.ceil(dt * rate - 1e-9))
    steps = len(t) - 1
    frames_t = t[0] + np.arange(steps * per_step + 1) * (t[-1] - t[0]) / (steps * per_step)
    frames_t[::per_step] = t  # waypoints exactly
    return frames_t, interpolate_path(t, q, frames_t)


def interpolate_path(t: np.ndarray, q: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Configurations (rad) at ``times`` (s), joints moving linearly between waypoints."""
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    times = np.clip(np.asarray(times, dtype=float), t[0], t[-1])
    if len(t) < 2:
        return np.repeat(q[:1], len(times), axis=0)
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 2)
    w = ((times - t[i]) / (t[i + 1] - t[i]))[:, None]
    return q[i] + w * (q[i + 1] - q[i])
