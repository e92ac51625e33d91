"""Typed access to a parsed YAML document (a ROS message written as YAML), with one-line
messages that name the file, the field's path (``world.collision_objects[2].primitives[0]
.dimensions``), the value and what was expected.

Used by the MoveIt readers (:mod:`deplan.config.moveit_scene`,
:mod:`deplan.config.moveit_request`).  Lengths are m, angles rad; a pose is a position
(3 numbers, a list ``[x, y, z]`` or a mapping ``{x, y, z}``) and a quaternion
(``[x, y, z, w]`` or ``{x, y, z, w}``), as ROS writes them.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, NoReturn

import numpy as np

from deplan.errors import ScenarioError, did_you_mean, path_of, shown
from deplan.shape_kinds.orientation import quaternion_matrix

#: a quaternion whose length is further than this from 1 is refused (ROS tools write unit
#: quaternions to about 1e-9; MoveIt itself normalises what it reads)
QUATERNION_LENGTH_TOLERANCE = 1e-3


def load_yaml(document: Any, what: str) -> tuple[Any, str]:
    """``(data, source)``: the parsed YAML of ``document`` -- a file path (``str`` or
    ``Path``) or data already parsed (a dict) -- and the name messages give it.  A missing
    file or malformed YAML raises :class:`~deplan.errors.ScenarioError`."""
    if isinstance(document, dict):
        return document, what
    if not isinstance(document, (str, os.PathLike)):
        raise ScenarioError(f"{what} = {shown(document)}: expected a YAML file path or a dict")
    path = path_of(document, what, ScenarioError)
    if not path.is_file():
        raise ScenarioError(f"{what} not found: {path}")
    import yaml

    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not a UTF-8 text file: {exc}") from None
    except yaml.YAMLError as exc:
        reason = " ".join(str(exc).split())
        raise ScenarioError(f"{path}: malformed YAML: {reason}") from None
    return data, str(path)


@dataclass(frozen=True)
class Field:
    """One value of a YAML document: ``data`` at ``path`` (dotted, with ``[k]`` indices) in
    the file ``source``."""

    source: str
    path: str
    data: Any

    def fail(self, message: str) -> NoReturn:
        """Raise :class:`~deplan.errors.ScenarioError` ``source: message``."""
        raise ScenarioError(f"{self.source}: {message}")

    def refuse(self, expected: str) -> NoReturn:
        """Raise ``source: path = value: expected ...``."""
        self.fail(f"{self.path or 'the document'} = {shown(self.data)}: expected {expected}")

    def child(self, key: str | int, data: Any) -> Field:
        step = f"[{key}]" if isinstance(key, int) else (f".{key}" if self.path else key)
        return Field(self.source, f"{self.path}{step}", data)

    def mapping(self, allowed: set[str] | None = None) -> Field:
        """This field, checked to be a mapping (with only ``allowed`` keys, when given)."""
        if not isinstance(self.data, dict):
            self.refuse("a mapping")
        if allowed is not None:
            unknown = sorted(str(k) for k in set(self.data) - allowed)
            if unknown:
                hint = did_you_mean(unknown[0], sorted(allowed)) if len(unknown) == 1 else ""
                self.fail(
                    f"{self.path or 'the document'} has unknown key(s) "
                    f"{', '.join(repr(k) for k in unknown)}; expected some of: "
                    f"{', '.join(sorted(allowed))}{hint}"
                )
        return self

    def has(self, key: str) -> bool:
        return isinstance(self.data, dict) and self.data.get(key) is not None

    def get(self, key: str, default: Any = None) -> Field:
        """The field ``key`` of this mapping (``default`` when absent or null)."""
        self.mapping()
        value = self.data.get(key)
        return self.child(key, default if value is None else value)

    def require(self, key: str) -> Field:
        """The field ``key`` of this mapping; an error naming it when absent."""
        if not self.has(key):
            self.mapping()
            where = f"{self.path}.{key}" if self.path else key
            self.fail(f"{where} is missing")
        return self.get(key)

    def items(self) -> Iterator[Field]:
        """The entries of this list."""
        if not isinstance(self.data, list):
            self.refuse("a list")
        return (self.child(k, v) for k, v in enumerate(self.data))

    def length(self) -> int:
        if not isinstance(self.data, list):
            self.refuse("a list")
        return len(self.data)

    def string(self) -> str:
        if not isinstance(self.data, str):
            self.refuse("a string")
        return self.data

    def number(self, unit: str = "", positive: bool = False) -> float:
        unit_text = f" ({unit})" if unit else ""
        value = self.data
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.refuse(f"a number{unit_text}")
        if not math.isfinite(value):
            self.refuse(f"a finite number{unit_text}")
        if positive and value <= 0:
            self.refuse(f"a number > 0{unit_text}")
        return float(value)

    def numbers(self, count: int | None, what: str, keys: tuple[str, ...] = ()) -> np.ndarray:
        """A list of ``count`` finite numbers (any length when None), or a mapping of
        ``keys`` (``{x, y, z}``) when ``keys`` are given."""
        value = self.data
        if keys and isinstance(value, dict) and set(value) <= set(keys):
            value = [value.get(k, 0.0) for k in keys]
        ok = isinstance(value, list) and (count is None or len(value) == count)
        if ok and all(not isinstance(v, bool) and isinstance(v, (int, float)) for v in value):
            array = np.array(value, dtype=float)
            if np.all(np.isfinite(array)):
                return array
        self.refuse(what)

    def position(self) -> np.ndarray:
        """A position (m): ``[x, y, z]`` or ``{x, y, z}``."""
        return self.numbers(3, "3 finite numbers [x, y, z] (m)", ("x", "y", "z"))

    def rotation(self) -> np.ndarray:
        """The rotation matrix of a quaternion ``[x, y, z, w]`` or ``{x, y, z, w}`` (of
        length 1 within :data:`QUATERNION_LENGTH_TOLERANCE`; normalised)."""
        what = "a quaternion [x, y, z, w] of length 1"
        quaternion = self.numbers(4, what, ("x", "y", "z", "w"))
        if abs(float(np.linalg.norm(quaternion)) - 1.0) > QUATERNION_LENGTH_TOLERANCE:
            self.refuse(what)
        return quaternion_matrix(quaternion)

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """``(translation (m), rotation 3x3)`` of a ``geometry_msgs/Pose``; a missing
        position is the origin, a missing orientation the identity."""
        self.mapping({"position", "orientation"})
        translation = self.get("position").position() if self.has("position") else np.zeros(3)
        rotation = self.get("orientation").rotation() if self.has("orientation") else np.eye(3)
        return translation, rotation


def document(data: Any, source: str) -> Field:
    """The whole of a parsed YAML document, as a mapping field."""
    root = Field(source, "", data)
    if not isinstance(data, dict):
        root.fail(f"expected a YAML mapping at the top, got {type(data).__name__}")
    return root
