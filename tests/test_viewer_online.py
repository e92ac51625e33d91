"""A closed-loop run in the viewer: each observed obstacle's reachable set since its last
observation (with a speed bound) and where the planner predicted it, one object each,
animated with two keys a tick; a plain plan, or a run without a speed bound, draws no
reachable set.

The run is a short one of ``examples/paper_turns.toml`` (1 s deadline, the evaluations
clock, sensor noise of 4 mm per axis); the loop writes the bounds its certificate assumed
in ``online.certificate`` (0.5 m/s, the default, and 20 mm, 5 times the noise).  Every shape's drawing of itself grown by a ball holds
the grown shape (checked with the kernel's distances).
"""

from __future__ import annotations

import json
import logging
import re

import numpy as np
import pytest
from test_shape_registry import TABLES
from test_viewer_shapes import _keys, _objects, _transforms
from viewer_helpers import EXAMPLES, animation_of, decoded_commands

import deplan
from deplan import cli
from deplan.config.obstacle_reader import read_obstacle
from deplan.kernel.points_distance import PointClouds
from deplan.kernel.shape_distance import clearances
from deplan.online import OnlineOptions, simulate
from deplan.shape_kinds.registry import KINDS
from deplan.viewer import offline
from deplan.viewer.meshcat_compat import mg
from deplan.viewer.run_ticks import JUMP_S, RunTicks
from deplan.world.obstacle_set import ObstacleSet

SPEED, NOISE = 0.5, 0.02  # m/s, m
REACH, PREDICTED = "/meshcat/deplan/reachable", "/meshcat/deplan/predicted"


@pytest.fixture(scope="module")
def run_doc(tmp_path_factory):
    """``(folder, document)`` of the run's plan file, with a speed and a noise bound."""
    folder = tmp_path_factory.mktemp("online_view")
    scenario = deplan.load_scenario(EXAMPLES / "paper_turns.toml")
    options = OnlineOptions(deadline=1.0, clock="evaluations", noise_m=NOISE / 5)
    run = simulate(scenario, options)
    doc = json.loads(run.to_json(folder / "run.json").read_text())
    certificate = doc["online"]["certificate"]
    assert certificate["max_obstacle_speed"] == SPEED
    assert certificate["noise_bound"] == pytest.approx(NOISE)
    return folder, doc


def _page(folder, doc: dict, name: str):
    """``(commands, scene, page)`` of ``doc`` written beside the run (its URDF is relative)."""
    path = folder / f"{name}.json"
    path.write_text(json.dumps(doc))
    plan_file = deplan.read_plan(path)
    _, scene, _ = offline.record_plan(plan_file)
    page = offline.plan_html(plan_file)
    return decoded_commands(page), scene, page


@pytest.fixture(scope="module")
def run_page(run_doc):
    return _page(*run_doc, "bounded")


def _at(animation: dict, node: str, track: str, times: np.ndarray) -> np.ndarray:
    """What meshcat shows of ``track`` at ``times`` (s): linear between the keys."""
    key_t, values = _keys(animation, node, track)
    return np.stack([np.interp(times, key_t, values[:, i]) for i in range(3)], axis=1)


def _legend(page: str) -> str:
    return re.search(r'id="deplan-legend">(.*?)</div>', page, re.S).group(1)


def _probe_times(ticks: np.ndarray, end: float) -> np.ndarray:
    """Times (s) over the whole motion, clear of the ticks' jumps."""
    times = np.linspace(0.0, end, 997)
    return times[np.abs(times[:, None] - ticks[None]).min(axis=1) > 10 * JUMP_S]


