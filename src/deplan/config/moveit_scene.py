"""The obstacles of a MoveIt ``moveit_msgs/PlanningScene`` written as YAML.

Read: ``world.collision_objects[]``, each a ``moveit_msgs/CollisionObject`` of solid
primitives (``shape_msgs/SolidPrimitive``), placed by the object's ``pose`` (MoveIt 1
Noetic and later, MoveIt 2; absent: the identity) times each ``primitive_poses[k]``:

* ``box``: ``dimensions = [x, y, z]``, full edge lengths (m) -> a deplan box (``size``);
* ``sphere``: ``dimensions = [radius]`` (m) -> a sphere;
* ``cylinder``: ``dimensions = [height, radius]`` (m), the axis along local z -> a deplan
  cylinder (``length = height``, flat caps);

every one static, with its rotation.  The type may be the name or ROS's code (1 box,
2 sphere, 3 cylinder).  Refused, naming the object: cones, meshes and planes (deplan
has no such obstacle shapes: a mesh would have to be approximated, a MoveIt plane is two-
sided, deplan's a half-space), ``operation`` other than ADD (0), and a ``header.frame_id``
other than the world or the robot's base frame.  The robot's own state in the scene and
its allowed-collision matrix are not read (deplan checks the robot's self-collision from
its SRDF).  Positions are m in the scene's world frame, given as the robot's base frame;
``base_pose`` (the base's pose in the world) maps them into it when they differ.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from deplan.config.yaml_fields import Field
from deplan.world.obstacles import Obstacle

#: the fields of ``moveit_msgs/CollisionObject``
OBJECT_KEYS = {
    "header",
    "pose",
    "id",
    "type",
    "primitives",
    "primitive_poses",
    "meshes",
    "mesh_poses",
    "planes",
    "plane_poses",
    "subframe_names",
    "subframe_poses",
    "operation",
}
#: ``shape_msgs/SolidPrimitive`` type codes
PRIMITIVE_CODES = {1: "box", 2: "sphere", 3: "cylinder", 4: "cone"}
#: what each primitive's ``dimensions`` hold
DIMENSIONS = {
    "box": (3, "[x, y, z], 3 full edge lengths > 0 (m)"),
    "sphere": (1, "[radius], 1 number > 0 (m)"),
    "cylinder": (2, "[height, radius], 2 numbers > 0 (m)"),
}
#: ``CollisionObject.operation``: ADD (0) is the only one a scene file describes
ADD = 0


@dataclass(frozen=True)
class Frame:
    """A rigid transform: ``x_parent = translation + rotation @ x_child`` (m)."""

    translation: np.ndarray
    rotation: np.ndarray

    def then(self, other: Frame) -> Frame:
        """``self * other``: ``other`` given in ``self``'s frame."""
        return Frame(
            self.translation + self.rotation @ other.translation, self.rotation @ other.rotation
        )

    def inverse(self) -> Frame:
        return Frame(-self.rotation.T @ self.translation, self.rotation.T)


IDENTITY = Frame(np.zeros(3), np.eye(3))


@dataclass(frozen=True)
class SceneObstacles:
    """The obstacles of a scene, and for each the id of its collision object (its
    ``primitives[k]`` index appended when an object has several)."""

    obstacles: tuple[Obstacle, ...]
    labels: tuple[str, ...]


