"""What the viewer tests share: the paper plan as a file, and the repository's folders.

The fixtures are imported by the ``test_viewer_*`` modules (pytest finds them by their
``name``, so the imported names do not shadow the tests' arguments).
"""

from __future__ import annotations

from pathlib import Path

import pytest

import deplan
from deplan.io.plan_file import write_plan_json

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="module", name="plan_path")
def plan_path_fixture(paper_greedy_plan, tmp_path_factory) -> Path:
    """The paper scenario's greedy plan as a file (it skims an obstacle inside the margin,
    which the warning-colour tests need)."""
    return write_plan_json(paper_greedy_plan, tmp_path_factory.mktemp("viewer") / "paper.json")


@pytest.fixture(scope="module", name="plan_file")
def plan_file_fixture(plan_path):
    """The plan of ``plan_path``, read back."""
    return deplan.read_plan(plan_path)
