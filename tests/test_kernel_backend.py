"""Cross-check: the kernel backend and the Pinocchio/Coal backend agree on every quantity
and on the step sweep, on the paper arm, the UR5 and the Panda; a kernel plan validates."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

import deplan
from conftest import ARM_URDF, EXAMPLES, random_configurations
from deplan import geometry
from deplan.backends import BACKEND_NAMES, make_backend
from deplan.backends.kernel_backend import KernelBackend
from deplan.backends.pinocchio_backend import PinocchioBackend
from deplan.backends.sweep import SweepStep, grid_size
from deplan.io.plan_file import read_plan, write_plan_json
from deplan.planning.cost import CostOptions, StepCost
from deplan.robot import load_robot
from deplan.validate import validate_plan
from deplan.world.obstacle_set import ObstacleSet

TOL = 1e-9
ARMS = ["arm3dof", "ur5", "panda"]
#: Step length (s) per arm: the paper arm's joints are slow (1 rad/s), the others' fast.
DT = {"arm3dof": 0.5, "ur5": 0.15, "panda": 0.2}


def obstacles_near(robot, backend, rng: np.random.Generator, J: int = 4) -> ObstacleSet:
    """J moving spheres near the arm: each starts just off a point of a capsule in a random
    configuration, and is kept when, at every 0.1 s up to 1 s, it collides with the arm
    in 2-40 % of random configurations and is 0.15 m clear of it in 30 % or more (so
    not a sphere that always touches the base)."""
    A, B = backend.segments(random_configurations(robot, 300, seed=int(rng.integers(1 << 30))))
    centers, velocities, radii = [], [], []
    while len(centers) < J:
        n, c, u = rng.integers(A.shape[1]), rng.integers(A.shape[2]), rng.random()
        radius, velocity = rng.uniform(0.08, 0.2), rng.normal(scale=0.2, size=3)
        direction = rng.normal(size=3)
        gap = backend.segment_radius[c] + radius + rng.uniform(-0.05, 0.15)
        centre = (1 - u) * A[0, n, c] + u * B[0, n, c] + gap * direction / np.linalg.norm(direction)
        path = centre + np.linspace(0.0, 1.0, 11)[:, None] * velocity
        clear = geometry.pair_clearance(  # the sphere at each time as one of 11 spheres
            A, B, backend.segment_radius, path[None], np.full(len(path), radius)
        )[0].min(axis=1)  # (configurations, times)
        hit, far = (clear < 0).mean(axis=0), (clear > 0.15).mean(axis=0)
        if np.all((hit >= 0.02) & (hit <= 0.4) & (far >= 0.3)):
            centers.append(centre)
            velocities.append(velocity)
            radii.append(radius)
    return ObstacleSet(np.array(centers), np.array(velocities), np.array(radii))


@pytest.fixture(scope="module")
def setup(known_arms):
    """``setup(name)``: (robot, obstacles, pinocchio backend, kernel backend), built once."""
    cache: dict = {}

    def get(name: str) -> tuple:
        if name not in cache:
            robot = load_robot(ARM_URDF, "ee") if name == "arm3dof" else known_arms(name)
            rng = np.random.default_rng(sum(map(ord, name)))
            obstacles = obstacles_near(robot, PinocchioBackend(robot, np.zeros(0)), rng)
            cache[name] = (
                robot,
                obstacles,
                PinocchioBackend(robot, obstacles.radii),
                make_backend("kernel", robot, obstacles.radii),
            )
        return cache[name]

    return get


def test_the_registry_lists_the_kernel_last():
    assert BACKEND_NAMES == ("analytic", "pinocchio", "kernel")


@pytest.mark.parametrize("name", ARMS)
def test_quantities_agree(setup, name):
    robot, obstacles, pinocchio, kernel = setup(name)
    assert isinstance(kernel, KernelBackend) and kernel.name == "kernel"
    np.testing.assert_array_equal(kernel.segment_radius, pinocchio.segment_radius)
    Q = random_configurations(robot, 3 * 50, seed=7).reshape(3, 50, robot.nq)
    V = np.random.default_rng(8).normal(scale=1.5, size=(50, robot.nq))
    q = Q[0]
    pairs = [
        (kernel.ee_position(q), pinocchio.ee_position(q)),
        (kernel.kinetic_energy(q, V), pinocchio.kinetic_energy(q, V)),
        (kernel.potential_energy(q), pinocchio.potential_energy(q)),
        *zip(kernel.segments(Q), pinocchio.segments(Q)),
        (kernel.self_clearances(Q), pinocchio.self_clearances(Q)),
    ]
    for mine, theirs in pairs:
        assert mine.shape == theirs.shape
        np.testing.assert_allclose(mine, theirs, atol=TOL, rtol=0)
    centers = obstacles.at(np.array([0.0, 0.4, 0.9]))
    ck, cp = kernel.clearances(Q, centers), pinocchio.clearances(Q, centers)
    assert (cp < 0).mean() > 0.01, "the batch must include penetrating configurations"
    np.testing.assert_allclose(ck, cp, atol=TOL, rtol=0)
    mk, mp = kernel.min_clearance(Q, centers), pinocchio.min_clearance(Q, centers)
    assert mk.shape == mp.shape == (3, 50)
    np.testing.assert_allclose(mk, mp, atol=TOL, rtol=0)


@pytest.mark.parametrize("name", ARMS)
def test_rnea_and_jacobian_agree_with_pinocchio(setup, name):
    robot, _, _, kernel = setup(name)
    rng = np.random.default_rng(3)
    Q = random_configurations(robot, 30, seed=5)
    V, A = rng.normal(size=Q.shape), rng.normal(size=Q.shape)
    model, data = robot.model, robot.model.createData()
    tau = np.array([pin.rnea(model, data, q, v, a) for q, v, a in zip(Q, V, A)])
    np.testing.assert_allclose(kernel.rnea(Q, V, A), tau, atol=TOL, rtol=0)
    frame, world = robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED
    jac = np.array([pin.computeFrameJacobian(model, data, q, frame, world)[:3] for q in Q])
    np.testing.assert_allclose(kernel.ee_jacobian(Q), jac, atol=1e-12, rtol=0)


def random_steps(robot, pinocchio, obstacles, dt: float, margin: float, count: int = 4):
    """Steps from configurations whose clearance spans colliding to far, with candidates
    uniform in each step's box (joint limits intersected with ``q_prev +- w_max dt``)."""
    rng = np.random.default_rng(11)
    Q = random_configurations(robot, 300, seed=12)
    t_prev = 0.3
    start = pinocchio.min_clearance(Q[None], obstacles.at(t_prev))[0]
    grid = grid_size(robot, dt, obstacles.max_speed, margin)
    for wanted in np.linspace(-0.02, 0.3, count):
        n = int(np.argmin(np.abs(start - wanted)))
        q_prev = Q[n]
        box = robot.velocity_limit * dt
        targets = q_prev + rng.uniform(-1.0, 1.0, (60, robot.nq)) * box
        targets = np.clip(targets, robot.lower, robot.upper)
        yield SweepStep(q_prev, float(start[n]), t_prev, dt, obstacles, margin, grid), targets


