"""synth and simulate run the vacuity check of check realizability: a warning, or a refusal with --strict."""

from __future__ import annotations

import json

from click.testing import CliRunner

from semplan.cli import main
from test_diagnosis_cli import fine_spec, vacuous_spec

MAP_SPEC = """\
map "{map}"
sensor s
initially s
initially not s
visit living_room
"""


def run(*args: str):
    return CliRunner().invoke(main, list(args))


def test_synth_warns_about_a_vacuous_spec_and_names_the_assumptions(tmp_path):
    path = vacuous_spec(tmp_path)
    result = run("synth", path, "-o", str(tmp_path / "c.json"))
    assert result.exit_code == 0, result.output
    assert f"{path}:4:1: warning: the initial assumptions contradict each other" in result.output
    assert (tmp_path / "c.json").is_file()


def test_synth_strict_refuses_a_vacuous_spec_and_writes_nothing(tmp_path):
    path = vacuous_spec(tmp_path)
    result = run("synth", path, "--strict", "-o", str(tmp_path / "c.json"))
    assert result.exit_code == 2, result.output
    assert f"{path}:4:1: error: the initial assumptions contradict each other" in result.output
    assert not (tmp_path / "c.json").exists()


def test_synth_json_lists_the_vacuity_warnings(tmp_path):
    document = json.loads(run("synth", vacuous_spec(tmp_path), "--json").output)
    assert [d["severity"] for d in document["vacuity"]] == ["warning", "warning"]
    fine = json.loads(run("synth", fine_spec(tmp_path), "--json").output)
    assert fine["vacuity"] == []


def test_simulate_warns_and_strict_refuses(tmp_path):
    from pathlib import Path

    house = Path(__file__).resolve().parents[1] / "maps" / "house.yaml"
    path = tmp_path / "vacuous.spec"
    path.write_text(MAP_SPEC.format(map=house))
    warned = run("simulate", str(path), "--steps", "3", "--samples", "300")
    assert f"{path}:3:1: warning: the initial assumptions contradict each other" in warned.output
    refused = run("simulate", str(path), "--strict", "--samples", "300")
    assert refused.exit_code == 2 and f"{path}:3:1: error:" in refused.output
    assert "step" not in refused.output.split("error:")[0]
