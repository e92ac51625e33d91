"""The viewer: offline HTML (self-contained, animated), headless-browser rendering, and the
live meshcat server (bound to 127.0.0.1, always stopped)."""

from __future__ import annotations

import asyncio
import base64
import colorsys
import json
import math
import os
import re
import selectors
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
import umsgpack

import deplan
from deplan import cli
from deplan.io.plan_file import write_plan_json
from deplan.robot.known import load_known
from deplan.viewer import offline
from deplan.viewer.scene import (
    PALETTE,
    frame_camera,
    interpolate_path,
    sample_path,
)
from deplan.viewer.screenshot import find_chromium, screenshot
from deplan.viewer.server import url_host
from deplan.viewer.windows import RecordingWindow

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


# -- fixtures -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def plan_path(paper_greedy_plan, tmp_path_factory) -> Path:
    """The paper scenario's greedy plan as a file (it skims an obstacle inside the margin,
    which the warning-colour tests need)."""
    return write_plan_json(paper_greedy_plan, tmp_path_factory.mktemp("viewer") / "paper.json")


@pytest.fixture(scope="module")
def plan_file(plan_path):
    return deplan.read_plan(plan_path)


def _rewrite(path: Path, out: Path, **changes) -> Path:
    doc = json.loads(path.read_text())
    doc.update(changes)
    out.write_text(json.dumps(doc))
    return out


def decoded_commands(html: str) -> list[dict]:
    """The meshcat messages embedded in a page written by deplan."""
    block = re.search(r"var commands = (\[.*?\]);", html, re.S)
    assert block, "no embedded commands"
    return [umsgpack.unpackb(base64.b64decode(b)) for b in json.loads(block.group(1))]


def animation_of(commands: list[dict]) -> dict:
    animations = [c for c in commands if c["type"] == "set_animation"]
    assert len(animations) == 1
    return animations[0]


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


# -- offline HTML -----------------------------------------------------------------------------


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


def test_animation_places_the_arm_at_each_waypoint(plan_file):
    _, scene, source = offline.record_plan(plan_file)
    animation = animation_of(decoded_commands(offline.plan_html(plan_file)))
    entry = next(a for a in animation["animations"] if a["path"].endswith("link3_0"))
    fps = entry["clip"]["fps"]
    keys = next(t for t in entry["clip"]["tracks"] if t["name"] == ".position")["keys"]
    positions = {round(k["time"] / fps, 9): np.array(k["value"]) for k in keys}
    placements = [p[:3, 3] for p in (scene._robot_placements(q)[2] for q in source.q)]
    for t, expected in zip(source.t, placements):
        np.testing.assert_allclose(positions[round(float(t), 9)], expected, atol=1e-9)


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
    doc = {
        "format": "deplan.plan/1",
        "robot": {
            "urdf": str(robot.urdf_path),
            "ee_frame": robot.ee_frame,
            "joint_names": list(robot.joint_names),
            "package_dirs": [str(d) for d in robot.package_dirs],
        },
        "dt": 0.1,
        "t": [0.0, 0.1, 0.2],
        "q": Q.tolist(),
        "goal": [0.3, 0.3, 0.3],
        "goal_tolerance": 0.01,
        "obstacles": [{"center": [0.5, 0.0, 0.3], "radius": 0.1, "velocity": [0.0, 0.1, 0.0]}],
        "capsules": [
            {"frame": c.link, "a": c.a.tolist(), "b": c.b.tolist(), "radius": c.radius}
            for c in robot.capsules
        ],
        "status": "not_reached",
        "goal_error": None,
    }
    path = tmp_path / "ur5.json"
    path.write_text(json.dumps(doc))
    commands = decoded_commands(offline.plan_html(deplan.read_plan(path)))
    meshes = [
        c["object"]["object"]
        for c in commands
        if c["type"] == "set_object" and c["object"]["object"].get("type") == "_meshfile_object"
    ]
    assert len(meshes) == 7  # one per UR5 link with a visual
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


