"""The tight collision model: a few capsules per link whose union covers the link.

Method, per link (its surface from :mod:`deplan.robot.link_surface`):

1. The link is cut into convex *prism cells*: half-spaces whose normals are all
   perpendicular to one direction ``d`` (tried: the principal axes of the link's vertices
   and the link frame's axes).  Each cell gets one capsule, fitted around the link's
   triangles clipped to the cell and the balls centred in it
   (:func:`deplan.robot.capsule_fit.fit_capsule`, exact: every point is inside).  A
   capsule is convex, so it holds every clipped polygon and, the cells being prisms along
   ``d``, the part of the link's solid in its cell (:mod:`deplan.robot.prism_clip`): the
   union covers every point of every triangle and of the solid, whatever the cuts.
2. The cuts are greedy (a binary space partition): from one cell, the cut of one cell
   that most shrinks the capsules' union volume is made, until ``max_capsules``.  A
   cut's normal is one of ``angles`` directions in the plane normal to ``d``, its offset
   one of ``offsets`` quantiles of the cell's surface points along it; the union volume
   is counted on fixed Monte Carlo points in the box around the link's points grown by
   the single capsule's radius (a cell whose capsule leaves the box is not made).
3. Of the directions, the least union volume is kept for each number of capsules ``k``;
   the link gets the smallest ``k`` within ``tolerance`` (a share of the link's single
   capsule volume) of the least, as the kernel's cost grows with the capsules.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numba
import numpy as np

from deplan.robot.capsule_fit import fit_capsule
from deplan.robot.link_surface import LinkSurface
from deplan.robot.prism_clip import clip_triangles
from deplan.robot.quick_capsule import quick_capsule


@numba.njit(cache=True)
def _inside(points, a, b, radius):
    """Whether each point ``(n, 3)`` lies in the capsule ``[a, b]`` of ``radius``."""
    bx, by, bz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    ab2 = bx * bx + by * by + bz * bz
    out = np.empty(points.shape[0], dtype=np.bool_)
    for i in range(points.shape[0]):
        dx, dy, dz = points[i, 0] - a[0], points[i, 1] - a[1], points[i, 2] - a[2]
        u = 0.0 if ab2 == 0.0 else min(max((dx * bx + dy * by + dz * bz) / ab2, 0.0), 1.0)
        ex, ey, ez = dx - u * bx, dy - u * by, dz - u * bz
        out[i] = ex * ex + ey * ey + ez * ez <= radius * radius
    return out


log = logging.getLogger(__name__)

#: a fitted capsule: ``(a, b, radius)`` in the link's frame (m)
Fit = tuple[np.ndarray, np.ndarray, float]


@dataclass(frozen=True)
class TightFitOptions:
    """How the tight fit searches.

    ``max_capsules`` per link; ``tolerance``: the share of the single capsule's volume by
    which a fit of fewer capsules may exceed the best; ``angles`` and ``offsets``: the cut
    normals and positions tried; ``samples``: surface points for the offsets;
    ``mc_points``: the Monte Carlo points the union volume is counted on.
    """

    max_capsules: int = 3
    tolerance: float = 0.04
    angles: int = 6
    offsets: int = 5
    samples: int = 800
    mc_points: int = 10000


@dataclass
class _Cell:
    """A prism cell ``normals . x <= offsets`` and its capsule."""

    normals: np.ndarray
    offsets: np.ndarray
    fit: Fit
    inside: np.ndarray = field(repr=False)  # Monte Carlo points in its capsule
    cuts: list[tuple[_Cell, _Cell]] | None = field(default=None, repr=False)


def surface_samples(triangles: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` points uniform by area on ``triangles (T, 3, 3)`` (m), ``(count, 3)``."""
    edge1 = triangles[:, 1] - triangles[:, 0]
    edge2 = triangles[:, 2] - triangles[:, 0]
    area = np.linalg.norm(np.cross(edge1, edge2), axis=1) / 2
    if len(triangles) == 0 or area.sum() <= 0:
        return np.zeros((0, 3))
    pick = rng.choice(len(triangles), size=count, p=area / area.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    return triangles[pick, 0] + u[:, None] * edge1[pick] + v[:, None] * edge2[pick]


class _Search:
    """The greedy cuts of one link's surface, with its Monte Carlo points."""

    def __init__(self, surface: LinkSurface, opts: TightFitOptions) -> None:
        self.surface, self.opts = surface, opts
        rng = np.random.default_rng(0)
        self.samples = np.vstack(
            [surface_samples(surface.triangles, opts.samples, rng), surface.ball_centres]
        )
        single = self.fit(np.zeros((0, 3)), np.zeros(0), exact=True)
        assert single is not None
        self.single = single
        a, b, r = self.single
        points = surface.points()[0]
        lo = np.minimum(np.minimum(a, b), points.min(axis=0)) - r
        hi = np.maximum(np.maximum(a, b), points.max(axis=0)) + r
        self.box = (lo, hi)
        self.mc = rng.uniform(lo, hi, (opts.mc_points, 3))
        self.mc_volume = float(np.prod(hi - lo)) / opts.mc_points

    def fit(self, normals: np.ndarray, offsets: np.ndarray, exact: bool = False) -> Fit | None:
        """The capsule of the cell ``normals . x <= offsets`` (``exact``: by ``fit_capsule``,
        else :func:`~deplan.robot.quick_capsule.quick_capsule`); None when it is empty."""
        s = self.surface
        pts = clip_triangles(s.triangles, normals, offsets)
        mine = np.all(s.ball_centres @ normals.T <= offsets, axis=1)
        centres = np.vstack([pts, s.ball_centres[mine]])
        if not len(centres):
            return None
        radii = np.concatenate([np.zeros(len(pts)), s.ball_radii[mine]])
        return (fit_capsule if exact else quick_capsule)(centres, radii)

    def cell(self, normals: np.ndarray, offsets: np.ndarray) -> _Cell | None:
        """The cell and its capsule; None when it is empty or its capsule leaves the box
        the volume is counted in."""
        fit = self.fit(normals, offsets)
        if fit is None:
            return None
        a, b, r = fit
        if np.any(np.minimum(a, b) - r < self.box[0]) or np.any(np.maximum(a, b) + r > self.box[1]):
            return None
        return _Cell(normals, offsets, fit, _inside(self.mc, fit[0], fit[1], fit[2]))

    def candidate_cuts(self, cell: _Cell, d: np.ndarray) -> list[tuple[_Cell, _Cell]]:
        """The two cells of every cut of ``cell`` tried (normals perpendicular to ``d``)."""
        helper = np.eye(3)[np.argmin(np.abs(d))]
        e1 = np.cross(d, helper)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(d, e1)
        mine = self.samples[np.all(self.samples @ cell.normals.T <= cell.offsets, axis=1)]
        if len(mine) < 2:
            return []
        found = []
        quantiles = np.linspace(0, 1, self.opts.offsets + 2)[1:-1]
        for angle in math.pi * np.arange(self.opts.angles) / self.opts.angles:
            n = math.cos(angle) * e1 + math.sin(angle) * e2
            for c in np.unique(np.quantile(mine @ n, quantiles)):
                left = self.cell(np.vstack([cell.normals, n]), np.append(cell.offsets, c))
                right = self.cell(np.vstack([cell.normals, -n]), np.append(cell.offsets, -c))
                if left is not None and right is not None:
                    found.append((left, right))
        return found

    def best_cut(self, cell: _Cell, d: np.ndarray, others: np.ndarray):
        """``(count inside the union, two cells)`` of the best cut of ``cell``, or None."""
        if cell.cuts is None:
            cell.cuts = self.candidate_cuts(cell, d)
        best = None
        for left, right in cell.cuts:
            count = int((others | left.inside | right.inside).sum())
            if best is None or count < best[0]:
                best = (count, (left, right))
        return best

    def cuts(self, d: np.ndarray) -> list[tuple[float, list[_Cell]]]:
        """``(union volume m^3, cells)`` for 1 .. max_capsules greedy cells across ``d``."""
        cells = [self.cell(np.zeros((0, 3)), np.zeros(0))]
        found = [(float(cells[0].inside.sum()) * self.mc_volume, cells)]
        for _ in range(1, self.opts.max_capsules):
            best = None
            for i, cell in enumerate(cells):
                others = np.zeros(len(self.mc), dtype=bool)
                for j, other in enumerate(cells):
                    if j != i:
                        others |= other.inside
                cut = self.best_cut(cell, d, others)
                if cut is not None and (best is None or cut[0] < best[0]):
                    best = (cut[0], i, cut[1])
            if best is None:
                break
            count, i, pair = best
            cells = cells[:i] + cells[i + 1 :] + list(pair)
            found.append((count * self.mc_volume, cells))
        return found


def _directions(surface: LinkSurface) -> np.ndarray:
    """The principal axes of the link's points, then the link frame's axes."""
    points = surface.points()[0]
    axes = np.linalg.svd(points - points.mean(axis=0), full_matrices=False)[2]
    return np.vstack([axes, np.eye(3)])


def tight_capsules(surface: LinkSurface, opts: TightFitOptions = TightFitOptions()) -> list[Fit]:
    """A few capsules ``(a, b, radius)`` (link frame, m) whose union covers ``surface``."""
    search = _Search(surface, opts)
    if len(surface.triangles) == 0 or opts.max_capsules == 1:
        return [search.single]
    best: dict[int, tuple[float, list[_Cell]]] = {}
    for d in _directions(surface):
        for volume, cells in search.cuts(d):
            k = len(cells)
            if k not in best or volume < best[k][0]:
                best[k] = (volume, cells)
    least = min(v for v, _ in best.values())
    slack = opts.tolerance * (4 / 3 * math.pi * search.single[2] ** 3 + least)
    k = min(k for k, (v, _) in best.items() if v <= least + slack)
    log.debug("tight fit: %d capsules, union %.3g m^3", k, best[k][0])
    if k == 1:
        return [search.single]
    fits = [search.fit(c.normals, c.offsets, exact=True) for c in best[k][1]]
    return [f for f in fits if f is not None]
