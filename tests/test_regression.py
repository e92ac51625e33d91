"""Regression guard: fixed scenarios and seeds give the recorded waypoints, bit for bit.

The records (``tests/data/regression/plans.json``, and ``plans-openblas-<core>.json`` for
a process run with ``OPENBLAS_CORETYPE`` set: :func:`regression_cases.records_path`) were
made by ``scripts/record_regression.py`` before code was moved; any change in behaviour,
however small, shows here.  Re-record only for a deliberate change of behaviour, and say so in the
commit.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from regression_cases import CASES, plan_case, records_path

RECORDS = json.loads(records_path().read_text())


def test_every_case_is_recorded():
    assert set(RECORDS) == set(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_same_waypoints_bit_for_bit(name):
    plan = plan_case(name)
    recorded = RECORDS[name]
    assert plan.status == recorded["status"]
    q = np.array(recorded["q"])
    assert plan.q.shape == q.shape
    assert np.array_equal(plan.q, q), f"{name}: max |dq| = {np.abs(plan.q - q).max()}"
