"""A meshcat server whose web port listens on one address (127.0.0.1 unless asked otherwise).

meshcat 0.3.2's own server (``meshcat.servers.zmqserver``) binds its web port on
every interface, so anyone on the network could watch, and its ZeroMQ command
port follows the same host.  ``python -m deplan.viewer.server`` runs meshcat's
bridge with the web port bound to ``--host`` only and the command port always on
127.0.0.1, prints ``zmq_url=...`` and ``web_url=...``, and stops when its parent
process (``--parent-pid``) is gone.  :class:`ServerProcess` starts and stops it.
"""

from __future__ import annotations

import argparse
import atexit
import ipaddress
import os
import selectors
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from deplan.viewer.windows import ViewerError

#: First web port tried when none is given (meshcat's default).
DEFAULT_PORT = 7000
STARTUP_TIMEOUT_S = 30.0


def url_host(host: str) -> str:
    """The host to put in a URL for a server listening on ``host``."""
    if host in ("", "0.0.0.0", "::"):
        return "127.0.0.1"
    try:
        if ipaddress.ip_address(host).version == 6:
            return f"[{host}]"
    except ValueError:
        pass
    return host


def _serve(host: str, port: int | None, parent_pid: int | None) -> int:
    import tornado.ioloop
    import zmq
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class Bridge(ZMQWebSocketBridge):
        def __init__(self) -> None:
            super().__init__(zmq_url="tcp://127.0.0.1:*", host="127.0.0.1", port=port)

        def make_app(self) -> Any:
            app = super().make_app()
            listen = app.listen

            def listen_on_host(port_: int, **kwargs: Any) -> Any:
                return listen(port_, address=host, **kwargs)

            app.listen = listen_on_host
            return app

        def setup_zmq(self, url: str) -> tuple[Any, Any, str]:
            sock, stream, _ = super().setup_zmq(url)
            return sock, stream, sock.getsockopt_string(zmq.LAST_ENDPOINT)

    try:
        bridge = Bridge()
    except OSError as exc:
        print(f"error: cannot listen on {host}:{port}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # meshcat raises a bare Exception when no port in its range is free
        print(f"error: cannot start the meshcat server: {exc}", file=sys.stderr)
        return 2
    print(f"zmq_url={bridge.zmq_url}")
    print(f"web_url=http://{url_host(host)}:{bridge.fileserver_port}/static/")
    sys.stdout.flush()
    # Nothing more to say: meshcat prints a line per browser connection, which nobody reads.
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)

    loop = tornado.ioloop.IOLoop.current()
    if parent_pid is not None:

        def check_parent() -> None:
            if os.getppid() != parent_pid:
                loop.stop()

        tornado.ioloop.PeriodicCallback(check_parent, 500).start()
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m deplan.viewer.server")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=0, help="0: the first free from 7000")
    parser.add_argument("--parent-pid", type=int)
    args = parser.parse_args(argv)
    return _serve(args.host, args.port or None, args.parent_pid)


class ServerProcess:
    """The server of this module in a child process; :meth:`stop` (or exit) ends it."""

    def __init__(self, proc: subprocess.Popen, zmq_url: str, web_url: str, host: str) -> None:
        self.proc = proc
        self.zmq_url = zmq_url
        self.web_url = web_url
        self.host = host
        atexit.register(self.stop)

    @property
    def pid(self) -> int:
        return self.proc.pid

    @property
    def running(self) -> bool:
        return self.proc.poll() is None

    @classmethod
    def start(
        cls, host: str = "127.0.0.1", port: int | None = None, timeout_s: float = STARTUP_TIMEOUT_S
    ) -> ServerProcess:
        """Start a server on ``host``:``port`` (``None``: the first free port from 7000).

        Raises ViewerError when it cannot listen there or does not come up in time.
        """
        if port is not None and not 0 < port < 65536:
            raise ViewerError(f"--port {port}: expected 1..65535")
        env = dict(os.environ)
        src = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
        command = [sys.executable, "-m", "deplan.viewer.server", "--host", host]
        command += ["--port", str(port or 0), "--parent-pid", str(os.getpid())]
        proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
        try:
            lines = _read_urls(proc, timeout_s)
        except BaseException:
            _stop(proc)
            raise
        finally:
            for pipe in (proc.stdout, proc.stderr):
                if pipe is not None:
                    pipe.close()
        return cls(proc, lines["zmq_url"], lines["web_url"], host)

    def stop(self) -> None:
        """End the server (SIGTERM, then SIGKILL after 5 s); safe to call twice."""
        _stop(self.proc)
        atexit.unregister(self.stop)


def _read_urls(proc: subprocess.Popen, timeout_s: float) -> dict[str, str]:
    """The ``zmq_url`` and ``web_url`` the server prints; ViewerError if it fails or hangs."""
    assert proc.stdout is not None and proc.stderr is not None
    fd = proc.stdout.fileno()
    text = b""
    deadline = time.monotonic() + timeout_s
    with selectors.DefaultSelector() as selector:
        selector.register(fd, selectors.EVENT_READ)
        while True:
            lines = dict(
                line.partition("=")[::2] for line in text.decode().splitlines() if "=" in line
            )
            if "zmq_url" in lines and "web_url" in lines and text.endswith(b"\n"):
                return lines
            left = deadline - time.monotonic()
            if left <= 0:
                raise ViewerError(f"the meshcat server did not start in {timeout_s:.0f} s")
            if not selector.select(timeout=left):
                continue
            chunk = os.read(fd, 4096)
            if not chunk:  # it exited
                proc.wait(timeout=5)
                errors = [x for x in proc.stderr.read().decode().splitlines() if x.strip()]
                reason = errors[-1].removeprefix("error: ") if errors else f"exit {proc.returncode}"
                raise ViewerError(f"the meshcat server did not start: {reason}")
            text += chunk


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


if __name__ == "__main__":
    raise SystemExit(main())
