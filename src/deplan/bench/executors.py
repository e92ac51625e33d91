"""Where the bench's jobs run.

An executor's ``run(fn, items, options)`` calls ``fn(item)`` for every item, somewhere,
and yields ``(index, result)`` as each one finishes: in completion order, not item order
(the runner puts the rows back in job order).  Closing the iterator early stops the work
that is left and frees the workers.

* ``local``: processes on this machine, ``options.jobs`` at a time (``jobs=1``: in this
  process, one after the other);
* ``dask``: a ``distributed`` cluster: the scheduler at ``options.scheduler``, or else a
  ``LocalCluster`` of ``options.jobs`` single-threaded worker processes, started for the
  run and shut down after it.  Workers import deplan themselves: every worker needs the
  same deplan version installed (it is checked before any job is sent) and the scenario
  files at the same paths.

A new executor is a function like :func:`run_local` and one entry in :data:`EXECUTORS`.
Nothing here imports numba, Pinocchio or ``distributed`` until a run starts.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from deplan.errors import DeplanError, shown
from deplan.registry import Entry, Registry

log = logging.getLogger(__name__)

#: seconds to wait for a dask scheduler to answer, and for it to have a worker
CONNECT_TIMEOUT_S = 5.0
#: what to install where ``distributed`` is missing
DASK_INSTALL = 'pip install "deplan[dask]"'


@dataclass(frozen=True)
class ExecutorOptions:
    """How many workers (``jobs``: processes here, or a local cluster's workers) and which
    dask scheduler to use (``scheduler``: an address such as ``tcp://host:8786``; None
    starts a local cluster).  ``connect_timeout_s`` bounds the wait for the scheduler."""

    jobs: int = 1
    scheduler: str | None = None
    connect_timeout_s: float = CONNECT_TIMEOUT_S

    def __post_init__(self) -> None:
        if isinstance(self.jobs, bool) or not isinstance(self.jobs, int) or self.jobs < 1:
            raise DeplanError(f"jobs {self.jobs!r}: expected a whole number >= 1")
        if not self.connect_timeout_s > 0:
            raise DeplanError(f"connect_timeout_s {self.connect_timeout_s!r}: expected > 0 s")


Run = Callable[[Callable[[Any], Any], Sequence[Any], ExecutorOptions], Iterator[tuple[int, Any]]]


@dataclass(frozen=True)
class Executor(Entry):
    """A named way to run the jobs (``target``: a :data:`Run`); ``takes_scheduler``:
    whether it connects to one."""

    takes_scheduler: bool = False


def run_local(fn, items: Sequence, options: ExecutorOptions) -> Iterator[tuple[int, Any]]:
    """``fn`` over ``items`` in this process (``jobs=1``) or in a pool of ``jobs`` processes."""
    if options.jobs <= 1 or len(items) <= 1:
        for i, item in enumerate(items):
            yield i, fn(item)
        return
    pool = ProcessPoolExecutor(max_workers=min(options.jobs, len(items)))
    try:
        futures = {pool.submit(fn, item): i for i, item in enumerate(items)}
        for future in as_completed(futures):
            yield futures[future], future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def run_dask(fn, items: Sequence, options: ExecutorOptions) -> Iterator[tuple[int, Any]]:
    """``fn`` over ``items`` on a dask cluster (see the module docstring)."""
    if not items:
        return
    distributed = _import_distributed()
    with _quiet_distributed(), _client(distributed, options, len(items)) as client:
        check_workers(client, local=options.scheduler is None)
        futures = client.map(fn, list(items), pure=False)
        index = {future.key: i for i, future in enumerate(futures)}
        for future in distributed.as_completed(futures):
            i = index[future.key]
            yield i, _result(distributed, future, items[i])


def _import_distributed():
    try:
        import distributed
    except ImportError as error:
        raise DeplanError(
            f"the dask executor needs the distributed package ({error}): {DASK_INSTALL}"
        ) from None
    return distributed


@contextlib.contextmanager
def _quiet_distributed():
    """Keep the scheduler's and nannies' INFO lines (they run in this process for a local
    cluster) out of the log, unless deplan logs at DEBUG level (``deplan -v``)."""
    logger = logging.getLogger("distributed")
    previous = logger.level
    if not log.isEnabledFor(logging.DEBUG):
        logger.setLevel(max(logging.ERROR, previous))
    try:
        yield
    finally:
        logger.setLevel(previous)


@contextlib.contextmanager
def _client(distributed, options: ExecutorOptions, count: int):
    """A client of the scheduler at ``options.scheduler`` (which must have a worker), or of
    a local cluster of ``min(jobs, count)`` workers that is shut down on exit."""
    if options.scheduler is None:
        workers = min(options.jobs, count)
        log.info("starting a local dask cluster of %d worker processes", workers)
        with (
            distributed.LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
            ) as cluster,
            distributed.Client(cluster) as client,
        ):
            yield client
        return
    address, timeout = options.scheduler, options.connect_timeout_s
    try:
        client = distributed.Client(address, timeout=timeout)
    except (ValueError, TypeError) as error:
        raise DeplanError(
            f"scheduler {address!r}: not a scheduler address ({_first_line(error)}); "
            "expected one like tcp://host:8786"
        ) from None
    except Exception as error:  # refused, unknown host, timed out: all one message
        raise DeplanError(
            f"scheduler {address!r}: no dask scheduler answered within {timeout:g} s "
            f"({_first_line(error)})"
        ) from None
    with client:
        try:
            client.wait_for_workers(1, timeout=timeout)
        except Exception:
            raise DeplanError(
                f"scheduler {address!r}: no worker joined within {timeout:g} s; start some "
                f"with `dask worker {address}` where deplan is installed"
            ) from None
        log.info("dask scheduler %s: %d workers", address, len(client.scheduler_info()["workers"]))
        yield client


def _first_line(error: BaseException) -> str:
    text = str(error).strip().splitlines()
    return f"{type(error).__name__}: {text[0]}" if text else type(error).__name__


def _result(distributed, future, item):
    """The future's result; a worker that died running it is a one-line error naming it."""
    killed = getattr(distributed, "KilledWorker", None)
    try:
        return future.result()
    except Exception as error:
        if killed is not None and isinstance(error, killed):
            raise DeplanError(
                f"job {shown(item)}: the dask workers running it died ({_first_line(error)})"
            ) from None
        raise


def worker_deplan() -> tuple[str, str]:
    """This process's deplan version and the folder it was imported from (run on workers)."""
    import deplan

    return deplan.__version__, str(Path(deplan.__file__).resolve().parent)


def check_workers(client, local: bool) -> None:
    """Refuse a cluster whose workers import another deplan version than this process
    (or, for a ``local`` cluster, deplan from another folder)."""
    here = worker_deplan()
    try:
        theirs = client.run(worker_deplan)
    except Exception as error:  # a worker that cannot import deplan at all
        raise DeplanError(
            f"the dask workers cannot run deplan ({_first_line(error)}); install deplan "
            f"{here[0]} on every worker ({DASK_INSTALL})"
        ) from None
    for worker, (version, folder) in sorted(theirs.items()):
        if version != here[0]:
            raise DeplanError(
                f"dask worker {worker} has deplan {version}, this is deplan {here[0]}: "
                f"install deplan {here[0]} on every worker"
            )
        if local and folder != here[1]:
            raise DeplanError(
                f"dask worker {worker} imports deplan from {folder}, this process from "
                f"{here[1]}: start the run where both import the same deplan"
            )


EXECUTORS = Registry(
    "executor",
    (
        Executor("local", run_local, "processes on this machine (--jobs; 1 runs in this process)"),
        Executor(
            "dask",
            run_dask,
            "a dask cluster: --scheduler ADDRESS, or a local one of --jobs workers",
            takes_scheduler=True,
        ),
    ),
)


def executor(name: str) -> Executor:
    """The executor called ``name``; an unknown name is a DeplanError listing them."""
    return EXECUTORS.entry(name)


def check_scheduler(chosen: Executor, scheduler: str | None) -> None:
    """Refuse a scheduler address for an executor that does not connect to one."""
    if scheduler is not None and not chosen.takes_scheduler:
        takes = ", ".join(e.name for e in EXECUTORS.values() if e.takes_scheduler)
        raise DeplanError(
            f"scheduler {scheduler!r}: the {chosen.name} executor takes no scheduler "
            f"(only: {takes})"
        )
