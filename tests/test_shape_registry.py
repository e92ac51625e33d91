"""The registry of obstacle shapes is the one list of them: every registered shape reads and
writes through the one codec (scenario table and plan entry), has a Coal geometry, a
viewer geometry, a bounding radius and a code the kernel dispatches on; the generic code
names no shape."""

from __future__ import annotations

import re
from pathlib import Path

import coal
import numpy as np
import pytest

from deplan.config.obstacle_reader import read_obstacle
from deplan.io.plan_obstacles import obstacle_entries, read_obstacles
from deplan.kernel import shape_distance
from deplan.shape_kinds.orientation import rpy_matrix
from deplan.shape_kinds.registry import KINDS, SHAPE_CODES, SHAPE_NAMES, kind_of
from deplan.viewer.meshcat_compat import mg
from deplan.viewer.shapes import obstacle_geometry, obstacle_material
from deplan.world.coal_shapes import coal_parts
from deplan.world.obstacle_codec import obstacle_table
from deplan.world.obstacle_set import ObstacleSet

SRC = Path(__file__).resolve().parents[1] / "src" / "deplan"
ROTATION = rpy_matrix(0.3, -0.2, 1.1).tolist()
#: one table per registered shape, rotated where it takes a rotation
TABLES = {
    "sphere": {"center": [0.1, 0.2, 0.3], "radius": 0.05, "velocity": [0.0, 0.1, 0.0]},
    "box": {
        "shape": "box",
        "center": [0.4, 0.0, 0.2],
        "size": [0.1, 0.2, 0.3],
        "rotation": ROTATION,
    },
    "capsule": {
        "shape": "capsule",
        "center": [0, 0.5, 0.5],
        "radius": 0.04,
        "length": 0.3,
        "rotation": ROTATION,
        "velocity": [0.05, 0.0, 0.0],
    },
    "cylinder": {
        "shape": "cylinder",
        "center": [0.2, -0.4, 0.3],
        "radius": 0.06,
        "length": 0.2,
        "keyframes": {"t": [0.0, 1.5], "center": [[0.2, -0.4, 0.3], [0.3, -0.4, 0.3]]},
    },
    "plane": {"shape": "plane", "center": [0.0, 0.0, -0.2], "normal": [0.0, 0.6, 0.8]},
    "points": {
        "shape": "points",
        "center": [0.3, 0.3, 0.4],
        "radius": 0.01,
        "points": [[0.0, 0.0, 0.0], [0.05, -0.02, 0.1], [-0.1, 0.03, 0.02]],
        "rotation": ROTATION,
    },
}


def test_the_registry_lists_every_shape_once_in_code_order():
    assert [k.code for k in KINDS] == list(range(len(KINDS)))
    assert SHAPE_NAMES == tuple(TABLES) and len(set(SHAPE_NAMES)) == len(KINDS)
    assert all(kind_of(k.name) is k and kind_of(k.code) is k for k in KINDS)
    assert shape_distance.ALL_SHAPES == tuple(SHAPE_CODES.values())
    assert shape_distance.POINTS == SHAPE_CODES["points"]  # the kernel's codes are the registry's
    with pytest.raises(ValueError, match="unknown obstacle shape"):
        kind_of(len(KINDS))


@pytest.mark.parametrize("name", SHAPE_NAMES)
def test_every_shape_round_trips_through_the_scenario_table_bit_for_bit(name, tmp_path):
    obstacle = read_obstacle("test.toml", 0, dict(TABLES[name]), tmp_path)
    assert obstacle.shape == name and obstacle.kind == kind_of(name).code
    table = obstacle_table(obstacle)
    again = read_obstacle("test.toml", 0, table, tmp_path)
    for key in ("center", "velocity", "rotation", "dims", "cloud"):
        assert np.array_equal(getattr(again, key), getattr(obstacle, key)), key
    assert obstacle_table(again) == table


@pytest.mark.parametrize("name", SHAPE_NAMES)
def test_every_shape_round_trips_through_the_plan_entry_bit_for_bit(name, tmp_path):
    world = ObstacleSet.of([read_obstacle("test.toml", 0, dict(TABLES[name]), tmp_path)])
    entries = obstacle_entries(world)
    assert entries[0]["shape"] == name
    back, _ = read_obstacles(entries, tmp_path / "plan.json", "deplan.plan/2")
    for key in ("centers", "velocities", "kinds", "dims", "rotations", "key_t", "key_centers",
                "key_count", "points", "point_start"):  # fmt: skip
        assert np.array_equal(getattr(back, key), getattr(world, key)), key


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: k.name)
def test_every_shape_has_coal_geometry_viewer_geometry_and_a_bounding_radius(kind, tmp_path):
    world = ObstacleSet.of([read_obstacle("test.toml", 0, dict(TABLES[kind.name]), tmp_path)])
    dims, cloud = world.dims[0], world.cloud(0)
    parts = coal_parts(kind.code, dims, cloud)
    assert parts and all(isinstance(g, coal.CollisionGeometry) for g, _ in parts)
    assert len(parts) == max(1, len(cloud))
    geometry, local = obstacle_geometry(kind.code, dims, np.zeros(3), cloud)
    assert isinstance(geometry, mg.Geometry) and local.shape == (4, 4)
    material = obstacle_material(kind.code, (0.2, 0.4, 0.6), dims)
    assert isinstance(material, mg.Material)
    radius = world.bounding_radii[0]
    assert radius > 0 and (np.isinf(radius) == (kind.name == "plane"))


#: a shape named in a comparison or a membership test, outside the descriptions
SWITCH = re.compile(r"""(==|!=|\bin)\s*\(?\s*["'](sphere|box|capsule|cylinder|plane|points)["']""")


def test_no_generic_code_switches_on_a_shape_name():
    found = []
    for path in SRC.rglob("*.py"):
        if "shape_kinds" in path.parts:
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if SWITCH.search(line):
                found.append(f"{path.relative_to(SRC)}:{number}: {line.strip()}")
    assert not found, found


def test_a_new_shape_is_found_in_its_own_module(tmp_path, monkeypatch):
    """The registry lists what the package holds: a new shape is its module (with its own
    code), its compiled distance and its dispatch branch -- no list to edit."""
    import importlib
    import sys

    from deplan.shape_kinds import registry

    package = tmp_path / "more_shapes"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "ball.py").write_text(
        "from deplan.shape_kinds.base import ShapeKind\n"
        "class Ball(ShapeKind):\n    name, code = 'ball', 0\n"
        "KIND = Ball()\n"
    )
    (package / "helper.py").write_text("X = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    found = registry.discover(importlib.import_module("more_shapes"))
    assert [k.name for k in found] == ["ball"]
    (package / "twin.py").write_text(
        "from deplan.shape_kinds.base import ShapeKind\n"
        "class Twin(ShapeKind):\n    name, code = 'twin', 0\n"
        "KIND = Twin()\n"
    )
    sys.modules.pop("more_shapes", None)
    importlib.invalidate_caches()
    with pytest.raises(ValueError, match="each once"):
        registry.discover(importlib.import_module("more_shapes"))
    assert [k.name for k in KINDS] == list(SHAPE_NAMES)
