"""The diagnosis on the command line: exit codes, core rules with file:line and caret, JSON."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main

SPECS = Path(__file__).resolve().parents[1] / "specs"
DOOR = str(SPECS / "unrealizable-door.spec")


def run(*args: str):
    return CliRunner().invoke(main, list(args))


def vacuous_spec(tmp_path) -> str:
    path = tmp_path / "vacuous.spec"
    path.write_text("regions kitchen, hall\nkitchen connects to hall\nsensor s\n"
                    "initially s\ninitially not s\nvisit hall\n")
    return str(path)


def fine_spec(tmp_path) -> str:
    path = tmp_path / "fine.spec"
    path.write_text("regions kitchen, hall\nkitchen connects to hall\nvisit hall\nvisit kitchen\n")
    return str(path)


def assert_core_printed(output: str) -> None:
    lines = output.splitlines()
    for line_number, text in ((10, "visit kitchen"), (11, "visit bedroom")):
        note = f"{DOOR}:{line_number}:1: note: in the unrealizable core: goal '{text}'"
        assert note in lines
        at = lines.index(note)
        assert lines[at + 1] == f"  {line_number} | {text}"
        assert lines[at + 2].strip() == "^" + "~" * (len(text) - 1)
    assert f"{DOOR}:11:1: error: unrealizable: the environment can keep the robot from goal 'visit bedroom'" in output
    assert "the robot never reaches goal 'visit bedroom'" in output


def test_explain_unrealizable_exits_1_with_the_core():
    result = run("explain", DOOR)
    assert result.exit_code == 1, result.output
    assert result.output.startswith("unrealizable (default semantics)")
    assert_core_printed(result.output)


def test_explain_json():
    result = run("explain", DOOR, "--json")
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert data["ok"] is False
    assert [r["span"]["line"] for r in data["explanation"]["core"]["rules"]] == [10, 11]


def test_explain_vacuous_exits_2_with_the_assumption_lines(tmp_path):
    path = vacuous_spec(tmp_path)
    result = run("explain", path)
    assert result.exit_code == 2
    assert result.output.startswith("realizable, but only vacuously")
    for line in (4, 5):
        assert f"{path}:{line}:1: error: the initial assumptions contradict each other" in result.output


def test_explain_realizable_exits_0(tmp_path):
    result = run("explain", fine_spec(tmp_path))
    assert result.exit_code == 0
    assert result.output.strip() == "realizable (default semantics)"


def test_explain_bad_input_is_a_positioned_error(tmp_path):
    path = tmp_path / "broken.spec"
    path.write_text("regions kitchen\nvisit cellar\n")
    result = run("explain", str(path))
    assert result.exit_code == 2
    assert f"{path}:2:" in result.output and "Traceback" not in result.output


def test_check_realizability_explains_an_unrealizable_spec():
    result = run("check", "realizability", DOOR)
    assert result.exit_code == 1, result.output
    assert result.output.startswith("unrealizable (default semantics)")
    assert_core_printed(result.output)


def test_check_realizability_without_explanation():
    result = run("check", "realizability", DOOR, "--no-explain")
    assert result.exit_code == 1
    assert "unrealizable core" not in result.output and "how the environment wins" not in result.output


def test_check_realizability_json_carries_the_explanation():
    result = run("check", "realizability", DOOR, "--json")
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert data["realizable"] is False
    assert data["explanation"]["failure"]["kind"] == "goal"
    assert [r["text"] for r in data["explanation"]["core"]["rules"]] == ["visit kitchen", "visit bedroom"]


@pytest.mark.parametrize("explain_flag, code", [((), 2), (("--no-explain",), 0)])
def test_check_realizability_of_a_vacuous_spec(tmp_path, explain_flag, code):
    path = vacuous_spec(tmp_path)
    result = run("check", "realizability", path, *explain_flag)
    assert result.exit_code == code
    assert result.output.startswith("realizable")
    assert (f"{path}:4:1: error: the initial assumptions contradict" in result.output) == (code == 2)


def test_check_realizability_of_a_fine_spec(tmp_path):
    result = run("check", "realizability", fine_spec(tmp_path))
    assert result.exit_code == 0
    assert "error" not in result.output
