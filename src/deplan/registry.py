"""One registry type for everything deplan selects by name: planning methods, backends,
the online loop's planners, the benchmark's contenders and executors.

A :class:`Registry` maps a name to an :class:`Entry`: the name, a one-line summary and
the thing itself, given either directly or as ``"module:attribute"`` text, imported on
first :meth:`Registry.load`.  Text targets let a low layer (configuration, the command
line's ``--help``) list the names of what lives in a higher one without importing it, so
layers keep pointing one way.  A new method, backend or planner is one module and one
entry.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from deplan.errors import DeplanError, lookup


@dataclass(frozen=True)
class Entry:
    """A named choice: ``target`` is the object itself or ``"module:attribute"`` text.
    A registry whose entries carry more facts (an executor's ``takes_scheduler``, a
    contender's ``deterministic``) subclasses this frozen dataclass with fields that have
    defaults."""

    name: str
    target: Any
    summary: str = ""

    def load(self) -> Any:
        """The registered object (imported on first use when ``target`` is text)."""
        if not isinstance(self.target, str):
            return self.target
        module, _, attribute = self.target.partition(":")
        return getattr(importlib.import_module(module), attribute)


class Registry(Mapping[str, Entry]):
    """Name -> :class:`Entry`, in the order given; an unknown name is a one-line ``error``
    naming the known ones (and a near miss)."""

    def __init__(
        self, what: str, entries: Iterable[Entry], error: type[DeplanError] = DeplanError
    ) -> None:
        self.what, self.error = what, error
        self._entries: dict[str, Entry] = {}
        for entry in entries:
            if entry.name in self._entries:
                raise ValueError(f"{what} {entry.name!r} is registered twice")
            self._entries[entry.name] = entry

    def __getitem__(self, name: str) -> Entry:
        return self._entries[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"Registry({self.what!r}: {', '.join(self._entries)})"

    @property
    def names(self) -> tuple[str, ...]:
        """The registered names, in order."""
        return tuple(self._entries)

    def entry(self, name: str) -> Entry:
        """The entry called ``name``; an unknown name is this registry's error."""
        return lookup(self._entries, name, self.what, self.error)

    def load(self, name: str) -> Any:
        """The object registered as ``name`` (imported on first use)."""
        return self.entry(name).load()
