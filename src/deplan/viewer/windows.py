"""Where meshcat commands go: a recording (for offline HTML) or a live server over ZeroMQ.

``meshcat.Visualizer(window=...)`` accepts any object with ``send(command)``;
both windows here lower the command to meshcat's message (a dict packed with
msgpack).  They replace meshcat's random object UUIDs (``uuid1``, which embed
the machine's MAC address) by short sequential ids, so a file holds nothing
about the machine that wrote it and the same plan gives the same file.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import umsgpack
import zmq

from deplan.errors import DeplanError


class ViewerError(DeplanError):
    """The viewer cannot start, reach its server, or write its file."""


class _Window:
    """Lowers meshcat commands to packed messages with stable ids."""

    def __init__(self) -> None:
        self._ids: dict[str, str] = {}

    def _renumber(self, data: Any) -> Any:
        def collect(value: Any) -> None:
            if isinstance(value, dict):
                uid = value.get("uuid")
                if isinstance(uid, str) and uid not in self._ids:
                    self._ids[uid] = f"deplan-{len(self._ids)}"
                for v in value.values():
                    collect(v)
            elif isinstance(value, list):
                for v in value:
                    collect(v)

        def replace(value: Any) -> Any:
            if isinstance(value, dict):
                return {k: replace(v) for k, v in value.items()}
            if isinstance(value, list):
                return [replace(v) for v in value]
            if isinstance(value, str):
                return self._ids.get(value, value)
            return value

        collect(data)
        return replace(data)

    def lower(self, command: Any) -> dict[str, Any]:
        """The message of a meshcat command (``SetObject``, ``SetTransform``, ...)."""
        data = command.lower()
        if data.get("type") == "set_object":
            data = self._renumber(data)
        return data


@dataclass
class _Node:
    object: bytes | None = None
    properties: dict[str, bytes] = field(default_factory=dict)
    transform: bytes | None = None
    children: dict[str, _Node] = field(default_factory=dict)


class RecordingWindow(_Window):
    """Keeps the final state of the scene a series of commands builds, like meshcat's server.

    :meth:`commands` gives the packed messages that rebuild it (objects, then their
    properties and transforms, parents first, and the animation last).
    """

    def __init__(self) -> None:
        super().__init__()
        self.root = _Node()
        self.animation: bytes | None = None

    def _node(self, path: str) -> _Node:
        node = self.root
        for part in (p for p in path.split("/") if p):
            node = node.children.setdefault(part, _Node())
        return node

    def send(self, command: Any) -> None:
        data = self.lower(command)
        kind, path = data["type"], data.get("path", "")
        packed = umsgpack.packb(data)
        if kind == "set_object":
            node = self._node(path)
            node.object, node.properties = packed, {}
        elif kind == "set_transform":
            self._node(path).transform = packed
        elif kind == "set_property":
            self._node(path).properties[data["property"]] = packed
        elif kind == "set_animation":
            self.animation = packed
        elif kind == "delete":
            parts = [p for p in path.split("/") if p]
            if not parts:
                self.root, self.animation = _Node(), None
            else:
                self._node("/".join(parts[:-1])).children.pop(parts[-1], None)
        else:
            raise ViewerError(f"meshcat command {kind!r} cannot be recorded")

    def commands(self) -> list[bytes]:
        def walk(node: _Node) -> Iterator[bytes]:
            if node.object is not None:
                yield node.object
            yield from node.properties.values()
            if node.transform is not None:
                yield node.transform
            for child in node.children.values():
                yield from walk(child)

        out = list(walk(self.root))
        if self.animation is not None:
            out.append(self.animation)
        return out


class ZmqWindow(_Window):
    """Sends commands to a running meshcat server (its ZeroMQ REP socket at ``zmq_url``).

    Every send waits for the server's reply for at most ``timeout_s`` seconds.
    """

    def __init__(self, zmq_url: str, timeout_s: float = 20.0) -> None:
        super().__init__()
        self.zmq_url = zmq_url
        self._socket = zmq.Context.instance().socket(zmq.REQ)
        self._socket.setsockopt(zmq.RCVTIMEO, int(timeout_s * 1000))
        self._socket.setsockopt(zmq.SNDTIMEO, int(timeout_s * 1000))
        self._socket.setsockopt(zmq.LINGER, 0)
        self._socket.connect(zmq_url)

    def send(self, command: Any) -> None:
        data = self.lower(command)
        try:
            self._socket.send_multipart(
                [data["type"].encode(), data.get("path", "").encode(), umsgpack.packb(data)]
            )
            reply = self._socket.recv()
        except zmq.error.Again:
            raise ViewerError(f"the meshcat server at {self.zmq_url} does not answer") from None
        if reply != b"ok":
            raise ViewerError(f"the meshcat server refused {data['type']}: {reply.decode()!r}")

    def close(self) -> None:
        self._socket.close(linger=0)