def test_sample_path_hits_every_waypoint_at_real_time():
    t = np.arange(5) * 0.1
    q = np.cumsum(np.ones((5, 2)), axis=0)
    frames_t, frames_q = sample_path(t, q, 30.0)
    assert len(frames_t) == 4 * 3 + 1
    np.testing.assert_allclose(frames_t[::3], t)
    np.testing.assert_allclose(frames_q[::3], q)
    np.testing.assert_allclose(frames_q[1], q[0] + (q[1] - q[0]) / 3)
    assert sample_path(t[:1], q[:1], 30.0)[0].tolist() == [0.0]


def test_camera_sees_every_ball():
    rng = np.random.default_rng(0)
    points = rng.uniform(-1, 1, (50, 3)) + [2.0, 1.0, 0.5]
    radii = rng.uniform(0, 0.2, 50)
    cam = frame_camera(points, radii)
    forward = (cam.target - cam.position) / np.linalg.norm(cam.target - cam.position)
    half = math.radians(cam.fov_deg) / 2
    for p, r in zip(points, radii):
        v = p - cam.position
        angle = math.acos(np.clip(v @ forward / np.linalg.norm(v), -1, 1))
        assert angle + math.asin(min(1.0, r / np.linalg.norm(v))) <= half + 1e-9


def test_url_host():
    assert url_host("127.0.0.1") == "127.0.0.1"
    assert url_host("0.0.0.0") == "127.0.0.1"
    assert url_host("::1") == "[::1]"


def test_view_html_command(plan_path, tmp_path, capsys):
    out = tmp_path / "view.html"
    assert cli.main(["view", str(plan_path), "--html", str(out)]) == 0
    assert out.stat().st_size > 100_000 and "MeshCat.Viewer" in out.read_text()


