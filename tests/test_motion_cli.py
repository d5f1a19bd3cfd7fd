"""``semplan path``: exit codes, JSON and error messages."""

from __future__ import annotations

import json
from pathlib import Path as FsPath

import pytest
from click.testing import CliRunner

from semplan.cli import main

HOUSE = str(FsPath(__file__).resolve().parent.parent / "maps" / "house.yaml")


def _run(*args: str):
    return CliRunner().invoke(main, ["path", HOUSE, *args, "--samples", "300"])


def test_a_path_between_regions_is_printed_as_waypoints():
    result = _run("--from", "bedroom", "--to", "hallway")
    assert result.exit_code == 0, result.output
    assert "bedroom" in result.output and "hallway" in result.output and "m" in result.output


def test_the_json_path_starts_and_ends_where_asked():
    result = _run("--from", "2.5,5", "--to", "10.6,4.0", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["found"] and data["path"]["points"][0] == [2.5, 5.0] and data["path"]["points"][-1] == [10.6, 4.0]
    assert data["path"]["length"] >= ((10.6 - 2.5) ** 2 + 1.0) ** 0.5


def test_a_closed_door_in_the_only_way_exits_one():
    result = _run("--from", "bedroom", "--to", "kitchen", "--closed", "bedroom_door", "--json")
    assert result.exit_code == 1
    assert json.loads(result.output)["found"] is False


def test_a_closed_container_is_accepted_and_blocks_nothing():
    assert _run("--from", "kitchen", "--to", "fridge", "--closed", "fridge_door").exit_code == 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--from", "attic", "--to", "kitchen"), "--from attic: "),
        (("--from", "2.5,five", "--to", "kitchen"), "neither X,Y nor a region name"),
        (("--from", "2.5,5", "--to", "kitchen", "--closed", "garage_door"), "no such door or container"),
    ],
)
def test_bad_input_exits_two_with_a_message(args, message):
    result = _run(*args)
    assert result.exit_code == 2
    # the console wraps long lines, so compare the words
    assert message in " ".join(result.output.split()) and "Traceback" not in result.output


def test_bad_input_with_json_gives_diagnostics():
    result = _run("--from", "attic", "--to", "kitchen", "--json")
    assert result.exit_code == 2
    assert json.loads(result.output)["diagnostics"][0]["hint"].startswith("regions: ")


def test_a_missing_map_exits_two():
    result = CliRunner().invoke(main, ["path", "no/such/map.yaml", "--from", "1,1", "--to", "2,2"])
    assert result.exit_code == 2 and "no such file" in result.output
