"""Checks on a URDF's XML that Pinocchio and urdfdom do not make.

urdfdom drops a ``<collision>`` whose geometry it does not know (a
``<capsule>`` written inside ``<geometry>``, say) with a message on stderr and
no exception, and Pinocchio accepts negative masses.  These functions read the
XML themselves so such files fail loudly, with the link and value named.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from deplan.errors import RobotModelError

URDF_GEOMETRIES = ("box", "cylinder", "sphere", "mesh")
#: Relative tolerance on the triangle inequality of principal moments of inertia.
INERTIA_TOLERANCE = 1e-9


def parse_urdf_xml(path: Path) -> ET.Element:
    """Parse ``path`` and return its ``<robot>`` element, or raise RobotModelError."""
    if not path.is_file():
        raise RobotModelError(f"URDF not found: {path}")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise RobotModelError(f"URDF {path} is not valid XML: {exc}") from None
    if root.tag != "robot":
        raise RobotModelError(f"URDF {path}: root element is <{root.tag}>, expected <robot>")
    return root


def collision_counts(root: ET.Element, path: Path) -> dict[str, int]:
    """Return the number of ``<collision>`` elements per link; refuse unknown geometry.

    Raises RobotModelError naming the link when a collision's geometry is not one
    of URDF's box/cylinder/sphere/mesh (urdfdom would drop it silently).
    """
    counts: dict[str, int] = {}
    for link in root.iter("link"):
        name = link.get("name", "?")
        counts[name] = 0
        for collision in link.findall("collision"):
            geometry = collision.find("geometry")
            shapes = [] if geometry is None else list(geometry)
            if len(shapes) != 1 or shapes[0].tag not in URDF_GEOMETRIES:
                found = ", ".join(f"<{s.tag}>" for s in shapes) or "nothing"
                raise RobotModelError(
                    f"URDF {path}: link '{name}' has a <collision> whose <geometry> holds {found}; "
                    f"expected one of <box>, <cylinder>, <sphere>, <mesh> (urdfdom silently drops "
                    f"anything else: for a capsule write a <cylinder> and add "
                    f'<collision_checking><capsule name="..."/></collision_checking> to the link)'
                )
            counts[name] += 1
    return counts


def _float_attr(element: ET.Element, attr: str, where: str, path: Path) -> float:
    text = element.get(attr)
    try:
        value = float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise RobotModelError(f"URDF {path}: {where} {attr}={text!r} is not a number") from None
    if not math.isfinite(value):
        raise RobotModelError(f"URDF {path}: {where} {attr}={text} is not finite")
    return value


def check_inertials(root: ET.Element, path: Path) -> None:
    """Refuse negative masses and inertia tensors that no rigid body can have.

    A physical inertia tensor is symmetric positive semi-definite and its
    principal moments obey the triangle inequality ``I1 + I2 >= I3``.
    """
    for link in root.iter("link"):
        name = link.get("name", "?")
        inertial = link.find("inertial")
        if inertial is None:
            continue
        mass_el = inertial.find("mass")
        if mass_el is None:
            raise RobotModelError(f"URDF {path}: link '{name}' has an <inertial> without <mass>")
        mass = _float_attr(mass_el, "value", f"link '{name}' <mass>", path)
        if mass < 0:
            raise RobotModelError(f"URDF {path}: link '{name}' has mass {mass} kg; expected >= 0")
        inertia_el = inertial.find("inertia")
        if inertia_el is None or mass == 0:
            continue
        keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        ixx, ixy, ixz, iyy, iyz, izz = (
            _float_attr(inertia_el, k, f"link '{name}' <inertia>", path) for k in keys
        )
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        moments = np.linalg.eigvalsh(tensor)
        scale = max(float(np.abs(moments).max()), 1e-300)
        tol = INERTIA_TOLERANCE * scale
        if moments[0] < -tol or moments[0] + moments[1] < moments[2] - tol:
            raise RobotModelError(
                f"URDF {path}: link '{name}' has inertia principal moments "
                f"{np.array2string(moments, precision=6)} kg m^2, which no rigid body has "
                f"(expected >= 0 and I1 + I2 >= I3)"
            )


def visual_counts(root: ET.Element) -> dict[str, int]:
    """The number of ``<visual>`` elements per link."""
    return {link.get("name", "?"): len(link.findall("visual")) for link in root.iter("link")}


def resolve_mesh(filename: str, urdf: Path, package_dirs: tuple[Path, ...]) -> Path | None:
    """Where a ``<mesh filename>`` points: ``package://`` against each package folder (as
    ``folder/<package>/<rest>``), ``file://`` and plain paths relative to the URDF's folder."""
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        for folder in package_dirs:
            if (folder / rest).is_file():
                return folder / rest
        return None
    if filename.startswith("file://"):
        filename = filename[len("file://") :]
    candidate = Path(filename)
    candidate = candidate if candidate.is_absolute() else urdf.parent / candidate
    return candidate if candidate.is_file() else None


def mesh_files(root: ET.Element, urdf: Path, package_dirs: tuple[Path, ...]) -> list[str | Path]:
    """Every mesh the URDF names (collision and visual): resolved paths, or the raw name."""
    out: list[str | Path] = []
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        out.append(resolve_mesh(name, urdf, package_dirs) or name)
    return out


def disabled_collision_pairs(srdf: Path) -> set[frozenset[str]]:
    """The link pairs an SRDF's ``<disable_collisions>`` elements exclude from self-collision."""
    if not srdf.is_file():
        raise RobotModelError(f"SRDF not found: {srdf}")
    try:
        root = ET.parse(srdf).getroot()
    except ET.ParseError as exc:
        raise RobotModelError(f"SRDF {srdf} is not valid XML: {exc}") from None
    pairs = set()
    for element in root.iter("disable_collisions"):
        a, b = element.get("link1"), element.get("link2")
        if not a or not b:
            raise RobotModelError(f"SRDF {srdf}: <disable_collisions> without link1/link2")
        pairs.add(frozenset((a, b)))
    return pairs


def link_masses(root: ET.Element) -> dict[str, float]:
    """Each link's ``<inertial><mass>`` (kg), 0 for links without one."""
    masses = {}
    for link in root.iter("link"):
        mass = link.find("inertial/mass")
        masses[link.get("name", "?")] = float(mass.get("value", 0.0)) if mass is not None else 0.0
    return masses
