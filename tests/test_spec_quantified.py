"""Rules that quantify over the map (each door, any container, each object in kitchen, it, its),
nested regions (in kitchen includes the fridge area; exactly in kitchen does not), putting objects
somewhere, and the inputs the compiler leaves out."""

from __future__ import annotations

from pathlib import Path

import pytest
from dd import autoref

from semplan.errors import SemplanError
from semplan.logic.bitblast import bitblast
from semplan.logic.expr import Compare, Implies, Not, Var, conj, disj
from semplan.logic.gr1 import PARTS
from semplan.spec import compile_text
from semplan.synthesis.encoding import SymbolicGame

ROOT = Path(__file__).resolve().parents[1]
HOUSE = ROOT / "maps" / "house.yaml"
MAP = f'map "{HOUSE}"\n'

#: specs/house-rules.spec as it was written before it quantified over the map, one rule per door
#: and container; 'next to' is the exact regions the door joins, so 'exactly in' stands for it
HOUSE_RULES_BY_HAND = MAP + """\
action open bedroom_door, open bathroom_door, open fridge_door
after the robot opens bedroom_door, bedroom_door is open
after the robot opens bathroom_door, bathroom_door is open
after the robot opens fridge_door, fridge_door is open
if bedroom_door is closed then the robot never moves from bedroom to kitchen
if bedroom_door is closed then the robot never moves from kitchen to bedroom
if bathroom_door is closed then the robot never moves from bathroom to living_room
if bathroom_door is closed then the robot never moves from living_room to bathroom
never open bedroom_door unless exactly in any of (bedroom, kitchen)
never open bathroom_door unless exactly in any of (bathroom, living_room)
never open fridge_door unless exactly in fridge
"""


def parts_as_bdds(spec, bdd):
    blasted, _ = bitblast(spec)
    game = SymbolicGame(blasted, reorder=False, bdd=bdd)
    result = {}
    for part in PARTS:
        u = bdd.true
        for clause_bdd in game.clause_bdds[part]:
            u &= clause_bdd
        result[part] = u
    return result, game


def assert_equivalent(a, b):
    assert [(v.name, v.owner, v.domain) for v in a.variables] == [(v.name, v.owner, v.domain) for v in b.variables]
    bdd = autoref.BDD()
    left, _ = parts_as_bdds(a, bdd)
    right, _ = parts_as_bdds(b, bdd)
    for part in PARTS:
        if part.endswith("liveness"):
            assert len(a.part(part)) == len(b.part(part)), part
        assert left[part] == right[part], part


def house(rules: str, filename: str = "t.spec"):
    return compile_text(MAP + rules, filename)


def clauses(spec, part: str) -> dict[str, object]:
    return {c.text: c.formula for c in spec.part(part)}


def at(region: str, primed: bool = False) -> Compare:
    return Compare("location", "==", region, primed)


# ---- the shipped house rules ------------------------------------------------


def test_quantified_house_rules_compile_to_the_rules_written_per_door():
    shipped = compile_text((ROOT / "specs" / "house-rules.spec").read_text(), str(ROOT / "specs" / "house-rules.spec"))
    assert_equivalent(shipped, compile_text(HOUSE_RULES_BY_HAND, str(ROOT / "specs" / "by-hand.spec")))


def test_the_equivalence_check_sees_a_missing_member():
    shipped = compile_text((ROOT / "specs" / "house-rules.spec").read_text(), str(ROOT / "specs" / "house-rules.spec"))
    weaker = HOUSE_RULES_BY_HAND.replace("unless exactly in any of (bedroom, kitchen)", "unless in any of (bedroom, kitchen)")
    with pytest.raises(AssertionError):
        assert_equivalent(shipped, compile_text(weaker, str(ROOT / "specs" / "by-hand.spec")))


# ---- groups, one clause per member ------------------------------------------


