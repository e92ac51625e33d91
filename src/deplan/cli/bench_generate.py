"""``deplan bench generate OUT``: seeded scenario suites, and the flags only some families
take (``--obstacles``, ``--max-speed`` and ``--radius`` for random-obstacles and
interceptor; ``--mbm-archive`` and its kin for mbm), each refused without its family."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.console import Console

from deplan.cli.common import EXIT_OK, check_output_dir
from deplan.errors import DeplanError


def names(text: str) -> list[str]:
    """The comma-separated names of ``text``, stripped, empty ones left out."""
    return [t.strip() for t in text.split(",") if t.strip()]


def obstacle_counts(text: str) -> list[int]:
    """``--obstacles "1,2,5"``: distinct counts >= 1."""
    try:
        values = [int(x) for x in names(text)]
    except ValueError:
        values = []
    if not values or min(values) < 1:
        raise DeplanError(
            f"--obstacles {text!r}: expected a comma-separated list of obstacle counts >= 1, "
            f"e.g. 1,2,5,10,20,50"
        )
    twice = sorted({n for n in values if values.count(n) > 1})
    if twice:
        raise DeplanError(f"--obstacles {text!r}: {twice[0]} is given twice")
    return values


def _obstacle_flags(
    args: argparse.Namespace, families: list[str]
) -> tuple[list[int] | None, float | None, float | None]:
    """``--obstacles``, ``--max-speed`` and ``--radius`` (None when not given), refused
    without a family that uses them (random-obstacles, interceptor)."""
    from deplan.bench.random_obstacles import RADIUS_RANGE
    from deplan.bench.suites import obstacle_families

    takers = obstacle_families()
    flags = (("--obstacles", args.obstacles), ("--max-speed", args.max_speed))
    for flag, value in (*flags, ("--radius", args.radius)):
        if value is not None and not set(takers) & set(families):
            raise DeplanError(
                f"{flag} {value}: only the {' and '.join(takers)} families use it; "
                f"--families is {','.join(families)}"
            )
    speed, radius = args.max_speed, args.radius
    if speed is not None and not (0.0 < speed <= 100.0):
        raise DeplanError(f"--max-speed {speed}: expected a speed > 0 and <= 100 (m/s)")
    low, high = RADIUS_RANGE
    if radius is not None and not (low <= radius <= high):
        raise DeplanError(f"--radius {radius}: expected a radius >= {low:g} and <= {high:g} (m)")
    counts = None if args.obstacles is None else obstacle_counts(args.obstacles)
    return counts, speed, radius


MBM = "mbm"


def _mbm_flags(args: argparse.Namespace, families: list[str]):
    """The mbm family's options (None without it); its flags refused without it."""
    from deplan.bench.mbm import MbmOptions

    flags = (
        ("--mbm-archive", args.mbm_archive),
        ("--mbm-margin", args.mbm_margin),
        ("--mbm-time-limit", args.mbm_time_limit),
    )
    if MBM not in families:
        for flag, value in flags:
            if value is not None:
                raise DeplanError(
                    f"{flag} {value}: only the mbm family uses it; --families is "
                    f"{','.join(families)}"
                )
        return None
    if args.mbm_archive is None:
        raise DeplanError(
            "--families mbm needs --mbm-archive PATH (a MotionBenchMaker problems.tar.bz2)"
        )
    margin = MbmOptions.margin if args.mbm_margin is None else args.mbm_margin
    if not (1e-4 <= margin <= 10.0):
        raise DeplanError(f"--mbm-margin {margin}: expected a margin >= 0.0001 and <= 10 (m)")
    limit = args.mbm_time_limit
    if limit is not None and not (0.0 < limit <= 1e6):
        raise DeplanError(f"--mbm-time-limit {limit}: expected a time > 0 and <= 1e6 (s)")
    return MbmOptions(margin=margin, time_limit=limit)


def _generate_mbm(args: argparse.Namespace, options, console: Console) -> list[Path]:
    """Convert the archive's problems; print the refusals and where they are written."""
    from deplan.bench import mbm

    paths, refusals = mbm.generate(args.out, names(args.robots), args.mbm_archive, options)
    for refusal in refusals:
        console.print(f"refused {refusal}", markup=False, soft_wrap=True)
    console.print(mbm.summary(paths, refusals), markup=False)
    console.print(f"wrote the refusals to {args.out / mbm.REFUSALS_FILE}", markup=False)
    return paths


def add_generate(sub) -> None:
    """``deplan bench generate``'s arguments."""
    g = sub.add_parser("generate", help="write seeded scenario files")
    g.add_argument("out", type=Path, help="folder for the scenario files")
    g.add_argument("--robots", default="arm3dof", help="comma-separated, e.g. arm3dof,ur5,panda")
    g.add_argument(
        "--families",
        help="comma-separated, e.g. static,paper,fast,crowded (default: every family)",
    )
    g.add_argument("--count", type=int, default=10, help="scenarios per robot and family")
    g.add_argument("--seed", type=int, default=0)
    g.add_argument(
        "--obstacles",
        help="random-obstacles and interceptor only: comma-separated obstacle counts, one "
        "set of scenarios each (default: 1,2,5,10,20,50; interceptor 1,2,5,10)",
    )
    g.add_argument(
        "--max-speed",
        type=float,
        help="random-obstacles and interceptor only: fastest obstacle speed in m/s, every "
        "interceptor's speed (default: 0.5)",
    )
    g.add_argument(
        "--radius",
        type=float,
        metavar="METRES",
        help="random-obstacles and interceptor only: obstacle radius in m, 0.001 to 0.5 "
        "(default: RPMPLv2's 1 cm cube scaled to the arm, 1.07 cm on arm3dof)",
    )
    g.add_argument(
        "--mbm-archive",
        type=Path,
        metavar="PATH",
        help="mbm only: a MotionBenchMaker problems.tar.bz2 (VAMP's resources/<arm>/); "
        "every problem is converted, --count does not apply",
    )
    g.add_argument(
        "--mbm-margin",
        type=float,
        metavar="METRES",
        help="mbm only: the scenarios' [planner.cost] safety_margin in m (default: 0.002)",
    )
    g.add_argument(
        "--mbm-time-limit",
        type=float,
        metavar="SECONDS",
        help="mbm only: the scenarios' [planner] time_limit in s (default: deplan's, 120)",
    )


def generate(args: argparse.Namespace, console: Console) -> int:
    """``deplan bench generate``: the drawn families' files, then mbm's conversions."""
    from deplan.bench import suites

    check_output_dir("out", args.out)
    families = list(suites.DEFAULT_FAMILIES) if args.families is None else names(args.families)
    counts, max_speed, radius = _obstacle_flags(args, families)
    mbm_options = _mbm_flags(args, families)
    drawn = [f for f in families if f != MBM]
    paths = []
    if drawn:
        paths += suites.generate(
            args.out,
            names(args.robots),
            drawn,
            args.count,
            args.seed,
            obstacle_counts=counts,
            max_speed=max_speed,
            radius=radius,
        )
    if mbm_options is not None:
        paths += _generate_mbm(args, mbm_options, console)
    console.print(f"wrote {len(paths)} scenarios to {args.out}")
    return EXIT_OK
