"""COLLADA (``.dae``) meshes cut into parts that meshcat 0.3.2 draws whole.

meshcat's viewer loads a ``.dae`` with three.js's ColladaLoader and merges every
mesh of the file into one geometry, one group per mesh, whose material list has
one entry per mesh.  A mesh that ColladaLoader builds from several primitives
(``<triangles>`` of different materials in one ``<geometry>``) carries a list of
materials itself; once merged with other meshes, its group's material is that
nested list, which three.js skips: the mesh is not drawn at all.  The UR5's joint
housings are such meshes (housing and disc in one geometry, the blue cap in
another), so its caps float.  A file with a single mesh keeps that mesh's own
groups and list of materials, and three.js draws all of them.

:func:`split_collada` therefore cuts such a file into parts: each mesh with several
primitives alone in a file of its own, and the meshes of one primitive together in
one more, each part keeping the file's effects, materials, asset (unit, up axis)
and the transforms of the nodes above its meshes.  Files that meshcat draws whole
are left as they are.  The parts hold the original data once (geometries a part
does not use are left out), so the page grows by a few file headers only.

:class:`MeshcatVisualizer` is Pinocchio's meshcat visualizer sending the parts, as
children of the geometry object's node, instead of the whole file.
"""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from deplan.viewer.dae_compact import compact_dae
from deplan.viewer.meshcat_compat import DaeMeshGeometry, mg
from deplan.viewer.meshcat_compat import MeshcatVisualizer as _PinocchioVisualizer

#: Primitives ColladaLoader makes a mesh of, one mesh per kind in a geometry.
MESH_PRIMITIVES = ("triangles", "polylist")
#: Every primitive element (those a part does not draw are dropped from its copy).
PRIMITIVES = (*MESH_PRIMITIVES, "lines", "linestrips", "polygons", "trifans", "tristrips")
#: Elements whose meshes ColladaLoader builds in ways this module does not follow.
_UNHANDLED = ("instance_node", "instance_controller")


@dataclass(frozen=True)
class LoaderMesh:
    """One mesh ColladaLoader builds: the primitives of one kind of one geometry instance."""

    instance: int  # the ``<instance_geometry>``'s index, in document order
    geometry: str  # the geometry's id
    kind: str  # "triangles" or "polylist"
    materials: tuple[str, ...]  # the bound material (its id) of each primitive

    @property
    def multi_material(self) -> bool:
        """Whether ColladaLoader gives this mesh a list of materials (several primitives)."""
        return len(self.materials) > 1


def _instances(root: ET.Element) -> list[ET.Element]:
    scenes = root.find("library_visual_scenes")
    return [] if scenes is None else list(scenes.iter("instance_geometry"))


def _geometries(root: ET.Element) -> dict[str, ET.Element]:
    library = root.find("library_geometries")
    if library is None:
        return {}
    return {g.get("id", ""): g for g in library.findall("geometry")}


def _bindings(instance: ET.Element) -> dict[str, str]:
    """Material symbol -> material id, from the instance's ``<bind_material>``."""
    return {
        m.get("symbol", ""): m.get("target", "").lstrip("#")
        for m in instance.iter("instance_material")
    }


def loader_meshes(root: ET.Element) -> list[LoaderMesh]:
    """The meshes ColladaLoader builds from the document ``root``, in its order."""
    geometries = _geometries(root)
    meshes = []
    for i, instance in enumerate(_instances(root)):
        gid = instance.get("url", "").lstrip("#")
        mesh = geometries[gid].find("mesh") if gid in geometries else None
        if mesh is None:
            continue
        bound = _bindings(instance)
        kinds: dict[str, list[str]] = {}
        for prim in mesh:
            if prim.tag in MESH_PRIMITIVES:
                symbol = prim.get("material", "")
                kinds.setdefault(prim.tag, []).append(bound.get(symbol, symbol))
        meshes += [LoaderMesh(i, gid, k, tuple(m)) for k, m in kinds.items()]
    return meshes


def parse(text: str) -> ET.Element:
    """The document element of a COLLADA file's text, its elements named without the
    document's namespace (as ColladaLoader reads them), which is kept as ``xmlns``."""
    root = ET.fromstring(text.encode("utf-8"))
    namespace, brace, _ = root.tag[1:].partition("}")
    if root.tag.startswith("{") and brace:
        prefix = f"{{{namespace}}}"
        for element in root.iter():
            if element.tag.startswith(prefix):
                element.tag = element.tag[len(prefix) :]
        root.set("xmlns", namespace)
    return root


