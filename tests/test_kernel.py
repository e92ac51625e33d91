"""The compiled kernel against Pinocchio (kinematics, Jacobian, energies, RNEA) and Coal
(signed distances, penetrations included), on the paper arm and five known arms.

Seeded and deterministic.  Each arm is checked with its own capsules and self pairs
(``Kernel.for_robot``) and with random capsules (zero-length ones too) on all pairs, so
that overlapping neighbours give self penetrations.  Every kernel compiles once per
process (numba caches them on disk); the data and references are built once per arm.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from conftest import ARM_URDF
from deplan.errors import BackendError, DeplanError
from deplan.kernel import THREADS_ENV, Kernel, point_segment_distance, segment_segment_distance
from deplan.robot import load_robot
from deplan.robot.known import resolve

ARMS = ["arm3dof", "ur5", "panda", "so100", "xarm7", "z1"]
N_CONFIGS = 200
TOL = 1e-9
FK_TOL = 1e-12


def random_capsules(model: pin.Model, rng: np.random.Generator) -> tuple:
    """1-2 capsules per joint with random radii: one from near the joint towards a child
    joint (so neighbours overlap), the others random (zero-length every so often); all pairs."""
    joints, a, b, r = [], [], [], []
    for j in range(1, model.njoints):
        children = [k for k in range(j + 1, model.njoints) if model.parents[k] == j]
        for m in range(rng.integers(1, 3)):
            start = rng.uniform(-0.12, 0.12, 3)
            if m == 0 and children:
                end = model.jointPlacements[children[0]].translation + rng.uniform(-0.05, 0.05, 3)
            else:
                direction = rng.normal(size=3)
                length = 0.0 if rng.random() < 0.1 else rng.uniform(0.02, 0.35)
                end = start + length * direction / np.linalg.norm(direction)
            joints.append(j)
            a.append(start)
            b.append(end)
            r.append(rng.uniform(0.01, 0.08))
    C = len(joints)
    pairs = np.array([(i, k) for i in range(C) for k in range(i + 1, C)], dtype=np.int64)
    return np.array(joints), np.array(a), np.array(b), np.array(r), pairs.reshape(-1, 2)


def coal_shape(a: np.ndarray, b: np.ndarray, radius: float) -> tuple:
    """Coal capsule (z along AB, centred at the midpoint) or sphere, with its transform."""
    axis = b - a
    length = float(np.linalg.norm(axis))
    centre = 0.5 * (a + b)
    if length == 0.0:
        return coal.Sphere(radius), coal.Transform3s(np.eye(3), centre)
    rot = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), axis / length).matrix()
    return coal.Capsule(radius, length), coal.Transform3s(rot, centre)


def coal_distance(s1, t1, s2, t2) -> float:
    return coal.distance(s1, t1, s2, t2, coal.DistanceRequest(), coal.DistanceResult())


def coal_clearances(A, B, radii, centers, sphere_radius, pairs, per: int) -> tuple:
    """Coal's ``(N, C, J)`` capsule-sphere and ``(N, P)`` capsule-capsule distances for
    world segments ``A, B (N, C, 3)``; row n sees ``centers[n // per]``."""
    spheres = [coal.Sphere(r) for r in sphere_radius]
    N, C, J = A.shape[0], A.shape[1], len(sphere_radius)
    obstacle, selfd = np.empty((N, C, J)), np.empty((N, len(pairs)))
    for n in range(N):
        shapes = [coal_shape(A[n, c], B[n, c], radii[c]) for c in range(C)]
        for c, (shape, tf) in enumerate(shapes):
            for j in range(J):
                place = coal.Transform3s(np.eye(3), centers[n // per, j])
                obstacle[n, c, j] = coal_distance(shape, tf, spheres[j], place)
        for m, (i, k) in enumerate(pairs):
            selfd[n, m] = coal_distance(*shapes[i], *shapes[k])
    return obstacle, selfd


def pinocchio_reference(robot, caps: tuple, Q, V, Acc) -> dict:
    """Everything Pinocchio says of each configuration: placements, frames, the ee
    Jacobian, world capsule ends (of ``robot`` and of ``caps``), energies, RNEA."""
    model, data = robot.model, robot.model.createData()
    ends = [(c.joint_id, c.a_joint, c.b_joint) for c in robot.capsules]
    ends_random = list(zip(caps[0], caps[1], caps[2]))
    keys = ("R", "p", "frames", "jac", "A", "B", "A2", "B2", "ke", "pe", "tau")
    ref = {key: [] for key in keys}
    for q, v, acc in zip(Q, V, Acc):
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        ref["R"].append([data.oMi[j].rotation.copy() for j in range(model.njoints)])
        ref["p"].append([data.oMi[j].translation.copy() for j in range(model.njoints)])
        ref["frames"].append([data.oMf[f].translation.copy() for f in range(model.nframes)])
        for key, table in (("", ends), ("2", ends_random)):
            ref["A" + key].append([data.oMi[int(j)].act(a) for j, a, _ in table])
            ref["B" + key].append([data.oMi[int(j)].act(b) for j, _, b in table])
        jac = pin.computeFrameJacobian(model, data, q, robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED)
        ref["jac"].append(jac[:3].copy())
        ref["ke"].append(pin.computeKineticEnergy(model, data, q, v))
        ref["pe"].append(pin.computePotentialEnergy(model, data, q))
        ref["tau"].append(pin.rnea(model, data, q, v, acc).copy())
    return {key: np.array(x) for key, x in ref.items()}


def spheres_near(A, B, rng, per: int, J: int = 4) -> tuple:
    """``(S, J, 3)`` centres, each near a random point of a random capsule of its sample,
    and ``(J,)`` radii, so that many capsule-sphere pairs penetrate."""
    S = A.shape[0] // per
    centers = np.empty((S, J, 3))
    for s in range(S):
        for j in range(J):
            n, c, u = s * per + rng.integers(per), rng.integers(A.shape[1]), rng.random()
            point = (1 - u) * A[n, c] + u * B[n, c]
            centers[s, j] = point + rng.normal(scale=0.05, size=3)
    return centers, rng.uniform(0.1, 0.4, J)


def build_case(name: str, robot) -> dict:
    rng = np.random.default_rng(sum(map(ord, name)))  # seeded per arm
    model = robot.model
    caps = random_capsules(model, rng)
    Q = rng.uniform(robot.lower, robot.upper, (N_CONFIGS, robot.nq))
    V = rng.normal(scale=1.5, size=Q.shape)
    Acc = rng.normal(scale=3.0, size=Q.shape)
    ref = pinocchio_reference(robot, caps, Q, V, Acc)
    per = 2
    centers, sphere_radius = spheres_near(ref["A2"], ref["B2"], rng, per)
    real = [c.radius for c in robot.capsules]
    all_pairs = np.array(
        [(i, k) for i in range(len(real)) for k in range(i + 1, len(real))], dtype=np.int64
    )
    return dict(
        robot=robot,
        Q=Q,
        V=V,
        Acc=Acc,
        ref=ref,
        per=per,
        centers=centers,
        sphere_radius=sphere_radius,
        caps=caps,
        all_pairs=all_pairs,
        kernel=Kernel.for_robot(robot, threads=1),
        random=Kernel(model, *caps, ee_frame_id=robot.ee_frame_id, threads=1),
        coal_real=coal_clearances(ref["A"], ref["B"], real, centers, sphere_radius, all_pairs, per),
        coal_random=coal_clearances(
            ref["A2"], ref["B2"], caps[3], centers, sphere_radius, caps[4], per
        ),
    )


@pytest.fixture(scope="module")
def case(known_arms):
    """``case(name)``: the arm's kernels, random data and references, built once."""
    cache: dict = {}

    def get(name: str) -> dict:
        if name not in cache:
            robot = load_robot(ARM_URDF, "ee") if name == "arm3dof" else known_arms(name)
            cache[name] = build_case(name, robot)
        return cache[name]

    return get


def time_samples(c: dict, X: np.ndarray) -> np.ndarray:
    return X.reshape(len(X) // c["per"], c["per"], *X.shape[1:])


@pytest.mark.parametrize("name", ARMS)
def test_kinematics_match_pinocchio(case, name):
    c = case(name)
    kernel, Q, ref = c["kernel"], c["Q"], c["ref"]
    R, p = kernel.joint_placements(Q)
    frames = np.stack([kernel.frame_position(Q, f) for f in range(len(kernel.tree.frames))], 1)
    A, B = kernel.segments(Q)
    A2, B2 = c["random"].segments(Q)
    errors = {
        "oMi_R": np.abs(R - ref["R"]).max(),
        "oMi_p": np.abs(p - ref["p"]).max(),
        "frames": np.abs(frames - ref["frames"]).max(),
        "ee": np.abs(kernel.ee_position(Q) - ref["frames"][:, kernel.ee_frame_id]).max(),
        "jacobian": np.abs(kernel.ee_jacobian(Q) - ref["jac"]).max(),
        "segments": max(np.abs(A - ref["A"]).max(), np.abs(B - ref["B"]).max()),
        "random segments": max(np.abs(A2 - ref["A2"]).max(), np.abs(B2 - ref["B2"]).max()),
    }
    assert max(errors.values()) < FK_TOL, errors


@pytest.mark.parametrize("name", ARMS)
def test_dynamics_match_pinocchio(case, name):
    c = case(name)
    kernel, Q, V, ref = c["kernel"], c["Q"], c["V"], c["ref"]
    ke, pe = kernel.energies(Q, V)
    errors = {
        "kinetic": np.abs(ke - ref["ke"]).max(),
        "kinetic alone": np.abs(kernel.kinetic_energy(Q, V) - ref["ke"]).max(),
        "potential": np.abs(pe - ref["pe"]).max(),
        "potential alone": np.abs(kernel.potential_energy(Q) - ref["pe"]).max(),
        "rnea": np.abs(kernel.rnea(Q, V, c["Acc"]) - ref["tau"]).max(),
    }
    assert max(errors.values()) < TOL, errors


@pytest.mark.parametrize("name", ARMS)
@pytest.mark.parametrize("capsules", ["robot", "random"])
def test_distances_match_coal(case, name, capsules):
    c = case(name)
    Qs = time_samples(c, c["Q"])
    if capsules == "robot":
        kernel, pairs, (obstacle, selfd) = c["kernel"], c["all_pairs"], c["coal_real"]
    else:
        kernel, pairs, (obstacle, selfd) = c["random"], c["caps"][4], c["coal_random"]
    mine_obstacle = kernel.sphere_clearance(Qs, c["centers"], c["sphere_radius"])
    mine_self = kernel.self_clearance(c["Q"], pairs)
    assert (obstacle < 0).mean() >= 0.1, "the batch must include penetrating spheres"
    assert (selfd < 0).mean() >= 0.05, "the batch must include penetrating capsule pairs"
    np.testing.assert_allclose(mine_obstacle, time_samples(c, obstacle), atol=TOL, rtol=0)
    np.testing.assert_allclose(mine_self, selfd, atol=TOL, rtol=0)


@pytest.mark.parametrize("name", ARMS)
def test_min_clearance_is_the_min_of_the_arrays(case, name):
    c = case(name)
    Q, centers, sr = c["Q"], c["centers"], c["sphere_radius"]
    Qs = time_samples(c, Q)
    for kernel in (c["kernel"], c["random"]):
        expected = np.minimum(
            kernel.sphere_clearance(Qs, centers, sr).min(axis=(2, 3), initial=np.inf),
            kernel.self_clearance(Qs).min(axis=2, initial=np.inf),
        )
        np.testing.assert_array_equal(kernel.min_clearance(Qs, centers, sr), expected)
    kernel, none = c["random"], np.zeros((0, 2), dtype=np.int64)
    flat = kernel.sphere_clearance(Q, centers[0], sr).min(axis=(1, 2))
    np.testing.assert_array_equal(kernel.min_clearance(Q, centers[0], sr, none), flat)
    no_spheres = kernel.min_clearance(Q, np.zeros((0, 3)), np.zeros(0))
    np.testing.assert_array_equal(no_spheres, kernel.self_clearance(Q).min(axis=1))
    assert np.all(np.isinf(kernel.min_clearance(Q, np.zeros((0, 3)), np.zeros(0), none)))


def test_parallel_equals_serial(case):
    c = case("panda")
    kernel, Q, V, Acc = c["random"], c["Q"], c["V"], c["Acc"]
    args = (time_samples(c, Q), c["centers"], c["sphere_radius"])
    results = []
    for threads in (1, 2):
        kernel.threads = threads
        results.append(
            [
                *kernel.joint_placements(Q),
                kernel.ee_position(Q),
                kernel.ee_jacobian(Q),
                *kernel.segments(Q),
                kernel.sphere_clearance(*args),
                kernel.self_clearance(Q),
                kernel.min_clearance(*args),
                *kernel.energies(Q, V),
                kernel.rnea(Q, V, Acc),
            ]
        )
    kernel.threads = 1
    for serial, parallel in zip(*results):
        np.testing.assert_array_equal(serial, parallel)


def test_threads_come_from_the_environment(case, monkeypatch):
    robot = case("arm3dof")["robot"]
    monkeypatch.delenv(THREADS_ENV, raising=False)
    assert Kernel.for_robot(robot).threads == 1
    monkeypatch.setenv(THREADS_ENV, "3")
    assert Kernel.for_robot(robot).threads == 3
    for bad in ("0", "two", "-1"):
        monkeypatch.setenv(THREADS_ENV, bad)
        with pytest.raises(DeplanError, match=THREADS_ENV):
            Kernel.for_robot(robot)


def _brute_segment_distance(P, Q, R, S, n: int = 2001) -> float:
    """Dense-grid minimum refined by the exact point-segment distance (an independent check)."""
    u = np.linspace(0.0, 1.0, n)
    d1 = min(point_segment_distance(R, S, x) for x in P + u[:, None] * (Q - P))
    d2 = min(point_segment_distance(P, Q, x) for x in R + u[:, None] * (S - R))
    return min(d1, d2)


def test_segment_distance_degenerate_cases():
    rng = np.random.default_rng(7)
    z, o, x = np.array([0.0, 0.0, 1.0]), np.zeros(3), np.array([1.0, 0.0, 0.0])
    approx = lambda value: pytest.approx(value, abs=1e-15)  # noqa: E731
    assert segment_segment_distance(o, z, x, x + z) == approx(1.0)  # parallel, overlapping
    assert segment_segment_distance(o, z, x + 2 * z, x + 3 * z) == approx(np.sqrt(2.0))
    assert segment_segment_distance(o, z, x + z, x) == approx(1.0)  # anti-parallel
    assert segment_segment_distance(o, z, 0.5 * z, 2 * z) == 0.0  # collinear, overlapping
    assert segment_segment_distance(o, z, 2 * z, 3 * z) == approx(1.0)  # collinear, apart
    assert segment_segment_distance(x, x, o, z) == approx(1.0)  # point - segment
    assert segment_segment_distance(o, z, x + 2 * z, x + 2 * z) == approx(np.sqrt(2.0))
    assert segment_segment_distance(x, x, o, o) == approx(1.0)  # point - point
    assert point_segment_distance(o, o, x) == approx(1.0)
    for _ in range(60):  # crossing and nearly parallel segments
        P, Q = rng.normal(size=3), rng.normal(size=3)
        if rng.random() < 0.5:
            R = P + rng.normal(scale=0.3, size=3)
            S = R + (Q - P) * rng.uniform(-1.5, 1.5) + rng.normal(scale=1e-9, size=3)
        else:
            R, S = rng.normal(size=3), rng.normal(size=3)
        exact, brute = segment_segment_distance(P, Q, R, S), _brute_segment_distance(P, Q, R, S)
        assert exact <= brute + 1e-12
        assert brute - exact < 1e-5  # the grid's resolution


def test_degenerate_capsules_match_coal():
    """Sphere-like (zero-length) and parallel capsules against Coal."""
    z = np.array([0.0, 0.0, 1.0])
    cases = [
        (np.zeros(3), 0.4 * z, [0.1, 0, 0.1], [0.1, 0, 0.5], 0.05, 0.03),  # parallel, overlap
        (np.zeros(3), 0.4 * z, [0.3, 0, 0.7], [0.3, 0, 0.9], 0.05, 0.03),  # parallel, apart
        (np.zeros(3), np.zeros(3), [0.1, 0, -0.1], [0.1, 0, 0.4], 0.05, 0.03),  # a point
        (np.zeros(3), 0.4 * z, [0.02, 0, 0.1], [0.02, 0, 0.1], 0.05, 0.03),  # point inside
    ]
    for a1, b1, a2, b2, r1, r2 in cases:
        a2, b2 = np.array(a2, dtype=float), np.array(b2, dtype=float)
        mine = segment_segment_distance(a1, b1, a2, b2) - r1 - r2
        theirs = coal_distance(*coal_shape(a1, b1, r1), *coal_shape(a2, b2, r2))
        assert abs(mine - theirs) < TOL


def test_refuses_a_prismatic_joint():
    _, urdf, _ = resolve("panda")  # the full model, fingers (prismatic) included
    model = pin.buildModelFromUrdf(str(urdf))
    with pytest.raises(BackendError, match="revolute joints only"):
        Kernel(model, [1], np.zeros((1, 3)), np.zeros((1, 3)), [0.1])
