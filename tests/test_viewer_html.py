"""The viewer's offline HTML: self-contained, animated, deterministic; ``deplan view --html``."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser

import numpy as np
import pytest
import umsgpack
from viewer_helpers import (  # noqa: F401 (fixtures)
    animation_of,
    decoded_commands,
    plan_file_fixture,
    plan_path_fixture,
    robot_plan_document,
)

import deplan
from deplan import cli
from deplan.collision.clearance import interpolate_path
from deplan.robot.loading import load_known
from deplan.viewer import offline
from deplan.viewer.windows import RecordingWindow


def track_keys(animation: dict, path_end: str, name: str) -> list[dict]:
    for entry in animation["animations"]:
        if entry["path"].endswith(path_end):
            for track in entry["clip"]["tracks"]:
                if track["name"] == name:
                    return track["keys"]
    raise AssertionError(f"no track {name} on {path_end}")


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.refs: list[tuple[str, str, str]] = []
        self.tags: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        for key, value in attrs:
            if key in ("src", "href", "srcset", "data", "poster", "action"):
                self.refs.append((tag, key, value or ""))


def test_html_is_self_contained_and_holds_the_animation(plan_file):
    html = offline.plan_html(plan_file)
    parser = _Links()
    parser.feed(html)
    assert parser.refs == [], f"the page refers to outside resources: {parser.refs}"
    assert "link" not in parser.tags and "iframe" not in parser.tags
    assert parser.tags.count("script") == 2  # meshcat's viewer inline, then the scene
    assert "MeshCat.Viewer" in html
    commands = decoded_commands(html)
    assert all("fetch(" not in json.dumps(c, default=str) for c in commands)
    animation = animation_of(commands)
    assert animation["options"]["play"] is True
    # Every robot part and every obstacle is animated, over the plan's whole duration.
    paths = {a["path"] for a in animation["animations"]}
    robot_parts = {p for p in paths if "/robot/" in p}
    assert len(robot_parts) == len(plan_file.capsules)  # the paper arm: one shape per link
    for j in range(len(plan_file.obstacles)):
        assert f"/meshcat/deplan/obstacles/{j}" in paths
        assert f"/meshcat/deplan/obstacles/{j}/warning" in paths
    for entry in animation["animations"]:
        clip = entry["clip"]
        last = max(k["time"] for t in clip["tracks"] for k in t["keys"])
        assert last / clip["fps"] == pytest.approx(plan_file.t[-1], abs=1e-9)  # real time


def test_animation_moves_obstacles_where_they_are(plan_file):
    animation = animation_of(decoded_commands(offline.plan_html(plan_file)))
    for j in range(len(plan_file.obstacles)):
        keys = track_keys(animation, f"/obstacles/{j}", ".position")
        fps = next(a["clip"]["fps"] for a in animation["animations"] if a["path"].endswith(f"/{j}"))
        times = np.array([k["time"] for k in keys]) / fps
        positions = np.array([k["value"] for k in keys])
        expected = plan_file.obstacles.at(times)[:, j]
        np.testing.assert_allclose(positions, expected, atol=1e-9)
        # Between the waypoints too: at least 30 keyframes a second.
        assert np.max(np.diff(times)) <= 1 / 30 + 1e-9


def test_animation_follows_the_executed_motion(plan_file):
    _, scene, source = offline.record_plan(plan_file)
    animation = animation_of(decoded_commands(offline.plan_html(plan_file)))
    entry = next(a for a in animation["animations"] if a["path"].endswith("link3_0"))
    fps = entry["clip"]["fps"]
    keys = next(t for t in entry["clip"]["tracks"] if t["name"] == ".position")["keys"]
    positions = {round(k["time"] / fps, 9): np.array(k["value"]) for k in keys}
    # the keyframes follow the executed motion (the trajectory's samples, interpolated)
    motion_t, motion_q = source.motion()
    assert len(motion_t) > len(source.t)  # the plan has its executed motion
    times = np.array(sorted(positions))
    assert times[0] == 0.0 and times[-1] == pytest.approx(source.t[-1], abs=1e-9)
    frames_q = interpolate_path(motion_t, motion_q, times)
    for time, q in zip(times, frames_q):
        expected = scene._robot_placements(q)[2][:3, 3]
        np.testing.assert_allclose(positions[time], expected, atol=1e-9)
    # and it ends at the last waypoint
    last = scene._robot_placements(source.q[-1])[2][:3, 3]
    np.testing.assert_allclose(positions[times[-1]], last, atol=1e-9)


@pytest.mark.slow
def test_obstacle_turns_warning_colour_within_the_margin(plan_file):
    """The obstacle the arm passes closest to warns at that time, and only then."""
    _, scene, source = offline.record_plan(plan_file)
    check = plan_file.document["collision_check"]
    t_min, c_min = check["time_of_min_s"], check["min_clearance_m"]
    assert c_min < source.margin  # the paper plan skims one obstacle inside the margin
    per_obstacle = scene.obstacle_clearance(
        interpolate_path(source.t, source.q, np.array([t_min])), np.array([t_min])
    )[0]
    closest = int(np.argmin(per_obstacle))
    animation = animation_of(decoded_commands(offline.plan_html(plan_file)))

    def warned_at(j: int, t: float) -> bool:
        keys = track_keys(animation, f"/obstacles/{j}/warning", ".visible")
        fps = next(
            a["clip"]["fps"]
            for a in animation["animations"]
            if a["path"].endswith(f"/obstacles/{j}/warning")
        )
        state = False
        for key in keys:
            if key["time"] / fps <= t + 1e-9:
                state = key["value"]
        return state

    assert warned_at(closest, t_min)
    assert not any(warned_at(j, 0.0) for j in range(len(plan_file.obstacles)))  # start is clear
    # With a margin smaller than every clearance, nothing ever warns.
    tiny = offline.plan_html(plan_file, margin=min(0.5 * c_min, 1e-3))
    for entry in animation_of(decoded_commands(tiny))["animations"]:
        if entry["path"].endswith("/warning"):
            assert not any(k["value"] for t in entry["clip"]["tracks"] for k in t["keys"])


def test_same_plan_same_file_and_no_machine_ids(plan_file):
    first = offline.plan_html(plan_file)
    assert first == offline.plan_html(plan_file)
    # meshcat's uuid1 ids (which embed the MAC address) are replaced.
    uuid1 = re.compile(r"[0-9a-f]{8}-[0-9a-f]{4}-1[0-9a-f]{3}-[0-9a-f]{4}-[0-9a-f]{12}")
    assert not any(uuid1.search(json.dumps(c, default=str)) for c in decoded_commands(first))


def test_mesh_robot_embeds_its_meshes(tmp_path):
    """A UR5 draws its URDF's .dae meshes, embedded: nothing left to load from disk."""
    _, robot = load_known("ur5")
    q0 = np.radians([0.0, -90.0, 90.0, -90.0, -90.0, 0.0])
    Q = np.array([q0, q0 + 0.1, q0 + 0.2])
    obstacle = {"center": [0.5, 0.0, 0.3], "radius": 0.1, "velocity": [0.0, 0.1, 0.0]}
    doc = robot_plan_document(robot, Q, [0.3, 0.3, 0.3], [obstacle])
    path = tmp_path / "ur5.json"
    path.write_text(json.dumps(doc))
    commands = decoded_commands(offline.plan_html(deplan.read_plan(path)))
    meshes = [
        c["object"]["object"]
        for c in commands
        if c["type"] == "set_object" and c["object"]["object"].get("type") == "_meshfile_object"
    ]
    # one per UR5 link with a visual, plus the parts of the four links whose .dae has a
    # mesh of two materials (sent split, so that three.js draws them: viewer/collada.py)
    assert len(meshes) == 12
    assert all(m["format"] == "dae" and "<COLLADA" in m["data"] for m in meshes)
    assert all(all(v.startswith("data:") for v in m["resources"].values()) for m in meshes)
    with_capsules = decoded_commands(offline.plan_html(deplan.read_plan(path), collision=True))
    assert not any(
        c["type"] == "set_object" and c["object"]["object"].get("type") == "_meshfile_object"
        for c in with_capsules
    )