def test_the_reachable_set_grows_from_each_observation(run_doc, run_page):
    _, doc = run_doc
    commands, scene, _ = run_page
    online, end = doc["online"], doc["trajectory"]["t"][-1]
    t, t_obs = np.array(online["ticks"]["t"]), np.array(online["ticks"]["t_obs"])
    seen = np.array(online["ticks"]["observed_centers"])
    radii = [o["radius"] for o in doc["obstacles"]]
    objects = _objects(commands)
    assert sorted(p for p in objects if p.startswith(REACH)) == [
        f"{REACH}/{j}/shape" for j in range(len(radii))
    ]  # one object per observed obstacle, not one per tick
    assert objects[f"{REACH}/0/shape"]["opacity"] < 0.5  # faded
    animation = animation_of(commands)
    times = _probe_times(t, end)
    k = np.searchsorted(t, times, side="right") - 1
    for j, r in enumerate(radii):
        # a sphere of radius r drawn with radius r + 0.5 (t - t_obs) + noise during tick k
        radius = r * _at(animation, f"/reachable/{j}", ".scale", times)
        expected = r + SPEED * (times - t_obs[k]) + NOISE
        np.testing.assert_allclose(radius, np.repeat(expected[:, None], 3, axis=1))
        centres = _at(animation, f"/reachable/{j}", ".position", times)
        np.testing.assert_allclose(centres, seen[k, j], atol=1e-12)
        key_t, _ = _keys(animation, f"/reachable/{j}", ".scale")
        assert len(key_t) == 2 * len(t) and key_t[-1] == pytest.approx(end)  # not longer
    # e.g. during tick 3, 50 ms in: grown by 0.5 m/s times the reading's age, plus the noise
    at = np.array([t[3] + 0.05])
    radius = radii[0] * _at(animation, "/reachable/0", ".scale", at)[0, 0]
    assert radius == pytest.approx(radii[0] + SPEED * (at[0] - t_obs[3]) + NOISE)
    # after the last tick (the arm brakes to rest) the last observation's set keeps growing
    assert end > t[-1]
    late = radii[0] * _at(animation, "/reachable/0", ".scale", np.array([end]))[0, 0]
    assert late == pytest.approx(radii[0] + SPEED * (end - t_obs[-1]) + NOISE)
    # the page opens on the first tick's set (its static transform)
    start = _transforms(commands)[f"{REACH}/0"]
    assert np.linalg.norm(start[:3, 0]) == pytest.approx((radii[0] + NOISE) / radii[0])
    assert scene.run_view is not None and scene.run_view.reachable == [0, 1, 2, 3]


def test_the_prediction_is_a_wireframe_where_the_planner_put_it(run_doc, run_page):
    _, doc = run_doc
    commands, _, page = run_page
    ticks = doc["online"]["ticks"]
    t, predicted = np.array(ticks["t"]), np.array(ticks["predicted_centers"])
    objects = [c for c in commands if c["type"] == "set_object" and c["path"].startswith(PREDICTED)]
    assert len(objects) == len(doc["obstacles"])
    assert all(c["object"]["materials"][0]["wireframe"] for c in objects)
    animation = animation_of(commands)
    times = _probe_times(t, doc["trajectory"]["t"][-1])
    k = np.searchsorted(t, times, side="right") - 1
    for j in range(len(doc["obstacles"])):
        shown = _at(animation, f"/predicted/{j}", ".position", times)
        np.testing.assert_allclose(shown, predicted[k, j], atol=1e-12)
    legend = _legend(page)
    assert "reachable set since the last observation, at 0.5 m/s (+ 20 mm noise bound)" in legend
    assert "where the planner predicted it" in legend


def test_no_speed_bound_no_reachable_set_and_a_plain_plan_draws_neither(run_doc):
    folder, doc = run_doc
    unbounded = json.loads(json.dumps(doc))
    unbounded["online"]["certificate"] = None  # what the loop writes with certify = false
    commands, scene, page = _page(folder, unbounded, "unbounded")
    paths = {c["path"] for c in commands}
    assert not any(p.startswith(REACH) for p in paths) and "reachable" not in _legend(page)
    assert f"{PREDICTED}/0/shape" in paths  # the predictions need the online block only
    assert scene.run_view.reachable == []
    del unbounded["online"]["certificate"]  # a record from before the certificate
    unbounded["online"]["options"].pop("max_obstacle_speed", None)
    commands, *_ = _page(folder, unbounded, "null")
    assert not any(c["path"].startswith(REACH) for c in commands)
    plain = {k: v for k, v in doc.items() if k != "online"}
    commands, scene, page = _page(folder, plain, "plain")
    assert not any(c["path"].startswith((REACH, PREDICTED)) for c in commands)
    assert scene.run_view is None and "predicted" not in _legend(page)


def test_every_shape_is_drawn_grown_in_its_rotation(run_doc):
    """The run's obstacles swapped for one of every shape (and the floor, which the sensor
    does not read): each reachable set is its shape's drawing, rotated, then scaled and
    shifted as its description grows it."""
    folder, doc = run_doc
    entries = [dict(TABLES[kind.name]) for kind in KINDS]
    entries.append({"shape": "plane", "center": [0, 0, -0.05], "normal": [0, 0, 1], "floor": True})
    ticks = doc["online"]["ticks"]
    count = len(ticks["t"])
    centres = [e["center"] for e in entries[:-1]] + [[None] * 3]
    swapped = json.loads(json.dumps(doc))
    swapped["obstacles"] = entries
    swapped["online"]["observed"] = [True] * len(KINDS) + [False]
    for key in ("observed_centers", "predicted_centers"):
        swapped["online"]["ticks"][key] = [centres] * count
    commands, scene, _ = _page(folder, swapped, "shapes")
    assert scene.run_view.reachable == list(range(len(KINDS)))  # not the floor
    obstacles, g = scene.obstacles, NOISE  # at t = 0 = t_obs: the noise bound alone
    transforms = _transforms(commands)
    for j, kind in enumerate(KINDS):
        scale, shift = kind.grown(obstacles.dims[j], obstacles.cloud(j), g)
        R = obstacles.rotations[j]
        T = transforms[f"{REACH}/{j}"]
        np.testing.assert_allclose(T[:3, :3], R * scale[None, :], atol=1e-9)
        np.testing.assert_allclose(T[:3, 3], np.array(entries[j]["center"]) + R @ shift)


