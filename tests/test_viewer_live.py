"""The live meshcat server: bound to 127.0.0.1, serving the scene, always stopped."""

from __future__ import annotations

import asyncio
import os
import re
import selectors
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
import umsgpack
from viewer_helpers import (  # noqa: F401 (fixture)
    EXAMPLES,
    ROOT,
    animation_of,
    decoded_commands,
    plan_path_fixture,
)

from conftest import assert_drawn_png
from deplan import cli
from deplan.viewer.server import url_host


def test_url_host():
    assert url_host("127.0.0.1") == "127.0.0.1"
    assert url_host("0.0.0.0") == "127.0.0.1"
    assert url_host("::1") == "[::1]"


def test_view_port_taken_is_one_line_exit_2(plan_path, capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert cli.main(["view", str(plan_path), "--port", str(port), "--no-browser"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"127.0.0.1:{port}" in err[0]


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
@pytest.mark.slow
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
@pytest.mark.slow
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
    animated = {a["path"] for a in animation_of(decoded_commands(html.read_text()))["animations"]}
    assert {f"/meshcat/deplan/obstacles/{j}" for j in range(3)} <= animated  # the paper's 3
    assert len(list(plots.glob("*.png"))) == 5
    for png in plots.glob("*.png"):
        assert_drawn_png(png)
    assert run.stop() == 0  # the plan's exit status (reached) after the viewer stops
