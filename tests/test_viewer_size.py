"""The UR5's offline page is smaller (its meshes' numbers rounded far below a pixel,
``deplan.viewer.dae_compact``), and the meshes it draws are the same within that rounding."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from viewer_helpers import robot_plan_document

import deplan
from deplan.robot.loading import load_known
from deplan.viewer import offline
from deplan.viewer.dae_compact import RELATIVE, compact_dae

pytest.importorskip("collada")
pytestmark = pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")

#: the page of the 14 s UR5 plan below, before the meshes were compacted: 10.2 MB
BEFORE_MB = 10.2


def _ur5_document():
    _, robot = load_known("ur5")
    a = np.radians([0.0, -90.0, 90.0, -90.0, -90.0, 0.0])
    b = np.radians([120.0, -60.0, 60.0, -90.0, -90.0, 0.0])
    q = [(a + (b - a) * s).tolist() for s in np.linspace(0.0, 1.0, 141)]  # 14 s at 0.1 s
    return robot, robot_plan_document(robot, q, [0.0, -0.5, 0.1])


def test_the_ur5_page_is_a_fifth_smaller(tmp_path):
    _, doc = _ur5_document()
    path = tmp_path / "ur5.json"
    path.write_text(json.dumps(doc))
    page = offline.write_html(deplan.read_plan(path), tmp_path / "ur5.html")
    size_mb = page.stat().st_size / 1e6
    assert size_mb < 0.82 * BEFORE_MB, size_mb


def _vertices(text: str) -> list[np.ndarray]:
    import io

    import collada

    mesh = collada.Collada(io.BytesIO(text.encode()))
    return [np.asarray(p.vertex) for g in mesh.geometries for p in g.primitives]


def test_compacted_meshes_are_the_same_within_the_rounding():
    robot, _ = _ur5_document()
    from deplan.viewer.scene import _visual_model

    files = sorted({Path(str(g.meshPath)) for g in _visual_model(robot).geometryObjects})
    dae = [f for f in files if f.suffix == ".dae"]
    assert dae
    for path in dae:
        text = path.read_text()
        small = compact_dae(text)
        assert len(small) < len(text)
        for before, after in zip(_vertices(text), _vertices(small), strict=True):
            assert before.shape == after.shape
            scale = np.abs(before).max()
            assert np.abs(before - after).max() <= RELATIVE * scale + 1e-12, path.name