@pytest.mark.parametrize("name", ARMS)
def test_sweep_clearance_agrees(setup, name):
    robot, obstacles, pinocchio, kernel = setup(name)
    margin = 0.05
    found, skipped = [], 0
    for step, targets in random_steps(robot, pinocchio, obstacles, DT[name], margin):
        sk, sp = kernel.sweep_clearance(step, targets), pinocchio.sweep_clearance(step, targets)
        np.testing.assert_allclose(sk, sp, atol=TOL, rtol=0)
        found.append(sk)
        args = (step.q_prev, step.t_prev, step.dt, step.obstacles, step.margin)
        skipped += int((~kernel._step_filter(kernel, *args).active).sum())
    found = np.concatenate(found)
    assert (found < margin).any() and (found >= margin).any(), "both kinds of candidate"
    assert skipped > 0, "some pairs must be prefiltered away (the floor is used)"


def test_step_cost_terms_agree(setup):
    """The planner's cost of one UR5 step is the same with either backend."""
    robot, obstacles, pinocchio, kernel = setup("ur5")
    step, targets = next(iter(random_steps(robot, pinocchio, obstacles, DT["ur5"], 0.05, 1)))
    options = CostOptions(safety_margin=0.05)
    goal = np.array([-0.35, 0.45, 0.35])
    terms = [
        StepCost(b, obstacles, goal, step.q_prev, step.t_prev, step.dt, options, step.grid).terms(
            targets
        )
        for b in (pinocchio, kernel)
    ]
    for field in dataclasses.fields(terms[0]):
        a, b = getattr(terms[0], field.name), getattr(terms[1], field.name)
        np.testing.assert_allclose(a, b, atol=TOL, rtol=1e-12, err_msg=field.name)


def test_nothing_to_check_gives_infinite_clearance():
    robot = load_robot(ARM_URDF, "ee", self_collision=False)
    backend = make_backend("kernel", robot, np.zeros(0))
    Q = random_configurations(robot, 4, 0)
    assert np.all(np.isinf(backend.min_clearance(Q[None], np.zeros((1, 0, 3)))))
    step = SweepStep(Q[0], np.inf, 0.0, 0.1, ObstacleSet.of([]), 0.05, 8)
    assert np.all(np.isinf(backend.sweep_clearance(step, Q)))


def test_a_kernel_plan_of_the_paper_scenario_validates(tmp_path):
    scenario = deplan.load_scenario(EXAMPLES / "paper.toml")
    plan = deplan.plan(scenario.with_options(backend="kernel", method="greedy"))
    assert plan.reached, plan.status
    report = validate_plan(read_plan(write_plan_json(plan, tmp_path / "plan.json")))
    assert report.valid, report.problems
    assert report.min_clearance_m > 0
