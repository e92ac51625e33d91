"""Triangles clipped to a convex prism: the pieces of a link's surface one capsule covers.

A *prism cell* is ``{x : n_m . x <= c_m for every m}`` with every normal ``n_m``
perpendicular to one direction ``d`` (the cell is infinite along ``d``).  Clipping a
triangle to the cell (Sutherland-Hodgman, one half-space after the other) gives the
convex polygon ``triangle ∩ cell``; a convex set holding the polygon's vertices holds the
polygon.  Cells that cover space cover every triangle with their polygons.

Why prisms: for a solid bounded by a closed surface S and a prism cell C, every point p
of ``solid ∩ C`` lies on the line ``p + s d``, which stays in C and leaves the bounded
solid on both sides through S, so p is between two points of ``S ∩ C``:
``solid ∩ C ⊆ conv(S ∩ C)``.  A capsule (convex) holding the clipped vertices of cell C
then holds the solid's part in C as well as its surface there.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def _clip_one(poly, count, normal, offset, out):
    """Clip the polygon ``poly[:count]`` to ``normal . x <= offset`` into ``out``; its size."""
    k = 0
    for i in range(count):
        p = poly[i]
        q = poly[(i + 1) % count]
        fp = normal[0] * p[0] + normal[1] * p[1] + normal[2] * p[2] - offset
        fq = normal[0] * q[0] + normal[1] * q[1] + normal[2] * q[2] - offset
        if fp <= 0.0:
            out[k] = p
            k += 1
        if (fp < 0.0 < fq) or (fq < 0.0 < fp):
            t = fp / (fp - fq)
            out[k] = p + t * (q - p)
            k += 1
    return k


@numba.njit(cache=True)
def clip_triangles(triangles, normals, offsets):
    """Vertices ``(P, 3)`` of every non-empty polygon ``triangle ∩ cell`` of ``triangles
    (T, 3, 3)`` with the cell ``normals (M, 3) . x <= offsets (M,)`` (m)."""
    m = normals.shape[0]
    size = 3 + m
    out = np.empty((triangles.shape[0] * size, 3))
    a = np.empty((size, 3))
    b = np.empty((size, 3))
    n = 0
    for t in range(triangles.shape[0]):
        count = 3
        a[:3] = triangles[t]
        for j in range(m):
            count = _clip_one(a, count, normals[j], offsets[j], b)
            a[:count] = b[:count]
            if count == 0:
                break
        out[n : n + count] = a[:count]
        n += count
    return out[:n].copy()


def voronoi_cells(
    centres2: np.ndarray, e1: np.ndarray, e2: np.ndarray
) -> list[tuple[np.ndarray, np.ndarray]]:
    """The Voronoi cells of 2-D ``centres2 (k, 2)`` in the plane spanned by ``e1, e2``, as
    prism cells ``(normals (k - 1, 3), offsets (k - 1,))``.

    Cell i holds the points nearer to centre i than to any other:
    ``|x - c_i|^2 <= |x - c_j|^2``, i.e. ``(c_j - c_i) . x <= (|c_j|^2 - |c_i|^2) / 2``.
    """
    cells = []
    for i, ci in enumerate(centres2):
        others = np.delete(centres2, i, axis=0)
        diff = others - ci
        normals = diff[:, :1] * e1 + diff[:, 1:] * e2
        offsets = ((others**2).sum(axis=1) - ci @ ci) / 2
        cells.append((np.ascontiguousarray(normals), offsets))
    return cells
