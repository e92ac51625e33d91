"""The exceptions deplan raises for bad input.

Every error a user can cause derives from :class:`DeplanError`, so a caller
(and the CLI) can catch one type and show its one-line message.
"""

from __future__ import annotations

import difflib
import functools
import inspect
import os
from pathlib import Path
from typing import Any, TypeVar

#: longest value (characters) a message shows before cutting it short
SHOWN_LIMIT = 200


def shown(value: object, limit: int = SHOWN_LIMIT) -> str:
    """``repr(value)`` for a one-line message: at most ``limit`` characters (cut with
    ``...``), and something even for values Python refuses to print (huge integers)."""
    try:
        text = repr(value)
    except ValueError:  # an int beyond sys.get_int_max_str_digits()
        text = f"<a {type(value).__name__} too large to print>"
    text = " ".join(text.splitlines())
    return text if len(text) <= limit else text[: limit - 3] + "..."


class DeplanError(Exception):
    """Base class of every user-facing deplan error; the message is one line.

    Line breaks inside a message (a file name holding one, a library's own text) are
    shown escaped, as ``\\n``, so that the message stays one line whoever raised it.
    """

    def __str__(self) -> str:
        text = super().__str__()
        return text.replace("\r", "\\r").replace("\n", "\\n")


class ScenarioError(DeplanError):
    """A scenario file is missing, malformed, or holds an invalid value."""


class ObstacleError(ScenarioError):
    """An obstacle holds an invalid value.  The message is ``Obstacle key = value: expected
    ...``; ``problem`` is the same without the word ``Obstacle``, for readers that name the
    obstacle their own way (``[obstacle 2] key = value: ...``)."""

    def __init__(self, problem: str, prefix: str = "") -> None:
        self.problem = problem
        super().__init__(f"{prefix}{problem}")


class UnsupportedShapeError(ScenarioError, NotImplementedError):
    """Code that handles spheres only was given another obstacle shape (a box, a capsule,
    a cylinder, a plane or the floor)."""


class RobotModelError(DeplanError):
    """A URDF is missing or malformed, or describes a robot deplan cannot plan for."""


class BackendError(DeplanError):
    """A backend cannot model the given robot (e.g. the analytic backend on a UR5)."""


class PlanFileError(DeplanError):
    """A plan JSON file is missing, malformed, or not a ``deplan.plan/1`` or ``/2`` document."""


class OptionError(ScenarioError, ValueError):
    """An option holds a value it does not accept (raised on construction of any options
    class, :mod:`deplan.schema`); ``where`` names the table it was read from, if any."""

    def __init__(
        self, key: str | None, value: object, expected: str, where: str = "", hint: str = ""
    ) -> None:
        self.key, self.value, self.expected, self.where, self.hint = (
            key,
            value,
            expected,
            where,
            hint,
        )
        prefix = f"{where} " if where else ""
        tail = f" {hint}" if hint else ""
        if key is None:
            text = f"{prefix}must be {expected}"
        else:
            text = f"{prefix}{key} = {shown(value)}: expected {expected}{tail}"
        super().__init__(text)

    @classmethod
    def unknown(cls, where: str, unknown: list[str], known: list[str]) -> OptionError:
        """The error for keys ``unknown`` in the table ``where`` that accepts ``known``."""
        error = cls(None, None, "")
        hint = did_you_mean(unknown[0], known) if len(unknown) == 1 else ""
        error.args = (
            f"{where} has unknown key(s) {', '.join(repr(k) for k in unknown)}; "
            f"expected some of: {', '.join(sorted(known))}{hint}",
        )
        return error

    def within(self, where: str) -> OptionError:
        """The same error, said of the table ``where`` (unless it already names one)."""
        if self.where or self.key is None:
            return self
        return OptionError(self.key, self.value, self.expected, where, self.hint)


def path_of(value: str | os.PathLike, what: str, error: type[DeplanError] = DeplanError) -> Path:
    """``value`` as an absolute, resolved Path; ``error`` naming ``what`` when it holds a NUL
    character, which no file system accepts (``Path.resolve`` would raise ValueError)."""
    if "\x00" in os.fspath(value):
        raise error(f"{what} {shown(os.fspath(value))}: a path may not hold a NUL character")
    return Path(value).expanduser().resolve()


def lookup(
    table: dict, name: str, what: str, error: type[DeplanError] = DeplanError, hint: str = ""
):
    """``table[name]``, or ``error`` saying ``unknown {what} 'name'`` with the known names (and
    a near miss, if any)."""
    try:
        return table[name]
    except KeyError:
        known = list(table)
        raise error(
            f"unknown {what} '{name}'{did_you_mean(str(name), known)}; expected one of: "
            f"{', '.join(known)}{hint}"
        ) from None


def did_you_mean(word: str, choices: list[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices``, or an empty string."""
    close = difflib.get_close_matches(word, choices, n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


# ------------------------------------------------ constructors that refuse bad arguments
#
# A dataclass's generated ``__init__`` raises a bare ``TypeError`` for an unknown keyword, a
# missing argument or too many positional ones.  :func:`checked_arguments` wraps it so that
# the public classes (the scenario, its options, obstacles, the world) raise OptionError
# instead, naming the class and the argument, with a "did you mean" for a near miss: the
# API's contract (``docs/api.md``) is that bad input raises only DeplanErrors.

T = TypeVar("T", bound=type)


def unknown_names(where: str, given: Any, known: list[str]) -> None:
    """Raise ``OptionError`` naming ``where`` when some of the names ``given`` are not
    ``known`` (with a "did you mean" for one near miss)."""
    unknown = [name for name in given if name not in known]
    if unknown:
        raise OptionError.unknown(where, unknown, known)


def checked_arguments(cls: T) -> T:
    """``cls`` with an ``__init__`` that raises :class:`OptionError` for arguments it
    cannot take (unknown keywords, missing or extra ones) before the original runs."""
    init = cls.__init__
    signature = inspect.signature(init)
    known = [name for name in signature.parameters if name != "self"]
    where = f"{cls.__name__}()"

    @functools.wraps(init)
    def __init__(self, /, *args: Any, **kwargs: Any) -> None:  # "self" may be a keyword
        unknown_names(where, kwargs, known)
        try:
            signature.bind(self, *args, **kwargs)
        except TypeError as exc:
            raise OptionError(
                None, None, f"called with arguments it takes ({exc})", where
            ) from None
        init(self, *args, **kwargs)

    cls.__init__ = __init__
    return cls
