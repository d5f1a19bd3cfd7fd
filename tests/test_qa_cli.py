"""Regressions found by using every command as a user would: JSON always parses, inputs are never overwritten."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main

ROOT = Path(__file__).resolve().parents[1]
HOUSE = str(ROOT / "maps" / "house.yaml")


def run(*args: str):
    return CliRunner().invoke(main, list(args))


def _write(path: Path, text: str) -> str:
    path.write_text(text, encoding="utf-8")
    return str(path)


@pytest.mark.parametrize(
    "args",
    [
        ("map", "locate", HOUSE, "abc", "1", "--json"),  # not a number
        ("compile", "x.spec", "--to", "xml", "--json"),  # not a choice
        ("path", HOUSE, "--json"),  # a required option missing
        ("no-such-command", "--json"),
    ],
)
def test_usage_errors_are_json_when_json_is_asked_for(args):
    result = run(*args)
    assert result.exit_code == 2
    document = json.loads(result.stdout)
    assert document["ok"] is False
    assert document["diagnostics"][0]["severity"] == "error" and document["diagnostics"][0]["message"]


def test_usage_errors_stay_plain_text_without_json():
    result = run("map", "locate", HOUSE, "abc", "1")
    assert result.exit_code == 2
    assert "is not a number" in result.output and not result.output.lstrip().startswith("{")


@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "1e400"])
def test_map_locate_rejects_coordinates_that_are_not_finite(value):
    result = run("map", "locate", HOUSE, value, "1", "--json")
    assert result.exit_code == 2
    document = json.loads(result.stdout)  # strict JSON: no NaN or Infinity
    assert "finite" in document["diagnostics"][0]["message"]


@pytest.mark.parametrize("point", ["nan,1", "1,inf", "1e400,5"])
def test_path_rejects_points_that_are_not_finite(point):
    result = run("path", HOUSE, "--from", point, "--to", "fridge", "--samples", "50", "--json")
    assert result.exit_code == 2
    assert "finite" in json.loads(result.stdout)["diagnostics"][0]["message"]


@pytest.mark.parametrize(
    ("point", "reason"),
    [("-50,1", "outside every region"), ("0.5,6", "would overlap furniture 'bed'")],  # (0.5, 6) is on the bed
)
def test_path_says_why_an_end_point_has_no_path(point, reason):
    result = run("path", HOUSE, "--from", point, "--to", "fridge", "--samples", "50")
    assert result.exit_code == 1
    assert reason in " ".join(result.output.split())
    document = json.loads(run("path", HOUSE, "--from", point, "--to", "fridge", "--samples", "50", "--json").stdout)
    assert document["found"] is False and reason in document["reason"]


def test_compile_never_writes_over_an_included_file_or_the_map(tmp_path):
    rules = _write(tmp_path / "rules.spec", "sensor s\naction wave\nif s then wave\n")
    task = _write(tmp_path / "task.spec", 'include "rules.spec"\ninfinitely often wave\n')
    before = Path(rules).read_text()
    for target in (rules, task):
        result = run("compile", task, "-o", target, "--json")
        assert result.exit_code == 2
        assert "input files" in json.loads(result.stdout)["diagnostics"][0]["message"]
    assert Path(rules).read_text() == before

    map_copy = tmp_path / "house.yaml"
    map_copy.write_text(Path(HOUSE).read_text())
    mapped = _write(tmp_path / "mapped.spec", 'map "house.yaml"\nvisit kitchen\n')
    result = run("compile", mapped, "-o", str(map_copy))
    assert result.exit_code == 2 and map_copy.read_text() == Path(HOUSE).read_text()


def test_map_locate_prints_the_point_as_given_not_rounded_onto_the_map():
    result = run("map", "locate", HOUSE, "12.0000001", "8")
    assert result.exit_code == 1 and "(12.0000001, 8) is outside every region" in result.output
