"""Where the bench's jobs run (local processes, a dask cluster) and resuming a run."""

from __future__ import annotations

import argparse
import json
import socket
import sys

import pytest
from rich.console import Console

import deplan
from deplan.bench import executors, jobs, runner
from deplan.cli import bench as bench_command
from deplan.errors import DeplanError

PLANNERS, SEEDS, MAX_STEPS = "straight,greedy", "3", "3"  # 1 scenario x 2 x 3 = 6 jobs


def run_command(*argv: str) -> int:
    parser = argparse.ArgumentParser()
    bench_command.add_arguments(parser)
    return bench_command.run(parser.parse_args(list(argv)), Console(width=250))


def bench_run(suite, out, *extra: str) -> int:
    return run_command(
        "run", str(suite), "--planners", PLANNERS, "--seeds", SEEDS, "--max-steps", MAX_STEPS,
        "--out", str(out), *extra,
    )  # fmt: skip


def comparable(rows: list[dict]) -> list[dict]:
    return [runner.without_timing(r) for r in rows]


def test_executor_options_and_registry():
    assert list(executors.EXECUTORS) == ["local", "dask"]
    assert executors.EXECUTORS["dask"].takes_scheduler
    with pytest.raises(DeplanError, match="jobs 0: expected a whole number >= 1"):
        executors.ExecutorOptions(jobs=0)
    with pytest.raises(DeplanError, match="the local executor takes no scheduler"):
        executors.check_scheduler(executors.executor("local"), "tcp://h:1")
    parser = argparse.ArgumentParser()
    bench_command.add_arguments(parser)
    run_parser = parser._subparsers._group_actions[0].choices["run"]
    flag = next(a for a in run_parser._actions if a.dest == "executor")
    assert all(name in flag.help for name in executors.EXECUTORS)  # the help names them all
    # processes here (before any dask cluster has started threads in this process):
    # each result with its index, in completion order
    done = sorted(executors.run_local(abs, [-3, 1, -2], executors.ExecutorOptions(jobs=2)))
    assert done == [(0, 3), (1, 1), (2, 2)]


@pytest.fixture(scope="module")
def suite(tmp_path_factory):
    folder = tmp_path_factory.mktemp("exec") / "suite"
    assert run_command("generate", str(folder), "--families", "paper", "--count", "1") == 0
    return folder


@pytest.fixture(scope="module")
def local_rows(suite, tmp_path_factory):
    """The whole suite, run in this process: the rows every other run must match."""
    out = tmp_path_factory.mktemp("local") / "rows.jsonl"
    assert bench_run(suite, out, "--jobs", "1") == 0
    assert not out.with_suffix(".jsonl.partial").exists()
    return runner.read_rows(out)


