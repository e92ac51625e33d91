"""One schema for options: each option dataclass declares a field's kind, unit and bounds once.

An options class is a frozen dataclass whose fields are made with :func:`option` (a
value) or :func:`table` (a nested options class).  From those declarations come

* validation on construction (:func:`check`, called from ``__post_init__``), raising
  :class:`~deplan.errors.OptionError` that names the field, the value and what was
  expected -- whoever builds the object, the TOML reader or Python code;
* reading a table of plain values (:func:`from_table`: unknown keys are errors, with a
  "did you mean" for a near miss), which the scenario reader uses with the TOML table's
  name so that messages read ``[planner.de] population = 2: expected an integer >= 4``;
* writing it back (:func:`to_table`), for scenario files and the plan's ``planner`` block;
* the documentation table (:func:`doc_rows`), for ``docs/scenario-format.md``.

This module knows nothing of TOML files or of the classes that use it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from deplan.errors import OptionError, did_you_mean  # noqa: F401  (re-exported)

KINDS = ("integer", "number", "boolean", "choice", "string", "table")
META = "deplan.option"


@dataclass(frozen=True)
class Spec:
    """What one option accepts.

    ``minimum``/``maximum`` are inclusive bounds, ``above`` an exclusive lower bound;
    ``optional`` lets the value be None (meaning "derived", said in ``doc``); ``hint``
    follows the expectation in error messages.
    """

    kind: str
    unit: str = ""
    minimum: float | None = None
    maximum: float | None = None
    above: float | None = None
    choices: tuple[str, ...] = ()
    optional: bool = False
    doc: str = ""
    hint: str = ""

    def expectation(self) -> str:
        """The "expected ..." text of an error message."""
        unit = f" ({self.unit})" if self.unit else ""
        if self.kind == "boolean":
            return "true or false"
        if self.kind == "choice":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "string":
            return "a non-empty string"
        noun = "an integer" if self.kind == "integer" else "a number"
        return noun + self.bounds_text() + unit

    def bounds_text(self) -> str:
        low = f"> {_fmt(self.above)}" if self.above is not None else None
        if low is None and self.minimum is not None:
            low = f">= {_fmt(self.minimum)}"
        high = f"<= {_fmt(self.maximum)}" if self.maximum is not None else None
        return "".join(f" {part}" for part in (low, high) if part).replace(" <=", ", <=", 1)

    def problem(self, value: Any) -> str | None:
        """Why ``value`` is not acceptable, or None."""
        if value is None:
            return None if self.optional else "missing"
        if self.kind == "boolean":
            return None if isinstance(value, bool) else "kind"
        if self.kind == "choice":
            return None if isinstance(value, str) and value in self.choices else "kind"
        if self.kind == "string":
            return None if isinstance(value, str) and value else "kind"
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return "kind"
        if self.kind == "integer" and not isinstance(value, int):
            return "kind"
        if self.kind == "number" and not is_finite(value):  # nan, inf, an int beyond float
            return "kind"
        if self.above is not None and not value > self.above:
            return "bounds"
        if self.minimum is not None and value < self.minimum:
            return "bounds"
        if self.maximum is not None and value > self.maximum:
            return "bounds"
        return None


def is_finite(value: int | float) -> bool:
    """Whether ``value`` is a finite float, or an int that converts to one."""
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def _fmt(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else repr(x)


def option(default: Any, kind: str, **spec: Any) -> Any:
    """A dataclass field holding one value (see :class:`Spec` for ``spec``)."""
    if kind not in KINDS or kind == "table":
        raise ValueError(f"option kind {kind!r}: expected one of {KINDS[:-1]}")
    return dataclasses.field(default=default, metadata={META: Spec(kind, **spec)})


def table(cls: type, doc: str = "") -> Any:
    """A dataclass field holding a nested options class (a sub-table)."""
    return dataclasses.field(default_factory=cls, metadata={META: Spec("table", doc=doc)})


def specs(cls_or_instance: Any) -> dict[str, Spec]:
    """The declared fields of an options class, in order."""
    return {
        f.name: f.metadata[META]
        for f in dataclasses.fields(cls_or_instance)
        if META in f.metadata
    }


def check(instance: Any) -> None:
    """Validate every declared field of ``instance``; raise OptionError for the first bad one."""
    for name, spec in specs(instance).items():
        if spec.kind == "table":
            continue
        value = getattr(instance, name)
        if spec.problem(value) is not None:
            raise OptionError(name, value, spec.expectation(), hint=spec.hint)


def from_table(cls: type, data: Mapping[str, Any], where: str) -> Any:
    """Build ``cls`` from the plain values of ``data`` (a parsed table called ``where``).

    Missing keys keep their defaults; a TOML integer given for a number becomes a float.
    Raises OptionError naming ``where`` (e.g. ``[planner.de]``) for unknown keys and bad
    values; nested tables are read recursively as ``where.key``.
    """
    if not isinstance(data, Mapping):
        raise OptionError(None, data, f"a table, got {type(data).__name__}", where=where)
    declared = specs(cls)
    unknown = sorted(set(data) - set(declared))
    if unknown:
        raise OptionError.unknown(where, unknown, list(declared))
    values: dict[str, Any] = {}
    for name, value in data.items():
        spec = declared[name]
        if spec.kind == "table":
            values[name] = from_table(_table_class(cls, name), value, f"{where[:-1]}.{name}]")
            continue
        problem = spec.problem(value)
        if problem is not None:
            raise OptionError(name, value, spec.expectation(), where=where, hint=spec.hint)
        values[name] = float(value) if spec.kind == "number" and value is not None else value
    try:
        return cls(**values)
    except OptionError as exc:
        raise exc.within(where) from None


def _table_class(cls: type, name: str) -> type:
    field = next(f for f in dataclasses.fields(cls) if f.name == name)
    return type(field.default_factory())  # type: ignore[misc]


def to_table(instance: Any) -> dict[str, Any]:
    """The declared fields of ``instance`` as plain values (nested tables as dicts); None
    values (derived defaults) are left out."""
    out: dict[str, Any] = {}
    for name, spec in specs(instance).items():
        value = getattr(instance, name)
        if spec.kind == "table":
            out[name] = to_table(value)
        elif value is not None:
            out[name] = value
    return out


def doc_rows(cls: type, where: str) -> list[tuple[str, str, str, str, str, str]]:
    """``(table, key, kind, unit, default, accepted)`` rows of ``cls`` and its sub-tables,
    with each option's doc appended to ``accepted``."""
    rows = []
    default = cls()
    nested = []
    for name, spec in specs(cls).items():
        if spec.kind == "table":
            nested.append((name, type(getattr(default, name))))
            continue
        value = getattr(default, name)
        shown = "derived" if value is None else (
            str(value).lower() if isinstance(value, bool) else repr(value)
        )
        accepted = spec.expectation() if spec.kind != "choice" else ", ".join(
            f"`{c}`" for c in spec.choices
        )
        text = accepted + (f" -- {spec.doc}" if spec.doc else "")
        rows.append((where, name, spec.kind, spec.unit, shown, text))
    for name, sub in nested:
        rows += doc_rows(sub, f"{where[:-1]}.{name}]")
    return rows
