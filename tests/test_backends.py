"""Cross-check: the analytic oracle and the Pinocchio/Coal backend agree on every term."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from conftest import ARM_URDF, random_configurations
from deplan import geometry
from deplan.backends import make_backend
from deplan.backends.analytic import AnalyticBackend
from deplan.backends.pinocchio_backend import PinocchioBackend
from deplan.backends.sweep import SweepStep, grid_size
from deplan.errors import BackendError
from deplan.planning.cost import CostOptions, StepCost
from deplan.robot import load_robot
from deplan.world.obstacle_set import ObstacleSet
from deplan.world.obstacles import Obstacle

TOL = 1e-9


@pytest.fixture(scope="module")
def obstacles():
    rng = np.random.default_rng(42)
    centers = rng.uniform([-0.5, -0.5, 0.5], [0.5, 0.5, 1.2], (4, 3))
    return ObstacleSet(
        centers, rng.normal(scale=0.2, size=(4, 3)), np.array([0.15, 0.2, 0.25, 0.3])
    )


@pytest.fixture(scope="module")
def backends(arm, obstacles):
    return AnalyticBackend(arm, obstacles.radii), PinocchioBackend(arm, obstacles.radii)


@pytest.fixture(scope="module")
def batch(arm):
    Q = random_configurations(arm, 3 * 60, seed=7).reshape(3, 60, 3)
    V = np.random.default_rng(8).normal(scale=1.5, size=(60, 3))
    return Q, V


def test_positions_and_energies_agree(backends, batch):
    analytic, pinocchio = backends
    Q, V = batch
    q = Q[0]
    np.testing.assert_allclose(analytic.ee_position(q), pinocchio.ee_position(q), atol=TOL, rtol=0)
    np.testing.assert_allclose(
        analytic.kinetic_energy(q, V), pinocchio.kinetic_energy(q, V), atol=TOL, rtol=0
    )
    np.testing.assert_allclose(
        analytic.potential_energy(q), pinocchio.potential_energy(q), atol=TOL, rtol=0
    )
    for a, b in zip(analytic.segments(Q), pinocchio.segments(Q)):
        np.testing.assert_allclose(a, b, atol=TOL, rtol=0)


def test_clearances_agree_including_penetrations(backends, batch, obstacles):
    analytic, pinocchio = backends
    Q, _ = batch
    centers = obstacles.at(np.array([0.0, 0.7, 1.9]))
    ca, cp = analytic.clearances(Q, centers), pinocchio.clearances(Q, centers)
    assert (ca < 0).mean() > 0.05, "the batch must include penetrating configurations"
    np.testing.assert_allclose(ca, cp, atol=TOL, rtol=0)
    np.testing.assert_allclose(
        analytic.min_clearance(Q, centers), pinocchio.min_clearance(Q, centers), atol=TOL, rtol=0
    )
    np.testing.assert_allclose(pinocchio.min_clearance(Q, centers), cp.min(axis=(2, 3)), atol=TOL)


def test_paper_distances_agree(backends, batch, obstacles):
    analytic, pinocchio = backends
    Q, _ = batch
    centers = obstacles.at(np.array([0.0, 0.7, 1.9]))
    da, on_a = geometry.perpendicular_distance(*analytic.segments(Q), centers)
    dp, on_p = geometry.perpendicular_distance(*pinocchio.segments(Q), centers)
    np.testing.assert_allclose(da, dp, atol=TOL, rtol=0)
    np.testing.assert_array_equal(on_a, on_p)
    assert 0.1 < on_a.mean() < 0.9


@pytest.mark.parametrize("model", ["clearance", "paper", "paper-basic"])
@pytest.mark.parametrize("normalize", [True, False])
def test_step_cost_terms_agree(backends, batch, obstacles, arm, model, normalize):
    analytic, pinocchio = backends
    Q, _ = batch
    options = CostOptions(obstacle_model=model, normalize=normalize, safety_margin=0.05)
    goal = np.array([0.5, 0.3, 0.9])
    q_prev = Q[1, 0]
    # Put a sphere on the previous end-effector position at t_prev: many candidates hit it.
    centers = obstacles.centers.copy()
    centers[0] = analytic.ee_position(q_prev[None])[0] - 0.4 * obstacles.velocities[0]
    obstacles = ObstacleSet(centers, obstacles.velocities, obstacles.radii)
    candidates = np.clip(
        q_prev + np.random.default_rng(1).uniform(-0.3, 0.3, (60, 3)), arm.lower, arm.upper
    )
    terms = [
        StepCost(b, obstacles, goal, q_prev, 0.4, 0.1, options, 12).terms(candidates)
        for b in (analytic, pinocchio)
    ]
    for field in dataclasses.fields(terms[0]):
        a, p = getattr(terms[0], field.name), getattr(terms[1], field.name)
        np.testing.assert_allclose(a, p, atol=TOL, rtol=1e-12, err_msg=field.name)
    assert (terms[0].obstacle > 0).any(), "some candidates must be penalised"


def test_kinetic_energy_is_half_qdot_crba_qdot(arm, backends, batch):
    analytic, _ = backends
    Q, V = batch
    data = arm.model.createData()
    M_closed = analytic.arm.mass_matrix(Q[0])
    for q, M in zip(Q[0], M_closed):
        crba = pin.crba(arm.model, data, q)
        crba = np.triu(crba) + np.triu(crba, 1).T
        np.testing.assert_allclose(M, crba, atol=TOL, rtol=0)
    expected = 0.5 * np.einsum("ni,nij,nj->n", V, M_closed, V)
    np.testing.assert_allclose(analytic.kinetic_energy(Q[0], V), expected, atol=TOL, rtol=0)


def test_potential_energy_is_sum_m_g_z(arm, backends, batch):
    analytic, _ = backends
    Q, _ = batch
    data = arm.model.createData()
    for q, P in zip(Q[0], analytic.potential_energy(Q[0])):
        pin.forwardKinematics(arm.model, data, q)
        z = [
            (data.oMi[j].act(arm.model.inertias[j].lever))[2] * arm.model.inertias[j].mass
            for j in range(1, 4)
        ]
        assert abs(P - 9.81 * sum(z)) < TOL


def test_nothing_to_check_gives_infinite_clearance():
    robot = load_robot(ARM_URDF, "ee", self_collision=False)
    assert robot.self_pairs == ()
    for name in ("analytic", "pinocchio"):
        backend = make_backend(name, robot, np.zeros(0))
        out = backend.min_clearance(random_configurations(robot, 4, 0)[None], np.zeros((1, 0, 3)))
        assert np.all(np.isinf(out))


def test_analytic_backend_refuses_other_arms(arm_variant):
    tilted = arm_variant((r'(<joint name="joint2".*?<axis xyz=")-1 0 0', r"\g<1>0 1 0"))
    with pytest.raises(BackendError, match="paper's 3-DOF arm"):
        AnalyticBackend(load_robot(tilted, "ee"), np.zeros(0))
    off_axis = arm_variant((r'<origin xyz="0 0 0.2159"', '<origin xyz="0.01 0 0.2159"'))
    with pytest.raises(BackendError, match="centre of mass off its axis"):
        AnalyticBackend(load_robot(off_axis, "ee"), np.zeros(0))


def test_unknown_backend_is_refused(arm):
    with pytest.raises(BackendError, match="unknown backend 'mujoco'"):
        make_backend("mujoco", arm, np.zeros(0))


def test_obstacle_from_dataclass(arm):
    obstacles = ObstacleSet.of(
        [Obstacle(np.array([0.0, 0.5, 1.0]), 0.1, np.array([0.0, 0.1, 0.0]))]
    )
    np.testing.assert_allclose(obstacles.at(2.0)[0, 0], [0.0, 0.7, 1.0])
    assert obstacles.max_speed == pytest.approx(0.1)


@pytest.mark.parametrize("margin", [0.05, 0.02])
def test_sweep_clearance_agrees_and_is_sound(backends, batch, obstacles, arm, margin):
    """Both backends sample the same times; samples >= m prove >= m/2 along the motion."""
    analytic, pinocchio = backends
    Q, _ = batch
    t_prev, dt = 0.3, 0.6  # velocity limits 1 rad/s: candidates within +-0.6 rad
    clear = analytic.min_clearance(Q[2][None], obstacles.at(t_prev))[0]
    q_prev = Q[2][np.argmax((clear > 0.08) & (clear < 0.15))]  # clear, with obstacles near
    start = float(pinocchio.min_clearance(q_prev[None, None], obstacles.at(t_prev))[0, 0])
    assert 0.08 < start < 0.15
    targets = np.clip(
        q_prev + np.random.default_rng(4).uniform(-0.6, 0.6, (80, 3)), arm.lower, arm.upper
    )
    grid = grid_size(arm, dt, obstacles.max_speed, margin)
    step = SweepStep(q_prev, start, t_prev, dt, obstacles, margin, grid)
    sa, sp = analytic.sweep_clearance(step, targets), pinocchio.sweep_clearance(step, targets)
    np.testing.assert_allclose(sa, sp, atol=TOL, rtol=0)
    tau = np.linspace(0.0, 1.0, 801)[1:]
    dense = analytic.min_clearance(
        q_prev + tau[:, None, None] * (targets - q_prev)[None], obstacles.at(t_prev + tau * dt)
    ).min(axis=0)
    assert (dense < 0).any() and (sa >= margin).any(), "the batch must have both kinds"
    assert np.all(dense[sa >= margin] >= margin / 2 - 1e-12)
    assert np.all(sa[dense < 0] < margin)
    assert np.all(sa >= dense - 1e-12), "samples are points of the motion"


def test_next_sample_rule():
    from deplan.backends.sweep import next_sample

    assert next_sample(0, 10, 0.3, 0.05, 0.0) == 10  # nothing moves: only the waypoint
    assert next_sample(0, 10, 0.3, 0.05, 1.0) == 3  # 0.3 / 1.0 of the way: grid point 3
    assert next_sample(4, 10, 0.01, 0.05, 1.0) == 5  # inside the margin: the next point
    assert next_sample(4, 10, 2.0, 0.05, 1.0) == 10  # far: straight to the waypoint
    assert next_sample(10, 10, 0.3, 0.05, 1.0) == 11  # done after the waypoint


def test_self_collision_agrees_and_counts(backends, arm):
    """The column-forearm pair: analytic kernel and Coal agree, and min_clearance includes it."""
    analytic, pinocchio = backends
    assert arm.self_pairs == ((0, 2),)
    Q = random_configurations(arm, 400, seed=21)[None]
    sa, sp = analytic.self_clearances(Q), pinocchio.self_clearances(Q)
    np.testing.assert_allclose(sa, sp, atol=TOL, rtol=0)
    folded = np.array([[[0.0, np.radians(110), np.radians(135)]]])  # forearm tip at the column
    assert analytic.self_clearances(folded)[0, 0, 0] < 0
    no_centres = np.zeros((1, 0, 3))
    for name in ("analytic", "pinocchio"):
        backend = make_backend(name, arm, np.zeros(0))
        np.testing.assert_allclose(backend.min_clearance(Q, no_centres), sp[..., 0], atol=TOL)
        # a sweep into the folded pose sees the self-collision, without any obstacle
        q_prev = np.array([0.0, np.radians(110), np.radians(100)])
        empty = ObstacleSet.of([])
        start = float(backend.min_clearance(q_prev[None, None], no_centres)[0, 0])
        assert start > 0.05
        step = SweepStep(q_prev, start, 0.0, 0.1, empty, 0.05, 8)
        sweep = backend.sweep_clearance(step, folded[0])
        assert sweep[0] < 0


def test_vectorised_next_sample_matches_scalar():
    from deplan.backends.sweep import next_sample, next_samples

    rng = np.random.default_rng(9)
    clearance = np.concatenate([rng.uniform(-0.2, 1.5, 500), [np.inf, 0.05, 0.0]])
    lipschitz = np.concatenate([rng.uniform(0.0, 2.0, 500), [1.0, 0.0, 0.3]])
    for k in (0, 3, 11, 12):
        expected = [next_sample(k, 12, c, 0.05, lip) for c, lip in zip(clearance, lipschitz)]
        np.testing.assert_array_equal(next_samples(k, 12, clearance, 0.05, lipschitz), expected)
