"""The play-out shows a robot that tries, so the environment's trick is visible, and the hint names an
assumption that rules the trick out: each hint is checked here by adding its sentence to the spec's text
and solving it again with a fresh solver."""

from __future__ import annotations

from pathlib import Path

import pytest

from semplan.diagnosis.explain import explain
from semplan.diagnosis.hint import extended_with, spec_words, third_person, verdict
from semplan.logic.gr1 import Variable
from semplan.spec import compile_file, compile_text
from semplan.synthesis.solver import Solver

ROOT = Path(__file__).resolve().parents[1]
SPECS = ROOT / "specs"
HOUSE = ROOT / "maps" / "house.yaml"
SLUGS = ROOT.parent / "shared" / "bench" / "slugs-examples" / "unrealizable1.slugsin"

#: a corridor a-b-c-d and a room behind a door at its end; nothing is assumed about the door
CORRIDOR = """regions a, b, c, d, room
a connects to b
b connects to c
c connects to d
door room_door between d and room
the robot starts in a
visit room
visit a
"""

#: the cup is kept in the bedroom or the bathroom, three rooms apart; nothing says it ever comes to the robot
CUP = f"""map "{HOUSE}"
include "{SPECS / 'house-rules.spec'}"
the robot starts in living_room
initially cup is in bedroom and cup is not in bathroom
assume always (cup is in bedroom or cup is in bathroom)
infinitely often ((cup is in bedroom and in bedroom) or (cup is in bathroom and in bathroom))
"""

#: the goal is forbidden by a rule written before it; a goal the core does not need comes first
OWN_RULES = """regions kitchen, hall, bathroom
kitchen connects to hall
hall connects to bathroom
the robot starts in hall
visit kitchen
always avoid bathroom
visit bathroom
always avoid kitchen
"""


