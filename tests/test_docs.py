"""The docs stay true to the code: generated tables current, links alive, no tracker talk,
README short, module and function sizes within the house rules."""

from __future__ import annotations

import ast
import re
import subprocess
import sys

import pytest

from conftest import ROOT

DOCS = sorted((ROOT / "docs").glob("*.md"))


def test_the_options_tables_are_generated_from_the_schema():
    script = ROOT / "scripts" / "make_options_doc.py"
    done = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_the_readme_is_short_enough_for_a_newcomer():
    assert len((ROOT / "README.md").read_bytes()) <= 8192


@pytest.mark.parametrize("page", [ROOT / "README.md", *DOCS], ids=lambda p: p.name)
def test_relative_links_point_at_files_that_exist(page):
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text()):
        if "://" in target or target.startswith("mailto:"):
            continue
        assert (page.parent / target).exists(), f"{page.name} links to missing {target}"


@pytest.mark.parametrize("page", [ROOT / "README.md", *DOCS], ids=lambda p: p.name)
def test_no_tracker_language(page):
    text = page.read_text().lower()
    for phrase in ("issue ", "this stop", "this session", "targets of the"):
        assert phrase not in text, f"{page.name} says {phrase!r}"


def _python_files():
    return sorted((ROOT / "src" / "deplan").rglob("*.py"))


def test_no_module_over_400_lines():
    sizes = {str(p.relative_to(ROOT)): len(p.read_text().splitlines()) for p in _python_files()}
    assert not {name: n for name, n in sizes.items() if n > 400}


def test_no_function_over_80_lines():
    long = []
    for path in _python_files():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > 80:
                    long.append(f"{path.relative_to(ROOT)}:{node.name} ({length})")
    assert not long
