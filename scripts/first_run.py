"""What the first run of deplan costs: the CLI timed in subprocesses with a fresh numba cache.

    python scripts/first_run.py                 # the quick start's plan, cold then warm
    python scripts/first_run.py --ur5           # and the first UR5 plan
    python scripts/first_run.py --warmup        # cold `deplan warmup`, then the plans warm

numba keeps compiled kernels under ``deplan/*/__pycache__`` or, when the environment
variable is set, ``NUMBA_CACHE_DIR``: each measurement here points ``NUMBA_CACHE_DIR`` at
a new temporary folder (a fresh machine), runs the command there (cold: everything
compiles), then again with the same folder (warm: the cache is loaded; the script checks
that nothing was compiled then, with ``NUMBA_DEBUG_CACHE``).  It prints wall time and the
child's CPU time (user + system, s), which on a loaded machine says more than the wall.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def timed(command: list[str], cache: Path, cwd: Path) -> tuple[float, float, int, int]:
    """Run ``command`` with ``NUMBA_CACHE_DIR=cache``: (wall s, CPU s, functions compiled
    into the cache, functions loaded from it)."""
    env = os.environ | {
        "NUMBA_CACHE_DIR": str(cache),
        "NUMBA_DEBUG_CACHE": "1",
        "PYTHONPATH": str(ROOT / "src"),
    }
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    began = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - began
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if done.returncode not in (0, 1):
        sys.exit(f"{' '.join(command)} exited {done.returncode}: {done.stderr[-2000:]}")
    saved = done.stdout.count("data saved") + done.stderr.count("data saved")
    loaded = done.stdout.count("data loaded") + done.stderr.count("data loaded")
    return wall, cpu, saved, loaded


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ur5", action="store_true", help="time the first UR5 plan too")
    parser.add_argument("--warmup", action="store_true", help="`deplan warmup` first")
    args = parser.parse_args()
    cli = [sys.executable, "-m", "deplan.cli"]
    plans = [("paper", ["plan", str(ROOT / "examples/paper.toml"), "--out", "plan.json"])]
    if args.ur5:
        plans.append(("ur5", ["plan", str(ROOT / "examples/ur5.toml"), "--out", "ur5.json"]))
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        rows = []
        if args.warmup:  # one warmup, then each plan, first and again
            cache = work / "cache"
            rows.append(("deplan warmup (cold)", *timed(cli + ["warmup", "-q"], cache, work)))
            for name, command in plans:
                rows.append(
                    (f"{name}: first plan after warmup", *timed(cli + command, cache, work))
                )
                rows.append((f"{name}: next plan (warm)", *timed(cli + command, cache, work)))
        for name, command in [] if args.warmup else plans:
            cache = work / f"cache-{name}"
            rows.append((f"{name}: first plan (cold)", *timed(cli + command, cache, work)))
            rows.append((f"{name}: next plan (warm)", *timed(cli + command, cache, work)))
    print(f"{'run':42s} {'wall s':>8s} {'CPU s':>8s} {'compiled':>9s} {'loaded':>7s}")
    for label, wall, cpu, saved, loaded in rows:
        print(f"{label:42s} {wall:8.1f} {cpu:8.1f} {saved:9d} {loaded:7d}")
    print(f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
