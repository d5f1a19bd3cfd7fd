"""The floorplan commands: check map and map locate, with their exit codes and JSON."""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner

from semplan.cli import main

ROOT = Path(__file__).resolve().parent.parent
HOUSE = str(ROOT / "maps" / "house.yaml")


def run(*args: str):
    return CliRunner().invoke(main, list(args))


def test_check_map_accepts_the_house():
    result = run("check", "map", HOUSE)
    assert result.exit_code == 0, result.output
    assert "bedroom_door" in result.output and result.output.rstrip().endswith("ok")


def test_check_map_json_lists_derived_adjacency():
    result = run("check", "map", HOUSE, "--json")
    assert result.exit_code == 0
    data = json.loads(result.output)
    assert data["ok"] is True
    edges = {(e["a"], e["b"], e["door"]) for e in data["floorplan"]["adjacency"]}
    assert ("bedroom", "kitchen", "bedroom_door") in edges and len(edges) == 5
    fridge = next(r for r in data["floorplan"]["regions"] if r["name"] == "fridge")
    assert fridge["parent"] == "kitchen"


def test_check_map_reports_a_bad_map_compiler_style():
    bad = ROOT / "tests" / "maps" / "partial_overlap.yaml"
    result = run("check", "map", str(bad))
    assert result.exit_code == 2
    words = " ".join(result.output.split())  # the console may wrap long lines
    assert f"{bad}:5:16: error: region 'right' overlaps region 'left'" in words
    assert "Traceback" not in result.output


def test_check_map_json_error_carries_the_span():
    bad = ROOT / "tests" / "maps" / "negative_radius.yaml"
    data = json.loads(run("check", "map", str(bad), "--json").output)
    assert data["ok"] is False
    assert (data["diagnostics"][0]["span"]["line"], data["diagnostics"][0]["span"]["col"]) == (3, 11)


def test_map_locate():
    assert run("map", "locate", HOUSE, "8", "7").output.strip() == "fridge"
    outside = run("map", "locate", HOUSE, "--json", "-1", "3")
    assert outside.exit_code == 1
    assert json.loads(outside.output)["region"] is None
