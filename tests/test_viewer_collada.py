"""COLLADA files cut so that meshcat 0.3.2 draws every material (``deplan.viewer.collada``).

meshcat merges the meshes of a ``.dae``; a mesh of several materials merged with
others is skipped by three.js.  The parts must each be drawn whole, and together
hold every primitive of the file once.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
from viewer_helpers import drawn_by_meshcat, triangles_per_material

from deplan.robot.known import robots_dir
from deplan.viewer.collada import loader_meshes, parse, split_collada

pytest.importorskip("collada")  # pycollada (a trimesh dependency): an independent reader

# pycollada builds numpy.matrix objects, which numpy deprecates: not ours.
pytestmark = pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")

NS = "http://www.collada.org/2005/11/COLLADASchema"


def _geometry(gid: str, primitives: list[tuple[str, str]]) -> str:
    """A triangle geometry of three vertices and one face per primitive ``(tag, symbol)``."""
    prims = "".join(
        f'<{tag} material="{symbol}" count="1">'
        f'<input semantic="VERTEX" source="#{gid}-v" offset="0"/>'
        + ("<vcount>3</vcount>" if tag == "polylist" else "")
        + f"<p>0 1 2</p></{tag}>"
        for tag, symbol in primitives
    )
    return (
        f'<geometry id="{gid}"><mesh><source id="{gid}-pos">'
        f'<float_array id="{gid}-arr" count="9">0 0 0 1 0 0 0 1 0</float_array>'
        f'<technique_common><accessor source="#{gid}-arr" count="3" stride="3">'
        '<param name="X" type="float"/><param name="Y" type="float"/>'
        '<param name="Z" type="float"/></accessor></technique_common></source>'
        f'<vertices id="{gid}-v"><input semantic="POSITION" source="#{gid}-pos"/></vertices>'
        f"{prims}</mesh></geometry>"
    )


def _document(geometries: dict[str, list[tuple[str, str]]], extra: str = "") -> str:
    """A COLLADA file: one node (translated by its index along x) per geometry; the
    materials ``red``, ``green`` and ``blue``."""
    colors = {"red": "1 0 0 1", "green": "0 1 0 1", "blue": "0 0 1 1"}
    effects = "".join(
        f'<effect id="{c}-fx"><profile_COMMON><technique sid="common"><phong><diffuse>'
        f"<color>{rgba}</color></diffuse></phong></technique></profile_COMMON></effect>"
        for c, rgba in colors.items()
    )
    materials = "".join(
        f'<material id="{c}-mat"><instance_effect url="#{c}-fx"/></material>' for c in colors
    )
    nodes = "".join(
        f'<node id="n{i}"><matrix>1 0 0 {i} 0 1 0 0 0 0 1 0 0 0 0 1</matrix>'
        f'<instance_geometry url="#{gid}"><bind_material><technique_common>'
        + "".join(
            f'<instance_material symbol="{s}" target="#{s}-mat"/>' for s in {s for _, s in prims}
        )
        + "</technique_common></bind_material></instance_geometry></node>"
        for i, (gid, prims) in enumerate(geometries.items())
    )
    return (
        f'<?xml version="1.0" encoding="utf-8"?><COLLADA xmlns="{NS}" version="1.4.1">'
        '<asset><unit meter="0.001"/><up_axis>Z_UP</up_axis></asset>'
        f"<library_effects>{effects}</library_effects>"
        f"<library_materials>{materials}</library_materials>"
        "<library_geometries>"
        + "".join(_geometry(g, p) for g, p in geometries.items())
        + f'</library_geometries><library_visual_scenes><visual_scene id="s">{nodes}{extra}'
        '</visual_scene></library_visual_scenes><scene><instance_visual_scene url="#s"/>'
        "</scene></COLLADA>"
    )


def test_a_mesh_of_two_materials_gets_a_part_of_its_own():
    text = _document({"housing": [("triangles", "red"), ("triangles", "green")],
                      "cap": [("triangles", "blue")]})  # fmt: skip
    assert drawn_by_meshcat(text) == Counter({"blue-mat": 1})  # the bug: red, green skipped
    parts = split_collada(text)
    assert parts is not None and len(parts) == 2
    assert [drawn_by_meshcat(p) for p in parts] == [
        Counter({"red-mat": 1, "green-mat": 1}),
        Counter({"blue-mat": 1}),
    ]
    first = parse(parts[0])
    assert [g.get("id") for g in first.iter("geometry")] == ["housing"]  # the cap's data left out
    assert first.find("asset/unit").get("meter") == "0.001"
    drawing = [n.get("id") for n in first.iter("node") if n.find("instance_geometry") is not None]
    assert drawing == ["n0"]  # the cap's node stays, empty
    (cap,) = [n for n in parse(parts[1]).iter("node") if n.find("instance_geometry") is not None]
    assert cap.find("matrix").text.startswith("1 0 0 1 ")  # its node's transform kept
    assert parts[0].startswith("<?xml") and f'xmlns="{NS}"' in parts[0]
    assert "ns0:" not in parts[0]  # ColladaLoader matches names without a prefix
    assert sum((triangles_per_material(p) for p in parts), Counter()) == triangles_per_material(
        text
    )
    assert split_collada(text) == parts  # deterministic


def test_files_meshcat_draws_whole_are_left_as_they_are():
    one_mesh = _document({"g": [("triangles", "red"), ("triangles", "green")]})
    single_materials = _document({"a": [("triangles", "red")], "b": [("triangles", "blue")]})
    assert split_collada(one_mesh) is None
    assert split_collada(single_materials) is None
    assert split_collada("not xml <") is None
    assert split_collada("<mesh/>") is None
    node_instance = _document(
        {"a": [("triangles", "red"), ("triangles", "green")], "b": [("triangles", "blue")]},
        extra='<node id="x"><instance_node url="#n0"/></node>',
    )
    assert split_collada(node_instance) is None  # not followed: left alone


def test_primitives_of_other_kinds_are_filtered_into_copies():
    """A geometry of two triangle sets and a polylist makes two meshes in ColladaLoader:
    the triangles' part keeps a copy without the polylist, and the other part the rest."""
    text = _document(
        {
            "g": [("triangles", "red"), ("triangles", "green"), ("polylist", "blue")],
            "h": [("triangles", "blue")],
        }
    )
    parts = split_collada(text)
    assert parts is not None and len(parts) == 2
    assert sum((drawn_by_meshcat(p) for p in parts), Counter()) == Counter(
        {"red-mat": 1, "green-mat": 1, "blue-mat": 2}
    )
    ids = [[g.get("id") for g in parse(p).iter("geometry")] for p in parts]
    assert ids == [["g-part0"], ["h", "g-part0"]] or ids == [["g-part0"], ["g-part0", "h"]]
    assert sum((triangles_per_material(p) for p in parts), Counter()) == triangles_per_material(
        text
    )


