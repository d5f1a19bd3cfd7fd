"""Outputs never replace an input; inputs of the wrong kind are input errors (exit 2), not tracebacks."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main
from semplan.errors import SemplanError
from semplan.synthesis.controller import ExplicitController

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def house(tmp_path):
    """A copy of the shipped specs and maps, so a bug cannot damage the repository's files."""
    shutil.copytree(ROOT / "specs", tmp_path / "specs")
    shutil.copytree(ROOT / "maps", tmp_path / "maps")
    return tmp_path


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_simulate_refuses_to_write_its_picture_over_an_included_spec(house):
    rules = house / "specs" / "house-rules.spec"
    before = rules.read_bytes()
    result = run("simulate", house / "specs" / "beer.spec", "--animate", rules)
    assert result.exit_code == 2
    assert "refusing to write" in result.output
    assert rules.read_bytes() == before


def test_simulate_with_a_controller_made_for_another_spec_is_an_input_error(house, tmp_path):
    controller = tmp_path / "patrol.json"
    assert run("synth", house / "specs" / "patrol.spec", "-o", controller).exit_code == 0
    result = run("simulate", house / "specs" / "beer.spec", "--controller", controller)
    assert result.exit_code == 2
    assert "made for other variables" in result.output


def test_a_binary_scenario_is_reported_not_raised(house, tmp_path):
    garbage = tmp_path / "garbage.yaml"
    garbage.write_bytes(bytes(range(128, 256)))
    result = run("simulate", house / "specs" / "beer.spec", "--scenario", garbage)
    assert result.exit_code == 2
    assert "not a UTF-8 text file" in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)


def test_a_controller_file_with_a_repeated_state_id_says_so(house, tmp_path):
    controller = tmp_path / "beer.json"
    assert run("synth", house / "specs" / "beer.spec", "-o", controller).exit_code == 0
    data = json.loads(controller.read_text())
    data["states"][1]["id"] = data["states"][0]["id"]
    with pytest.raises(SemplanError, match="used by more than one state"):
        ExplicitController.from_json(data, source="beer.json")


def test_synth_refuses_to_write_its_controller_over_an_included_spec(house):
    rules = house / "specs" / "house-rules.spec"
    before = rules.read_bytes()
    result = run("synth", house / "specs" / "beer.spec", "-o", rules)
    assert result.exit_code == 2
    assert "refusing to write" in result.output
    assert rules.read_bytes() == before


def test_a_spec_without_inputs_simulates_without_library_noise(tmp_path):
    (tmp_path / "two.yaml").write_text(
        "robot: {radius: 0.2, start: [1, 1]}\nregions:\n  a: {box: [0, 0, 4, 4]}\n  b: {box: [4, 0, 8, 4]}\n"
    )
    spec = tmp_path / "two.spec"
    spec.write_text('map "two.yaml"\npatrol a, b\n')
    # a real process: under pytest the root logger has pytest's handler, so the
    # last-resort handler that printed the noise never runs in-process
    result = subprocess.run(
        [sys.executable, "-m", "semplan", "simulate", str(spec), "--steps", "4"],
        capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert "BDD.let" not in result.stderr
