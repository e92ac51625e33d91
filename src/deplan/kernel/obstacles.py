"""The obstacles as the compiled clearances read them: one table of shapes and checked pairs.

For J obstacles and C capsules (the encoding of :mod:`deplan.kernel.shape_distance`):

=========  ================  =====================================================
array      shape             meaning
=========  ================  =====================================================
kinds      (J,) int64        shape code: SPHERE 0, BOX 1, CAPSULE 2, CYLINDER 3, PLANE 4,
                             POINTS 5 (the registry's, :mod:`.shape_distance`)
rots       (J, 3, 3) float   world from local (a plane's normal is ``rots[j][:, 2]``)
dims       (J, 3) float      the shape's dimensions (m); a sphere's radius is ``dims[j, 0]``
checked    (C, J) bool       whether the pair (capsule c, obstacle j) is checked at all
ends       (C, J) int8       what of capsule c meets obstacle j: its segment (SEGMENT 0),
                             or only its end A (END_A 1) or its end B (END_B 2)
mode       (C, J) int8       what the kernels read: 0 not checked, else ``1 + ends``
radius     (J,) float        ``dims[:, 0]``, contiguous (a sphere's radius)
plain      bool              every obstacle a sphere and every pair checked whole
clouds     PointClouds       the trees of the point clouds among them (variable size:
                             :mod:`.points_distance`), shared by :meth:`ShapeTable.columns`
=========  ================  =====================================================

The kernels take the tuple :attr:`ShapeTable.args` ``(kinds, rots, dims, mode, radius,
plain, clouds.args)``.

An unchecked pair (a link standing on the floor, :mod:`deplan.robot.floor_contact`) has
clearance ``+inf`` in every kernel; a pair checked by one end is the clearance of the
ball of the capsule's radius at that end (a floor pair whose other end rests).  The
centres are not in the table: they change with time and are passed per call.  Every
array is C-contiguous and writable, as numba wants.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from deplan.kernel.points_distance import PointClouds
from deplan.kernel.shape_distance import ALL_SHAPES, POINTS, SPHERE
from deplan.kernel.tree import writable

#: What of a capsule meets an obstacle (``ends``): its segment, or only one end.
SEGMENT, END_A, END_B = 0, 1, 2


@dataclass(frozen=True, eq=False)
class ShapeTable:
    """J obstacles' shapes and the (C, J) checked pairs (module docstring)."""

    kinds: np.ndarray
    rots: np.ndarray
    dims: np.ndarray
    checked: np.ndarray
    ends: np.ndarray | None = None
    clouds: PointClouds | None = None
    mode: np.ndarray = field(init=False)
    radius: np.ndarray = field(init=False)
    plain: bool = field(init=False)

    def __post_init__(self) -> None:
        kinds = writable(np.reshape(self.kinds, -1), np.int64)
        J = len(kinds)
        checked = writable(np.asarray(self.checked), np.bool_)
        if checked.ndim != 2 or checked.shape[1] != J:
            raise ValueError(f"checked has shape {checked.shape}; expected (C, {J})")
        object.__setattr__(self, "kinds", kinds)
        object.__setattr__(self, "rots", writable(np.reshape(self.rots, (J, 3, 3))))
        object.__setattr__(self, "dims", writable(np.reshape(self.dims, (J, 3))))
        object.__setattr__(self, "checked", checked)
        if J and not np.isin(kinds, ALL_SHAPES).all():
            raise ValueError(f"kinds = {kinds.tolist()}: expected shape codes {ALL_SHAPES}")
        clouds = PointClouds.empty(J) if self.clouds is None else self.clouds
        if len(clouds.root) != J or np.any((clouds.root >= 0) != (kinds == POINTS)):
            raise ValueError("clouds: expected a tree for each point cloud and none for the rest")
        object.__setattr__(self, "clouds", clouds)
        ends = np.zeros(checked.shape, np.int8) if self.ends is None else self.ends
        ends = writable(np.asarray(ends), np.int8)
        if ends.shape != checked.shape or not np.isin(ends, (SEGMENT, END_A, END_B)).all():
            raise ValueError(f"ends: expected {checked.shape} codes SEGMENT, END_A or END_B")
        object.__setattr__(self, "ends", ends)
        mode = np.where(checked, ends + 1, 0).astype(np.int8)
        object.__setattr__(self, "mode", np.ascontiguousarray(mode))
        object.__setattr__(self, "radius", np.ascontiguousarray(self.dims[:, 0]))
        plain = bool(np.all(kinds == SPHERE) and np.all(mode == 1))
        object.__setattr__(self, "plain", plain)

    @property
    def args(self) -> tuple:
        """What the compiled kernels take: ``(kinds, rots, dims, mode, radius, plain,
        clouds)`` (``clouds``: :attr:`PointClouds.args`)."""
        clouds = self.clouds.args
        return (self.kinds, self.rots, self.dims, self.mode, self.radius, self.plain, clouds)

    @classmethod
    def spheres(cls, radii: np.ndarray, capsules: int) -> ShapeTable:
        """Spheres of ``radii`` (m), every pair with ``capsules`` capsules checked."""
        radii = np.asarray(radii, dtype=float).reshape(-1)
        J = len(radii)
        dims = np.zeros((J, 3))
        dims[:, 0] = radii
        return cls(
            np.full(J, SPHERE, dtype=np.int64),
            np.tile(np.eye(3), (J, 1, 1)),
            dims,
            np.ones((capsules, J), dtype=bool),
        )

    def __len__(self) -> int:
        return len(self.kinds)

    @property
    def all_spheres(self) -> bool:
        return bool(np.all(self.kinds == SPHERE))

    def columns(self, index: np.ndarray) -> ShapeTable:
        """The obstacles ``index`` (int array), in that order, with their checked pairs."""
        return ShapeTable(
            self.kinds[index],
            self.rots[index],
            self.dims[index],
            self.checked[:, index],
            self.ends[:, index],
            self.clouds.select(index),
        )


def as_table(obstacles: ShapeTable | np.ndarray, capsules: int) -> ShapeTable:
    """``obstacles`` as a :class:`ShapeTable`: a table as it is (its ``checked`` must have
    ``capsules`` rows), or a 1-D array of sphere radii (m) with every pair checked."""
    if isinstance(obstacles, ShapeTable):
        if obstacles.checked.shape[0] != capsules:
            raise ValueError(
                f"the obstacle table's checked pairs have {obstacles.checked.shape[0]} rows; "
                f"expected {capsules}, one per capsule"
            )
        return obstacles
    return ShapeTable.spheres(obstacles, capsules)
