"""A link's collision geometry as one closed surface: triangles and balls in the link frame.

The tight collision model (:mod:`deplan.robot.tight_fit`) covers a link's *surface*
piece by piece, and the measures of a fit (:mod:`deplan.robot.fit_quality`) read the
same surface.  Every shape becomes closed triangles (m, in the link's frame) or balls:

* a mesh: its own triangles (a BVH model's ``tri_indices`` on its ``vertices``);
* a box: its 12 triangles;
* a cylinder: the prism on the 64-gons circumscribing its rims (so the prism contains
  the cylinder), its side as 128 triangles and its caps as 2 x 62;
* a sphere or a capsule: balls (a capsule is the convex hull of its two end balls, so
  a capsule containing both end balls contains it).

Each closed triangle surface bounds a solid; the solid of the link is their union, with
the balls' (and the capsules') solids.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from deplan.robot.capsule_fit import RIM_SIDES

#: the 12 triangles of a box, as indices into its corners ``(±1, ±1, ±1)`` in binary order
#: (corner ``4 x + 2 y + z`` with 1 for +)
_BOX_TRIANGLES = np.array(
    [
        [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5],  # x = -1, x = +1
        [0, 4, 5], [0, 5, 1], [2, 3, 7], [2, 7, 6],  # y = -1, y = +1
        [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],  # z = -1, z = +1
    ]
)  # fmt: skip


@dataclass(frozen=True, eq=False)
class LinkSurface:
    """Triangles ``(T, 3, 3)`` and balls (centres ``(B, 3)``, radii ``(B,)``), m, link frame."""

    triangles: np.ndarray
    ball_centres: np.ndarray
    ball_radii: np.ndarray

    @property
    def vertices(self) -> np.ndarray:
        """Every triangle corner, ``(3 T, 3)`` (with repeats)."""
        return self.triangles.reshape(-1, 3)

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """Balls ``(centres, radii)`` whose union's convex hull contains the link: the
        triangle corners (radius 0) and the balls."""
        centres = np.vstack([self.vertices, self.ball_centres])
        radii = np.concatenate([np.zeros(len(self.vertices)), self.ball_radii])
        return centres, radii


def _box(shape: coal.Box) -> np.ndarray:
    signs = np.array([[(k >> 2) & 1, (k >> 1) & 1, k & 1] for k in range(8)]) * 2 - 1
    corners = signs * np.asarray(shape.halfSide)
    return corners[_BOX_TRIANGLES]


def _cylinder(shape: coal.Cylinder) -> np.ndarray:
    angle = 2 * np.pi * np.arange(RIM_SIDES) / RIM_SIDES
    rim = shape.radius / math.cos(math.pi / RIM_SIDES)
    ring = np.stack([rim * np.cos(angle), rim * np.sin(angle)], axis=1)
    top = np.hstack([ring, np.full((RIM_SIDES, 1), shape.halfLength)])
    bottom = np.hstack([ring, np.full((RIM_SIDES, 1), -shape.halfLength)])
    nxt = np.roll(np.arange(RIM_SIDES), -1)
    idx = np.arange(RIM_SIDES)
    side = np.concatenate(
        [
            np.stack([bottom[idx], bottom[nxt], top[nxt]], axis=1),
            np.stack([bottom[idx], top[nxt], top[idx]], axis=1),
        ]
    )
    fan = np.arange(1, RIM_SIDES - 1)
    caps = np.concatenate(
        [
            np.stack([top[np.zeros_like(fan)], top[fan], top[fan + 1]], axis=1),
            np.stack([bottom[np.zeros_like(fan)], bottom[fan + 1], bottom[fan]], axis=1),
        ]
    )
    return np.concatenate([side, caps])


def shape_surface(shape: coal.CollisionGeometry) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(triangles (T, 3, 3), ball centres (B, 3), ball radii (B,))`` of ``shape`` in its
    own frame; ValueError for a geometry this cannot describe."""
    none3, none = np.zeros((0, 3, 3)), np.zeros((0, 3))
    if isinstance(shape, coal.Sphere):
        return none3, np.zeros((1, 3)), np.array([shape.radius])
    if isinstance(shape, coal.Capsule):
        half = shape.halfLength
        ends = np.array([[0.0, 0.0, -half], [0.0, 0.0, half]])
        return none3, ends, np.full(2, shape.radius)
    if isinstance(shape, coal.Box):
        return _box(shape), none, np.zeros(0)
    if isinstance(shape, coal.Cylinder):
        return _cylinder(shape), none, np.zeros(0)
    if hasattr(shape, "tri_indices") and shape.num_tris > 0:
        vertices = np.asarray(shape.vertices(), dtype=float)
        tris = np.array(
            [[t[0], t[1], t[2]] for t in map(shape.tri_indices, range(shape.num_tris))],
            dtype=np.int64,
        )
        return vertices[tris], none, np.zeros(0)
    raise ValueError(f"cannot describe the surface of {type(shape).__name__} geometry")


def geometry_by_link(model: pin.Model, geom: pin.GeometryModel) -> dict[str, list]:
    """``{link: [(shape, shape-to-link placement), ...]}`` of a Pinocchio geometry model."""
    out: dict[str, list] = {}
    for obj in geom.geometryObjects:
        frame = model.frames[obj.parentFrame]
        to_link = frame.placement.inverse() * obj.placement  # shape frame -> link frame
        out.setdefault(frame.name, []).append((obj.geometry, to_link))
    return out


def urdf_surfaces(urdf: Path, package_dirs: Sequence[Path] = ()) -> dict[str, LinkSurface]:
    """``{link: surface}`` of a URDF's collision geometry (links without any left out)."""
    model = pin.buildModelFromUrdf(str(urdf))
    geom = pin.buildGeomFromUrdf(
        model, str(urdf), pin.GeometryType.COLLISION, package_dirs=[str(d) for d in package_dirs]
    )
    return {link: link_surface(shapes) for link, shapes in geometry_by_link(model, geom).items()}


def link_surface(shapes: list[tuple[coal.CollisionGeometry, pin.SE3]]) -> LinkSurface:
    """The surface of a link's ``shapes`` (each with its shape-to-link placement)."""
    tris, centres, radii = [], [], []
    for shape, to_link in shapes:
        t, c, r = shape_surface(shape)
        rot, trans = np.asarray(to_link.rotation), np.asarray(to_link.translation)
        tris.append(t @ rot.T + trans)
        centres.append(c @ rot.T + trans)
        radii.append(r)
    return LinkSurface(
        np.concatenate(tris).reshape(-1, 3, 3), np.vstack(centres), np.concatenate(radii)
    )
