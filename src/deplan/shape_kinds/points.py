"""The point cloud: balls of one ``radius`` (m) about each of its ``points`` (what a depth
camera gives), ``shape = "points"``.

The points are in the obstacle's local frame (m): the world point is ``c + R p`` with the
cloud's reference point ``c`` (``center``, moved as a whole by ``velocity`` or
``keyframes``) and its rotation ``R`` (``rotation_deg``, ``quaternion`` or ``rotation``);
``center = [0, 0, 0]`` keeps them in world coordinates.  A scenario gives them inline,
``points = [[x, y, z], ...]``, or as ``points_file`` (relative to the scenario's folder):
a ``.npy`` array ``(n, 3)`` or a ``.ply`` file (ASCII or binary little-endian, the
``x``, ``y``, ``z`` properties of its first element, ``vertex``).  ``dims = (R, 0, 0)``;
the points themselves go to ``ObstacleSet.points`` (the compiled kernels build a
bounding-sphere tree of them, :mod:`deplan.kernel.points_distance`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from deplan.errors import ObstacleError, shown
from deplan.shape_kinds.base import ShapeKind, radius_problem
from deplan.shape_kinds.values import floats

#: PLY scalar types and their numpy codes (little-endian)
PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "<i2", "int16": "<i2", "ushort": "<u2", "uint16": "<u2",
    "int": "<i4", "int32": "<i4", "uint": "<u4", "uint32": "<u4",
    "float": "<f4", "float32": "<f4", "double": "<f8", "float64": "<f8",
}  # fmt: skip


def cloud_problem(key: str, value: object) -> str | None:
    """``key = ...: expected ...`` unless ``value`` is ``(n, 3)`` finite numbers, n >= 1."""
    array = floats(value)
    if array is None or array.ndim != 2 or array.shape[1:] != (3,) or not len(array):
        got = "" if array is None else f" (an array of shape {array.shape})"
        return f"{key} = {shown(value)}{got}: expected a list of [x, y, z] points (m), at least one"
    bad = np.flatnonzero(~np.all(np.isfinite(array), axis=1))
    if bad.size:
        k = int(bad[0])
        return f"{key}[{k}] = {array[k].tolist()}: expected finite coordinates (m)"
    return None


def read_ply(path: Path) -> np.ndarray:
    """The ``x, y, z`` of the first element of a PLY file, ``(n, 3)`` float; ValueError
    saying what is wrong with the file."""
    raw = path.read_bytes()
    end = raw.find(b"end_header")
    if not raw.startswith(b"ply") or end < 0:
        raise ValueError("is not a PLY file (no 'ply' ... 'end_header' header)")
    header = raw[:end].decode("ascii", "replace").splitlines()
    body = raw[raw.index(b"\n", end) + 1 :]
    fmt, count, props = None, None, []
    for line in header[1:]:
        words = line.split()
        if words[:1] == ["format"]:
            fmt = words[1] if len(words) > 1 else None
        elif words[:1] == ["element"]:
            if count is not None:
                break  # only the first element is read
            if len(words) != 3 or words[1] != "vertex" or not words[2].isdigit():
                raise ValueError(f"its first element is {' '.join(words[1:])!r}; expected vertex N")
            count = int(words[2])
        elif words[:1] == ["property"] and count is not None:
            if words[1] == "list" or words[1] not in PLY_TYPES or len(words) != 3:
                raise ValueError(
                    f"has the vertex property {' '.join(words[1:])!r}; expected scalars"
                )
            props.append((words[2], PLY_TYPES[words[1]]))
    names = [n for n, _ in props]
    if count is None or not all(a in names for a in "xyz"):
        raise ValueError("has no vertex element with x, y and z properties")
    if fmt == "ascii":
        rows = body.decode("ascii", "replace").split("\n")[:count]
        try:
            table = np.array([[float(v) for v in r.split()[: len(props)]] for r in rows])
        except ValueError:
            raise ValueError("holds a vertex line that is not numbers") from None
        if table.shape != (count, len(props)):
            raise ValueError(f"holds fewer than its {count} vertices (or short lines)")
        return table[:, [names.index(a) for a in "xyz"]]
    if fmt != "binary_little_endian":
        raise ValueError(f"is in format {fmt!r}; expected ascii or binary_little_endian")
    dtype = np.dtype([(n, t) for n, t in props])
    if len(body) < count * dtype.itemsize:
        raise ValueError(f"is shorter than its {count} vertices")
    table = np.frombuffer(body, dtype=dtype, count=count)
    return np.column_stack([table[a].astype(float) for a in "xyz"])


def load_points(path: Path) -> np.ndarray:
    """The points of a ``.npy`` or ``.ply`` file, ``(n, 3)`` float; ObstacleError naming
    ``points_file``, the file and what is wrong."""
    where = f"points_file = {shown(str(path))}"
    if not path.is_file():
        raise ObstacleError(f"{where}: no such file (expected a .npy or .ply point cloud)")
    suffix = path.suffix.lower()
    try:
        if suffix == ".npy":
            array = np.load(path, allow_pickle=False)
        elif suffix == ".ply":
            array = read_ply(path)
        else:
            raise ValueError(f"has the suffix {suffix!r}; expected .npy or .ply")
    except (ValueError, OSError) as exc:
        raise ObstacleError(f"{where}: {' '.join(str(exc).split())}") from None
    shape = getattr(array, "shape", ())
    if floats(array) is None or len(shape) != 2 or shape[1] != 3 or not shape[0]:
        raise ObstacleError(
            f"{where}: holds an array of shape {shape}; expected (n, 3) points (m), at least one"
        )
    problem = cloud_problem("points_file", array)
    if problem is not None:
        raise ObstacleError(f"{where}: {problem}")
    return np.asarray(array, dtype=float)


class Points(ShapeKind):
    name, code = "points", 5
    variable_size = True
    keys, scenario_keys, rotated = ("radius", "points"), ("points_file",), True
    needs = "'radius' (m) and 'points' ([[x, y, z], ...], m) or 'points_file' (.npy or .ply)"
    takes = "radius and points or points_file (and rotation_deg, quaternion or rotation)"

    def read(self, entry: Any) -> dict[str, Any]:
        if not entry.has("radius") or entry.has("points") == entry.has("points_file"):
            entry.refuse(f'a point cloud (shape = "points") needs {self.needs}')
        radius = entry.number("radius", positive=True, unit="m")
        if entry.has("points"):
            problem = cloud_problem("points", entry.data["points"])
            if problem is not None:
                entry.refuse(problem)
            return {"radius": radius, "points": floats(entry.data["points"])}
        try:
            points = load_points(entry.folder / entry.path("points_file"))
        except ObstacleError as exc:
            entry.refuse(exc.problem)
        return {"radius": radius, "points": points}

    def unpack(self, dims, rotation, points) -> dict[str, Any]:
        return {"radius": float(dims[0]), "points": np.asarray(points, dtype=float).tolist()}

    def problem(self, o) -> str | None:
        return radius_problem(o) or cloud_problem("points", o.points)

    def dims(self, o) -> np.ndarray:
        return np.array([o.radius, 0.0, 0.0])

    def points(self, o) -> np.ndarray:
        return np.asarray(o.points, dtype=float).reshape(-1, 3)  # checked on construction

    def bounding_radius(self, dims, points) -> float:
        return float(np.sqrt((points * points).sum(axis=1)).max() + dims[0])

    def coal_parts(self, dims, points):
        import coal

        ball = coal.Sphere(float(dims[0]))  # one shape, shared by every part
        return [(ball, p.copy()) for p in np.asarray(points, dtype=float)]

    def viewer_geometry(self, mg, dims, points, plane_offset):
        return mg.PointsGeometry(np.asarray(points, dtype=np.float32).T), np.eye(4)

    def viewer_material(self, mg, color, dims):
        return mg.PointsMaterial(size=2.0 * float(dims[0]), color=color)


KIND = Points()