def test_view_bad_plan_is_one_line_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "something else"}')
    assert cli.main(["view", str(bad), "--html", str(tmp_path / "x.html")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("deplan: error:") and "format" in err[0]
    assert cli.main(["view", str(tmp_path / "missing.json")]) == 2
    assert "not found" in capsys.readouterr().err


def test_view_port_taken_is_one_line_exit_2(plan_path, capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert cli.main(["view", str(plan_path), "--port", str(port), "--no-browser"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"127.0.0.1:{port}" in err[0]


# -- a real browser ---------------------------------------------------------------------------


def _chromium() -> str:
    exe = find_chromium()
    if exe is None:
        pytest.skip(
            "no chromium on PATH: .ci/run installs Debian's chromium package "
            "(apt-get install -y chromium); it could not be installed here"
        )
    return exe


def _hue_mask(image: np.ndarray, rgb: tuple[float, float, float], tol_deg: float = 12.0):
    """Pixels of about the hue of ``rgb`` (any shade), saturated enough not to be grey."""
    target = colorsys.rgb_to_hsv(*rgb)[0] * 360.0
    x = image.astype(float) / 255.0
    mx, mn = x.max(axis=2), x.min(axis=2)
    chroma = mx - mn
    r, g, b = x[..., 0], x[..., 1], x[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.where(
            mx == r,
            ((g - b) / chroma) % 6,
            np.where(mx == g, (b - r) / chroma + 2, (r - g) / chroma + 4),
        )
    hue = 60.0 * np.nan_to_num(h)
    diff = np.abs((hue - target + 180.0) % 360.0 - 180.0)
    return (diff <= tol_deg) & (chroma > 0.25 * mx) & (mx > 0.15)


def _project(camera, point, width: int, height: int) -> tuple[float, float]:
    forward = camera.target - camera.position
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, camera.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    v = np.asarray(point) - camera.position
    depth = v @ forward
    scale = math.tan(math.radians(camera.fov_deg) / 2)
    return (
        (1 + (v @ right) / (depth * scale * width / height)) / 2 * width,
        (1 - (v @ up) / (depth * scale)) / 2 * height,
    )


def _share(mask: np.ndarray, x: float, y: float, r: int) -> float:
    ys, xs = np.ogrid[: mask.shape[0], : mask.shape[1]]
    disc = (xs - x) ** 2 + (ys - y) ** 2 <= r * r
    return float(mask[disc].mean())


W, H = 1000, 700


@pytest.fixture(scope="module")
def rendered(plan_path, tmp_path_factory):
    """Screenshots of the paper plan: at its start, without obstacles, at the closest
    approach and at the end of the animation."""
    from PIL import Image

    exe = _chromium()
    folder = tmp_path_factory.mktemp("shots")
    empty = _rewrite(plan_path, folder / "empty.json", obstacles=[])
    t_min = deplan.read_plan(plan_path).document["collision_check"]["time_of_min_s"]
    jobs = {
        "start": (plan_path, {"autoplay": False}),
        "empty": (empty, {"autoplay": False}),
        "end": (plan_path, {"at_time": float(deplan.read_plan(plan_path).t[-1])}),
        "closest": (plan_path, {"at_time": t_min}),
    }
    shots, cameras = {}, {}

    def render(name: str) -> Path:
        source, options = jobs[name]
        html = offline.write_html(deplan.read_plan(source), folder / f"{name}.html", **options)
        return screenshot(html, folder / f"{name}.png", width=W, height=H, chromium=exe)

    with ThreadPoolExecutor(max_workers=2) as pool:  # chromium runs in child processes
        pngs = dict(zip(jobs, pool.map(render, jobs)))
    for name, png in pngs.items():
        shots[name] = np.asarray(Image.open(png).convert("RGB"))
        cameras[name] = offline.record_plan(deplan.read_plan(jobs[name][0]))[1].camera
    _, scene, source = offline.record_plan(deplan.read_plan(plan_path))
    return shots, cameras, scene, source


def test_browser_draws_obstacles_and_robot_where_they_are(rendered):
    shots, _, scene, source = rendered
    image = shots["start"]
    assert image.shape == (H, W, 3)
    orange = _hue_mask(image, PALETTE.obstacle)
    blue = _hue_mask(image, PALETTE.robot)
    for centre, radius in zip(source.obstacles.at(0.0)[0], source.obstacles.radii):
        x, y = _project(scene.camera, centre, W, H)
        r_px = abs(_project(scene.camera, centre + radius * 0.5 * np.array([0, 0, 1]), W, H)[1] - y)
        assert _share(orange, x, y, max(3, int(r_px))) > 0.8, f"no obstacle at {x:.0f},{y:.0f}"
    column = np.array([0.0, 0.0, 0.45])  # the paper arm's column at the start
    x, y = _project(scene.camera, column, W, H)
    assert _share(blue, x, y, 4) > 0.8, f"no robot at {x:.0f},{y:.0f}"
    goal_x, goal_y = _project(scene.camera, source.goal, W, H)
    assert _share(_hue_mask(image, PALETTE.goal), goal_x, goal_y, 3) > 0.5


def test_browser_scene_without_obstacles_differs(rendered):
    shots, cameras, scene, source = rendered
    orange_with = _hue_mask(shots["start"], PALETTE.obstacle)
    orange_without = _hue_mask(shots["empty"], PALETTE.obstacle)
    assert orange_with.mean() > 0.01
    assert orange_without.mean() < 0.001
    x, y = _project(cameras["empty"], np.array([0.0, 0.0, 0.45]), W, H)
    assert _share(_hue_mask(shots["empty"], PALETTE.robot), x, y, 4) > 0.8
    assert np.abs(shots["start"].astype(int) - shots["empty"].astype(int)).sum() > 0


def test_browser_animation_ends_at_the_goal(rendered):
    """At the end of the animation the arm is at the goal and the obstacles have moved on.

    (Seeking, as meshcat's time slider does: a page that plays by itself keeps headless
    Chromium rendering, and its virtual clock then sometimes stalls.)
    """
    shots, _, scene, source = rendered
    image = shots["end"]
    end = source.t[-1]
    orange = _hue_mask(image, PALETTE.obstacle)
    red = _hue_mask(image, PALETTE.warning)
    close = scene.obstacle_clearance(source.q[-1:], np.array([end]))[0] < source.margin
    for j, centre in enumerate(source.obstacles.at(end)[0]):
        x, y = _project(scene.camera, centre, W, H)
        mask = red if close[j] else orange
        assert _share(mask, x, y, 4) > 0.8, f"obstacle {j} not at its final place"
    # The end effector sits at the goal: robot colour right next to the green marker.
    tip = source.ee()[-1]
    link = scene._robot_placements(source.q[-1])[2][:3, 3]  # last link's centre
    near_tip = tip + 0.1 * (link - tip) / np.linalg.norm(link - tip)
    x, y = _project(scene.camera, near_tip, W, H)
    assert _share(_hue_mask(image, PALETTE.robot), x, y, 3) > 0.5
    start_x, start_y = _project(scene.camera, source.ee()[0], W, H)
    assert _share(_hue_mask(image, PALETTE.robot), start_x, start_y, 3) < 0.5


def test_browser_shows_the_warning_colour_within_the_margin(rendered):
    """Paused at the closest approach, the obstacle the arm skims is drawn in warning red."""
    shots, _, scene, source = rendered
    image = shots["closest"]
    t_min = source.document["collision_check"]["time_of_min_s"]
    q = interpolate_path(source.t, source.q, np.array([t_min]))
    within = scene.obstacle_clearance(q, np.array([t_min]))[0] < source.margin
    assert within.any()
    red = _hue_mask(image, PALETTE.warning)
    orange = _hue_mask(image, PALETTE.obstacle)
    for j, centre in enumerate(source.obstacles.at(t_min)[0]):
        x, y = _project(scene.camera, centre, W, H)
        assert _share(red if within[j] else orange, x, y, 4) > 0.8, f"obstacle {j}"
    assert _hue_mask(shots["start"], PALETTE.warning).mean() < 0.001  # none at the start


# -- the live server --------------------------------------------------------------------------


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _descendants(pid: int) -> list[int]:
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            children = (task / "children").read_text().split()
        except OSError:
            continue
        for child in map(int, children):
            out += [child, *_descendants(child)]
    return out


def _listening(pids: list[int]) -> list[tuple[str, str, int]]:
    """(family, address hex, port) of every listening TCP socket the processes hold."""
    inodes = set()
    for pid in pids:
        for fd in Path(f"/proc/{pid}/fd").glob("*"):
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    found = []
    for family in ("tcp", "tcp6"):
        lines = Path(f"/proc/net/{family}").read_text().splitlines()[1:]
        for line in lines:
            fields = line.split()
            local, state, inode = fields[1], fields[3], fields[9]
            if state == "0A" and inode in inodes:  # LISTEN
                address, port = local.split(":")
                found.append((family, address, int(port, 16)))
    return found


class _Deplan:
    """``deplan ARGS`` in a child process, its stdout read line by line with a deadline."""

    def __init__(self, *args: str) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "deplan.cli", *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            cwd=ROOT,
        )
        self.out = b""
        self.servers: list[int] = []

    def wait_for(self, pattern: str, timeout_s: float = 90.0) -> re.Match:
        deadline = time.monotonic() + timeout_s
        fd = self.proc.stdout.fileno()
        with selectors.DefaultSelector() as sel:
            sel.register(fd, selectors.EVENT_READ)
            while True:
                match = re.search(pattern, self.out.decode(errors="replace"))
                if match:
                    return match
                left = deadline - time.monotonic()
                assert left > 0, f"timed out waiting for {pattern!r}; got {self.out!r}"
                if sel.select(timeout=left):
                    chunk = os.read(fd, 65536)
                    assert chunk, f"deplan exited: {self.out!r} {self.proc.stderr.read()!r}"
                    self.out += chunk

    def stop(self) -> int | None:
        """SIGTERM to deplan (then SIGKILL), and to any server child still there, by pid."""
        if self.proc.poll() is None:
            self.servers = _descendants(self.proc.pid) or self.servers
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        for pid in self.servers:
            deadline = time.monotonic() + 10
            while Path(f"/proc/{pid}").exists() and time.monotonic() < deadline:
                time.sleep(0.1)
            if Path(f"/proc/{pid}").exists():
                os.kill(pid, signal.SIGKILL)
        for pipe in (self.proc.stdout, self.proc.stderr):
            pipe.close()
        return self.proc.returncode


@pytest.fixture
def deplan_process():
    """Start ``deplan`` children; each is stopped at the end of the test, whatever happens."""
    started: list[_Deplan] = []

    def start(*args: str) -> _Deplan:
        started.append(_Deplan(*args))
        return started[-1]

    try:
        yield start
    finally:
        for process in started:
            process.stop()


async def _scene_messages(url: str, *paths: str, timeout_s: float = 30.0) -> list[dict]:
    """What the server sends a browser that connects to ``url``, read until an animation and
    a message for each of ``paths`` arrived."""
    from tornado.websocket import websocket_connect

    conn = await asyncio.wait_for(websocket_connect(url), timeout_s)
    messages: list[dict] = []

    def complete() -> bool:
        seen = {m.get("path", "") for m in messages}
        has_animation = any(m.get("type") == "set_animation" for m in messages)
        return has_animation and all(any(s.endswith(p) for s in seen) for p in paths)

    try:
        deadline = time.monotonic() + timeout_s
        while not complete():
            left = deadline - time.monotonic()
            assert left > 0, f"the scene is incomplete: {[m.get('path') for m in messages]}"
            data = await asyncio.wait_for(conn.read_message(), left)
            assert data is not None, "the server closed the websocket"
            messages.append(umsgpack.unpackb(data))
    finally:
        conn.close()
    return messages


needs_proc = pytest.mark.skipif(
    not Path("/proc/net/tcp").exists(), reason="reads listening sockets from Linux's /proc"
)


@needs_proc
def test_live_view_serves_on_loopback_only(plan_path, deplan_process):
    port = _free_port()
    view = deplan_process("view", str(plan_path), "--port", str(port), "--no-browser")
    url = view.wait_for(r"viewer: (http://\S+)").group(1)
    assert url == f"http://127.0.0.1:{port}/static/"
    view.wait_for("Ctrl-C to stop")
    page = urllib.request.urlopen(url, timeout=30).read().decode()
    assert "MeshCat" in page and "main.min.js" in page
    script = urllib.request.urlopen(url + "main.min.js", timeout=30).read()
    assert len(script) > 100_000
    view.servers = _descendants(view.proc.pid)
    assert view.servers, "the meshcat server is a child process"
    sockets = _listening([view.proc.pid, *view.servers])
    assert ("tcp", "0100007F", port) in sockets  # the web port, on 127.0.0.1
    assert all(family == "tcp" and address == "0100007F" for family, address, _ in sockets), (
        f"something listens beyond 127.0.0.1: {sockets}"
    )
    # The scene, animation included, reaches a browser that connects now.
    messages = asyncio.run(_scene_messages(f"ws://127.0.0.1:{port}/", "deplan/goal"))
    assert any(m.get("path", "").endswith("robot/visuals/link3_0") for m in messages)
    assert view.stop() == 0  # SIGTERM: the viewer stops cleanly...
    assert not any(Path(f"/proc/{pid}").exists() for pid in view.servers)  # ...and its server


@needs_proc
def test_plan_view_shows_waypoints_live_then_the_plan(deplan_process, tmp_path):
    port = _free_port()
    html, plots = tmp_path / "view.html", tmp_path / "plots"
    run = deplan_process(
        "plan",
        str(EXAMPLES / "paper.toml"),
        "--view",
        "--port",
        str(port),
        "--no-browser",
        "--html",
        str(html),
        "--plots",
        str(plots),
    )
    run.wait_for(rf"viewer: http://127\.0\.0\.1:{port}/static/")
    run.wait_for("deplan: reached")
    run.wait_for("Ctrl-C to stop")
    messages = asyncio.run(_scene_messages(f"ws://127.0.0.1:{port}/", "ee_path/waypoints"))
    waypoints = next(m for m in messages if m.get("path", "").endswith("ee_path/waypoints"))
    assert waypoints["type"] == "set_object"  # the end-effector path is shown
    assert html.stat().st_size > 100_000 and len(list(plots.glob("*.png"))) == 5
    assert run.stop() == 0  # the plan's exit status (reached) after the viewer stops
