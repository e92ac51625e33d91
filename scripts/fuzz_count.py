"""Fuzz the options and tables end to end and count what is not a one-line DeplanError.

    python scripts/fuzz_count.py CASES OUT.json [SEED]

Runs ``tests/test_fuzz.py``'s options-and-tables case (1-4 planner options set to any
value through the scenario dict or ``with_options``, up to 2 table mutations, then
``deplan.plan`` with greedy and ``max_steps = 2`` or the path method on a tiny budget)
``CASES`` times, derandomized or from hypothesis seed ``SEED``.  Unlike the test it does
not stop at the first traceback: every exception that is not a :class:`DeplanError` with
a one-line message is counted, grouped by type and place, and written to ``OUT.json``
(every 500 cases and at the end).
"""

from __future__ import annotations

import collections
import json
import os
import sys
import time
import traceback
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import test_fuzz  # noqa: E402


def main() -> None:
    cases, out = int(sys.argv[1]), Path(sys.argv[2])
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else None
    found: dict = collections.OrderedDict()
    count, began = [0], time.time()
    check = test_fuzz.check_plan

    def dump() -> None:
        distinct = [dict(key=list(k), **v) for k, v in found.items()]
        tracebacks = sum(v["n"] for v in found.values())
        report = dict(cases=count[0], seconds=round(time.time() - began), tracebacks=tracebacks)
        out.write_text(json.dumps({**report, "distinct": distinct}, indent=1))

    def counted(data, api=None):
        count[0] += 1
        try:
            return check(data, api)
        except Exception as exc:  # noqa: BLE001 - counting is the point
            frames = traceback.extract_tb(exc.__traceback__)
            last = ([f for f in frames if "deplan" in f.filename] or frames)[-1]
            key = (type(exc).__name__, last.filename.split("src/")[-1], last.lineno)
            entry = found.setdefault(key, {"error": f"{type(exc).__name__}: {exc}"[:300], "n": 0})
            entry["n"] += 1
            entry.setdefault("planner", repr(data.get("planner"))[:1500])
            entry.setdefault("api", repr(api)[:1500])
        finally:
            if count[0] % 500 == 0:
                dump()

    test_fuzz.check_plan = counted
    inner = test_fuzz.test_fuzzed_options_and_tables_plan_or_give_one_line_errors
    run = settings(
        max_examples=cases,
        derandomize=seed is None,
        deadline=None,
        database=None,
        suppress_health_check=list(HealthCheck),
    )(given(st.data())(inner.hypothesis.inner_test))
    if seed is not None:
        run = hypothesis_seed(seed)(run)
    os.environ.setdefault("PYTHONHASHSEED", "0")
    run()
    dump()
    print(out.read_text()[:2000])


if __name__ == "__main__":
    main()