def test_each_door_makes_one_clause_per_door_with_it_naming_the_door():
    spec = house("action open each door\nafter the robot opens each door, it is open\n")
    assert [v.name for v in spec.outputs if v.role == "action"] == ["open_bedroom_door", "open_bathroom_door"]
    env = clauses(spec, "env_safety")
    assert env["after the robot opens each door, it is open [bedroom_door]"] == Implies(
        Var("open_bedroom_door"), Var("bedroom_door_open", True)
    )
    assert "after the robot opens each door, it is open [bathroom_door]" in env


def test_next_to_is_the_regions_a_door_joins_or_where_a_container_or_object_is():
    spec = house("action open each door, open each container, grab beer, grab cup\n"
                 "never open each door unless next to it\n"
                 "never open each container unless next to it\n"
                 "never grab beer unless next to beer\n"
                 "never grab cup unless the robot is next to cup\n")
    safety = clauses(spec, "sys_safety")
    bedroom = safety["never open each door unless next to it [bedroom_door]"]
    assert bedroom.right == disj([at("bedroom", True), at("kitchen", True)])  # not the fridge area of the kitchen
    assert safety["never open each container unless next to it [fridge_door]"].right == at("fridge", True)
    assert safety["never grab beer unless next to beer"].right == at("fridge", True)  # the beer is in the fridge
    assert safety["never grab cup unless the robot is next to cup"].right == at("kitchen", True)


def test_each_object_in_a_container_with_its_container():
    spec = house("action open each container, grab each object\n"
                 "never grab each object in fridge_door unless next to it and its container is open\n")
    safety = clauses(spec, "sys_safety")
    assert list(k for k in safety if k.startswith("never grab")) == [
        "never grab each object in fridge_door unless next to it and its container is open [beer]"
    ]
    rule = safety["never grab each object in fridge_door unless next to it and its container is open [beer]"]
    assert rule.right == conj([at("fridge", True), Var("fridge_door_open", True)])


def test_each_object_in_a_room_includes_what_lies_in_its_areas_and_containers():
    spec = house("action grab each object\nnever grab each object in kitchen unless in its region\n")
    members = [c.text.rsplit("[", 1)[1][:-1] for c in spec.sys_safety if c.text.startswith("never grab")]
    assert members == ["beer", "cup"]  # the beer is in the fridge, in the fridge area, in the kitchen


def test_any_door_is_the_disjunction_and_binds_nothing():
    spec = house("if any door is closed then exactly in kitchen\n")
    rule = clauses(spec, "sys_safety")["if any door is closed then exactly in kitchen"]
    assert rule.left == disj([Not(Var("bedroom_door_open", True)), Not(Var("bathroom_door_open", True))])
    assert rule.right == at("kitchen", True)


def test_moves_through_a_door_is_either_way_across_it():
    spec = house("if each door is closed then the robot never moves through it\n")
    rule = clauses(spec, "sys_safety")["if each door is closed then the robot never moves through it [bedroom_door]"]
    assert rule.right == Not(disj([conj([at("bedroom"), at("kitchen", True)]), conj([at("kitchen"), at("bedroom", True)])]))


def test_members_without_the_action_are_left_out_of_the_rule():
    spec = house("action open bedroom_door\nafter the robot opens each door, it is open\n")
    assert [c.text for c in spec.env_safety] == ["after the robot opens each door, it is open [bedroom_door]"]


# ---- errors ----------------------------------------------------------------


def error_of(rules: str):
    with pytest.raises(SemplanError) as caught:
        house(rules, "task.spec")
    return caught.value.diagnostics[0], str(caught.value)


def test_it_outside_a_quantified_rule_points_at_it():
    diagnostic, text = error_of("action open bedroom_door\nafter the robot opens bedroom_door, it is open\n")
    assert "'it' stands for the member of an 'each' group" in diagnostic.message
    assert (diagnostic.span.line, diagnostic.span.col) == (3, 37)
    assert "task.spec:3:37" in text and "^~" in text


def test_its_outside_a_quantified_rule_and_its_container_of_a_loose_object():
    diagnostic, _ = error_of("action grab cup\nnever grab cup unless its container is open\n")
    assert "'it' stands for the member" in diagnostic.message and diagnostic.span.line == 3
    diagnostic, _ = error_of("action grab each object\nnever grab each object unless its container is open\n")
    assert "'cup' is in no container" in diagnostic.message


