"""Reading one table of a scenario: typed access to its keys, with one-line messages that
name the file, the table, the key, the value and what was expected."""

from __future__ import annotations

from typing import Any

import numpy as np

from deplan.errors import ScenarioError, did_you_mean, shown
from deplan.schema import is_finite


class TableReader:
    """Typed access to one TOML table, with messages that name file, table, key and value."""

    def __init__(self, source: str, table: str, data: Any, allowed: set[str]) -> None:
        self.source, self.table = source, table
        if not isinstance(data, dict):
            self.fail(f"[{table}] must be a table, got {type(data).__name__}")
        self.data = data
        unknown = sorted(set(data) - allowed)
        if unknown:
            hint = did_you_mean(str(unknown[0]), sorted(allowed)) if len(unknown) == 1 else ""
            self.fail(
                f"[{table}] has unknown key(s) {', '.join(repr(k) for k in unknown)}; "
                f"expected some of: {', '.join(sorted(allowed))}{hint}"
            )

    def fail(self, message: str) -> None:
        raise ScenarioError(f"{self.source}: {message}")

    def where(self, key: str) -> str:
        return f"[{self.table}] {key}"

    def has(self, key: str) -> bool:
        return key in self.data

    def require(self, key: str) -> Any:
        if key not in self.data:
            self.fail(f"[{self.table}] is missing '{key}'")
        return self.data[key]

    def number(
        self,
        key: str,
        default: float | None = None,
        *,
        positive: bool = False,
        nonnegative: bool = False,
        unit: str = "",
    ) -> float:
        if key not in self.data:
            if default is None:
                self.require(key)
            return default  # type: ignore[return-value]
        value = self.data[key]
        unit_text = f" ({unit})" if unit else ""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(f"{self.where(key)} = {shown(value)}: expected a number{unit_text}")
        if not is_finite(value):
            self.fail(f"{self.where(key)} = {shown(value)}: expected a finite number{unit_text}")
        if positive and value <= 0:
            self.fail(f"{self.where(key)} = {shown(value)}: expected a number > 0{unit_text}")
        if nonnegative and value < 0:
            self.fail(f"{self.where(key)} = {shown(value)}: expected a number >= 0{unit_text}")
        return float(value)

    def integer(self, key: str, default: int, minimum: int) -> int:
        value = self.data.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            self.fail(f"{self.where(key)} = {shown(value)}: expected an integer >= {minimum}")
        return int(value)

    def boolean(self, key: str, default: bool) -> bool:
        value = self.data.get(key, default)
        if not isinstance(value, bool):
            self.fail(f"{self.where(key)} = {shown(value)}: expected true or false")
        return value

    def choice(self, key: str, default: str, choices: tuple[str, ...]) -> str:
        value = self.data.get(key, default)
        if value not in choices:
            self.fail(
                f"{self.where(key)} = {shown(value)}: expected one of "
                f"{', '.join(repr(c) for c in choices)}"
            )
        return value

    def string(self, key: str, default: str | None = None) -> str:
        value = self.data.get(key, default) if default is not None else self.require(key)
        if not isinstance(value, str) or not value:
            self.fail(f"{self.where(key)} = {shown(value)}: expected a non-empty string")
        return value

    def path(self, key: str) -> str:
        """A non-empty string that can name a file (no NUL character)."""
        value = self.string(key)
        if "\x00" in value:
            self.fail(f"{self.where(key)} = {shown(value)}: a path may not hold a NUL character")
        return value

    def vector(
        self, key: str, length: int, unit: str, default: list[float] | None = None
    ) -> np.ndarray:
        if key not in self.data and default is not None:
            return np.array(default, dtype=float)
        value = self.require(key)
        if not isinstance(value, list) or any(
            isinstance(v, bool) or not isinstance(v, (int, float)) for v in value
        ):
            self.fail(
                f"{self.where(key)} = {shown(value)}: expected a list of {length} numbers ({unit})"
            )
        if len(value) != length:
            self.fail(f"{self.where(key)} has {len(value)} values; expected {length} ({unit})")
        array = _floats(value)
        if not np.all(np.isfinite(array)):
            self.fail(f"{self.where(key)} = {shown(value)}: expected finite numbers ({unit})")
        return array


def _floats(values: list) -> np.ndarray:
    """``values`` (a list of numbers) as floats; an int too large for a float becomes inf."""
    try:
        return np.array(values, dtype=float)
    except OverflowError:
        return np.array([v if is_finite(v) else np.inf for v in values], dtype=float)


def numbers(reader: TableReader, key: str, unit: str) -> np.ndarray:
    """A list of finite numbers of any length (checked against the robot later)."""
    value = reader.require(key)
    if not isinstance(value, list) or any(
        isinstance(v, bool) or not isinstance(v, (int, float)) for v in value
    ):
        reader.fail(f"{reader.where(key)} = {shown(value)}: expected a list of numbers ({unit})")
    array = _floats(value)
    if not np.all(np.isfinite(array)):
        reader.fail(f"{reader.where(key)} = {shown(value)}: expected finite numbers ({unit})")
    return array
