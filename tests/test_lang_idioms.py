"""The idioms LTLMoP specs are written in, in semplan's own language (issue 22): each construct's GR(1)
clauses, a realizability verdict on a small spec, an error, and the formatter's round trip."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
from shapely.geometry import box

from semplan.errors import SemplanError
from semplan.logic.gr1 import PARTS
from semplan.lsp import analysis
from semplan.lsp.ltl import render
from semplan.logic.expr import Compare, Iff, Implies, Not, Var, conj, disj
from semplan.spec import compile_text
from semplan.spec.format import format_text
from semplan.world.model import Adjacency, Floorplan, Region, Robot
from semplan.synthesis.solver import check_realizable
from test_spec_compile import WORLD, at

#: the first line of the rules, after WORLD
FIRST = WORLD.count("\n") + 1


def spec_of(rules: str, world: str = WORLD):
    return compile_text(world + textwrap.dedent(rules))


def rule_clauses(spec, part: str) -> list:
    """The formulas of ``part`` that came from the rules (not from the world or declarations)."""
    return [c.formula for c in spec.part(part) if c.origin is not None and c.origin.line >= FIRST
            and not c.text.startswith(("movement", "door ", "initially d", "initially x"))]


def error_of(rules: str, world: str = WORLD) -> SemplanError:
    with pytest.raises(SemplanError) as caught:
        spec_of(rules, world)
    return caught.value


def round_trips(text: str) -> str:
    """The canonical form of ``text``, checked to compile to the same clauses as ``text``."""
    formatted = format_text(WORLD + text)
    assert format_text(formatted) == formatted
    before, after = compile_text(WORLD + text), compile_text(formatted)
    assert all([c.formula for c in before.part(p)] == [c.formula for c in after.part(p)] for p in PARTS)
    return formatted[len(WORLD):]


# ---- the previous step and LTLMoP's timing ------------------------------------------------------


def test_was_makes_a_transition_clause_present_tense_reads_the_next_state():
    spec = spec_of("if the robot was in a and did grab x then open d\n")
    assert rule_clauses(spec, "sys_init") == []
    assert rule_clauses(spec, "sys_safety") == [Implies(conj([at("a"), Var("grab_x")]), Var("open_d", True))]
    spec = spec_of("if previously s and the robot was not in b then grab x\n")
    assert rule_clauses(spec, "sys_safety") == [Implies(conj([Var("s"), Not(at("b"))]), Var("grab_x", True))]


def test_a_rule_all_in_the_past_says_so_not_that_it_is_about_the_environment():
    [diagnostic] = error_of("always did grab x implies was in a\n").diagnostics
    assert "about the step before" in diagnostic.message and "environment" not in diagnostic.message
    assert (diagnostic.span.line, diagnostic.span.col) == (FIRST, 1)
    [diagnostic] = error_of("always was in a implies s\n").diagnostics  # the next input: the world's to keep
    assert "only what the environment reports" in diagnostic.message


def test_a_locative_or_a_goal_inside_a_formula_gets_a_hint_that_says_how_to_write_it():
    [diagnostic] = error_of("always near a implies not s\n").diagnostics
    assert diagnostic.hint == "'near a' is a group of regions; to say the robot is there, write 'in near a'"
    [diagnostic] = error_of("if s then visit b\n").diagnostics
    assert "'when <condition>, visit b'" in diagnostic.hint and (diagnostic.span.line, diagnostic.span.col) == (FIRST, 11)


def test_without_was_a_rule_binds_the_first_state_too():
    spec = spec_of("if s then grab x\n")
    assert rule_clauses(spec, "sys_init") == [Implies(Var("s"), Var("grab_x"))]
    assert rule_clauses(spec, "sys_safety") == [Implies(Var("s", True), Var("grab_x", True))]


LTLMOP_TIMING = """\
timing: ltlmop
if s then grab x
never open d unless was in a
assume if the robot was in b then not s
visit a
when was in c, visit b
after the robot grabs x, m
initially not m
"""


def test_ltlmop_timing_binds_next_states_only_and_goals_read_the_current_one():
    spec = spec_of(LTLMOP_TIMING)
    assert rule_clauses(spec, "sys_init") == [Not(Var("m"))]
    assert rule_clauses(spec, "sys_safety") == [
        Implies(Var("s", True), Var("grab_x", True)),
        Implies(Var("open_d", True), at("a")),
        Implies(Var("grab_x"), Var("m", True)),  # 'after' reads its trigger in the step before, as always
    ]
    assert rule_clauses(spec, "env_safety") == [Implies(at("b"), Not(Var("s", True)))]
    assert rule_clauses(spec, "env_init") == []
    assert rule_clauses(spec, "sys_liveness") == [at("a"), Implies(at("c"), at("b"))]


def test_a_goal_that_says_was_reads_the_present_in_the_next_state():
    assert rule_clauses(spec_of("when was in c, visit b\n"), "sys_liveness") == [Implies(at("c"), at("b", True))]


def test_a_move_reads_from_the_current_to_the_next_state_under_both_timings():
    for timing in ("", "timing: ltlmop\n"):
        spec = spec_of(timing + "if was s then never moves to c\n")
        assert rule_clauses(spec, "sys_safety") == [Implies(Var("s"), Not(conj([Not(at("c")), at("c", True)])))]


def test_the_timing_decides_the_verdict_of_a_rule_on_the_first_state():
    rules = "initially not grab x\nif s then grab x\nvisit c\n"
    assert not check_realizable(spec_of(rules)).realizable  # s may hold at step 0, where grab x may not
    assert check_realizable(spec_of("timing: ltlmop\n" + rules)).realizable


def test_the_timing_line_holds_for_its_own_file_only(tmp_path):
    (tmp_path / "rules.spec").write_text("if s then grab x\n")
    main = tmp_path / "main.spec"
    main.write_text(WORLD + 'timing: ltlmop\ninclude "rules.spec"\nif t then open d\n')
    spec = compile_text(main.read_text(), str(main))
    init = [c.text for c in spec.part("sys_init")]
    assert "if s then grab x" in init and "if t then open d" not in init


#: (rules, (line, column) of the error, words of its message)
TENSE_ERRORS = [
    ("if was s then next grab x\n", (FIRST, 15), "already reads the next state (the rule says 'was')"),
    ("timing: ltlmop\nif s then next grab x\n", (FIRST + 1, 11), "the file's timing is ltlmop"),
    ("initially did grab x\n", (FIRST, 11), "'was' has no step before it"),
    ("if was was s then grab x\n", (FIRST, 8), "'was' inside 'was'"),
    ("if was moves to c then grab x\n", (FIRST, 8), "'was' before a move"),
    ("timing: ltl\nvisit a\n", (FIRST, 9), "unknown timing 'ltl'"),
    ("timing: ltlmop\ntiming: semplan\nvisit a\n", (FIRST + 1, 1), "already given"),
]


def test_tense_forms_round_trip():
    text = "Timing : ltlmop\nIf The Robot Was In a And Did grab x Then open d\nnever grab x unless previously s\n"
    assert round_trips(text) == ("timing: ltlmop\nif the robot was in a and did grab x then open d\n"
                                 "never grab x unless previously s\n")


# ---- starts: with false, anywhere, in any of a set ----------------------------------------------

HOUSE = Path(__file__).parents[1] / "maps" / "house.yaml"


def test_with_false_starts_turn_off_every_action_memory_and_sensor():
    spec = spec_of("the robot starts in a with false\nthe environment starts with false\nwhen s or t, grab x\n")
    assert rule_clauses(spec, "sys_init") == [Not(Var("m")), Not(Var("grab_x")), Not(Var("open_d")), at("a")]
    assert rule_clauses(spec, "env_init") == [Not(Var("s")), Not(Var("t"))]
    assert [c.text for c in spec.part("env_init") if c.formula == Not(Var("d_open"))] == []  # the door keeps its state


def test_with_false_decides_verdicts():
    assert check_realizable(spec_of("the robot starts in a\ninitially grab x\nvisit c\n")).realizable
    assert not check_realizable(spec_of("the robot starts in a with false\ninitially grab x\nvisit c\n")).realizable
    guarded = "the robot starts in a\ninitially s implies in c\nvisit c\n"
    assert not check_realizable(spec_of(guarded)).realizable  # the environment may start with s
    assert check_realizable(spec_of(guarded + "the environment starts with false\n")).realizable


def test_a_start_in_any_of_a_set_lets_the_robot_choose():
    rules = "initially s implies in c\nvisit c\n"
    spec = spec_of("the robot starts in any of (a, c)\n" + rules)
    assert rule_clauses(spec, "sys_init")[0] == disj([at("a"), at("c")])
    assert check_realizable(spec).realizable
    assert not check_realizable(spec_of("the robot starts in a\n" + rules)).realizable


def map_spec(tmp_path, rules: str):
    path = tmp_path / "task.spec"
    path.write_text(f'map "{HOUSE}"\nsensor s\n' + rules)
    return compile_text(path.read_text(), str(path))


def test_the_specs_start_replaces_the_maps_and_anywhere_drops_it(tmp_path):
    def starts(rules):
        return [c.formula for c in map_spec(tmp_path, rules + "visit kitchen\n").part("sys_init")]

    assert starts("") == [at("bedroom")]  # where the map puts the robot
    assert starts("the robot starts in any of (kitchen, hallway)\n") == [disj([at("kitchen"), at("hallway")])]
    assert starts("the robot starts anywhere\n") == []
    assert starts("the robot starts anywhere\ninitially in kitchen\n") == [disj([at("kitchen"), at("fridge")])]
    assert starts("the robot starts in any room\n") == [disj([at(r) for r in ("bedroom", "kitchen", "living_room",
                                                                               "bathroom", "hallway")])]


def test_an_initial_location_the_maps_start_breaks_is_an_error_not_an_empty_start(tmp_path):
    with pytest.raises(SemplanError) as caught:
        map_spec(tmp_path, "initially in any of (kitchen, hallway) and not s\nvisit kitchen\n")
    [diagnostic] = caught.value.diagnostics
    assert "the map starts the robot in bedroom" in diagnostic.message and (diagnostic.span.line, diagnostic.span.col) == (3, 11)
    assert map_spec(tmp_path, "initially in any of (kitchen, bedroom)\nvisit kitchen\n").part("sys_init")


#: (rules, (line, column) of the error, words of its message)
START_ERRORS = [
    ("the robot starts in any of (a, b)\ninitially in c\nvisit a\n", (FIRST + 1, 11),
     "starts the robot in a or b, which this initial condition excludes"),
    ("the robot starts in any of (a, b)\ninitially in any of (b, c) and not s\ninitially not in b\nvisit a\n",
     (FIRST + 2, 11), "starts the robot in b, which"),
    ("the robot starts in each of (a, b)\nvisit a\n", (FIRST, 21), "'each' would make one start per member"),
    ("the robot starts in a\nthe robot starts anywhere\nvisit a\n", (FIRST + 1, 1), "the start is already given"),
    ("the robot starts with false\nthe robot starts in a with false\nvisit a\n", (FIRST + 1, 1), "already given"),
    ("the robot starts in z\nvisit a\n", (FIRST, 21), "unknown region 'z'"),
]


def test_start_forms_round_trip():
    text = "The Robot Starts In Any Of (a,c) With False\nthe environment  starts with FALSE\nvisit c\n"
    assert round_trips(text) == "the robot starts in any of (a, c) with false\nthe environment starts with false\nvisit c\n"
    assert round_trips("the robot starts anywhere\nvisit c\n") == "the robot starts anywhere\nvisit c\n"


# ---- stay there, start of, end of ----------------------------------------------------------------

STAY = conj([Implies(at(r), at(r, True)) for r in ("a", "b", "c")])


def test_stay_there_keeps_the_robot_where_it_is():
    assert rule_clauses(spec_of("if s then stay there\n"), "sys_safety") == [Implies(Var("s"), STAY)]
    spec = spec_of("visit c and stay there\n")
    assert rule_clauses(spec, "sys_liveness") == [at("c")]
    assert rule_clauses(spec, "sys_safety") == [Implies(at("c"), STAY)]
    ltlmop = spec_of("timing: ltlmop\nif s then the robot stays there\n")
    assert rule_clauses(ltlmop, "sys_safety") == [Implies(Var("s", True), STAY)]


def test_stay_there_decides_a_verdict():
    assert check_realizable(spec_of("the robot starts in b\nvisit c\nvisit b\n")).realizable
    assert not check_realizable(spec_of("the robot starts in b\nvisit c and stay there\nvisit b\n")).realizable


def test_start_of_and_end_of_are_edges():
    spec = spec_of("if start of s or end of grab x then next open d\nwhen beginning of t, grab x\n")
    assert rule_clauses(spec, "sys_safety") == [
        Implies(disj([conj([Not(Var("s")), Var("s", True)]), conj([Var("grab_x"), Not(Var("grab_x", True))])]),
                Var("open_d", True))]
    assert rule_clauses(spec, "sys_liveness") == [Implies(conj([Not(Var("t")), Var("t", True)]), Var("grab_x"))]


def test_an_edge_decides_a_verdict():
    # the robot must open d the step after s rises; it cannot when it stands in c, far from the door
    rules = "the robot starts in c\nassume always t\nif start of s then next in a\nvisit c\n"
    assert not check_realizable(spec_of(rules)).realizable
    assert check_realizable(spec_of(rules.replace("start of s", "start of t"))).realizable


#: (rules, (line, column) of the error, words of its message)
STAY_AND_EDGE_ERRORS = [
    ("if s then next stay there\n", (FIRST, 16), "'next' before 'stay there'"),
    ("if was start of s then grab x\n", (FIRST, 8), "'was' before 'start of'"),
    ("if next end of s then grab x\n", (FIRST, 9), "'next' before 'end of'"),
    ("if start of next s then grab x\n", (FIRST, 13), "'next' inside 'next'"),
]


def test_stay_and_edge_forms_round_trip():
    assert round_trips("If START OF s Then Stay There\nvisit c  and stay there\n") == (
        "if start of s then stay there\nvisit c and stay there\n")


# ---- memories: set, reset, toggled -----------------------------------------------------------


def test_set_and_reset_give_the_memorys_next_value_reset_winning():
    spec = spec_of("m is set on s and in a, reset on grab x\nvisit a\n")
    # the step's events: the sensor as the robot moves (next), the robot's own variables as they were
    assert rule_clauses(spec, "sys_safety") == [
        Iff(Var("m", True), conj([Not(Var("grab_x")), disj([conj([Var("s", True), at("a")]), Var("m")])]))]
    assert rule_clauses(spec_of("m is set on s\nvisit a\n"), "sys_safety") == [
        Iff(Var("m", True), disj([Var("s", True), Var("m")]))]
    for timing in ("", "timing: ltlmop\n"):  # the same under both timings
        assert rule_clauses(spec_of(timing + "m is toggled on t\nvisit a\n"), "sys_safety") == [
            Iff(Var("m", True), Not(Iff(Var("m"), Var("t", True))))]


def test_a_memory_decides_a_verdict():
    # once s was seen the robot must keep out of a, which it must visit: unless something resets the memory
    rules = "assume always d is open\ninitially not m\nif m then not in a\nvisit a\nvisit c\n"
    assert check_realizable(spec_of(rules)).realizable
    assert not check_realizable(spec_of("m is set on s\n" + rules)).realizable
    fair_reset = "m is set on s, reset on t\nassume infinitely often t\n"
    assert check_realizable(spec_of(fair_reset + rules)).realizable
    assert not check_realizable(spec_of(fair_reset.replace("reset on t", "reset on t and s") + rules)).realizable


#: (rules, (line, column) of the error, words of its message)
MEMORY_ERRORS = [
    ("s is set on t\nvisit a\n", (FIRST, 1), "'s' is a sensor"),
    ("grab_x is toggled on t\nvisit a\n", (FIRST, 1), "'grab_x' is an action"),
    ("q is set on t\nvisit a\n", (FIRST, 1), "'q' is not declared"),
    ("m is set on was s\nvisit a\n", (FIRST, 13), "'was' has no step before it"),
    ("m is set on s and reset on t\nvisit a\n", (FIRST, 28), "unexpected 't'"),
    ("m is set on s and reset on in a\nvisit a\n", (FIRST, 19), "no action 'reset on in a'"),
]


def test_memory_forms_round_trip():
    assert round_trips("m IS SET ON s ,Reset On grab x\nm is toggled when t\nvisit a\n") == (
        "m is set on s, reset on grab x\nm is toggled when t\nvisit a\n")


# ---- named groups of regions ------------------------------------------------------------------------

GROUP_ERRORS = [
    ("group corners is a, z\nvisit a\n", (FIRST, 21), "unknown region 'z'"),
    ("group corners is a, d\nvisit a\n", (FIRST, 21), "'d' is a door, not a region"),
    ("group corners is a, c\ngroup g: corners, a\nvisit a\n", (FIRST + 1, 19), "'a' is listed twice"),
    ("group s is a\nvisit a\n", (FIRST, 7), "'s' is already declared"),
]


def test_a_named_group_stands_for_its_regions_with_all_any_and_each():
    spec = spec_of("group corners is a, c\nvisit all corners\nwhen s, go to any corners\n"
                   "if in corners then next grab x\nthe robot starts in any corners\n")
    assert rule_clauses(spec, "sys_liveness") == [at("a"), at("c"), Implies(Var("s"), disj([at("a"), at("c")]))]
    assert rule_clauses(spec, "sys_safety") == [Implies(disj([at("a"), at("c")]), Var("grab_x", True))]
    assert rule_clauses(spec, "sys_init") == [disj([at("a"), at("c")])]
    each = spec_of("group corners is a, c\nvisit each of corners\npatrol corners\n")
    assert rule_clauses(each, "sys_liveness") == [at("a"), at("c")] * 2


def test_all_and_any_of_a_group_differ_in_realizability():
    rules = "group corners is b, c\nthe robot starts in b\ninitially d is closed\nassume always d is closed\n"
    assert check_realizable(spec_of(rules + "visit all corners\n")).realizable
    assert not check_realizable(spec_of(rules.replace("b, c", "a, c") + "visit all corners\n")).realizable
    assert check_realizable(spec_of(rules.replace("b, c", "a, c") + "visit any corners\n")).realizable


def test_group_forms_round_trip():
    assert round_trips("Group corners Is a,c\nVisit All corners\nvisit any corners\n") == (
        "group corners is a, c\nvisit all corners\nvisit any corners\n")



# ---- equality of two variables ------------------------------------------------------------------

EQUALITY_ERRORS = [
    ("environment variable target: a, b\nwhen s, location = target\n", (FIRST + 1, 20), "over the same values"),
    ("environment variable target: a, b, c\nwhen s, location < target\n", (FIRST + 1, 9), "with = or != only"),
    ("environment variable target: a, b, c\nalways location = s\n", (FIRST + 1, 19), "over the same values"),
]


def same_place(primed: bool = False):
    return disj([conj([at(r, primed), Compare("target", "==", r, primed)]) for r in ("a", "b", "c")])


def test_two_variables_over_the_same_values_are_equal_when_they_agree():
    spec = spec_of("environment variable target: a, b, c\nwhen s, location = target\nnever location is not target\n")
    assert rule_clauses(spec, "sys_liveness") == [Implies(Var("s"), same_place())]
    assert rule_clauses(spec, "sys_safety") == [Not(Not(same_place(True)))]


def test_two_variables_over_the_same_values_listed_in_another_order_are_equal_when_they_agree():
    spec = spec_of("environment variable target: c, a, b\nwhen s, location = target\n")
    listed = spec_of("environment variable target: a, b, c\nwhen s, location = target\n")
    assert rule_clauses(spec, "sys_liveness") == rule_clauses(listed, "sys_liveness") != []


def test_equality_decides_a_verdict():
    # the robot follows a target that moves to a neighbouring region, or jumps anywhere
    rules = ("environment variable target: a, b, c\ninitially target = b\nthe robot starts in b\n"
             "assume always d is open\nalways location = target\n")
    follow = "assume if target is a then next (target is a or target is b)\nassume if target is c then next (target is c or target is b)\n"
    assert check_realizable(spec_of(rules + follow + "visit a\n" + "assume infinitely often target is a\n")).realizable
    assert not check_realizable(spec_of(rules + "visit a\n")).realizable


def test_equality_round_trips():
    assert round_trips("environment variable target: a, b, c\nwhen s, location=target\n") == (
        "environment variable target: a, b, c\nwhen s, location = target\n")



# ---- inline LTL --------------------------------------------------------------------------------

LTL_ERRORS = [
    ('ltl "[]<>(cc)"\n', (FIRST, 11), "unknown proposition 'cc'"),
    ('ltl "<>(c)"\n', (FIRST, 6), "'<>' here is not GR(1)"),
    ('ltl "[](s -> <>c)"\n', (FIRST, 14), "'<>' here is not GR(1)"),
    ('ltl "[]<>[](c)"\n', (FIRST, 10), "'[]' here is not GR(1)"),
    ('ltl "[](next(next(m)))"\nvisit a\n', (FIRST, 14), "'next' inside 'next'"),
    ('ltl "next(m)"\n', (FIRST, 11), "describes the first state"),
    ('ltl "[](s &)"\n', (FIRST, 12), "expected a proposition"),
    ('ltl "s # t"\n', (FIRST, 8), "unexpected character '#'"),
    ('ltl "[](s)"\n', (FIRST, 1), "the robot cannot make this true"),
    ('assume ltl "[](next(grab_x))"\nvisit a\n', (FIRST, 21), "cannot constrain what the robot does next"),
]


def test_inline_ltl_goes_to_the_parts_its_conjuncts_belong_to():
    spec = spec_of('ltl "[]<>(c) & [](s -> next(grab_x)) & !m"\nassume ltl "[](e.s -> next(!t)) & []<>(t | s)"\n')
    assert rule_clauses(spec, "sys_liveness") == [at("c")]
    assert rule_clauses(spec, "sys_safety") == [Implies(Var("s"), Var("grab_x", True))]
    assert rule_clauses(spec, "sys_init") == [Not(Var("m"))]
    assert rule_clauses(spec, "env_safety") == [Implies(Var("s"), Not(Var("t", True)))]
    assert rule_clauses(spec, "env_liveness") == [disj([Var("t"), Var("s")])]
    invariant = spec_of('ltl "[](!c) & []<>(a)"\n')
    assert rule_clauses(invariant, "sys_init") == [Not(at("c"))] and rule_clauses(invariant, "sys_safety") == [
        Not(at("c", True))]


def test_an_inline_ltl_error_underlines_the_whole_operator():
    [diagnostic] = error_of('ltl "[](s -> <>c)"\n').diagnostics
    assert diagnostic.span.end_col - diagnostic.span.col == 2


def test_inline_ltl_decides_a_verdict():
    assert check_realizable(spec_of('the robot starts in b\nltl "[]<>(b) & []<>(c)"\n')).realizable
    assert not check_realizable(spec_of('the robot starts in b\nltl "[]<>(b) & []<>(c) & [](!c)"\n')).realizable


def test_inline_ltl_round_trips():
    assert round_trips('LTL  "[]<>(c)"\nAssume Ltl "[]<>(s)"\n') == 'ltl "[]<>(c)"\nassume ltl "[]<>(s)"\n'



# ---- locatives from the map's geometry ----------------------------------------------------------

#: a row a | b | c (2 m squares, open passages), and a long room d 1 m above them, reached from c
ROW = Floorplan(
    path="row.yaml",
    regions=(Region("a", box(0, 0, 2, 2), "room"), Region("b", box(2, 0, 4, 2), "room"),
             Region("c", box(4, 0, 6, 2), "room"), Region("d", box(0, 3, 6, 5), "room"),
             Region("nook", box(0.2, 0.2, 0.8, 0.8), "area", parent="a")),
    robot=Robot(0.2, (3, 1)),
    adjacency=(Adjacency("a", "b"), Adjacency("b", "c"), Adjacency("c", "d"), Adjacency("a", "nook")),
)


def on_row(rules: str):
    return compile_text("sensor s\n" + rules, "row.spec", floorplan=ROW)


def goal_regions(rules: str) -> list[str]:
    [goal] = [c.formula for c in on_row(rules).part("sys_liveness")]
    return [leaf.value for leaf in (goal.args if hasattr(goal, "args") else (goal,))]


def test_locatives_are_found_from_the_polygons():
    assert goal_regions("visit between a and c\n") == ["b"]  # overlaps the hull of a and c
    assert goal_regions("visit between a and d\n") == ["b", "c"]  # the hull's slant edge cuts through both
    assert goal_regions("visit within 0.5 of a\n") == ["b"]  # the nook inside a is a's own
    assert goal_regions("visit within 1 of a\n") == ["b", "d"]
    assert goal_regions("visit within 1.5 of nook\n") == ["b"]  # a holds the nook: not beside it
    assert goal_regions("visit near a\n") == ["b", "d"]  # d is 1 m away, within NEAR_METRES
    assert goal_regions("visit near d\n") == ["a", "nook", "b", "c"]  # "in" takes in the areas of a, as always


def test_a_locative_decides_a_verdict():
    rules = "the robot starts in c\nalways avoid within {} of a\nvisit d\n"
    assert check_realizable(on_row(rules.format("0.5"))).realizable  # out of b, which the robot never needs
    assert not check_realizable(on_row(rules.format(1))).realizable  # out of b and d, the goal


def test_locative_errors_are_positioned():
    with pytest.raises(SemplanError) as caught:
        on_row("visit between a and b\n")
    [diagnostic] = caught.value.diagnostics
    assert "no region of the map is between a and b" in diagnostic.message and diagnostic.span.col == 7
    [diagnostic] = error_of("visit near a\n").diagnostics
    assert "has no map" in diagnostic.message and (diagnostic.span.line, diagnostic.span.col) == (FIRST, 7)
    with pytest.raises(SemplanError) as caught:
        on_row("visit within 2 of zz\n")
    assert "unknown region 'zz'" in caught.value.diagnostics[0].message
    with pytest.raises(SemplanError) as caught:
        on_row("visit within -1 of a\n")
    assert "at least 0 metres" in caught.value.diagnostics[0].message


def test_locative_forms_round_trip():
    text = "Visit Between a And c\nalways avoid WITHIN 1.5 Of nook\nwhen s, go to near  c\n"
    formatted = format_text(text)
    assert formatted == "visit between a and c\nalways avoid within 1.5 of nook\nwhen s, go to near c\n"
    assert format_text(formatted) == formatted
    assert all([c.formula for c in on_row(text).part(p)] == [c.formula for c in on_row(formatted).part(p)]
               for p in PARTS)


ERRORS = (TENSE_ERRORS + START_ERRORS + STAY_AND_EDGE_ERRORS + MEMORY_ERRORS + GROUP_ERRORS + EQUALITY_ERRORS
          + LTL_ERRORS)


@pytest.mark.parametrize(("rules", "where", "message"), ERRORS)
def test_errors_are_positioned(rules, where, message):
    diagnostic, *_notes = error_of(rules).diagnostics
    assert (diagnostic.span.line, diagnostic.span.col) == where and message in diagnostic.message
    if "reset on" in rules:  # LTLMoP's "and reset on": the hint says to write a comma
        assert "'m is set on A, reset on B'" in diagnostic.hint


def test_a_keyword_in_place_of_a_name_says_so():
    [diagnostic] = error_of("if end then in a\n", WORLD.replace("sensor s, t", "sensor end")).diagnostics
    assert "'end' is a word of the language here" in diagnostic.hint


def test_the_language_server_knows_a_named_group(tmp_path):
    path = tmp_path / "main.spec"
    text = WORLD + "group corners is a, c\nvisit all corners\n"
    table = analysis.symbol_table(text, str(path), analysis.FloorplanCache())
    assert "corners" in {s.name for s in analysis.completions(table, "visit all ", 11)}
    found = analysis.definition(table, "visit all corners", FIRST + 1, 12)
    assert (found.line, found.col) == (FIRST, 7)
    assert analysis.hover_text(None, table, str(path), "visit all corners", FIRST + 1, 12)


# ---- an LTLMoP example, translated by hand --------------------------------------------------------

#: LTLMoP's firefighting example (examples/firefighting at its HEAD), sentence for sentence in semplan's idioms;
#: its regions and adjacency as LTLMoP's decomposition has them
FIREFIGHTING = """\
timing: ltlmop
regions porch, dining, deck, living, kitchen, bedroom
porch connects to living, kitchen
dining connects to living, kitchen
deck connects to kitchen, bedroom
living connects to bedroom
sensor person, hazardous_item
action pick_up, drop, radio
memory carrying_item
the environment starts with false
the robot starts in porch with false
assume if the robot was in porch then not hazardous_item
assume if the robot was in porch then not person
do pick_up iff (hazardous_item and not carrying_item)
if pick_up then stay there
carrying_item is set on pick_up, reset on drop
do drop iff (in porch and carrying_item)
if was not carrying_item then not in porch
do radio iff person
if radio or was radio then stay there
group rooms is living, bedroom, deck, kitchen, dining
when not carrying_item and not radio, visit all rooms
when carrying_item and not radio, visit porch
"""


def test_ltlmops_firefighting_compiles_as_ltlmop_compiled_it():
    """The clauses of LTLMoP's own firefighting.ltl (its region bits read as regions), and its verdict: realizable."""
    spec = compile_text(FIREFIGHTING, "firefighting.spec")
    regions = ("porch", "dining", "deck", "living", "kitchen", "bedroom")
    stay = " & ".join(f"(location = {r} -> X(location = {r}))" for r in regions)
    rules = {part: [render(c.formula) for c in spec.part(part) if c.origin and not c.text.startswith("movement")]
             for part in PARTS}
    assert rules["env_init"] == ["!person", "!hazardous_item"]
    assert rules["env_safety"] == ["location = porch -> !X hazardous_item", "location = porch -> !X person"]
    assert rules["sys_init"] == ["!pick_up", "!drop", "!radio", "!carrying_item", "location = porch"]
    assert rules["sys_safety"] == [
        "X pick_up <-> X hazardous_item & !X carrying_item",
        f"X pick_up -> {stay}",
        "X carrying_item <-> !drop & (pick_up | carrying_item)",  # LTLMoP's four clauses, in one
        "X drop <-> X(location = porch) & X carrying_item",
        "!carrying_item -> !X(location = porch)",
        "X radio <-> X person",
        f"X radio | radio -> {stay}",
    ]
    assert rules["sys_liveness"] == [f"!carrying_item & !radio -> location = {r}"
                                     for r in ("living", "bedroom", "deck", "kitchen", "dining")] + [
        "carrying_item & !radio -> location = porch"]
    assert check_realizable(spec).realizable