def write(tmp_path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def realizable_with(path: Path, *sentences: str) -> bool:
    """The spec with the hint's sentences as its last lines, compiled and solved from scratch."""
    text = path.read_text().rstrip("\n") + "".join(f"\n{sentence}" for sentence in sentences) + "\n"
    return Solver(compile_text(text, str(path))).solve(strategy=False).realizable


def locations(e) -> list[str]:
    return [line.split("robot: in ")[1].split(",")[0].split(";")[0] for line in e.playout if "robot: in " in line]


def test_the_robot_walks_to_the_door_the_environment_keeps_closed(tmp_path):
    path = write(tmp_path, "corridor.spec", CORRIDOR)
    e = explain(compile_file(str(path)))
    # it walks the corridor step by step instead of waiting where it starts
    assert locations(e) == ["b", "c", "d"]
    assert e.playout[0] == "step 0: in a, room_door open"
    assert "back at step" in e.playout[-3] and "the robot never reaches goal 'visit room'" in e.playout[-2]
    assert e.playout[-1] == "the environment's trick, forever: it keeps room_door closed"
    assert e.hint.sentences == ["assume infinitely often room_door is open"]
    assert realizable_with(path, *e.hint.sentences)


def test_the_robot_opens_the_door_and_the_hint_is_the_house_rule():
    path = SPECS / "unrealizable.spec"
    e = explain(compile_file(str(path)))
    assert "step 1: robot: open bedroom_door" in e.playout
    assert e.hint.trick == \
        "the environment's trick, forever: it keeps bedroom_door closed, even while the robot opens bedroom_door"
    assert e.hint.sentences == ["after the robot opens bedroom_door, bedroom_door is open"]
    assert realizable_with(path, *e.hint.sentences)
    diagnostic = e.diagnostics()[0]
    assert diagnostic.severity == "error" and "'after the robot opens bedroom_door, bedroom_door is open'" in diagnostic.hint
    assert "checked: with it the spec is realizable" in diagnostic.hint


def test_an_action_of_no_target_is_said_by_its_verb_alone():
    e = explain(compile_text("regions a, b\na connects to b\nsensor person\naction radio\nthe robot starts in a\n"
                             "always person iff radio\nalways radio implies stay there\nvisit b\nvisit a\n"))
    assert e.hint.trick.endswith("it keeps person true, even while the robot radios"), e.hint.trick


def test_a_grab_that_never_succeeds_gets_the_response_assumption(tmp_path):
    """The office delivery without 'a grab at the open cabinet eventually succeeds': the robot goes on grabbing
    (the helping environment does not put the parcel in the tray for it) and the hint is that response."""
    shipped = SPECS / "office-delivery.spec"
    response = "infinitely often, if the robot grabs parcel while supply_cabinet is open, has_parcel"
    text = shipped.read_text()
    assert response in text
    path = write(tmp_path, "office.spec", text.replace(response, "").replace(
        'map "../maps/office.yaml"', f'map "{ROOT / "maps" / "office.yaml"}"'))
    e = explain(compile_file(str(path)))
    assert e.hint.trick == "the environment's trick, forever: it keeps has_parcel false, even while the robot grabs parcel"
    assert e.hint.sentences == ["infinitely often, if the robot grabs parcel, has_parcel"]
    assert realizable_with(path, *e.hint.sentences)
    # realizable too, but only because a robot that never grabs keeps the environment from it: never offered
    plain = "assume infinitely often has_parcel"
    assert realizable_with(path, plain)
    extended, _ = extended_with(compile_file(str(path)), (str(path), path.read_text()), plain)
    assert verdict(extended, "default") == "vacuous"
    # a line that is no assumption is never offered
    assert extended_with(compile_file(str(path)), (str(path), path.read_text()), "visit kitchen") is None


def test_the_office_without_its_door_and_grab_assumptions_gets_both_back(tmp_path):
    """15 doors, none of which opens for sure, and a grab that may never work: one line for every door at once
    (not one per door), then the grab's response form."""
    text = (SPECS / "office-delivery.spec").read_text()
    for line in ("after the robot opens each door, it is open",
                 "infinitely often, if the robot grabs parcel while supply_cabinet is open, has_parcel"):
        assert line in text
        text = text.replace(line, "")
    path = write(tmp_path, "office.spec", text.replace("../maps/", f"{ROOT}/maps/"))
    e = explain(compile_file(str(path)))
    assert e.hint.sentences == ["after the robot opens each door, it is open",
                                "infinitely often, if the robot grabs parcel, has_parcel"]
    assert not realizable_with(path, e.hint.sentences[0])
    assert realizable_with(path, *e.hint.sentences)


def test_a_beer_that_never_comes_is_grabbed_for(tmp_path):
    """The beer spec without its grab assumption: the helping environment does not hand the robot the beer,
    so the robot grabs, and the hint is the response form rather than 'someone brings the beer'."""
    shipped = SPECS / "beer.spec"
    response = "infinitely often, if the robot grabs beer while fridge_door is open, has_beer"
    text = shipped.read_text()
    assert response in text
    path = write(tmp_path, "beer.spec", text.replace(response, "").replace("../maps/", f"{ROOT}/maps/").replace(
        'include "house-rules.spec"', f'include "{SPECS / "house-rules.spec"}"'))
    e = explain(compile_file(str(path)))
    # it keeps every rule of the spec, not only the core's: it opens the doors it needs and grabs in the fridge
    assert locations(e) == ["kitchen", "fridge"]
    assert e.playout[1] == "step 1: robot: open bedroom_door"
    assert e.playout[5] == "step 5: environment: fridge_door open; robot: not open fridge_door, grab beer"
    assert e.hint.trick == "the environment's trick, forever: it keeps has_beer false, even while the robot grabs beer"
    assert e.hint.sentences == ["infinitely often, if the robot grabs beer, has_beer"]
    assert realizable_with(path, *e.hint.sentences)


@pytest.mark.parametrize("name, sentence", [
    ("unrealizable-door.spec", "assume infinitely often bedroom_door is open"),
    ("unrealizable-goals.spec", "assume infinitely often button"),
    ("unrealizable-start.spec", "initially not person_in_hall"),
])
def test_hints_of_the_shipped_specs_make_them_realizable(name, sentence):
    path = SPECS / name
    e = explain(compile_file(str(path)))
    assert e.hint.sentences == [sentence]
    assert not Solver(compile_file(str(path))).solve(strategy=False).realizable
    assert realizable_with(path, sentence)


def test_a_deadlock_no_single_assumption_fixes_gets_two_lines():
    """Without the alarm the person in the hall still keeps the robot from its goals: the hint explains the spec
    with its first line again and adds the line for the trick the environment turns to then."""
    path = SPECS / "unrealizable-deadlock.spec"
    e = explain(compile_file(str(path)))
    assert e.hint.trick.startswith("the environment's trick: it answers alarm, person_in_hall")
    assert e.hint.sentences == ["assume never alarm", "assume infinitely often not person_in_hall"]
    assert not realizable_with(path, e.hint.sentences[0])
    assert realizable_with(path, *e.hint.sentences)
    assert "e.g. add the lines 'assume never alarm', then 'assume infinitely often not person_in_hall'" \
        in e.diagnostics()[0].hint
    single = explain(compile_file(str(path)), hint_lines=1).hint
    assert single.sentences == [] and single.tried == 2
    assert "none of the 2 assumptions tried against it makes the spec realizable" in single.text()


def test_the_house_rules_are_found_line_by_line(tmp_path):
    """The beer errand without house-rules.spec: the doors open only if someone says so, one line per door."""
    shipped = SPECS / "beer.spec"
    text = shipped.read_text().replace('include "house-rules.spec"', "action open each door, open each container")
    path = write(tmp_path, "beer.spec", text.replace("../maps/", f"{ROOT}/maps/"))
    e = explain(compile_file(str(path)))
    assert e.hint.trick == \
        "the environment's trick, forever: it keeps bedroom_door closed, even while the robot opens bedroom_door"
    assert e.hint.sentences == ["after the robot opens bedroom_door, bedroom_door is open",
                                "after the robot opens fridge_door, fridge_door is open"]
    assert not realizable_with(path, e.hint.sentences[0])
    assert realizable_with(path, *e.hint.sentences)


def test_a_placement_the_environment_keeps_away(tmp_path):
    path = write(tmp_path, "cup.spec", CUP)
    e = explain(compile_file(str(path)))
    assert locations(e) == ["bathroom"]
    assert e.hint.trick == "the environment's trick, forever: it keeps cup out of bathroom"
    assert e.hint.sentences == ["assume infinitely often cup is in bathroom"]
    assert realizable_with(path, *e.hint.sentences)


def test_the_trick_is_the_person_in_the_room_not_the_dirt(tmp_path):
    """'when living_room_dirty, go to living_room' is also met when the dirt goes away: the inputs the goal reads
    keep the environment's answer where they can, so the person who never leaves is named, whatever the order
    of the sensors."""
    for sensors in ("living_room_dirty, person_in_living_room", "person_in_living_room, living_room_dirty"):
        path = write(tmp_path, "sweep.spec", f'map "{ROOT / "maps" / "flat.yaml"}"\nsensor {sensors}\n'
                     "if person_in_living_room then avoid living_room\nwhen living_room_dirty, go to living_room\n")
        e = explain(compile_file(str(path)))
        assert "  (with not person_in_living_room the robot could get closer to its goal)" in e.playout
        assert e.hint.trick == "the environment's trick, forever: it keeps person_in_living_room true"
        assert e.hint.sentences == ["assume infinitely often not person_in_living_room"]
        assert realizable_with(path, *e.hint.sentences)


def test_two_inputs_needed_at_once(tmp_path):
    path = write(tmp_path, "both.spec", "regions kitchen, hall\nkitchen connects to hall\nsensor s, t\n"
                                          "the robot starts in hall\ninfinitely often (s and t and in kitchen)\n")
    e = explain(compile_file(str(path)))
    assert "  (with s and t the robot could get closer to its goal)" in e.playout
    # neither alone is enough: the hint is both together
    assert not realizable_with(path, "assume infinitely often s")
    assert e.hint.sentences == ["assume infinitely often (s and t)"]
    assert realizable_with(path, *e.hint.sentences)


def test_the_error_names_a_goal_of_the_core_and_says_when_no_assumption_helps(tmp_path):
    e = explain(compile_file(str(write(tmp_path, "own.spec", OWN_RULES))))
    core_lines = {rule.origin.line for rule in e.core.rules}
    assert core_lines == {6, 7}
    assert [goal.clause.origin.line for goal in e.failure.goals] == [7]
    assert e.failure.message.startswith("the robot's own rules keep it from goal 'visit bathroom'")
    assert e.diagnostics()[0].span.line == 7
    assert e.hint is None
    assert e.playout[1] == "step 1: no change"


def test_slugsin_gets_the_trick_but_no_sentence():
    if not SLUGS.is_file():
        pytest.skip(f"benchmark data {SLUGS} is absent")
    from semplan.logic.slugsin import read_slugsin

    e = explain(read_slugsin(str(SLUGS)))
    assert e.hint.trick.startswith("the environment's trick, forever: it answers ")
    assert e.hint.sentences == [] and e.hint.tried == 0
    assert e.diagnostics()[0].hint == e.hint.trick


def test_sentence_words():
    door = Variable("d_open", "env", role="openable", target="d")
    towel = Variable("towel_in_basket", "env", role="placement", target="towel in basket")
    sensor = Variable("alarm", "env")
    assert [spec_words(door, True), spec_words(door, False)] == ["d is open", "d is closed"]
    assert [spec_words(towel, True), spec_words(towel, False)] == ["towel is in basket", "towel is not in basket"]
    assert [spec_words(sensor, True), spec_words(sensor, False)] == ["alarm", "not alarm"]
    assert [third_person(v) for v in ("open", "push", "carry", "put", "close")] == \
        ["opens", "pushes", "carries", "puts", "closes"]
