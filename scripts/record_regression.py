"""Record the regression guard: the waypoints of fixed plans, to compare bit for bit.

Run before a refactoring that must not change behaviour::

    python scripts/record_regression.py   # writes tests/data/regression/plans*.json

``tests/test_regression.py`` re-plans every case and asserts the same ``q`` to the bit.
The cases are the examples and a few generated scenarios, under the greedy, path and
rescue methods, with budgets cut down so the whole guard runs in about a minute.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from regression_cases import CASES, plan_case, records_path  # noqa: E402


def main() -> None:
    out = records_path()
    records = {}
    for name in CASES:
        plan = plan_case(name)
        records[name] = {"status": plan.status, "q": plan.q.tolist()}
        print(f"{name:28s} {plan.status:12s} {len(plan.q) - 1:4d} steps", flush=True)
    out.write_text(json.dumps(records, indent=0) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
