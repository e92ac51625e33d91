"""What the viewer tests share: the paper plan as a file, the repository's folders, and
reading screenshots (a colour's pixels, where a world point lands, Chromium or a skip).

The fixtures are imported by the ``test_viewer_*`` modules (pytest finds them by their
``name``, so the imported names do not shadow the tests' arguments).
"""

from __future__ import annotations

import base64
import colorsys
import io
import json
import math
import re
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import umsgpack

import deplan
from deplan.io.plan_file import write_plan_json
from deplan.viewer.collada import loader_meshes, parse
from deplan.viewer.screenshot import find_chromium

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="module", name="plan_path")
def plan_path_fixture(paper_greedy_plan, tmp_path_factory) -> Path:
    """The paper scenario's greedy plan as a file (it skims an obstacle inside the margin,
    which the warning-colour tests need)."""
    return write_plan_json(paper_greedy_plan, tmp_path_factory.mktemp("viewer") / "paper.json")


@pytest.fixture(scope="module", name="plan_file")
def plan_file_fixture(plan_path):
    """The plan of ``plan_path``, read back."""
    return deplan.read_plan(plan_path)


def decoded_commands(html: str) -> list[dict]:
    """The meshcat messages embedded in a page written by deplan."""
    block = re.search(r"var commands = (\[.*?\]);", html, re.S)
    assert block, "no embedded commands"
    return [umsgpack.unpackb(base64.b64decode(b)) for b in json.loads(block.group(1))]


def animation_of(commands: list[dict]) -> dict:
    animations = [c for c in commands if c["type"] == "set_animation"]
    assert len(animations) == 1
    return animations[0]


def chromium_or_skip() -> str:
    """Chromium's path, or the test is skipped."""
    exe = find_chromium()
    if exe is None:
        pytest.skip(
            "no chromium on PATH: .ci/run installs Debian's chromium package "
            "(apt-get install -y chromium); it could not be installed here"
        )
    return exe


def hue_mask(image: np.ndarray, rgb: tuple[float, float, float], tol_deg: float = 12.0):
    """Pixels of about the hue of ``rgb`` (any shade), saturated enough not to be grey."""
    target = colorsys.rgb_to_hsv(*rgb)[0] * 360.0
    x = image.astype(float) / 255.0
    mx, mn = x.max(axis=2), x.min(axis=2)
    chroma = mx - mn
    r, g, b = x[..., 0], x[..., 1], x[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.where(
            mx == r,
            ((g - b) / chroma) % 6,
            np.where(mx == g, (b - r) / chroma + 2, (r - g) / chroma + 4),
        )
    hue = 60.0 * np.nan_to_num(h)
    diff = np.abs((hue - target + 180.0) % 360.0 - 180.0)
    return (diff <= tol_deg) & (chroma > 0.25 * mx) & (mx > 0.15)


def project_points(camera, points, width: int, height: int) -> np.ndarray:
    """Pixel coordinates ``(x, y)`` and depth along the view (m) of world points ``(..., 3)``
    seen by the scene's ``camera`` in a ``width`` x ``height`` page: ``(..., 3)``."""
    forward = camera.target - camera.position
    forward = forward / np.linalg.norm(forward)
    right = np.cross(forward, camera.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    v = np.asarray(points, dtype=float) - camera.position
    depth = v @ forward
    scale = math.tan(math.radians(camera.fov_deg) / 2)
    x = (1 + (v @ right) / (depth * scale * width / height)) / 2 * width
    y = (1 - (v @ up) / (depth * scale)) / 2 * height
    return np.stack([x, y, depth], axis=-1)


def project(camera, point, width: int, height: int) -> tuple[float, float]:
    """Where the world point lands in the page, in pixels ``(x, y)``."""
    x, y, _ = project_points(camera, point, width, height)
    return float(x), float(y)


def share(mask: np.ndarray, x: float, y: float, r: int) -> float:
    """The share of ``mask``'s pixels within ``r`` px of ``(x, y)``."""
    ys, xs = np.ogrid[: mask.shape[0], : mask.shape[1]]
    disc = (xs - x) ** 2 + (ys - y) ** 2 <= r * r
    return float(mask[disc].mean())


def drawn_by_meshcat(text: str) -> Counter:
    """The materials (one per primitive) meshcat 0.3.2 draws of a ``.dae``: every one when
    the file makes a single mesh, else only those of the meshes of one material (a mesh
    of several, merged with others, gets a nested material list that three.js skips)."""
    meshes = loader_meshes(parse(text))
    if len(meshes) == 1:
        return Counter(meshes[0].materials)
    return Counter(m for mesh in meshes if not mesh.multi_material for m in mesh.materials)


def _primitives(source):
    """pycollada's primitives of a ``.dae`` (a path or its text), as triangle sets."""
    import collada  # pycollada: a reader independent of deplan's

    if isinstance(source, str) and source.lstrip().startswith("<"):
        source = io.BytesIO(source.encode("utf-8"))
    for geometry in collada.Collada(source).scene.objects("geometry"):
        for prim in geometry.primitives():
            prim = prim.triangleset() if hasattr(prim, "triangleset") else prim
            if hasattr(prim, "vertex_index"):
                yield prim


def triangles_per_material(source) -> Counter:
    """Triangles of each material of a ``.dae`` (a path or its text), read by pycollada."""
    count: Counter = Counter()
    for prim in _primitives(source):
        count[prim.material.id] += len(prim)
    return count


def materials_of(source) -> Counter:
    """The material of each primitive of a ``.dae`` (a path or its text), read by pycollada."""
    return Counter(prim.material.id for prim in _primitives(source))


def mesh_triangles(source) -> tuple[np.ndarray, np.ndarray]:
    """The triangles ``(T, 3, 3)`` of a ``.dae`` in its file's frame (node transforms
    applied) and each one's material diffuse colour ``(T, 3)``, read by pycollada."""
    tris, colors = [], []
    for prim in _primitives(source):
        tris.append(np.asarray(prim.vertex)[np.asarray(prim.vertex_index)])
        diffuse = np.asarray(prim.material.effect.diffuse, dtype=float)[:3]
        colors.append(np.tile(diffuse, (len(prim), 1)))
    return np.concatenate(tris), np.concatenate(colors)


def robot_plan_document(robot, Q, goal, obstacles=(), dt: float = 0.1) -> dict:
    """A minimal ``deplan.plan/1`` document of ``robot`` through waypoints ``Q`` (rad) at
    ``i dt``, with its capsules, ``goal`` (m) and ``obstacles`` (plan-JSON dicts)."""
    Q = [list(map(float, q)) for q in Q]
    return {
        "format": "deplan.plan/1",
        "robot": {
            "urdf": str(robot.urdf_path),
            "ee_frame": robot.ee_frame,
            "joint_names": list(robot.joint_names),
            "package_dirs": [str(d) for d in robot.package_dirs],
        },
        "dt": dt,
        "t": [i * dt for i in range(len(Q))],
        "q": Q,
        "goal": list(goal),
        "goal_tolerance": 0.01,
        "obstacles": list(obstacles),
        "capsules": [
            {"frame": c.link, "a": c.a.tolist(), "b": c.b.tolist(), "radius": c.radius}
            for c in robot.capsules
        ],
        "status": "not_reached",
        "goal_error": None,
    }
