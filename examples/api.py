"""deplan's Python API in one script: plan the paper's scenario, save it, check it.

Run it from anywhere: ``python examples/api.py`` (docs/api.md describes every name).
"""

import sys
import tempfile
from pathlib import Path

import deplan

HERE = Path(__file__).resolve().parent


def main() -> int:
    try:
        scenario = deplan.Scenario.from_toml(HERE / "paper.toml")
        scenario = scenario.with_options(seed=1)  # a copy with other options, checked
        plan = deplan.plan(scenario)
        with tempfile.TemporaryDirectory() as folder:
            path = plan.to_json(Path(folder) / "plan.json")
            plan.to_csv(Path(folder) / "plan.csv")
            saved = deplan.read_plan(path)
            report = deplan.validate(saved)
    except deplan.DeplanError as exc:  # bad input: one line
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"status: {plan.status}, {plan.steps} steps, {plan.goal_error * 1000:.2f} mm from goal")
    if plan.metrics is not None:  # the energy the plan minimised first
        m = plan.metrics
        print(f"energy: {m.planned_energy:.1f} J {m.minimised} (minimised)")
        print(f"        {m.mechanical.energy:.1f} J mechanical")
    print(f"valid: {report.valid}" + "".join(f"\n  - {p}" for p in report.problems))
    return 0 if plan.reached and report.valid else 1


if __name__ == "__main__":
    raise SystemExit(main())
