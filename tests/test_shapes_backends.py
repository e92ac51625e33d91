"""Backends among obstacles of every shape: the kernel against the Pinocchio/Coal reference on
random scenes (penetrations included), the analytic backend's planes against the kernel and
its refusal of other shapes, the floor-exemption rule on the known arms, and the pieces the
sweeps rely on (per-obstacle speeds, the step cache's key)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import random_configurations
from deplan.backends import make_backend
from deplan.backends.sweep import StepFilter, SweepStep, grid_size, obstacles_key
from deplan.errors import BackendError
from deplan.kernel.obstacles import END_B, SEGMENT
from deplan.robot.floor_contact import floor_ends, floor_exempt, lowest_end_clearances
from deplan.world import shapes
from deplan.world.motion import Keyframes
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle

#: Kernel against Coal where Coal is exact (tests/test_shape_distance.py measured <= 1e-12).
EXACT_TOL = 1e-9
#: Cylinders: separated pairs against Coal's GJK at 1e-12 (measured 5e-11); penetrating
#: ones against Coal's EPA at its default 1e-6 (measured 1.1e-6), which never goes deeper
#: than the true depth.
CYLINDER_SEPARATED_TOL = 1e-9
CYLINDER_PENETRATING_TOL = 5e-6
SHAPES = ("sphere", "box", "capsule", "cylinder", "plane")


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    return shapes.quaternion_matrix(q / np.linalg.norm(q))


def random_obstacle(rng: np.random.Generator, shape: str) -> Obstacle:
    """An obstacle of ``shape`` at the origin (the tests give the centres per sample)."""
    rotation = None if shape in ("sphere", "plane") else random_rotation(rng)
    return Obstacle(
        center=np.zeros(3),
        shape=shape,
        radius=float(rng.uniform(0.03, 0.2)) if shape != "box" and shape != "plane" else None,
        size=rng.uniform(0.04, 0.4, 3) if shape == "box" else None,
        length=float(rng.uniform(0.05, 0.4)) if shape in ("capsule", "cylinder") else None,
        normal=rng.normal(size=3) if shape == "plane" else None,
        rotation=rotation,
    )


def scene(robot, rng: np.random.Generator, per_shape: int, samples: int):
    """``(obstacles, Q (S, 1, nq), centres (S, J, 3))``: ``per_shape`` obstacles of each
    shape, and at each of ``samples`` random configurations every obstacle centred just
    off a random point of a random capsule, so that many pairs penetrate."""
    obstacles = ObstacleSet.of([random_obstacle(rng, s) for s in SHAPES for _ in range(per_shape)])
    Q = random_configurations(robot, samples, int(rng.integers(1 << 30)))[:, None]
    A, B = make_backend("kernel", robot, np.zeros(0)).segments(Q)
    S, J = samples, len(obstacles)
    c = rng.integers(A.shape[2], size=(S, J))
    u = rng.random((S, J, 1))
    rows = np.arange(S)[:, None]
    points = (1 - u) * A[rows, 0, c] + u * B[rows, 0, c]
    offset = rng.normal(size=(S, J, 3))
    offset *= rng.uniform(0.0, 0.3, (S, J, 1)) / np.linalg.norm(offset, axis=2, keepdims=True)
    return obstacles, Q, points + offset


def assert_shapes_agree(kinds, kernel: np.ndarray, reference: np.ndarray) -> None:
    """Per shape, the kernel's clearances against the reference's (``(..., J)``)."""
    assert np.array_equal(np.isinf(kernel), np.isinf(reference))
    for code, name in enumerate(shapes.SHAPE_NAMES):
        k, p = kernel[..., kinds == code], reference[..., kinds == code]
        finite = np.isfinite(k)
        k, p = k[finite], p[finite]
        if code != shapes.CYLINDER:
            np.testing.assert_allclose(k, p, atol=EXACT_TOL, rtol=0, err_msg=name)
            continue
        apart = (k > 0) & (p > 0)
        np.testing.assert_allclose(k[apart], p[apart], atol=CYLINDER_SEPARATED_TOL, rtol=0)
        np.testing.assert_allclose(k[~apart], p[~apart], atol=CYLINDER_PENETRATING_TOL, rtol=0)
        assert np.all(k[~apart] <= p[~apart] + EXACT_TOL)  # EPA never goes too deep


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_kernel_matches_pinocchio_for_every_shape(known_arms, name):
    robot = known_arms(name)
    rng = np.random.default_rng(7)
    obstacles, Q, centres = scene(robot, rng, per_shape=3, samples=40)
    kernel = make_backend("kernel", robot, obstacles)
    reference = make_backend("pinocchio", robot, obstacles)
    mine, theirs = kernel.clearances(Q, centres), reference.clearances(Q, centres)
    assert (mine < 0).mean() > 0.1 and (mine > 0).mean() > 0.1  # both sides are tried
    assert_shapes_agree(obstacles.kinds, mine, theirs)
    own = kernel.self_clearances(Q)
    expected = np.minimum(mine.min(axis=(2, 3)), own.min(axis=2, initial=np.inf))
    np.testing.assert_array_equal(kernel.min_clearance(Q, centres), expected)
    np.testing.assert_allclose(
        reference.min_clearance(Q, centres), expected, atol=CYLINDER_PENETRATING_TOL
    )


def test_the_floor_pairs_agree_exempt_and_by_one_end(known_arms):
    robot = known_arms("ur5")
    rng = np.random.default_rng(3)
    obstacles, Q, centres = scene(robot, rng, per_shape=1, samples=30)
    world = obstacles.with_floor(0.0)
    floor_at = np.zeros((len(Q), 1, 3))
    centres = np.concatenate([centres, floor_at], axis=1)
    kernel, reference = (make_backend(n, robot, world, 0.05) for n in ("kernel", "pinocchio"))
    assert kernel.checked[:, -1].tolist() == [False, False] + [True] * 6
    assert kernel.ends[:, -1].tolist() == [0, 0, END_B, 0, 0, 0, 0, 0]
    mine, theirs = kernel.clearances(Q, centres), reference.clearances(Q, centres)
    assert_shapes_agree(world.kinds, mine, theirs)
    # the upper arm meets the floor by its end B: a ball of its radius there
    A, B = kernel.segments(Q)
    np.testing.assert_allclose(mine[:, 0, 2, -1], B[:, 0, 2, 2] - robot.capsules[2].radius)
    assert np.all(np.isinf(mine[:, 0, :2, -1]))


def test_every_backend_takes_radii_as_spheres(arm):
    radii = np.array([0.1, 0.2])
    for name in ("analytic", "pinocchio", "kernel"):
        backend = make_backend(name, arm, radii)
        assert backend.kinds.tolist() == [shapes.SPHERE] * 2 and backend.checked.all()
        np.testing.assert_array_equal(backend.dims[:, 0], radii)


def test_analytic_backend_refuses_a_box_naming_it(arm):
    obstacles = ObstacleSet.of(
        [
            Obstacle(center=[0.5, 0.0, 0.5], radius=0.1),
            Obstacle([0, 0, 1], shape="box", size=[1] * 3),
        ]
    )
    with pytest.raises(BackendError) as caught:
        make_backend("analytic", arm, obstacles)
    message = str(caught.value)
    assert "obstacle 2 is a box" in message and 'backend = "kernel"' in message
    assert "\n" not in message
    for name in ("kernel", "pinocchio"):  # the others take it
        make_backend(name, arm, obstacles)


def test_analytic_planes_match_the_kernel(arm):
    rng = np.random.default_rng(11)
    tilted = Obstacle(center=[0.3, 0.2, 0.9], shape="plane", normal=[0.3, -0.5, -1.0])
    ball = Obstacle(center=[0.4, 0.1, 0.8], radius=0.15, velocity=[0.0, 0.1, 0.0])
    obstacles = ObstacleSet.of([ball, tilted]).with_floor(-0.02)
    analytic = make_backend("analytic", arm, obstacles)
    kernel = make_backend("kernel", arm, obstacles)
    assert not analytic.checked[0, -1] and not kernel.checked[0, -1]  # the column stands
    Q = random_configurations(arm, 200, 5)[None]
    centres = obstacles.at(0.7)
    mine, theirs = analytic.clearances(Q, centres), kernel.clearances(Q, centres)
    assert np.array_equal(np.isinf(mine), np.isinf(theirs)) and (theirs < 0).any()
    finite = np.isfinite(theirs)
    np.testing.assert_allclose(mine[finite], theirs[finite], atol=1e-12, rtol=0)
    np.testing.assert_allclose(
        analytic.min_clearance(Q, centres), kernel.min_clearance(Q, centres), atol=1e-12
    )
    q_prev = random_configurations(arm, 1, 9)[0]
    dt, margin = 0.5, 0.05
    grid = grid_size(arm, dt, obstacles.max_speed, margin)
    start = float(kernel.min_clearance(q_prev[None, None], obstacles.at(1.0))[0, 0])
    step = SweepStep(q_prev, start, 1.0, dt, obstacles, margin, grid)
    box = arm.velocity_limit * dt
    Qs = q_prev + rng.uniform(-1, 1, (64, 3)) * box
    np.testing.assert_allclose(
        analytic.sweep_clearance(step, Qs), kernel.sweep_clearance(step, Qs), atol=1e-12
    )


@pytest.mark.parametrize(
    "name, exempt, resting",
    [
        ("ur5", ["base_link_0", "shoulder_link_0"], [("upper_arm_link_0", 0)]),
        ("panda", ["panda_link0_0"], []),
        ("arm3dof", ["link1_0"], []),
    ],
)
def test_floor_exemption_of_the_known_arms(known_arms, name, exempt, resting):
    robot = known_arms(name)
    names = [c.name for c in robot.capsules]
    found = [names[c] for c in np.flatnonzero(floor_exempt(robot, 0.0, 0.05))]
    print(f"{name}: exempt from the floor: {found}")
    assert found == exempt
    ends = floor_ends(robot, 0.0, 0.05)
    rests = [(names[c], 0 if ends[c] == END_B else 1) for c in np.flatnonzero(ends != SEGMENT)]
    print(f"{name}: resting capsule ends (0 = A, 1 = B): {rests}")
    assert rests == resting
    for capsule, end in rests:  # never touching, always within the margin
        assert 0.0 <= lowest_end_clearances(robot, 0.0)[names.index(capsule), end] < 0.05


def test_only_a_capsule_touching_the_floor_is_exempt(arm):
    """The column (on joint 1, vertical) is exempt from a floor it touches, not from one
    0.5 m below; the links on joints 2 and 3 (horizontal axes) never are."""
    assert floor_exempt(arm, -0.5, 0.05).tolist() == [False, False, False]
    assert floor_exempt(arm, 0.0, 0.05).tolist() == [True, False, False]
    assert floor_exempt(arm, -0.1, 0.05).tolist() == [True, False, False]  # 0.02 m clear


def test_speeds_and_bounding_radii_of_every_shape():
    course = Keyframes([0.0, 1.0, 3.0], [[0, 0, 0], [0.5, 0, 0], [0.5, 2.0, 0]])
    obstacles = ObstacleSet.of(
        [
            Obstacle([0, 0, 0], 0.1, velocity=[0.3, 0.4, 0.0]),
            Obstacle([0, 0, 0], 0.1, keyframes=course),
            Obstacle([0, 0, 0], shape="box", size=[0.2, 0.4, 0.4]),
            Obstacle([0, 0, 0], shape="capsule", radius=0.1, length=0.6),
            Obstacle([0, 0, 0], shape="cylinder", radius=0.3, length=0.8),
        ]
    ).with_floor(0.0)
    np.testing.assert_allclose(obstacles.speeds, [0.5, 1.0, 0, 0, 0, 0])
    assert obstacles.max_speed == pytest.approx(1.0)
    np.testing.assert_allclose(obstacles.bounding_radii, [0.1, 0.1, 0.3, 0.4, 0.5, np.inf])


def test_the_step_cache_sees_keyframes_and_shapes(arm):
    still = Obstacle([0.4, 0.0, 0.8], 0.1)
    keyed = Obstacle([0.4, 0.0, 0.8], 0.1, keyframes=Keyframes([0, 1], [[0.4, 0, 0.8], [2, 2, 2]]))
    cube = Obstacle([0.4, 0.0, 0.8], shape="box", size=[0.2] * 3)
    keys = {obstacles_key(ObstacleSet.of([o])) for o in (still, keyed, cube)}
    assert len(keys) == 3
    backend = make_backend("kernel", arm, ObstacleSet.of([still]))
    step_filter = StepFilter(arm, 1)
    q = np.array([0.0, 0.3, 0.5])
    first = step_filter(backend, q, 0.0, 0.5, ObstacleSet.of([still]), 0.05)
    again = step_filter(backend, q, 0.0, 0.5, ObstacleSet.of([keyed]), 0.05)
    assert again is not first  # recomputed: the keyframed sphere moves