def test_the_editor_grammar_scopes_the_new_words_and_decimal_distances():
    from test_lsp_editors import scopes

    assert ("1.5", "constant.numeric.decimal.semplan") in scopes("avoid within 1.5 of b")
    assert ("5", "constant.numeric.integer.semplan") in scopes("environment variable x: 0..5")
    words = {text: scope for text, scope in scopes("if the robot was in a then stay there")}
    assert words["was"] != "variable.other.semplan" and words["stay"] != "variable.other.semplan"


#: the beer errand under LTLMoP's timing, beside the house rules under semplan's: a start set, 'with false',
#: a memory, 'was' and 'stay there'
LTLMOP_BEER = f"""\
map "{HOUSE}"
timing: ltlmop
include "{HOUSE.parents[1] / 'specs' / 'house-rules.spec'}"
sensor has_beer
action grab beer
memory got_it
the robot starts in any of (bedroom, kitchen) with false
the environment starts with false
got_it is set on has_beer
assume if was has_beer then has_beer
infinitely often, if the robot grabs beer while fridge_door is open, has_beer
never grab beer unless was in fridge and fridge_door is open
when in fridge and fridge_door is open and not has_beer, grab beer
when not has_beer, go to fridge
if has_beer and was in bedroom then stay there
infinitely often (has_beer and in bedroom)
"""


def test_an_ltlmop_timed_errand_runs_to_its_task_in_the_house(tmp_path):
    from semplan.execution import simulate
    from semplan.execution.scenario import Scenario
    from semplan.motion.roadmap import Roadmap
    from semplan.synthesis.solver import synthesize
    from semplan.world.loader import load_floorplan

    path = tmp_path / "errand.spec"
    path.write_text(LTLMOP_BEER)
    spec = compile_text(LTLMOP_BEER, str(path))
    # the house rules keep semplan's timing: their invariant binds the first state too
    assert "never open each container unless next to it [fridge_door]" in [c.text for c in spec.sys_init]
    assert "never grab beer unless was in fridge and fridge_door is open" not in [c.text for c in spec.sys_init]
    result = synthesize(spec, counterstrategy=False)
    assert result.realizable
    floorplan = load_floorplan(str(HOUSE))
    trace = simulate(result.strategy, floorplan, Roadmap.build(floorplan, samples=600, k=10, seed=0), Scenario(), seed=1)
    assert trace.stop == "settled" and trace.final_world["region"] == "bedroom"
    assert trace.final_world["objects"]["beer"] == "robot"