@pytest.fixture(scope="module")
def cluster():
    """A 2-worker dask cluster standing in for one started with `dask scheduler`."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as running:
        yield running.scheduler_address


def test_the_rows_are_in_job_order_and_carry_their_job(local_rows, suite):
    assert len(local_rows) == 6
    assert [(r["planner"], r["seed"]) for r in local_rows] == [
        (p, s) for p in ("straight", "greedy") for s in (0, 1, 2)
    ]
    digest = jobs.scenario_digest(next(suite.glob("*.toml")))
    for row in local_rows:
        assert row["scenario_sha256"] == digest and row["max_steps_override"] == 3
        assert set(runner.TIMING_FIELDS) <= set(row)


@pytest.mark.slow
def test_a_local_dask_cluster_streams_the_rows_and_returns_them_in_job_order(suite, local_rows):
    pytest.importorskip("distributed")
    streamed: list[dict] = []
    rows = runner.run_suite(
        [suite], PLANNERS.split(","), [0, 1, 2], 2, on_row=streamed.append, max_steps=3,
        executor="dask",
    )  # fmt: skip
    assert comparable(rows) == comparable(local_rows)
    key = jobs.row_key
    assert sorted(map(key, streamed)) == sorted(map(key, rows))  # each row once, as it came


def test_an_interrupted_local_run_resumes_where_it_stopped(
    suite, local_rows, tmp_path, monkeypatch
):
    out = tmp_path / "rows.jsonl"
    partial = tmp_path / "rows.jsonl.partial"
    partial.write_text("left over from another run\n")
    real, calls = runner.run_one, []

    def interrupted(job):
        if len(calls) == 2:
            raise RuntimeError("stopped")
        calls.append(job)
        return real(job)

    monkeypatch.setattr(runner, "run_one", interrupted)
    with pytest.raises(RuntimeError, match="stopped"):
        bench_run(suite, out, "--jobs", "1")
    kept = jobs.read_partial(partial)  # without --resume the old partial file was replaced
    assert comparable(kept) == comparable(local_rows[:2])
    with partial.open("a") as handle:
        handle.write('{"scenario": "cut sh')  # a row cut short by the interruption
    calls.clear()
    monkeypatch.setattr(runner, "run_one", lambda job: calls.append(job) or real(job))
    assert bench_run(suite, out, "--jobs", "1", "--resume") == 0
    assert [(c.planner, c.seed) for c in calls] == [("straight", 2), ("greedy", 0), ("greedy", 1),
                                             ("greedy", 2)]  # fmt: skip
    assert comparable(runner.read_rows(out)) == comparable(local_rows)
    assert not partial.exists()


def test_a_run_on_a_running_scheduler_resumes_from_a_partial_file(
    suite, local_rows, cluster, tmp_path
):
    out = tmp_path / "rows.jsonl"
    marked = [{**r, "planning_time_s": -1.0} for r in (local_rows[4], local_rows[1])]
    (tmp_path / "rows.jsonl.partial").write_text("".join(json.dumps(r) + "\n" for r in marked))
    assert bench_run(suite, out, "--executor", "dask", "--scheduler", cluster, "--resume") == 0
    rows = runner.read_rows(out)
    assert comparable(rows) == comparable(local_rows)
    kept = [i for i, r in enumerate(rows) if r["planning_time_s"] == -1.0]
    assert kept == [1, 4]  # those two jobs were not run again


def _write_partial(path, rows):
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))


@pytest.mark.parametrize(
    "change, message",
    [
        ({"seed": 7}, "row 1: arm3dof-paper-000.toml straight seed 7 is not a job of this suite"),
        ({"planner": "path"}, "row 1: arm3dof-paper-000.toml path seed 0 is not a job"),
        ({"scenario_sha256": "0" * 16}, "made from a different arm3dof-paper-000.toml"),
        ({"max_steps_override": 9}, "ran with --max-steps 9, this run has 3"),
    ],
)
def test_a_partial_row_that_is_not_a_job_of_the_suite_is_refused(
    suite, local_rows, tmp_path, change, message
):
    out = tmp_path / "rows.jsonl"
    _write_partial(tmp_path / "rows.jsonl.partial", [{**local_rows[0], **change}])
    with pytest.raises(DeplanError, match=message):
        bench_run(suite, out, "--jobs", "1", "--resume")
    assert not out.exists()


def test_partial_files_that_are_not_rows(tmp_path, local_rows):
    path = tmp_path / "p.partial"
    path.write_text('{"a": 1}\nnot json\n{"b": 2}\n')
    with pytest.raises(DeplanError, match=r"p.partial:2: not a JSON row"):
        jobs.read_partial(path)
    path.write_text("[1, 2]\n")
    with pytest.raises(DeplanError, match=r"p.partial:1: a JSON list; expected a row"):
        jobs.read_partial(path)
    work = [jobs.Job("/s/x.toml", "straight", 0)]
    with pytest.raises(DeplanError, match="partial row 2: a second row of x.toml straight seed 0"):
        jobs.match_done(work, [""], [{"scenario": "x.toml", "planner": "straight", "seed": 0}] * 2)
    with pytest.raises(DeplanError, match="two scenario files named x.toml"):
        jobs.match_done(work * 2, ["", ""], local_rows[:1])


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--executor", "foo"], "unknown executor 'foo'; expected one of: local, dask"),
        (["--scheduler", "tcp://h:8786"], "--scheduler tcp://h:8786: only with --executor dask"),
        (["--executor", "local", "--scheduler", "tcp://h:1"], "only with --executor dask"),
        (["--jobs", "0"], "--jobs 0: expected a number of workers >= 1"),
    ],
)
def test_bad_executor_flags(suite, tmp_path, flags, message):
    partial = tmp_path / "rows.jsonl.partial"
    partial.write_text("kept\n")
    with pytest.raises(DeplanError, match=message):
        bench_run(suite, tmp_path / "rows.jsonl", *flags)
    assert partial.read_text() == "kept\n"  # a typo does not cost the interrupted run


def test_dask_missing_says_what_to_install(suite, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    with pytest.raises(DeplanError, match=r'pip install "deplan\[dask\]"'):
        runner.run_suite([suite], ["straight"], [0], executor="dask")


def test_an_unreachable_scheduler_is_a_one_line_error():
    pytest.importorskip("distributed")
    with socket.socket() as probe:  # a port nothing listens on
        probe.bind(("127.0.0.1", 0))
        address = f"tcp://127.0.0.1:{probe.getsockname()[1]}"
    options = executors.ExecutorOptions(scheduler=address, connect_timeout_s=1.0)
    with pytest.raises(DeplanError, match="no dask scheduler answered within 1 s") as info:
        list(executors.run_dask(str, [1], options))
    assert address in str(info.value) and "\n" not in str(info.value)


class FakeClient:
    def __init__(self, answer):
        self.answer = answer

    def run(self, fn):
        if isinstance(self.answer, Exception):
            raise self.answer
        return self.answer


def test_workers_must_import_the_same_deplan():
    version, folder = executors.worker_deplan()
    assert version == deplan.__version__
    executors.check_workers(FakeClient({"tcp://w:1": (version, "/elsewhere")}), local=False)
    with pytest.raises(DeplanError, match="tcp://w:1 has deplan 0.0.1, this is deplan"):
        executors.check_workers(FakeClient({"tcp://w:1": ("0.0.1", folder)}), local=False)
    with pytest.raises(DeplanError, match="imports deplan from /elsewhere"):
        executors.check_workers(FakeClient({"tcp://w:1": (version, "/elsewhere")}), local=True)
    missing = ModuleNotFoundError("No module named 'deplan'")
    with pytest.raises(DeplanError, match="cannot run deplan .*install deplan"):
        executors.check_workers(FakeClient(missing), local=False)
