"""Smaller input and output rules (issue 21 item 18): what a command refuses, and what its errors may quote."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main

ROOT = Path(__file__).resolve().parents[1]


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture
def house(tmp_path):
    """The shipped layout: specs/ and maps/ side by side."""
    shutil.copytree(ROOT / "specs", tmp_path / "specs")
    shutil.copytree(ROOT / "maps", tmp_path / "maps")
    return tmp_path


def test_a_broken_map_beside_the_specs_folder_is_quoted_with_its_message(house):
    plan = house / "maps" / "house.yaml"
    plan.write_text(plan.read_text(encoding="utf-8").replace("box: [0, 4, 4, 8]", "box: [0, 4, 4]"), encoding="utf-8")
    result = run("check", "syntax", house / "specs" / "beer.spec")
    assert result.exit_code == 2 and "is outside" not in result.output
    assert "house.yaml:23:22: error: the box of region 'bedroom' must be" in result.output
    assert "{box: [0, 4, 4]}" in result.output  # the line, with its caret
    result = run("check", "syntax", house / "specs" / "beer.spec", "--json")
    (diagnostic,) = json.loads(result.output)["diagnostics"]
    assert diagnostic["message"].startswith("the box of region 'bedroom' must be")
    assert diagnostic["span"]["file"].endswith("house.yaml") and diagnostic["span"]["line"] == 23
