"""A bench job's named fields: what its row is keyed by, the overrides it records and
applies, and the resume check that reads them back."""

from __future__ import annotations

import pickle

import pytest

from deplan.bench.jobs import Job, job_fields, job_key, job_scenario, match_done
from deplan.errors import DeplanError


def test_a_job_names_its_fields_and_survives_pickling():
    job = Job("/suite/a.toml", "greedy", 3, max_steps=40, duration=2.5)
    assert (job.scenario, job.planner, job.seed, job.max_steps, job.duration) == (
        "/suite/a.toml",
        "greedy",
        3,
        40,
        2.5,
    )
    assert Job("/suite/a.toml", "greedy", 3) == ("/suite/a.toml", "greedy", 3, None, None)
    assert pickle.loads(pickle.dumps(job)) == job  # what the workers get
    assert job_key(job) == ("a.toml", "greedy", 3)
    assert job_fields(job, "abc") == {
        "scenario_sha256": "abc",
        "max_steps_override": 40,
        "duration_override": 2.5,
    }


def test_a_job_scenario_has_its_seed_and_overrides(write_scenario):
    path = write_scenario()
    _, plain = job_scenario(Job(str(path), "greedy", 7))
    _, changed = job_scenario(Job(str(path), "greedy", 7, max_steps=50, duration=3.0))
    assert plain.options.seed == changed.options.seed == 7
    assert changed.options.max_steps == 50 != plain.options.max_steps
    assert changed.options.duration == 3.0 and changed.options.max_duration is None


def test_a_finished_row_is_checked_against_the_job_overrides():
    work = [Job("/s/a.toml", "greedy", 0, max_steps=10), Job("/s/a.toml", "greedy", 1)]
    row = {"scenario": "a.toml", "planner": "greedy", "seed": 0, "max_steps_override": 10}
    assert match_done(work, ["d", "d"], [row]) == {0: row}
    with pytest.raises(DeplanError, match="--max-steps 10, this run has none"):
        match_done(work, ["d", "d"], [{**row, "seed": 1}])
    with pytest.raises(DeplanError, match="--duration 2.0, this run has none"):
        match_done(work, ["d", "d"], [{**row, "duration_override": 2.0}])
