"""The paper's arm, urdf/arm3dof.urdf: geometry, inertias, limits, capsules."""

from __future__ import annotations

import importlib.util
import math
import xml.etree.ElementTree as ET

import coal
import numpy as np
import pinocchio as pin

from conftest import ARM_URDF, ROOT, random_configurations


def paper_ee(q: np.ndarray, L1: float, L2: float, L3: float) -> np.ndarray:
    """The paper's closed form (Sec. II-A), shoulder at height L1."""
    t1, t2, t3 = q
    r = L2 * math.sin(t2) + L3 * math.sin(t2 + t3)
    return np.array(
        [math.sin(t1) * r, math.cos(t1) * r, L1 + L2 * math.cos(t2) + L3 * math.cos(t2 + t3)]
    )


def test_file_is_what_the_generator_writes():
    spec = importlib.util.spec_from_file_location("gen", ROOT / "scripts" / "make_arm3dof_urdf.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    assert ARM_URDF.read_text() == gen.build()


def test_end_effector_matches_paper_closed_form(arm):
    data = arm.model.createData()
    L1, L2, L3 = 0.66, 0.4318, 0.4331
    for q in random_configurations(arm, 200, seed=11):
        pin.framesForwardKinematics(arm.model, data, q)
        x = data.oMf[arm.ee_frame_id].translation
        np.testing.assert_allclose(x, paper_ee(q, L1, L2, L3), atol=1e-12, rtol=0)


def test_joint_limits_are_table_ii(arm):
    np.testing.assert_allclose(np.degrees(arm.upper), [160, 110, 135], atol=1e-12)
    np.testing.assert_allclose(np.degrees(arm.lower), [-160, -110, -135], atol=1e-12)
    assert np.all(arm.velocity_limit > 0)


def test_inertias_are_uniform_solid_cylinders():
    root = ET.parse(ARM_URDF).getroot()
    links = [link for link in root.iter("link") if link.find("inertial") is not None]
    assert [link.get("name") for link in links] == ["link1", "link2", "link3"]
    for link in links:
        cylinder = link.find("collision/geometry/cylinder")
        r, length = float(cylinder.get("radius")), float(cylinder.get("length"))
        inertial = link.find("inertial")
        m = float(inertial.find("mass").get("value"))
        inertia = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
        assert math.isclose(inertia["ixx"], m * (3 * r * r + length * length) / 12, rel_tol=1e-15)
        assert math.isclose(inertia["iyy"], inertia["ixx"], rel_tol=1e-15)
        assert math.isclose(inertia["izz"], m * r * r / 2, rel_tol=1e-15)
        assert inertia["ixy"] == inertia["ixz"] == inertia["iyz"] == 0.0
        com = [float(v) for v in inertial.find("origin").get("xyz").split()]
        assert com == [0.0, 0.0, length / 2]


def test_pinocchio_builds_capsules(arm):
    geom = pin.buildGeomFromUrdf(arm.model, str(ARM_URDF), pin.GeometryType.COLLISION)
    assert geom.ngeoms == 3
    assert all(isinstance(g.geometry, coal.Capsule) for g in geom.geometryObjects)
    lengths = [np.linalg.norm(c.b - c.a) for c in arm.capsules]
    np.testing.assert_allclose(lengths, [0.66, 0.4318, 0.4331], atol=1e-15)
    assert [c.radius for c in arm.capsules] == [0.08, 0.06, 0.045]
    assert [c.link for c in arm.capsules] == ["link1", "link2", "link3"]


def test_arm_length_and_mass(arm):
    assert math.isclose(arm.arm_length, 0.4318 + 0.4331, rel_tol=1e-15)
    assert math.isclose(arm.moving_mass, 12.0 + 17.4 + 4.8, rel_tol=1e-15)


def test_motion_radius_bounds_point_speeds(arm):
    """No capsule point moves faster than sum_j |qdot_j| rho_j (checked by finite differences)."""
    from deplan.backends.pinocchio_backend import PinocchioBackend

    backend = PinocchioBackend(arm, np.zeros(0))
    rho = arm.motion_radius()
    rng = np.random.default_rng(5)
    for q in random_configurations(arm, 50, seed=6):
        dq = rng.normal(size=3) * 1e-6
        A0, B0 = backend.segments(q[None])
        A1, B1 = backend.segments((q + dq)[None])
        moved = max(np.linalg.norm(A1 - A0, axis=-1).max(), np.linalg.norm(B1 - B0, axis=-1).max())
        assert moved <= np.abs(dq) @ rho * (1 + 1e-6)


def test_reach_near_a_configuration_bounds_point_speeds(arm):
    """Within a step of q, no capsule point moves faster than capsule_reach_near allows."""
    from deplan.backends.pinocchio_backend import PinocchioBackend

    backend = PinocchioBackend(arm, np.zeros(0))
    step = arm.velocity_limit * 0.1
    rng = np.random.default_rng(8)
    for q in random_configurations(arm, 30, seed=9):
        reach = arm.capsule_reach_near(q, step)
        assert np.all(reach <= arm.capsule_reach() + 1e-12)
        for _ in range(5):
            q1 = np.clip(q + rng.uniform(-step, step), arm.lower, arm.upper)
            dq = rng.normal(size=3) * 1e-7
            A0, B0 = backend.segments(q1[None])
            A1, B1 = backend.segments((q1 + dq)[None])
            moved = np.maximum(np.linalg.norm(A1 - A0, axis=-1), np.linalg.norm(B1 - B0, axis=-1))
            assert np.all(moved[0, 0] <= reach @ np.abs(dq) * (1 + 1e-5) + 1e-15)


def test_the_package_ships_the_same_paper_arm():
    """The installed package's copy of the paper's arm (used by the bench suites) is the
    repository's ``urdf/arm3dof.urdf``, byte for byte."""
    from deplan.robot.model import PAPER_ARM_URDF

    assert PAPER_ARM_URDF.read_bytes() == ARM_URDF.read_bytes()
