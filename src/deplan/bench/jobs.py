"""The bench's jobs and what names them, so an interrupted run can be resumed.

A job (:class:`Job`) is a scenario path, a planner, a seed and the ``max_steps`` and
``duration`` overrides (or None); its row names it by ``(scenario file name, planner,
seed)`` (the row's ``scenario``, ``planner`` and
``seed``), and carries the :data:`JOB_FIELDS` that tell whether a finished row still fits
the job: the scenario file's digest and the ``max_steps`` and ``duration`` overrides it
ran with.  A row
from a ``.partial`` file is taken for a job only when all of these agree.
"""

from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

from deplan.errors import DeplanError


class Job(NamedTuple):
    """One bench job: what ``runner.run_one`` takes (pickled to the workers)."""

    #: the scenario file (an absolute path: workers may start elsewhere)
    scenario: str
    #: the planner's name (a contender of ``deplan bench planners``)
    planner: str
    seed: int
    #: ``--max-steps``: the ``[planner] max_steps`` override, or None
    max_steps: int | None = None
    #: ``--duration``: the ``[planner] duration`` override (s), or None
    duration: float | None = None


#: what a row names its job by: (scenario file name, planner, seed)
Key = tuple[str, str, int]
#: the fields the runner adds to every row so that a resumed run can check it
JOB_FIELDS = ("scenario_sha256", "max_steps_override", "duration_override")
#: hexadecimal digits of the scenario file's SHA-256 a row keeps
DIGEST_DIGITS = 16


def job_scenario(job: Job):
    """``(path, scenario)`` of ``job``: its scenario file read, with the job's seed and its
    ``max_steps`` and ``duration`` overrides (``duration`` for every planner, so that all
    compare at the same duration); numba's compile chatter quietened in the worker."""
    from deplan.config.scenario import load_scenario

    seed, max_steps, duration = job.seed, job.max_steps, job.duration
    logging.getLogger("numba").setLevel(logging.WARNING)
    path = Path(job.scenario)
    scenario = load_scenario(path).with_options(seed=seed)
    if max_steps is not None:
        scenario = scenario.with_options(max_steps=max_steps)
    if duration is not None:
        scenario = scenario.with_options(duration=duration, max_duration=None)
    return path, scenario


def job_key(job: Job) -> Key:
    """The key a job's row carries: its scenario's file name, its planner and its seed."""
    return Path(job.scenario).name, job.planner, job.seed


def row_key(row: dict) -> Key:
    """The key of the job that made ``row`` (see :func:`job_key`)."""
    return row["scenario"], row["planner"], row["seed"]


def scenario_digest(path: str | Path) -> str:
    """The first :data:`DIGEST_DIGITS` hexadecimal digits of the file's SHA-256; empty for a
    file that cannot be read (its job then fails with the scenario reader's message)."""
    try:
        data = Path(path).read_bytes()
    except OSError:
        return ""
    return hashlib.sha256(data).hexdigest()[:DIGEST_DIGITS]


def job_fields(job: Job, digest: str) -> dict:
    """The :data:`JOB_FIELDS` of a row of ``job`` whose scenario file has ``digest``."""
    return {
        "scenario_sha256": digest,
        "max_steps_override": job.max_steps,
        "duration_override": job.duration,
    }


def read_partial(path: str | Path) -> list[dict]:
    """The rows of a ``.partial`` file.  A last line cut short (no line end, not JSON: the
    run was stopped while writing it) is left out; any other line that is not a JSON
    object is an error naming the file and the line."""
    path = Path(path)
    text = path.read_text()
    lines = text.splitlines()
    rows = []
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            if number == len(lines) and not text.endswith("\n"):
                break  # an interrupted write: that job runs again
            raise DeplanError(
                f"{path}:{number}: not a JSON row; expected one row per line"
            ) from None
        if not isinstance(row, dict):
            raise DeplanError(f"{path}:{number}: a JSON {type(row).__name__}; expected a row")
        rows.append(row)
    return rows


def _describe(key: Key) -> str:
    return f"{key[0]} {key[1]} seed {key[2]}"


def match_done(
    work: Sequence[Job], digests: Sequence[str], rows: Sequence[dict], source: str = "partial"
) -> dict[int, dict]:
    """The finished ``rows`` (of a ``.partial`` file, named ``source`` in messages) by the
    index of their job in ``work`` (``digests[i]`` is job i's scenario digest).

    Raises DeplanError for a row whose job is not in ``work``, a job with two rows, a row
    made from a different scenario file or ``max_steps`` override, and a suite whose jobs
    cannot be told apart by their keys (two scenario files with one name)."""
    if not rows:
        return {}
    index: dict[Key, int] = {}
    for i, job in enumerate(work):
        if index.setdefault(job_key(job), i) != i:
            raise DeplanError(
                f"resume: two scenario files named {job_key(job)[0]} in the suite; rows name "
                "their scenario by file name, so resuming needs distinct names"
            )
    done: dict[int, dict] = {}
    for number, row in enumerate(rows, 1):
        try:
            key = row_key(row)
        except KeyError as missing:
            raise DeplanError(f"{source} row {number}: no {missing} field") from None
        i = index.get(key)
        if i is None:
            raise DeplanError(
                f"{source} row {number}: {_describe(key)} is not a job of this suite "
                f"(scenarios, --planners and --seeds must be those of the interrupted run)"
            )
        if i in done:
            raise DeplanError(f"{source} row {number}: a second row of {_describe(key)}")
        _check_fits(row, work[i], digests[i], f"{source} row {number} ({_describe(key)})")
        done[i] = row
    return done


def _check_fits(row: dict, job: Job, digest: str, where: str) -> None:
    """Refuse a finished row made from another version of the job's scenario file or with
    another ``max_steps`` override (fields missing from the row are not checked)."""
    if row.get("scenario_sha256", digest) != digest:
        raise DeplanError(
            f"{where}: made from a different {Path(job.scenario).name} (sha256 "
            f"{row['scenario_sha256']}, the file now has {digest}); run without --resume"
        )
    if row.get("max_steps_override", job.max_steps) != job.max_steps:
        raise DeplanError(
            f"{where}: ran with --max-steps {row['max_steps_override']}, this run has "
            f"{job.max_steps if job.max_steps is not None else 'none'}"
        )
    if row.get("duration_override", job.duration) != job.duration:
        raise DeplanError(
            f"{where}: ran with --duration {row['duration_override']}, this run has "
            f"{job.duration if job.duration is not None else 'none'}"
        )


def family_of(scenario_name: str, path: Path) -> str:
    """A suite scenario's family: its name up to the last ``-`` (``paper-003`` -> ``paper``)."""
    name = scenario_name or path.stem
    return name.rsplit("-", 1)[0] if "-" in name else name
