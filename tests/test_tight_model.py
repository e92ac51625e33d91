"""The tight collision model (``[robot] collision_model = "tight"``) tied to the meshes:
the union of each link's capsules holds every mesh vertex and points sampled on every
triangle, exceeds the surface by a bounded margin, is smaller than the single capsule,
skips adjacent links in its self pairs, and the kernel and Pinocchio backends agree on
its clearances."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import random_configurations
from deplan.backends import make_backend
from deplan.backends.pinocchio_backend import PinocchioBackend
from deplan.config.scenario_writer import robot_table
from deplan.errors import RobotModelError, ScenarioError
from deplan.robot import known as robots
from deplan.robot.fit_quality import (
    coverage_points,
    fit_quality,
    hull_volume,
    union_depth,
)
from deplan.robot.link_surface import urdf_surfaces
from deplan.robot.loading import load_known, load_robot
from deplan.world.obstacle_set import ObstacleSet

#: the largest mean distance (m) from the union's boundary to a moving link's surface, and
#: to the fixed base's (its cast foot is a flat-topped disc that capsules cannot follow)
MEAN_EXCESS, BASE_MEAN_EXCESS = 0.015, 0.03
#: coverage tolerance (m): rounding in the clipping and the fit
COVER_TOL = 1e-9


def _load(name: str, model: str):
    return load_known(name, collision_model=model)[1]


@pytest.fixture(scope="module")
def tight():
    cache: dict = {}

    def get(name: str):
        if name not in cache:
            arm, urdf, _ = robots.resolve(name)
            cache[name] = (
                _load(name, "tight"),
                _load(name, "single"),
                urdf_surfaces(urdf, robots.package_dirs(arm)),
            )
        return cache[name]

    return get


def _fits(robot, link):
    return [(c.a, c.b, c.radius) for c in robot.capsules if c.link == link]


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_the_capsules_cover_every_vertex_and_triangle(tight, name):
    robot, _, surfaces = tight(name)
    assert robot.collision_model == "tight"
    for link, surface in surfaces.items():
        fits = _fits(robot, link)
        assert fits, link
        points = coverage_points(surface, per_triangle=16, seed=3)
        assert len(points) >= len(surface.vertices) + 16 * len(surface.triangles)
        worst = union_depth(points, fits).max()
        assert worst <= COVER_TOL, f"{link}: a surface point {worst * 1e3:.3f} mm outside"


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_the_union_is_tighter_than_one_capsule(tight, name):
    robot, single, surfaces = tight(name)
    several = 0
    for link, surface in surfaces.items():
        hull = hull_volume(surface)
        mine = fit_quality(surface, _fits(robot, link), hull, samples=2000)
        theirs = fit_quality(surface, _fits(single, link), hull, samples=2000)
        fixed = robot.capsules[[c.link for c in robot.capsules].index(link)].joint_id == 0
        assert mine.mean_excess < (BASE_MEAN_EXCESS if fixed else MEAN_EXCESS), (link, mine)
        assert mine.union_volume <= theirs.union_volume * 1.01, (link, mine, theirs)
        assert mine.mean_excess <= theirs.mean_excess + 1e-4, (link, mine, theirs)
        several += mine.capsules > 1
    assert several >= len(surfaces) // 2, "most links get more than one capsule"


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_self_pairs_skip_capsules_of_one_link_and_of_adjacent_links(tight, name):
    robot, single, _ = tight(name)
    parents = robot.model.parents
    for i, j in robot.self_pairs:
        ji, jj = robot.capsules[i].joint_id, robot.capsules[j].joint_id
        assert ji != jj and parents[ji] != jj and parents[jj] != ji
    links = {
        frozenset((robot.capsules[i].link, robot.capsules[j].link)) for i, j in robot.self_pairs
    }
    single_links = {
        frozenset((single.capsules[i].link, single.capsules[j].link)) for i, j in single.self_pairs
    }
    assert single_links <= links  # tighter capsules touch less: no link pair is dropped


def _spheres_near(robot, backend, rng, count=6):
    """Spheres centred near points of the arm's capsules in random configurations."""
    A, B = backend.segments(random_configurations(robot, count, seed=int(rng.integers(1 << 30))))
    c = rng.integers(A.shape[2], size=count)
    u = rng.random(count)[:, None]
    centres = (1 - u) * A[0, np.arange(count), c] + u * B[0, np.arange(count), c]
    centres += rng.normal(scale=0.08, size=centres.shape)
    return ObstacleSet(centres, np.zeros_like(centres), rng.uniform(0.03, 0.1, count))


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_kernel_and_pinocchio_agree_on_the_tight_model(tight, name):
    robot, _, _ = tight(name)
    probe = PinocchioBackend(robot, np.zeros(0))
    obstacles = _spheres_near(robot, probe, np.random.default_rng(5))
    pinocchio = PinocchioBackend(robot, obstacles.radii)
    kernel = make_backend("kernel", robot, obstacles.radii)
    Q = random_configurations(robot, 2 * 40, seed=9).reshape(2, 40, robot.nq)
    centers = obstacles.at(np.array([0.0, 0.5]))
    ck, cp = kernel.clearances(Q, centers), pinocchio.clearances(Q, centers)
    assert (cp < 0).mean() > 0.001, "the batch must include penetrating configurations"
    np.testing.assert_allclose(ck, cp, atol=1e-9, rtol=0)
    sk, sp = kernel.self_clearances(Q), pinocchio.self_clearances(Q)
    np.testing.assert_allclose(sk, sp, atol=1e-9, rtol=0)
    mk, mp = kernel.min_clearance(Q, centers), pinocchio.min_clearance(Q, centers)
    np.testing.assert_allclose(mk, mp, atol=1e-9, rtol=0)


def test_the_scenario_option_reads_checks_and_writes_back(tight, tmp_path):
    from deplan.config.robot_reader import read_robot

    robot = read_robot("s.toml", {"name": "panda", "collision_model": "tight"}, tmp_path)
    assert robot.collision_model == "tight"
    assert len(robot.capsules) > 11
    assert robot_table(robot, tmp_path)["collision_model"] == "tight"
    assert "collision_model" not in robot_table(tight("panda")[1], tmp_path)
    with pytest.raises(ScenarioError, match="collision_model = 'snug'.*'single', 'tight'"):
        read_robot("s.toml", {"name": "panda", "collision_model": "snug"}, tmp_path)
    arm, urdf, _ = robots.resolve("ur5")
    with pytest.raises(RobotModelError, match="collision_model"):
        load_robot(urdf, arm.ee_frame, robots.package_dirs(arm), collision_model="snug")