def _arm_meshes() -> list[Path]:
    robots = robots_dir()
    files = sorted((robots / "ur_description" / "meshes").glob("*/visual/*.dae"))
    files += sorted((robots / "panda_description" / "meshes" / "visual").glob("*.dae"))
    return files


@pytest.mark.parametrize("path", _arm_meshes(), ids=lambda p: f"{p.parts[-3]}/{p.name}")
def test_every_material_of_the_known_arms_is_drawn(path):
    """Each UR and Panda visual mesh, as the viewer sends it, draws every primitive of every
    material once; the UR5's housings were the meshes that needed cutting."""
    text = path.read_text(encoding="utf-8")
    parts = split_collada(text)
    sent = parts if parts is not None else [text]
    every = Counter(m for mesh in loader_meshes(parse(text)) for m in mesh.materials)
    assert sum((drawn_by_meshcat(p) for p in sent), Counter()) == every
    if parts is not None:
        assert sum((triangles_per_material(p) for p in parts), Counter()) == (
            triangles_per_material(text)
        )
        assert sum(len(p) for p in parts) < 1.05 * len(text) + 10_000
    cut = {"shoulder.dae", "upperarm.dae", "wrist1.dae", "wrist2.dae"}
    assert (parts is not None) == (path.parts[-3] == "ur5" and path.name in cut)
