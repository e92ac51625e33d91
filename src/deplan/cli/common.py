"""What the subcommands share: exit statuses, output-path checks, progress reporting, and
the names the options choose from, read without importing the planner.

Each subcommand of ``deplan`` is one module of :mod:`deplan.cli`, with ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args, console) -> exit status``; commands never
import each other (shared helpers live in :mod:`deplan.cli.live_view` and here).
Nothing here imports numba, Pinocchio, matplotlib or meshcat.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from deplan.errors import DeplanError

EXIT_OK, EXIT_NOT_REACHED, EXIT_BAD_INPUT = 0, 1, 2
#: seconds between two progress lines when the output is not a terminal
PROGRESS_INTERVAL_S = 5.0


def progress_bar(label: str, console, counted: bool = False):
    """A transient rich progress bar: ``label``, the bar, ``done/total`` when ``counted``,
    the task's description and the time elapsed."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    columns = [TextColumn(label), BarColumn()]
    if counted:
        columns.append(MofNCompleteColumn())
    columns += [TextColumn("{task.description}"), TimeElapsedColumn()]
    return Progress(*columns, console=console, transient=True)


class Progress:
    """Progress of a long command on stderr, so that stdout keeps its results: a rich bar
    when stderr is a terminal, else a :class:`ProgressLines` line every few seconds, nothing
    when ``quiet``.  A context manager; :meth:`update` takes the text and, when the work is
    counted (``total``), how much is done."""

    def __init__(self, label: str, quiet: bool = False, total: int | None = None) -> None:
        self.label, self.quiet, self.total = label, quiet, total
        self._bar = self._task = self._lines = None

    def __enter__(self) -> Progress:
        if self.quiet:
            return self
        from rich.console import Console

        err = Console(stderr=True)
        if err.is_terminal:
            self._bar = progress_bar(self.label, err, counted=self.total is not None)
            self._bar.__enter__()
            self._task = self._bar.add_task("", total=self.total)
        else:
            self._lines = ProgressLines(self.label)
        return self

    def update(self, text: str, done: int | None = None) -> None:
        if self._bar is not None:
            self._bar.update(self._task, description=text, completed=done)
        elif self._lines is not None:
            counted = f"{done}/{self.total} " if done is not None and self.total else ""
            self._lines.update(counted + text)

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)


class ProgressLines:
    """Short progress lines for a log or a pipe, at most one per ``interval_s`` (s; default
    :data:`PROGRESS_INTERVAL_S`).

    :meth:`update` is cheap to call often: it writes ``deplan: <label>: <text> (<n> s)``
    to ``stream`` (default stderr) only when ``interval_s`` has passed since the start or
    the last line.  ``clock`` (s, default ``time.monotonic``) is replaceable for tests.
    """

    def __init__(
        self,
        label: str,
        interval_s: float | None = None,
        stream: TextIO | None = None,
        clock: Callable[[], float] | None = None,
    ) -> None:
        self.label = label
        self.interval_s = PROGRESS_INTERVAL_S if interval_s is None else interval_s
        self.clock = clock or time.monotonic
        self.stream = stream if stream is not None else sys.stderr
        self.started = self.last = self.clock()
        self.lines = 0

    def update(self, text: str) -> bool:
        """Write a line about ``text`` if it is time to; whether one was written."""
        now = self.clock()
        if now - self.last < self.interval_s:
            return False
        self.last = now
        self.lines += 1
        self.stream.write(f"deplan: {self.label}: {text} ({now - self.started:.0f} s)\n")
        self.stream.flush()
        return True


def check_output_file(option: str, path: Path | None) -> None:
    """Refuse, before any work, an output file ``path`` (given as ``option``) that cannot be
    written: its folder missing, not a folder or not writable, or the path a folder.
    Raises DeplanError with ``--option PATH: ...`` (one line)."""
    if path is None:
        return
    folder = path.expanduser().absolute().parent
    if path.is_dir():
        raise DeplanError(f"{option} {path}: is a folder; expected a file to write")
    _check_writable_folder(option, path, folder)
    if path.exists() and not os.access(path, os.W_OK):
        raise DeplanError(f"{option} {path}: the file is not writable")


def check_output_dir(option: str, path: Path | None) -> None:
    """Refuse, before any work, an output folder ``path`` that cannot be made or written
    into: not a folder, not writable, or missing with its parent folder missing (the
    command makes the folder itself, not the folders above it)."""
    if path is None:
        return
    folder = path.expanduser().absolute()
    if folder.exists():
        if not folder.is_dir():
            raise DeplanError(f"{option} {path}: is a file; expected a folder")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise DeplanError(f"{option} {path}: folder {folder} is not writable")
        return
    _check_writable_folder(option, path, folder.parent)


def _check_writable_folder(option: str, path: Path, folder: Path) -> None:
    """Refuse ``folder`` (where ``path``, given to ``option``, is to be written) when it is
    missing, not a folder or not writable."""
    if not folder.exists():
        raise DeplanError(f"{option} {path}: folder {folder} does not exist")
    if not folder.is_dir():
        raise DeplanError(f"{option} {path}: {folder} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise DeplanError(f"{option} {path}: folder {folder} is not writable")


def backend_names() -> tuple[str, ...]:
    """The backends' names (:mod:`deplan.config.backends`, which imports no backend)."""
    from deplan.config.backends import BACKEND_NAMES

    return BACKEND_NAMES


def method_names() -> tuple[str, ...]:
    """The planning methods' names (:mod:`deplan.config.methods`, which imports no method)."""
    from deplan.config.methods import METHOD_NAMES

    return METHOD_NAMES