def _part(root: ET.Element, meshes: list[LoaderMesh]) -> str:
    """The text of a copy of ``root`` that draws only ``meshes``."""
    doc = copy.deepcopy(root)
    parents = {child: parent for parent in doc.iter() for child in parent}
    geometries = _geometries(doc)
    library = doc.find("library_geometries")
    keep: dict[int, set[str]] = {}
    for m in meshes:
        keep.setdefault(m.instance, set()).add(m.kind)
    used = set()
    for i, instance in enumerate(_instances(doc)):
        if i not in keep:
            parents[instance].remove(instance)
            continue
        gid = instance.get("url", "").lstrip("#")
        mesh = geometries[gid].find("mesh")
        assert mesh is not None and library is not None
        drop = [j for j, p in enumerate(mesh) if p.tag in PRIMITIVES and p.tag not in keep[i]]
        if drop:  # other kinds of primitive drawn elsewhere: a filtered copy of its own
            geometry = copy.deepcopy(geometries[gid])
            gid = f"{gid}-part{i}"
            geometry.set("id", gid)
            copied = geometry.find("mesh")
            assert copied is not None
            for prim in [p for j, p in enumerate(copied) if j in drop]:
                copied.remove(prim)
            instance.set("url", f"#{gid}")
            library.append(geometry)
        used.add(gid)
    for gid, geometry in geometries.items():
        if gid not in used and library is not None:
            library.remove(geometry)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(doc, encoding="unicode")


def split_collada(text: str) -> list[str] | None:
    """``text`` cut into parts that meshcat draws whole, or None when it already does.

    Each mesh of several primitives (so several materials) gets a part of its own;
    the other meshes share one.  None too for text that is not COLLADA and for files
    this module does not follow (node instances, skinning).
    """
    try:
        root = parse(text)
    except ET.ParseError:
        return None
    if root.tag != "COLLADA":
        return None
    if any(next(root.iter(n), None) is not None for n in _UNHANDLED):
        return None
    meshes = loader_meshes(root)
    if len(meshes) <= 1 or not any(m.multi_material for m in meshes):
        return None
    groups = [[m] for m in meshes if m.multi_material]
    rest = [m for m in meshes if not m.multi_material]
    if rest:
        groups.append(rest)
    return [_part(root, group) for group in groups]


class DaePart(mg.ReferenceSceneElement):
    """A ``.dae`` text as a meshcat object at ``path`` (what Pinocchio sends for a file)."""

    def __init__(self, text: str, resources: dict[str, str], path: Any) -> None:
        super().__init__()
        self.text = text
        self.resources = resources
        self.path = path

    def lower(self) -> dict[str, Any]:
        identity = [float(i == j) for i in range(4) for j in range(4)]
        return {
            "type": "set_object",
            "path": self.path.lower(),
            "object": {
                "metadata": {"version": 4.5, "type": "Object"},
                "geometries": [],
                "materials": [],
                "object": {
                    "uuid": self.uuid,
                    "type": "_meshfile_object",
                    "format": "dae",
                    "data": self.text,
                    "resources": self.resources,
                    "matrix": identity,
                },
            },
        }


class MeshcatVisualizer(_PinocchioVisualizer):
    """Pinocchio's meshcat visualizer that sends a ``.dae`` in the parts of
    :func:`split_collada` (nodes ``part0``, ``part1``, ... under the object's node), so
    that every material of it is drawn; other geometry goes as Pinocchio sends it."""

    def loadViewerGeometryObject(self, geometry_object, geometry_type, color=None):
        path = str(geometry_object.meshPath)
        whole = parts = None
        if path.lower().endswith(".dae") and not geometry_object.overrideMaterial:
            if color is None and Path(path).is_file():
                whole = Path(path).read_text(encoding="utf-8", errors="replace")
                parts = split_collada(whole)
        try:
            resources = None if whole is None else DaeMeshGeometry(path).img_resources
        except Exception:  # a texture missing: Pinocchio warns of it and skips the mesh
            whole = None
        if whole is None or resources is None:
            return super().loadViewerGeometryObject(geometry_object, geometry_type, color)
        node = self.viewer[self.getViewerNodeName(geometry_object, geometry_type)]
        # each text compacted (dae_compact: its numbers rounded far below a pixel), with the
        # textures it names, as data URLs; a file meshcat draws whole goes to the node itself
        sent = (
            [(whole, node)]
            if parts is None
            else [(p, node[f"part{i}"]) for i, p in enumerate(parts)]
        )
        for text, target in sent:
            used = {k: v for k, v in resources.items() if k in text}
            node.window.send(DaePart(compact_dae(text), used, target.path))
        return None