def read_scene(scene: Field, frames: set[str], base: Frame = IDENTITY) -> SceneObstacles:
    """The obstacles of the PlanningScene ``scene``, in the robot's base frame.

    ``frames`` are the ``header.frame_id`` values taken as the world (an empty one always
    is); ``base`` is the base's pose in the world (identity: the world is the base frame).
    Raises :class:`~deplan.errors.ScenarioError` naming the field."""
    world = scene.mapping().get("world", {}).mapping()
    to_base = base.inverse()
    obstacles, labels = [], []
    for item in world.get("collision_objects", []).items():
        item.mapping(OBJECT_KEYS)
        name = item.get("id", "").string() if item.has("id") else ""
        who = f"{item.path} (id {name!r})" if name else item.path
        _check_object(item, who, frames)
        placed = to_base.then(_pose(item.get("pose"))) if item.has("pose") else to_base
        primitives = list(item.get("primitives", []).items())
        poses = list(item.get("primitive_poses", []).items())
        if len(poses) != len(primitives):
            item.fail(
                f"{who} has {len(primitives)} primitives and {len(poses)} primitive_poses; "
                f"expected one pose per primitive"
            )
        for k, (primitive, pose) in enumerate(zip(primitives, poses)):
            obstacles.append(_obstacle(primitive, placed.then(_pose(pose)), who))
            labels.append(name if len(primitives) == 1 else f"{name}[{k}]")
    return SceneObstacles(tuple(obstacles), tuple(labels))


def _check_object(item: Field, who: str, frames: set[str]) -> None:
    """Refuse what deplan cannot model, naming the object."""
    operation = item.data.get("operation", ADD)
    if operation not in (ADD, "ADD", b"\x00"):
        item.fail(
            f"{who} operation = {operation!r}: expected ADD (0); a scene file holds the "
            f"objects to add"
        )
    frame = item.get("header", {}).mapping().get("frame_id", "").string().lstrip("/")
    if frame and frame not in frames:
        item.fail(
            f"{who} header.frame_id = {frame!r}: expected the world or the robot's base frame "
            f"({', '.join(sorted(frames))}); deplan resolves no other frames"
        )
    for key, what in (("meshes", "meshes"), ("planes", "planes")):
        if item.has(key) and item.get(key).length() > 0:
            item.fail(
                f"{who} has {what}: deplan has no {what[:-1]} obstacles (it takes boxes, "
                f"cylinders and spheres); replace it by primitives"
            )


def _pose(pose: Field) -> Frame:
    translation, rotation = pose.pose()
    return Frame(translation, rotation)


def _primitive_type(primitive: Field, who: str) -> str:
    kind = primitive.require("type").data
    name = PRIMITIVE_CODES.get(kind, kind) if isinstance(kind, int) else kind
    name = name.lower() if isinstance(name, str) else name
    if name not in DIMENSIONS:
        expected = "box (1), sphere (2) or cylinder (3)"
        if name == "cone":
            primitive.fail(f"{who} {primitive.path}.type = cone: deplan has no cone; {expected}")
        primitive.get("type").refuse(expected)
    return name


def _obstacle(primitive: Field, frame: Frame, who: str) -> Obstacle:
    """The deplan obstacle of one primitive placed at ``frame`` (in the base frame)."""
    primitive.mapping({"type", "dimensions"})
    name = _primitive_type(primitive, who)
    count, what = DIMENSIONS[name]
    field = primitive.require("dimensions")
    dims = field.numbers(count, what)
    if not np.all(dims > 0):
        field.refuse(what)
    return CONVERTERS[name](frame, dims)


def _box(frame: Frame, dims: np.ndarray) -> Obstacle:
    """A MoveIt box: full edge lengths along its frame's axes."""
    return Obstacle(frame.translation, shape="box", size=dims, rotation=frame.rotation)


def _sphere(frame: Frame, dims: np.ndarray) -> Obstacle:
    return Obstacle(frame.translation, radius=float(dims[0]))


def _cylinder(frame: Frame, dims: np.ndarray) -> Obstacle:
    """A MoveIt cylinder: ``[height, radius]``, its axis along its frame's z."""
    height, radius = (float(d) for d in dims)
    return Obstacle(
        frame.translation, radius=radius, shape="cylinder", length=height, rotation=frame.rotation
    )


#: MoveIt's primitive type -> the deplan obstacle of it (by MoveIt's names, not deplan's)
CONVERTERS = {"box": _box, "sphere": _sphere, "cylinder": _cylinder}
