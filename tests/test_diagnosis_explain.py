"""explain(): failure, core, vacuity and play-out together, as text and JSON."""

from __future__ import annotations

import json
from pathlib import Path

from semplan.diagnosis.explain import explain
from semplan.spec import compile_file

SPECS = Path(__file__).resolve().parents[1] / "specs"


def explained(name: str):
    return explain(compile_file(str(SPECS / name)))


def test_goal_failure_names_the_goal_and_plays_it_out():
    e = explained("unrealizable-door.spec")
    assert not e.realizable and e.failure.kind == "goal"
    assert "'visit bedroom'" in e.failure.message and "unrealizable-door.spec:11:1" in e.failure.message
    # the full start, then only what changed, by whom: the robot walks to the door the environment keeps closed
    assert e.playout[:5] == [
        "step 0: in kitchen, bedroom_door open, not person_in_hall",
        "step 1: environment: bedroom_door closed; robot: in hall",
        "  (with bedroom_door open the robot could get closer to its goal)",
        "step 2: no change",
        "  (with bedroom_door open the robot could get closer to its goal)",
    ]
    assert "back at step 1" in e.playout[-3]
    assert e.playout[-2].startswith("the robot never reaches goal 'visit bedroom' (")
    assert e.playout[-1] == "the environment's trick, forever: it keeps bedroom_door closed"


def test_deadlock_play_ends_with_no_move():
    e = explained("unrealizable-deadlock.spec")
    assert e.failure.kind == "safety"
    assert e.playout[0] == "step 0: in kitchen, not alarm, not person_in_hall"
    assert "alarm" in e.playout[1] and "person_in_hall" in e.playout[1]
    assert e.playout[-1].strip() == "no move of the robot satisfies its safety rules"


def test_initial_play_names_the_environments_start():
    e = explained("unrealizable-start.spec")
    assert e.failure.kind == "initial"
    assert e.playout == ["step 0: the environment starts with person_in_hall; "
                         "no start of the robot satisfies its initial rules"]


def test_rendered_explanation_points_at_the_core_rules_with_carets():
    e = explained("unrealizable-goals.spec")
    text = e.render()
    lines = text.splitlines()
    assert lines[0].endswith("unrealizable-goals.spec:10:1: error: unrealizable: the environment can keep the robot "
                             "from fulfilling all of the goals 'infinitely often flag' "
                             f"({SPECS / 'unrealizable-goals.spec'}:10:1), 'infinitely often not flag' "
                             f"({SPECS / 'unrealizable-goals.spec'}:11:1); each one alone is possible")
    notes = [line for line in lines if ": note: in the unrealizable core" in line]
    assert [n.split(":")[1] for n in notes] == ["9", "10", "11"]
    for n in notes:
        excerpt = lines[lines.index(n) + 1]
        caret = lines[lines.index(n) + 2]
        assert excerpt.strip().split(" | ", 1)[1] in (SPECS / "unrealizable-goals.spec").read_text()
        assert caret.strip().startswith("^")
    assert "how the environment wins:" in text


def test_json_document():
    data = json.loads(json.dumps(explained("unrealizable-door.spec").to_json()))
    assert data["realizable"] is False and data["vacuous"] is False
    assert data["failure"]["kind"] == "goal"
    assert [g["span"]["line"] for g in data["failure"]["goals"]] == [11]
    assert [r["span"]["line"] for r in data["core"]["rules"]] == [10, 11]
    assert data["core"]["checks"] >= 1 and data["checks"] >= data["core"]["checks"]
    assert data["playout"][-2].startswith("the robot never reaches goal")
    assert data["hint"] == {"trick": data["playout"][-1], "sentences": ["assume infinitely often bedroom_door is open"],
                            "tried": 1}


def test_realizable_spec_gets_only_the_vacuity_check(tmp_path):
    path = tmp_path / "fine.spec"
    path.write_text("regions kitchen, hall\nkitchen connects to hall\nvisit hall\nvisit kitchen\n")
    e = explain(compile_file(str(path)))
    assert e.realizable and e.failure is None and e.core is None and e.playout == []
    assert e.vacuity == [] and not e.vacuous and e.diagnostics() == []


def test_vacuous_spec_is_flagged(tmp_path):
    path = tmp_path / "vacuous.spec"
    path.write_text("regions kitchen, hall\nkitchen connects to hall\nsensor s\n"
                    "assume always s\nassume always not s\nvisit hall\n")
    e = explain(compile_file(str(path)))
    assert e.realizable and e.vacuous
    assert [d.span.line for d in e.diagnostics()] == [4, 5]


def test_exit_codes(tmp_path):
    assert explained("unrealizable-door.spec").exit_code() == 1
    assert explained("unrealizable-door.spec").exit_code(strict=True) == 1
    fine = tmp_path / "fine.spec"
    fine.write_text("regions kitchen, hall\nkitchen connects to hall\nvisit hall\n")
    assert explain(compile_file(str(fine))).exit_code(strict=True) == 0
    vacuous = tmp_path / "vacuous.spec"
    vacuous.write_text("regions kitchen, hall\nkitchen connects to hall\nsensor s\ninitially s\ninitially not s\n"
                       "visit hall\n")
    vacuity = explain(compile_file(str(vacuous)))
    # a finding about a spec that solved, never the input-error code 2: 0 with a warning, 3 when strict
    assert (vacuity.exit_code(), vacuity.exit_code(strict=True)) == (0, 3)
    assert {d.severity for d in vacuity.diagnostics(strict=False)} == {"warning"}
    assert "error" in {d.severity for d in vacuity.diagnostics(strict=True)}
