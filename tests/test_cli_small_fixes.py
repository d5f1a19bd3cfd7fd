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


TINY = "sensor s\naction beep\nif s then beep\n"


@pytest.mark.parametrize("text", ["", "# only a comment\n\n", "sensor s\naction beep\n"])
def test_a_spec_without_rules_is_an_error_nothing_to_do(tmp_path, text):
    spec = tmp_path / "empty.spec"
    spec.write_text(text, encoding="utf-8")
    for command in (["check", "syntax"], ["check", "realizability"], ["synth"], ["compile"]):
        result = run(*command, spec)
        assert result.exit_code == 2, (command, result.output)
        assert "the spec has no rules, so there is nothing to do" in result.output


def test_an_output_in_a_folder_that_does_not_exist_is_an_error_and_no_folder_is_made(tmp_path):
    spec = tmp_path / "tiny.spec"
    spec.write_text(TINY, encoding="utf-8")
    result = run("compile", spec, "-o", tmp_path / "no" / "such" / "dir" / "c.json")
    assert result.exit_code == 2
    assert f"there is no folder {tmp_path / 'no' / 'such' / 'dir'}" in result.output
    assert not (tmp_path / "no").exists()


def test_verbs_are_read_in_any_case_as_keywords_are(tmp_path):
    spec = tmp_path / "case.spec"
    spec.write_text(f'map "{ROOT / "maps" / "house.yaml"}"\nAction Close each door\n'
                    "never close each door unless next to it\nthe robot starts in bedroom\n"
                    "infinitely often in kitchen\nnever the robot Closes bedroom_door\n", encoding="utf-8")
    result = run("check", "syntax", spec, "--json")
    assert result.exit_code == 0, result.output
    compiled = run("compile", spec, "--to", "json")
    names = {v["name"] for v in json.loads(compiled.output)["variables"]}
    assert "close_bedroom_door" in names and "Close_bedroom_door" not in names


@pytest.mark.parametrize("name", ["run.svg", "run.PNG"])
def test_animate_refuses_a_picture_name(tmp_path, name):
    target = tmp_path / name
    result = run("simulate", ROOT / "specs" / "beer.spec", "--animate", target)
    assert result.exit_code == 2
    assert "the animation is an HTML page, not a picture; name it .html" in result.output
    assert not target.exists()


def test_campaign_out_and_report_naming_one_file_say_so(tmp_path):
    same = tmp_path / "results"
    result = run("campaign", ROOT / "specs" / "beer.spec", "--faults", ROOT / "scenarios" / "faults-household.yaml",
                 "--runs", "2", "--out", same, "--report", same)
    assert result.exit_code == 2
    assert f"--out and --report both name {same}: give each output its own file" in result.output
    assert not same.exists()


def test_two_solves_of_one_spec_write_the_same_controller_file(tmp_path):
    first, second = tmp_path / "a.json", tmp_path / "b.json"
    for path in (first, second):
        assert run("synth", ROOT / "specs" / "beer.spec", "-o", path).exit_code == 0
    assert first.read_bytes() == second.read_bytes()
    stats = json.loads(first.read_text())["stats"]
    assert "states" in stats and "bdd_nodes" in stats
    assert not any(key.endswith("_seconds") for key in stats) and "peak_rss_mb" not in stats
    measured = json.loads(run("synth", ROOT / "specs" / "beer.spec", "--json").output)["stats"]
    assert "fixpoint_seconds" in measured  # the measurements stay in --json
