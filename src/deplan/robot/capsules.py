"""A robot's collision capsules: from the URDF, fitted to its shapes, placed on joints, and
the self-collision pairs to check.

Capsules come from the URDF when a link has only capsules and spheres (a
``<cylinder>`` with Pinocchio's ``<collision_checking><capsule/>`` tag); otherwise
they are fitted to all of the link's collision shapes, or to its visual shapes when it
has none: one capsule per link in the ``single`` collision model
(:mod:`deplan.robot.capsule_fit`), a few whose union covers the link within millimetres
to centimetres in the ``tight`` one (:mod:`deplan.robot.tight_fit`).  Self-collision pairs
are the capsules of non-adjacent links, minus the SRDF's disabled pairs and pairs
that touch in nearly every configuration.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from deplan import geometry
from deplan.errors import RobotModelError
from deplan.robot.capsule_fit import fit_capsule, shape_balls
from deplan.robot.link_surface import geometry_by_link, link_surface
from deplan.robot.model import Capsule, CapsuleSpec, frame_id
from deplan.robot.tight_fit import tight_capsules

log = logging.getLogger(__name__)


def fitted_capsules(shapes: list, collision_model: str = "single") -> list[tuple]:
    """Capsules ``(a, b, radius)`` (link frame, m) fitted around a link's ``shapes`` (each
    with its shape-to-link placement): one (``single``), or a few covering it tightly
    (``tight``; one when a shape has no surface that model can describe)."""
    if collision_model == "tight":
        try:
            return tight_capsules(link_surface(shapes))
        except ValueError as exc:
            log.debug("tight fit not possible (%s): one capsule", exc)
    centres, radii = [], []
    for shape, to_link in shapes:
        c, r = shape_balls(shape)
        centres.append(c @ to_link.rotation.T + to_link.translation)
        radii.append(r)
    return [fit_capsule(np.vstack(centres), np.concatenate(radii))]


def link_capsules(
    model: pin.Model,
    path: Path,
    dirs: Sequence[Path],
    xml_collisions: dict[str, int],
    xml_visuals: dict[str, int],
    collision_model: str = "single",
) -> tuple[list[CapsuleSpec], list[str]]:
    """Capsules of every link in link frames (URDF ones or fitted with ``collision_model``),
    and links without geometry."""
    try:
        collision = pin.buildGeomFromUrdf(
            model, str(path), pin.GeometryType.COLLISION, package_dirs=[str(d) for d in dirs]
        )
        needs_visual = any(xml_visuals.get(link, 0) and not n for link, n in xml_collisions.items())
        visual = (
            pin.buildGeomFromUrdf(
                model, str(path), pin.GeometryType.VISUAL, package_dirs=[str(d) for d in dirs]
            )
            if needs_visual
            else None
        )
    except (ValueError, RuntimeError) as exc:
        raise RobotModelError(f"URDF {path}: geometry could not be loaded: {exc}") from None
    by_link = geometry_by_link(model, collision)
    for link, count in xml_collisions.items():
        loaded = len(by_link.get(link, []))
        if loaded != count:
            raise RobotModelError(
                f"URDF {path}: link '{link}' declares {count} <collision> element(s) but "
                f"{loaded} were loaded; the parser dropped some geometry"
            )
    visual_by_link = geometry_by_link(model, visual) if visual is not None else {}
    specs: list[CapsuleSpec] = []
    bare: list[str] = []
    for link in xml_collisions:
        shapes, source = by_link.get(link), "fitted-collision"
        if not shapes:
            shapes, source = visual_by_link.get(link), "fitted-visual"
        if not shapes:
            bare.append(link)
            continue
        if source == "fitted-collision" and all(
            isinstance(s, (coal.Capsule, coal.Sphere)) for s, _ in shapes
        ):
            for shape, to_link in shapes:
                half = getattr(shape, "halfLength", 0.0)
                specs.append(
                    CapsuleSpec(
                        link,
                        to_link.act(np.array([0.0, 0.0, -half])),
                        to_link.act(np.array([0.0, 0.0, half])),
                        float(shape.radius),
                        "urdf",
                    )
                )
            continue
        for a, b, radius in fitted_capsules(shapes, collision_model):
            specs.append(CapsuleSpec(link, a, b, float(radius), source))
    return specs, bare


def place_capsules(
    model: pin.Model, specs: Sequence[CapsuleSpec], path: Path
) -> tuple[Capsule, ...]:
    capsules = []
    counts: dict[str, int] = {}
    for spec in specs:
        fid = frame_id(model, spec.link)
        if fid is None:
            raise RobotModelError(
                f"URDF {path}: capsule for unknown link '{spec.link}'; links: "
                f"{', '.join(f.name for f in model.frames if f.type == pin.FrameType.BODY)}"
            )
        frame = model.frames[fid]
        k = counts.get(spec.link, 0)
        counts[spec.link] = k + 1
        capsules.append(
            Capsule(
                name=f"{spec.link}_{k}",
                link=spec.link,
                joint_id=int(frame.parentJoint),
                a=np.asarray(spec.a, dtype=float),
                b=np.asarray(spec.b, dtype=float),
                a_joint=frame.placement.act(np.asarray(spec.a, dtype=float)),
                b_joint=frame.placement.act(np.asarray(spec.b, dtype=float)),
                radius=float(spec.radius),
                source=spec.source,
            )
        )
    return tuple(capsules)


def candidate_self_pairs(
    model: pin.Model, capsules: Sequence[Capsule], disabled: set[frozenset[str]]
) -> tuple[tuple[int, int], ...]:
    """Capsule pairs on links that are not adjacent and not disabled by the SRDF.

    Links joined by fixed joints form one rigid body (one Pinocchio joint): an
    SRDF pair disables every pair of capsules on the two bodies it names, so
    a flange link the SRDF does not mention (the UR5's ``ee_link``) inherits the
    disables of the link it is bolted to.
    """
    link_joint = {f.name: f.parentJoint for f in model.frames if f.type == pin.FrameType.BODY}
    disabled_bodies = {
        frozenset((link_joint[a], link_joint[b]))
        for a, b in (tuple(pair) for pair in disabled if len(pair) == 2)
        if a in link_joint and b in link_joint
    }
    pairs = []
    for i, ci in enumerate(capsules):
        for j in range(i + 1, len(capsules)):
            cj = capsules[j]
            ji, jj = ci.joint_id, cj.joint_id
            if ji == jj or model.parents[ji] == jj or model.parents[jj] == ji:
                continue
            if frozenset((ji, jj)) in disabled_bodies:
                continue
            pairs.append((i, j))
    return tuple(pairs)


#: A self-collision pair overlapping in at least this share of random configurations is taken
#: to be touching by construction (fat capsules on short links), like MoveIt's "always in
#: collision" pairs, and is not checked.
ALWAYS_TOUCHING = 0.95
TOUCH_SAMPLES = 256


def always_touching(
    model: pin.Model,
    capsules: Sequence[Capsule],
    pairs: Sequence[tuple[int, int]],
    lower: np.ndarray,
    upper: np.ndarray,
) -> set[tuple[int, int]]:
    if not pairs:
        return set()
    rng = np.random.default_rng(0)
    data = model.createData()
    Q = rng.uniform(lower, upper, (TOUCH_SAMPLES, model.nq))
    A = np.empty((1, TOUCH_SAMPLES, len(capsules), 3))
    B = np.empty_like(A)
    for n, q in enumerate(Q):
        pin.forwardKinematics(model, data, q)
        for c, cap in enumerate(capsules):
            A[0, n, c] = data.oMi[cap.joint_id].act(cap.a_joint)
            B[0, n, c] = data.oMi[cap.joint_id].act(cap.b_joint)
    radii = np.array([c.radius for c in capsules])
    clearance = geometry.self_clearance(A, B, radii, np.array(pairs, dtype=np.int64))[0]
    share = (clearance < 0).mean(axis=0)
    return {pair for pair, f in zip(pairs, share) if f >= ALWAYS_TOUCHING}
