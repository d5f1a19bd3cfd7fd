"""Diagnosis keeps the map's start (issue 8): a start line equal to it is never needed in a core, and
play-outs begin where the spec says the robot starts."""

from __future__ import annotations

from pathlib import Path

from semplan.diagnosis.core import unrealizable_core
from semplan.diagnosis.explain import explain
from semplan.spec import compile_text

HOUSE = Path(__file__).resolve().parents[1] / "maps" / "house.yaml"

#: the map starts the robot in the bedroom, behind bedroom_door, which the environment may keep closed
BEHIND_THE_DOOR = f'map "{HOUSE}"\n{{start}}always avoid kitchen\nvisit living_room\n'


def core_lines(text: str) -> list[int]:
    spec = compile_text(text, "start.spec")
    return [rule.origin.line for rule in unrealizable_core(spec).rules]


def test_a_start_line_equal_to_the_maps_start_is_not_in_the_core():
    without = core_lines(BEHIND_THE_DOOR.format(start=""))
    stated = core_lines(BEHIND_THE_DOOR.format(start="the robot starts in bedroom\n"))
    assert without == [3]
    # the same rule, one line further down: the start line is not needed
    assert stated == [4]


def test_the_playout_starts_where_the_spec_starts():
    """The core ('avoid fridge', 'visit fridge') needs no start; the play still begins in the hallway."""
    text = f'map "{HOUSE}"\nthe robot starts in hallway\nalways avoid fridge\nvisit fridge\n'
    explanation = explain(compile_text(text, "hallway.spec"))
    assert [r.origin.line for r in explanation.core.rules] == [3, 4]
    assert explanation.playout[0].startswith("step 0: in hallway")
