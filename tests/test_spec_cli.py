"""`semplan compile` and `semplan check syntax` from the command line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main

ROOT = Path(__file__).resolve().parents[1]
LAB = str(ROOT / "specs" / "lab-rounds.spec")


def run(*args):
    return CliRunner().invoke(main, list(args))


def test_compile_to_json_lists_variables_and_the_six_parts():
    result = run("compile", LAB, "--to", "json")
    assert result.exit_code == 0, result.output
    document = json.loads(result.output)
    assert document["format"] == "semplan-gr1"
    assert {v["name"]: v["role"] for v in document["variables"]}["open_lab_door"] == "action"
    goals = document["parts"]["sys_liveness"]
    assert [g["text"] for g in goals] == [
        "when battery_low, go to dock", "when not battery_low, visit lab", "when not battery_low, visit office"
    ]
    lines = Path(LAB).read_text().splitlines()
    assert goals[0]["origin"]["line"] == lines.index("when battery_low, go to dock") + 1
    assert goals[0]["formula"] == {
        "op": "implies",
        "args": [{"var": "battery_low", "next": False},
                 {"compare": "location", "op": "==", "value": "dock", "next": False}],
    }


def test_compile_to_ltl_is_readable():
    pytest.importorskip("semplan.lsp.ltl")
    result = run("compile", LAB, "--to", "ltl")
    assert result.exit_code == 0, result.output
    assert "G F (battery_low -> location = dock)    # when battery_low, go to dock" in result.output
    assert "G (open_lab_door -> X lab_door_open)" in result.output


def test_compile_to_slugsin():
    pytest.importorskip("semplan.logic.slugsin")
    result = run("compile", LAB, "--to", "slugsin")
    assert result.exit_code == 0, result.output
    assert "[INPUT]" in result.output and "[SYS_LIVENESS]" in result.output


def test_compile_writes_a_file_and_wraps_json(tmp_path):
    out = tmp_path / "lab.json"
    result = run("compile", LAB, "-o", str(out), "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.output) == {"ok": True, "format": "json", "file": str(out), "output": None}
    assert json.loads(out.read_text())["name"] == "lab-rounds"


def test_check_syntax_summarizes_the_parts():
    result = run("check", "syntax", LAB)
    assert result.exit_code == 0, result.output
    assert "sys_liveness" in result.output and "ok" in result.output
    document = json.loads(run("check", "syntax", LAB, "--json").output)
    assert document["ok"] is True and document["parts"]["sys_liveness"] == 3 and document["map"] is None
    # one "initially" rule with three conjuncts: three clauses
    assert document["rules"]["env_init"] == 1 and document["parts"]["env_init"] == 3


def test_check_syntax_reports_errors_compiler_style(tmp_path):
    bad = tmp_path / "bad.spec"
    bad.write_text("sensor s\nalways t\n")
    result = run("check", "syntax", str(bad))
    assert result.exit_code == 2
    assert f"{bad}:2:8: error: unknown name 't'" in result.output
    assert "Traceback" not in result.output
    document = json.loads(run("check", "syntax", str(bad), "--json").output)
    assert document["ok"] is False and document["diagnostics"][0]["span"]["line"] == 2


def test_compile_refuses_what_is_not_a_spec(tmp_path):
    other = tmp_path / "x.slugsin"
    other.write_text("[INPUT]\n")
    result = run("compile", str(other))
    assert result.exit_code == 2 and "expected a .spec file" in result.output
    result = run("compile", str(tmp_path / "missing.spec"))
    assert result.exit_code == 2 and "no such file" in result.output
