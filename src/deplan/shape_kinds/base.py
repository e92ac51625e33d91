"""What every obstacle shape declares: :class:`ShapeKind`, the base of the descriptions in
this package (one module per shape, listed in :mod:`~deplan.shape_kinds.registry`).

A description says, for its shape: its ``name`` and ``code`` (the integer the compiled
kernels dispatch on, :mod:`deplan.kernel.shape_distance`), its dimension ``keys`` (the same
in a scenario table and a plan-JSON entry), how they are read (:meth:`ShapeKind.read`,
through an entry reader of :mod:`deplan.world.obstacle_codec`) and written back
(:meth:`ShapeKind.write`), checked (:meth:`ShapeKind.problem`: ``key = value: expected
...``) and packed into the ``dims`` row (:meth:`ShapeKind.dims`, m) -- plus, for a shape of
variable size, its points (:meth:`ShapeKind.points`, ``ObstacleSet.points``) -- its
bounding radius, its Coal geometry (for the validator and the Pinocchio backend; ``coal``
is imported when asked, not with this module), its viewer geometry (the viewer hands
in ``meshcat.geometry``, so this layer imports nothing of the viewer) and how that drawing
grows by a ball (:meth:`ShapeKind.grown`: the viewer's reachable sets; by default the
bounding sphere grown, an outer approximation).

Every shape is placed by a centre ``c`` (m) and a rotation ``R`` (world from local): a
point ``p`` of its local frame is ``c + R p`` in the world.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from deplan.errors import shown
from deplan.shape_kinds.orientation import rotation_problem
from deplan.shape_kinds.values import floats, positive, shown_value

if TYPE_CHECKING:
    from deplan.world.obstacles import Obstacle

#: the keys that orient a rotated shape in a scenario or plan entry (at most one)
ROTATION_KEYS = ("rotation_deg", "quaternion", "rotation")
#: every dimension attribute an :class:`~deplan.world.obstacles.Obstacle` may hold
DIMENSION_FIELDS = ("radius", "size", "length", "normal", "points")


def radius_problem(o: Obstacle, key: str = "radius") -> str | None:
    """``radius = ...: expected a finite number > 0 (m)`` unless it is one."""
    value = getattr(o, key)
    return None if positive(value) else f"{key} = {shown(value)}: expected a finite number > 0 (m)"


class ShapeKind:
    """One obstacle shape (module docstring); subclasses set the class attributes and
    override what differs from the defaults."""

    #: the shape's name in scenarios and plans (``shape = "box"``)
    name: str = ""
    #: the integer the compiled kernels dispatch on
    code: int = -1
    #: its dimension keys, read and written the same way in scenarios and plan JSON
    keys: tuple[str, ...] = ()
    #: keys a scenario may give instead of some of ``keys`` (a sphere's ``cube_edge``)
    scenario_keys: tuple[str, ...] = ()
    #: whether a rotation key orients it (else its rotation is the identity or built)
    rotated: bool = False
    #: what it needs, for ``a box needs ...``
    needs: str = ""
    #: what it takes besides centre and motion, in words
    takes: str = ""
    #: the drawn opacity (a plane is see-through)
    #: whether the shape's points table holds it (a point cloud), not its ``dims`` row alone
    variable_size: bool = False
    opacity: float = 1.0
    #: why a scenario's rotation key means nothing for it (a shape that is not rotated),
    #: after the key's name
    unrotated: str = ""

    # -- reading and writing -------------------------------------------------------------

    def read(self, entry: Any) -> dict[str, Any]:
        """Its dimension values from an entry reader (:mod:`deplan.world.obstacle_codec`),
        as :class:`~deplan.world.obstacles.Obstacle` keyword arguments."""
        if not all(entry.has(k) for k in self.keys):
            entry.refuse(f"a {self.name} needs {self.needs}")
        return {k: entry.number(k, positive=True, unit="m") for k in self.keys}

    def unpack(self, dims: np.ndarray, rotation: np.ndarray, points: np.ndarray) -> dict[str, Any]:
        """Its dimension keys (plain numbers and lists) of the ``dims`` row, the rotation
        and the points: what :meth:`read` reads back to the same values, bit for bit."""
        raise NotImplementedError

    # -- checking and packing ------------------------------------------------------------

    def problem(self, o: Obstacle) -> str | None:
        """What is wrong with the values of its keys in ``o`` (one line), or None."""
        return None

    def rotation(self, o: Obstacle) -> tuple[np.ndarray | None, str | None]:
        """Its rotation matrix (world from local) from ``o.rotation``, or a problem: a
        rotated shape takes any rotation matrix (identity by default); another only the
        identity or none."""
        given = o.rotation
        if given is None:
            return np.eye(3), None
        matrix = floats(given)
        if not self.rotated:
            if matrix is not None and np.array_equal(matrix, np.eye(3)):
                return matrix, None
            return None, (
                f"rotation = {shown_value(given)}: means nothing for a {self.name}; expected none"
            )
        matrix = np.full((0,), np.nan) if matrix is None else matrix
        problem = rotation_problem(matrix)
        if problem is not None:
            return None, f"rotation = {shown_value(given)}: {problem}"
        return matrix, None

    def dims(self, o: Obstacle) -> np.ndarray:
        """The ``dims`` row (m, 3 numbers) the kernels read."""
        return np.zeros(3)

    def points(self, o: Obstacle) -> np.ndarray:
        """Its points (local frame, m), ``(n, 3)``: none but for a point cloud."""
        return np.zeros((0, 3))

    # -- geometry --------------------------------------------------------------------------

    def bounding_radius(self, dims: np.ndarray, points: np.ndarray) -> float:
        """Radius (m) of the smallest ball about the centre that holds the shape (``inf``
        when it is unbounded); for heuristics (seeding, framing), never for checks."""
        raise NotImplementedError

    def coal_geometry(self, dims: np.ndarray) -> Any:
        """The Coal shape (local frame) of ``dims``; a shape made of parts has none."""
        raise NotImplementedError

    def coal_parts(self, dims: np.ndarray, points: np.ndarray) -> list[tuple[Any, np.ndarray]]:
        """The Coal shapes whose union is the obstacle, each with its offset (m, local
        frame): one part, :meth:`coal_geometry` at the centre, but for a point cloud."""
        return [(self.coal_geometry(dims), np.zeros(3))]

    def viewer_geometry(
        self, mg: Any, dims: np.ndarray, points: np.ndarray, plane_offset: np.ndarray | None
    ) -> tuple[Any, np.ndarray]:
        """What the viewer draws (``mg``: ``meshcat.geometry``) and where in the obstacle's
        frame: ``(geometry, 4x4 transform)``; ``plane_offset`` (m) centres an unbounded one."""
        raise NotImplementedError

    def viewer_material(self, mg: Any, color: int, dims: np.ndarray) -> Any:
        """The material it is drawn in (``color`` 0xRRGGBB), or None: the viewer's shaded one
        at :attr:`opacity`."""
        return None

    # -- grown by a ball (the viewer's reachable sets) -------------------------------------

    def reach_geometry(
        self, mg: Any, dims: np.ndarray, points: np.ndarray, plane_offset: np.ndarray | None
    ) -> tuple[Any, np.ndarray]:
        """What the viewer draws the shape grown by a ball with (a mesh, drawn shaded), before
        :meth:`grown`'s scale and shift: ``(geometry, 4x4 transform in the obstacle's
        frame)``.  By default its bounding sphere (:meth:`bounding_radius`, m)."""
        return mg.Sphere(self.bounding_radius(dims, points)), np.eye(4)

    def grown(
        self, dims: np.ndarray, points: np.ndarray, g: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(scale (3,), shift (3,) m)``, in the obstacle's frame, that turn
        :meth:`reach_geometry` into a drawing of the shape grown by ``g`` >= 0 (m: its
        Minkowski sum with a ball of radius ``g``), or of a set that holds it.  By default
        the bounding sphere grown to radius ``R + g``: an outer approximation (exact for a
        sphere)."""
        radius = self.bounding_radius(dims, points)
        return np.full(3, (radius + g) / radius), np.zeros(3)


class AxisShape(ShapeKind):
    """A shape of ``radius`` and ``length`` along its local z (the full axis length, m):
    ``dims = (r, L/2, 0)``; the capsule and the cylinder."""

    keys, rotated = ("radius", "length"), True
    needs = "'radius' (m) and 'length' (m, of its axis)"
    takes = "radius and length (and rotation_deg, quaternion or rotation)"

    def problem(self, o: Obstacle) -> str | None:
        return radius_problem(o) or radius_problem(o, "length")

    def dims(self, o: Obstacle) -> np.ndarray:
        return np.array([o.radius, o.length / 2.0, 0.0])

    def unpack(self, dims: np.ndarray, rotation: np.ndarray, points: np.ndarray) -> dict[str, Any]:
        return {"radius": float(dims[0]), "length": float(2.0 * dims[1])}

    def reach_geometry(self, mg, dims, points, plane_offset):
        """Its own drawing, scaled by :meth:`grown`."""
        return self.viewer_geometry(mg, dims, points, plane_offset)
