"""Who a rule binds, said out loud: a rule whose consequence reads only the environment is an assumption
(whatever its form), an 'each' in a goal makes one goal per member, and 'all' makes one goal about every
member at once; `check syntax` and the language server note the first two."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main
from semplan.errors import SemplanError
from semplan.logic.expr import Implies, Not, Var, conj
from semplan.lsp import analysis
from semplan.spec import binding_notes, compile_text
from semplan.synthesis.solver import check_realizable

ROOT = Path(__file__).resolve().parents[1]
HOUSE = f'map "{ROOT / "maps" / "house.yaml"}"\n'
#: the house's two doors, in map order
DOORS = ("bedroom_door", "bathroom_door")
NIGHT = HOUSE + "sensor night\naction open each door, close each door\n"


def texts(spec, part: str) -> list[str]:
    return [c.text for c in spec.part(part) if c.origin and c.origin.file == "<string>"]


def notes(spec) -> list[tuple[int, str]]:
    return [(n.span.line, n.message) for n in binding_notes(spec)]


@pytest.mark.parametrize("rule", [
    "infinitely often, if night, each door is closed",
    "when night, each door is closed",
])
def test_a_recurrence_about_the_environment_alone_is_an_assumption_in_every_form(rule):
    # before: the first was silently an assumption, the second an error ("the robot cannot make this goal true")
    spec = compile_text(NIGHT + rule + "\nvisit kitchen\n")
    assert texts(spec, "env_liveness") == [f"{rule} [{door}]" for door in DOORS]
    line = NIGHT.count("\n") + 1
    assumption, each = [n for n in binding_notes(spec) if n.span.line == line]
    assert assumption.severity == each.severity == "note"
    assert assumption.message.startswith("this rule is an assumption about the environment, not a task for the robot")
    assert "'each door is closed'" in assumption.message and "bedroom_door_open, bathroom_door_open" in assumption.message
    assert "'assume'" in assumption.hint
    assert each.message.startswith("'each door' makes one fairness assumption per member (bedroom_door, bathroom_door)")
    assert "'all doors'" in each.hint
    assert (assumption.span.col, assumption.span.end_col) == (1, 1 + len(rule))


def test_a_rule_that_says_assume_or_binds_the_robot_gets_no_assumption_note():
    spec = compile_text(
        NIGHT + "assume when night, bedroom_door is closed\nwhen night, close bedroom_door\n"
        "after the robot opens bedroom_door, bedroom_door is open\nassume after the robot opens bathroom_door, "
        "bathroom_door is open\nvisit kitchen\n"
    )
    assert texts(spec, "env_liveness") == ["assume when night, bedroom_door is closed"]
    assert texts(spec, "sys_liveness")[0] == "when night, close bedroom_door"
    lines = [line for line, message in notes(spec) if "is an assumption" in message]
    assert lines == [NIGHT.count("\n") + 3]  # the 'after' without 'assume'


def test_each_in_a_goal_is_noted_and_patrol_and_safety_are_not():
    spec = compile_text(
        NIGHT + "visit each of kitchen, bedroom\npatrol bathroom, hallway\nalways (night implies each door is closed "
        "or in kitchen)\n"
    )
    [(line, message)] = notes(spec)
    assert line == NIGHT.count("\n") + 1
    assert message.startswith("'each of kitchen, bedroom' makes one goal per member (kitchen, bedroom)")
    assert binding_notes(spec)[0].hint is None  # a robot is in one region at a time: no 'all' to offer


def test_all_means_every_member_at_once():
    spec = compile_text(
        NIGHT + "when night, all doors are closed\nwhen night, close all doors\n"
        "assume always not (all doors are not open)\nvisit kitchen\n"
    )
    closed = conj([Not(Var(f"{door}_open")) for door in DOORS])
    env = {c.text: c.formula for c in spec.env_liveness}
    assert env == {"when night, all doors are closed": Implies(Var("night"), closed)}
    goals = {c.text: c.formula for c in spec.sys_liveness}
    assert goals["when night, close all doors"] == Implies(Var("night"), conj([Var(f"close_{d}") for d in DOORS]))
    assert [c.formula for c in spec.env_init if c.text.startswith("assume")] == [Not(closed)]
    assert not any("makes one" in message for _, message in notes(spec))


def test_all_objects_in_a_place_and_a_missing_action():
    spec = compile_text(HOUSE + "assume always not (all objects in kitchen are in bedroom)\nvisit kitchen\n")
    [formula] = [c.formula for c in spec.env_init if c.text.startswith("assume")]
    assert formula == Not(conj([Var("beer_in_bedroom"), Var("cup_in_bedroom")]))
    with pytest.raises(SemplanError, match="'all doors' needs it for every member"):
        compile_text(HOUSE + "action open bedroom_door\nvisit kitchen\ninfinitely often open all doors\n")


def test_each_and_all_differ_in_realizability():
    # a robot next to one door at a time can open each door infinitely often, never both in one step
    rules = NIGHT + "after the robot opens each door, it is open\nnever open each door unless next to it\n"
    assert check_realizable(compile_text(rules + "infinitely often open each door\n")).realizable
    assert not check_realizable(compile_text(rules + "infinitely often open all doors\n")).realizable


def test_check_syntax_prints_the_notes_and_lists_them_in_json(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = Path("night.spec")
    path.write_text(NIGHT + "infinitely often, if night, each door is closed\nvisit each room\n", encoding="utf-8")
    text = CliRunner().invoke(main, ["check", "syntax", str(path)])
    assert text.exit_code == 0, text.output
    output = " ".join(text.output.split())  # the terminal's width wraps the lines
    assert "night.spec:4:1: note: this rule is an assumption about the environment" in output
    assert "night.spec:5:1: note: 'each room' makes one goal per member" in output
    assert output.count("hint: write 'assume' in front") == 1
    listed = CliRunner().invoke(main, ["check", "syntax", str(path), "--json"])
    found = json.loads(listed.output)["notes"]
    assert [(n["kind"], n["span"]["line"]) for n in found] == [("assumption", 4), ("each", 4), ("each", 5)]
    assert found[0]["rule"] == "infinitely often, if night, each door is closed"


def test_the_language_server_shows_the_notes_of_the_buffer_as_information(tmp_path):
    library = tmp_path / "library.spec"
    library.write_text("action open each door\nafter the robot opens each door, it is open\n", encoding="utf-8")
    path = tmp_path / "main.spec"
    text = HOUSE + 'include "library.spec"\nsensor night\ninfinitely often, if night, each door is closed\nvisit kitchen\n'
    table = analysis.symbol_table(text, str(path), analysis.FloorplanCache())
    spec, found = analysis.compile_buffer(text, str(path), table)
    assert spec is not None
    # the included 'after' rule is an assumption too, but it is the library's to note, not this buffer's
    assert [(d.severity, d.span.line, d.span.col, d.span.end_col) for d in found] == [
        ("note", 4, 1, 1 + len("infinitely often, if night, each door is closed"))
    ] * 2