def _lowered(geometry) -> dict:
    """A meshcat geometry's message, less its id."""
    return {k: v for k, v in geometry.lower({}).items() if k != "uuid"}


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: k.name)
def test_each_shapes_grown_drawing_holds_the_shape_grown_by_a_ball(kind, tmp_path):
    """Points within g of the shape, mapped back through the drawing's scale and shift (in
    the shape's frame), lie within the drawing before them: the shape's own drawing, or
    else its bounding sphere."""
    table = {k: v for k, v in TABLES[kind.name].items() if k not in ("velocity", "keyframes")}
    world = ObstacleSet.of([read_obstacle("test.toml", 0, table, tmp_path)])
    dims, cloud, R, g = world.dims[0], world.cloud(0), world.rotations[0], 0.07
    scale, shift = kind.grown(dims, cloud, g)

    def distance(local):  # from points in the shape's frame (m) to the shape
        points = world.centers[0] + local @ R.T
        return clearances(
            points, points, np.zeros(len(points)), world.kinds, world.centers,
            world.rotations, world.dims, PointClouds.of(world),
        )[:, 0]  # fmt: skip

    radius = kind.bounding_radius(dims, cloud)
    extent = (radius if np.isfinite(radius) else 0.5) + 2 * g
    x = np.random.default_rng(3).uniform(-extent, extent, (20000, 3))
    near = x[distance(x) <= g]
    assert len(near) > 100
    back = (near - shift) / scale
    geometry, _ = kind.reach_geometry(mg, dims, cloud, None)
    own, _ = kind.viewer_geometry(mg, dims, cloud, None)
    if _lowered(geometry) == _lowered(own):
        assert distance(back).max() <= 1e-9
    else:
        assert isinstance(geometry, mg.Sphere) and geometry.radius == pytest.approx(radius)
        assert np.linalg.norm(back, axis=1).max() <= radius + 1e-9
        assert radius * scale == pytest.approx(np.full(3, radius + g))


def test_the_keys_jump_at_each_tick_or_follow_the_frames():
    ticks = RunTicks(
        t=np.array([0.0, 0.1, 0.2]),
        t_obs=np.array([0.0, 0.05, 0.15]),
        observed=np.array([True]),
        observed_centers=np.zeros((3, 1, 3)),
        predicted_centers=np.zeros((3, 1, 3)),
        max_speed=0.5,
        noise_bound=0.0,
    )
    frames = np.linspace(0.0, 0.3, 10)
    times, k = ticks.keys(frames)
    np.testing.assert_allclose(times, [0.0, 0.1 - JUMP_S, 0.1, 0.2 - JUMP_S, 0.2, 0.3])
    assert k.tolist() == [0, 0, 1, 1, 2, 2]
    np.testing.assert_allclose(ticks.growth(k, times), 0.5 * (times - ticks.t_obs[k]))
    dense = RunTicks(**{**ticks.__dict__, "t": np.arange(100) * 0.003, "t_obs": np.zeros(100)})
    times, k = dense.keys(frames)  # more ticks than frames: the frames
    assert np.array_equal(times, frames) and k.tolist() == dense.tick_of(frames).tolist()


def test_a_malformed_online_block_is_not_drawn(caplog):
    with caplog.at_level(logging.WARNING):
        assert RunTicks.of({"online": {"ticks": {"t": [0.0]}, "observed": [True]}}) is None
    assert "malformed" in caplog.text
    assert RunTicks.of({"t": [0.0]}) is None


def test_the_simulate_commands_page_draws_the_predictions(tmp_path):
    """``deplan simulate --html`` hands the run's online block to the page."""
    text = (EXAMPLES / "paper_turns.toml").read_text()
    urdf = (EXAMPLES / "../urdf/arm3dof.urdf").resolve()
    text = text.replace('"../urdf/arm3dof.urdf"', json.dumps(str(urdf)))
    scenario = tmp_path / "short.toml"
    scenario.write_text(text.replace("deadline = 30.0", "deadline = 0.5"))
    html = tmp_path / "run.html"
    command = ["simulate", str(scenario), "--html", str(html), "--clock", "evaluations", "-q"]
    assert cli.main(command) in (0, 1)  # (not reached by its deadline)
    paths = {c["path"] for c in decoded_commands(html.read_text())}
    assert f"{PREDICTED}/0/shape" in paths
