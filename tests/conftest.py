"""Shared fixtures: the paper's arm, scenario writers, URDF variants."""

from __future__ import annotations

import os
import re
import textwrap
from pathlib import Path

import numpy as np
import pytest

import deplan
from deplan.robot import load_robot

ROOT = Path(__file__).resolve().parents[1]
ARM_URDF = ROOT / "urdf" / "arm3dof.urdf"
EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="session", autouse=True)
def capsule_cache_dir(tmp_path_factory):
    """Keep the tests' fitted-capsule cache out of the user's home."""
    folder = tmp_path_factory.mktemp("deplan-cache")
    previous = os.environ.get("DEPLAN_CACHE_DIR")
    os.environ["DEPLAN_CACHE_DIR"] = str(folder)
    yield folder
    if previous is None:
        os.environ.pop("DEPLAN_CACHE_DIR", None)
    else:
        os.environ["DEPLAN_CACHE_DIR"] = previous


@pytest.fixture(scope="session")
def arm():
    return load_robot(ARM_URDF, "ee")


@pytest.fixture(scope="session")
def paper_scenario():
    return deplan.load_scenario(EXAMPLES / "paper.toml")


@pytest.fixture(scope="session")
def paper_plan(paper_scenario):
    """The paper's scenario planned with the default method."""
    return deplan.plan(paper_scenario)


@pytest.fixture(scope="session")
def paper_greedy_plan(paper_scenario):
    """The paper's scenario planned with the paper's greedy loop."""
    return deplan.plan(paper_scenario.with_options(method="greedy"))


BASE_SCENARIO = """
[robot]
urdf = "{urdf}"
ee_frame = "ee"

[start]
q_deg = [-60.0, 30.0, 60.0]

[goal]
position = [0.70, 0.40, 0.88]

[[obstacle]]
center = [0.05, 1.00, 0.95]
velocity = [0.0, -0.30, 0.0]
radius = 0.10

[planner]
backend = "analytic"
method = "greedy"  # quick plans for the input and output tests; test_methods.py has the rest
seed = 3
"""


#: the paper arm by file, its start and goal: the tables :func:`scenario_text` defaults to
PAPER_ARM = {"urdf": str(ARM_URDF), "ee_frame": "ee"}
PAPER_START = {"q_deg": [-60.0, 30.0, 60.0]}
PAPER_GOAL = {"position": [0.70, 0.40, 0.88]}


def scenario_text(
    robot: dict | None = None,
    start: dict | None = None,
    goal: dict | None = None,
    obstacles: list[dict] = (),
    planner: dict | None = None,
    **tables,
) -> str:
    """A scenario's TOML text from plain tables (as :meth:`deplan.Scenario.from_dict` reads
    them; sub-tables as nested dicts, ``[[obstacle]]`` tables as the list ``obstacles``).
    ``robot``, ``start`` and ``goal`` default to the paper arm's; there is no planner table
    unless given; ``tables`` adds others (``name``, ``world``, ``online``)."""
    from deplan.config.scenario_writer import doc_to_toml

    doc = {
        **{k: v for k, v in tables.items() if k in ("name", "description")},
        "robot": PAPER_ARM if robot is None else robot,
        "start": PAPER_START if start is None else start,
        "goal": PAPER_GOAL if goal is None else goal,
        **{k: v for k, v in tables.items() if k not in ("name", "description")},
        "obstacle": list(obstacles),
    }
    if planner is not None:
        doc["planner"] = planner
    return doc_to_toml(doc)


@pytest.fixture
def write_scenario(tmp_path):
    """Write a scenario file; ``text`` may use ``{urdf}`` for the paper arm's path."""

    def write(
        text: str = BASE_SCENARIO, name: str = "scenario.toml", urdf: Path = ARM_URDF
    ) -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text).replace("{urdf}", str(urdf)))
        return path

    return write


@pytest.fixture
def arm_variant(tmp_path):
    """Write a copy of arm3dof.urdf with regex substitutions applied; returns its path."""

    def make(*substitutions: tuple[str, str], name: str = "variant.urdf") -> Path:
        text = ARM_URDF.read_text()
        for pattern, replacement in substitutions:
            text, count = re.subn(pattern, replacement, text, count=1, flags=re.S)
            assert count == 1, f"pattern {pattern!r} not found"
        path = tmp_path / name
        path.write_text(text)
        return path

    return make


def assert_drawn_png(path: Path, smallest: int = 200) -> None:
    """``path`` is a PNG at least ``smallest`` pixels on each side with something drawn on
    it (more than a handful of colours: a figure, not a blank canvas)."""
    from PIL import Image

    with Image.open(path) as image:
        assert image.format == "PNG" and min(image.size) >= smallest, (image.format, image.size)
        colours = image.convert("RGB").getcolors(maxcolors=1 << 24)
    assert len(colours) > 8, f"{path.name}: {len(colours)} colours, nothing drawn"


def random_configurations(robot, n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(robot.lower, robot.upper, (n, robot.nq))


@pytest.fixture(scope="session")
def known_arms():
    """Known arms loaded once per session: {name: Robot}."""
    from deplan.robot.loading import load_known

    cache: dict = {}

    def get(name: str):
        if name not in cache:
            cache[name] = load_known(name)[1]
        return cache[name]

    return get