def test_recording_window_keeps_the_final_state():
    import meshcat
    import meshcat.geometry as mg

    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    vis["a/b"].set_object(mg.Sphere(0.1))
    vis["a/b"].set_property("visible", False)
    vis["a/b"].set_property("visible", True)
    vis["a/b"].set_transform(np.eye(4))
    vis["a/c"].set_object(mg.Box([1, 1, 1]))
    vis["a/c"].delete()
    kinds = [(m["type"], m["path"]) for m in map(umsgpack.unpackb, window.commands())]
    assert kinds == [
        ("set_object", "/meshcat/a/b"),
        ("set_property", "/meshcat/a/b"),
        ("set_transform", "/meshcat/a/b"),
    ]
    vis["a/b"].set_object(mg.Sphere(0.2))  # a new object drops the old one's properties
    assert [m["type"] for m in map(umsgpack.unpackb, window.commands())] == [
        "set_object",
        "set_transform",
    ]


def test_view_html_command(plan_path, plan_file, tmp_path, capsys):
    out = tmp_path / "view.html"
    assert cli.main(["view", str(plan_path), "--html", str(out)]) == 0
    text = out.read_text()
    paths = {a["path"] for a in animation_of(decoded_commands(text))["animations"]}
    obstacles = {f"/meshcat/deplan/obstacles/{j}" for j in range(len(plan_file.obstacles))}
    assert "MeshCat.Viewer" in text and obstacles <= paths  # the plan's scene, animated


def test_view_bad_plan_is_one_line_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "something else"}')
    assert cli.main(["view", str(bad), "--html", str(tmp_path / "x.html")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("deplan: error:") and "format" in err[0]
    assert cli.main(["view", str(tmp_path / "missing.json")]) == 2
    assert "not found" in capsys.readouterr().err
