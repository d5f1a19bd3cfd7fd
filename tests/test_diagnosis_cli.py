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


@pytest.mark.parametrize("strict, code, severity", [((), 0, "warning"), (("--strict",), 3, "error")])
def test_explain_vacuous_warns_with_the_assumption_lines(tmp_path, strict, code, severity):
    path = vacuous_spec(tmp_path)
    result = run("explain", path, *strict)
    assert result.exit_code == code
    assert result.output.startswith("realizable, but only vacuously")
    assert "warning: realizable only vacuously" in result.output
    for line in (4, 5):
        assert f"{path}:{line}:1: {severity}: the initial assumptions contradict each other" in result.output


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


def test_check_realizability_names_the_trick_and_the_assumption_that_stops_it():
    result = run("check", "realizability", DOOR)
    lines = result.output.splitlines()
    error = lines.index(f"{DOOR}:11:1: error: unrealizable: the environment can keep the robot from goal "
                        f"'visit bedroom' ({DOOR}:11:1) forever")
    assert lines[error + 3] == ("  hint: the environment's trick, forever: it keeps bedroom_door closed; an assumption "
                                "rules this out, e.g. add the line 'assume infinitely often bedroom_door is open' "
                                "(checked: with it the spec is realizable)")
    assert "  the environment's trick, forever: it keeps bedroom_door closed" in lines
    hint = json.loads(run("check", "realizability", DOOR, "--json").stdout)["explanation"]["hint"]
    assert hint["sentences"] == ["assume infinitely often bedroom_door is open"]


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


@pytest.mark.parametrize("flags, code, shown", [
    ((), 0, "warning"), (("--strict",), 3, "error"), (("--no-explain",), 0, None),
])
def test_check_realizability_of_a_vacuous_spec(tmp_path, flags, code, shown):
    path = vacuous_spec(tmp_path)
    result = run("check", "realizability", path, *flags)
    assert result.exit_code == code
    assert result.output.startswith("realizable")
    for severity in ("warning", "error"):
        assert (f"{path}:4:1: {severity}: the initial assumptions contradict" in result.output) == (severity == shown)


def blocking_spec(tmp_path) -> str:
    """Realizable only because the robot, staying in the hall, keeps the person from ever being seen."""
    path = tmp_path / "blocking.spec"
    path.write_text("regions kitchen, hall\nkitchen connects to hall\nsensor person_seen\n"
                    "assume infinitely often person_seen\nassume if in hall then next not person_seen\n"
                    "visit kitchen\n")
    return str(path)


@pytest.mark.parametrize("command", [["check", "realizability"], ["synth"]])
@pytest.mark.parametrize("strict, code", [((), 0), (("--strict",), 3)])
def test_a_robot_that_blocks_the_environment_is_a_warning_not_an_input_error(tmp_path, command, strict, code):
    path = blocking_spec(tmp_path)
    result = run(*command, path, *strict)
    assert result.exit_code == code, result.output
    assert "warning: realizable only vacuously" in result.output
    assert f"{path}:4:1: {'error' if strict else 'warning'}: the robot can keep the environment" in result.output
    data = json.loads(run(*command, path, *strict, "--json").stdout)
    assert data["ok"] is (code == 0)


def test_synth_still_writes_the_controller_of_a_vacuous_spec(tmp_path):
    controller = tmp_path / "c.json"
    result = run("synth", blocking_spec(tmp_path), "-o", str(controller))
    assert result.exit_code == 0
    assert json.loads(controller.read_text())["format"] == "semplan-controller"


def test_the_language_server_reports_vacuity_as_warnings(tmp_path):
    from semplan.lsp.analysis import realizability_diagnostics
    from semplan.spec import compile_file

    path = blocking_spec(tmp_path)
    found = realizability_diagnostics(compile_file(path), path)
    assert found and {d.severity for d in found} == {"warning"}
    assert any("keep the environment" in d.message for d in found)
    assert realizability_diagnostics(compile_file(fine_spec(tmp_path)), fine_spec(tmp_path)) == []


def test_check_realizability_of_a_fine_spec(tmp_path):
    result = run("check", "realizability", fine_spec(tmp_path))
    assert result.exit_code == 0
    assert "error" not in result.output