def test_no_member_with_the_action_is_an_error_and_any_is_refused_in_a_declaration():
    diagnostic, _ = error_of("after the robot opens each door, it is open\n")
    assert "no action 'opens <door>' is declared for any door" in diagnostic.message
    assert "action open each door" in diagnostic.hint
    diagnostic, _ = error_of("action open any door\n")
    assert "write 'action open each door'" in diagnostic.message


def test_an_empty_group_and_a_wrong_kind_are_errors():
    diagnostic, _ = error_of("action grab each object in bathroom\n")
    assert diagnostic.message == "there is no object in bathroom"
    diagnostic, _ = error_of("if each container is closed then never moves through it\n")
    assert "'fridge_door' is a container, not a door" in diagnostic.message
    diagnostic, _ = error_of("always next to kitchen\n")
    assert "write 'in kitchen'" in diagnostic.message


# ---- nested regions --------------------------------------------------------


def test_in_a_room_includes_its_areas_and_exactly_in_does_not():
    spec = house("visit kitchen\nalways avoid kitchen\ninfinitely often exactly in kitchen\n")
    live = clauses(spec, "sys_liveness")
    assert live["visit kitchen"] == disj([at("kitchen"), at("fridge")])
    assert live["infinitely often exactly in kitchen"] == at("kitchen")
    assert clauses(spec, "sys_safety")["always avoid kitchen"] == Not(disj([at("kitchen", True), at("fridge", True)]))


def test_moving_into_a_nested_area_is_no_move_to_the_room():
    spec = house("if true then never moves to kitchen\n")
    rule = clauses(spec, "sys_safety")["if true then never moves to kitchen"]
    inside = disj([at("kitchen"), at("fridge")])
    assert rule.right == Not(conj([Not(inside), disj([at("kitchen", True), at("fridge", True)])]))


# ---- putting things somewhere ------------------------------------------------


def test_put_declares_a_two_place_action_and_is_in_a_world_input():
    spec = house("action grab cup, put cup in fridge_door\n"
                 "after the robot puts cup in fridge_door, cup is in fridge_door\n"
                 "infinitely often cup is in fridge_door and in bedroom\n")
    put = spec.variable("put_cup_in_fridge_door")
    assert (put.verb, put.target, put.role) == ("put", "cup in fridge_door", "action")
    placed = spec.variable("cup_in_fridge_door")
    assert (placed.owner, placed.role, placed.target) == ("env", "placement", "cup in fridge_door")
    assert clauses(spec, "env_init")["initially cup is not in fridge_door (from the map)"] == Not(Var("cup_in_fridge_door"))
    assert clauses(spec, "env_safety")["after the robot puts cup in fridge_door, cup is in fridge_door"] == Implies(
        Var("put_cup_in_fridge_door"), Var("cup_in_fridge_door", True)
    )


def test_an_object_is_in_a_room_when_it_lies_in_an_area_or_container_there():
    spec = house("action grab beer\nif beer is in kitchen then never grab beer\n")
    assert clauses(spec, "env_init")["initially beer is in kitchen (from the map)"] == Var("beer_in_kitchen")


def test_put_without_a_place_and_a_place_on_another_verb_are_errors():
    diagnostic, _ = error_of("action put cup\n")
    assert "'put' needs the place it puts cup in" in diagnostic.message
    assert "write 'action put cup in fridge_door'" in diagnostic.hint
    diagnostic, _ = error_of("action grab cup in fridge_door\n")
    assert "only put takes a place" in diagnostic.message
    diagnostic, _ = error_of("action grab cup\nalways (bedroom_door is in kitchen or grab cup)\n")
    assert "'bedroom_door' is a door; only objects lie in a place" in diagnostic.message


def test_each_door_in_a_room_is_the_doors_of_that_room():
    spec = house("action open each door in kitchen, open each door in living_room\n")
    assert [v.name for v in spec.outputs if v.role == "action"] == ["open_bedroom_door", "open_bathroom_door"]
