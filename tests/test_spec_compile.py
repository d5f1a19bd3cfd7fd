"""Every construct of the spec language -> the exact GR(1) clauses it must produce."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
from shapely.geometry import LineString, box

from semplan.errors import SourceSpan
from semplan.logic.expr import FALSE, TRUE, Compare, Iff, Implies, Not, Var, conj, disj
from semplan.logic.gr1 import BoolDomain, EnumDomain, IntDomain
from semplan.spec import compile_text, parse_text
from semplan.world.model import Adjacency, Container, Door, Floorplan, Region, Robot, WorldObject

#: a small declared world: a -d- b - c
WORLD = """\
regions a, b, c
b connects to c
door d between a and b
sensor s, t
memory m
action grab x, open d
object x in c
"""


def spec_of(rules: str, world: str = WORLD, **kwargs):
    return compile_text(world + textwrap.dedent(rules), **kwargs)


def clauses(spec, part: str, text: str) -> list:
    """The formulas of ``part`` that came from the rule written as ``text``."""
    return [c.formula for c in spec.part(part) if c.text == text]


def at(region: str, primed: bool = False) -> Compare:
    return Compare("location", "==", region, primed)


def x(name: str) -> Var:
    return Var(name, True)


# ---- declarations and the world ---------------------------------------------


def test_declarations_make_typed_variables_with_roles():
    spec = spec_of("robot variable mode: idle, busy\nenvironment variable battery: 0..5\nrobot variable flag\nwhen s, visit c\n")
    v = spec.variable
    assert v("location").domain == EnumDomain(("a", "b", "c")) and v("location").role == "location"
    assert (v("d_open").owner, v("d_open").role, v("d_open").target) == ("env", "openable", "d")
    assert (v("s").owner, v("s").role) == ("env", "sensor")
    assert (v("m").owner, v("m").role) == ("sys", "memory")
    grab = v("grab_x")
    assert (grab.owner, grab.role, grab.verb, grab.target) == ("sys", "action", "grab", "x")
    assert v("open_d").verb == "open" and v("open_d").target == "d"
    assert v("mode").domain == EnumDomain(("idle", "busy")) and v("mode").owner == "sys"
    assert v("battery").domain == IntDomain(0, 5) and v("battery").owner == "env"
    assert v("flag").domain == BoolDomain() and v("flag").role == "variable"
    assert v("grab_x").origin == SourceSpan("<string>", 6, 8, 6, 14)


def test_movement_and_doors_follow_the_connections():
    spec = spec_of("")
    safety = {c.text: c.formula for c in spec.sys_safety}
    assert safety["movement: a connects to b"] == Implies(at("a"), disj([at("a", True), at("b", True)]))
    assert safety["movement: b connects to c, a"] == Implies(
        at("b"), disj([at("b", True), at("c", True), at("a", True)])
    )
    assert safety["movement: c connects to b"] == Implies(at("c"), disj([at("c", True), at("b", True)]))
    assert safety["door d closed blocks a -> b"] == Implies(
        conj([at("a"), Not(Var("d_open"))]), Compare("location", "!=", "b", True)
    )
    assert safety["door d closed blocks b -> a"] == Implies(
        conj([at("b"), Not(Var("d_open"))]), Compare("location", "!=", "a", True)
    )
    # a declared door starts open unless the spec says otherwise
    assert [c.formula for c in spec.env_init] == [Var("d_open")]


def test_floorplan_world_gives_start_region_and_initial_door_states():
    square = box(0, 0, 4, 4)
    plan = Floorplan(
        path="plan.yaml",
        regions=(
            Region("hall", square, "room"),
            Region("nook", box(0, 0, 1, 1), "area", parent="hall"),
            Region("room2", box(4, 0, 8, 4), "room"),
        ),
        doors=(Door("gate", ("hall", "room2"), LineString([(4, 1), (4, 2)]), initially_open=False),),
        containers=(Container("box_lid", "nook", initially_open=True, holds=("ball",)),),
        objects=(WorldObject("ball", "box_lid"),),
        robot=Robot(0.2, (0.5, 0.5)),
        adjacency=(Adjacency("hall", "nook"), Adjacency("hall", "room2", "gate")),
    )
    spec = compile_text("sensor has_ball\naction grab ball\nvisit any room\n", floorplan=plan)
    assert spec.variable("location").domain == EnumDomain(("hall", "nook", "room2"))
    assert [c.formula for c in spec.sys_init] == [at("nook")]  # the smallest region holding the start
    # nothing reads the lid of the box or the sensor: they are left out, with their initial states
    assert [c.formula for c in spec.env_init] == [Not(Var("gate_open"))]
    assert [(v["name"], v["why"]) for v in spec.metadata["left_out"]] == [
        ("box_lid_open", "no rule reads it"), ("has_ball", "no rule reads it"),
    ]
    # a room includes the areas nested in it
    assert clauses(spec, "sys_liveness", "visit any room") == [disj([at("hall"), at("nook"), at("room2")])]
    assert spec.metadata["map"].endswith("plan.yaml") and spec.metadata["includes"] == []


def test_spec_declaring_world_next_to_a_map_is_refused():
    plan = Floorplan(path="p.yaml", regions=(Region("r", box(0, 0, 1, 1), "room"),), robot=Robot(0.1, (0.5, 0.5)))
    with pytest.raises(Exception, match="the world comes from the map"):
        compile_text("regions k\n", floorplan=plan)


# ---- initial conditions ---------------------------------------------------------


def test_start_and_initially_split_by_owner_and_override_the_door_default():
    spec = spec_of("the robot starts in b\ninitially d is closed and not s and not m\nwhen s, visit c\n")
    text = "initially d is closed and not s and not m"
    assert [c.formula for c in spec.env_init] == [Not(Var("d_open")), Not(Var("s"))]
    assert clauses(spec, "sys_init", "the robot starts in b") == [at("b")]
    assert clauses(spec, "sys_init", text) == [Not(Var("m"))]


#: the shipped house: bedroom_door starts closed, bathroom_door open; the robot starts in the bedroom
HOUSE_MAP = f'map "{Path(__file__).resolve().parents[1] / "maps" / "house.yaml"}"\n'
#: realizable only from the house's start: the robot is in the bedroom, so bedroom_door must not start open
DOORS_STAY_SHUT = HOUSE_MAP + """\
assume never (bedroom_door is open and bathroom_door is open)
assume if bedroom_door is closed then next bedroom_door is closed
never bedroom_door is open unless in kitchen
visit bedroom
"""


def test_an_assumption_about_a_door_keeps_the_maps_initial_state():
    from semplan.synthesis.solver import check_realizable

    spec = compile_text(DOORS_STAY_SHUT)
    env_init = {c.text: c.formula for c in spec.env_init}
    assert env_init["initially bedroom_door is closed (from the map)"] == Not(Var("bedroom_door_open"))
    assert env_init["initially bathroom_door is open (from the map)"] == Var("bathroom_door_open")
    assert env_init["assume never (bedroom_door is open and bathroom_door is open)"] == Not(
        conj([Var("bedroom_door_open"), Var("bathroom_door_open")])
    )
    # from the house's start the door stays shut; were the doors' starts free (as the assumption alone
    # allows), the environment would start with bedroom_door open while the robot is in the bedroom
    assert check_realizable(spec).realizable


def test_an_initially_rule_replaces_the_maps_initial_state():
    from semplan.synthesis.solver import check_realizable

    spec = compile_text(DOORS_STAY_SHUT + "initially bedroom_door is open and bathroom_door is closed\n")
    texts = [c.text for c in spec.env_init]
    assert texts.count("initially bedroom_door is open and bathroom_door is closed") == 2
    assert not any(t.endswith("(from the map)") for t in texts)
    assert not check_realizable(spec).realizable


def test_keywords_are_case_insensitive_and_a_full_stop_may_end_a_rule():
    spec = spec_of("The robot starts in b.\nAlways Not s Or m.\n")
    assert clauses(spec, "sys_init", "The robot starts in b") == [at("b")]
    assert clauses(spec, "sys_safety", "Always Not s Or m") == [disj([Not(x("s")), x("m")])]


# ---- safety -------------------------------------------------------------------------


def test_invariant_holds_initially_and_at_every_next_state():
    spec = spec_of("always not (grab x and open d)\n")
    text = "always not (grab x and open d)"
    assert clauses(spec, "sys_init", text) == [Not(conj([Var("grab_x"), Var("open_d")]))]
    assert clauses(spec, "sys_safety", text) == [Not(conj([x("grab_x"), x("open_d")]))]


def test_rule_with_next_is_kept_as_written():
    spec = spec_of("if s then next m\nalways (next m iff (m or grab x))\n")
    assert clauses(spec, "sys_safety", "if s then next m") == [Implies(Var("s"), x("m"))]
    assert clauses(spec, "sys_init", "if s then next m") == []
    assert clauses(spec, "sys_safety", "always (next m iff (m or grab x))") == [
        Iff(x("m"), disj([Var("m"), Var("grab_x")]))
    ]


def test_never_unless_and_never():
    spec = spec_of("never grab x unless in c and d is open\nnever m\ndo grab x\n")
    assert clauses(spec, "sys_safety", "never grab x unless in c and d is open") == [
        Implies(x("grab_x"), conj([at("c", True), x("d_open")]))
    ]
    assert clauses(spec, "sys_safety", "never m") == [Not(x("m"))]
    assert clauses(spec, "sys_safety", "do grab x") == [x("grab_x")]


def test_avoid_forms():
    spec = spec_of("always avoid c\navoid any of a, c\n")
    assert clauses(spec, "sys_safety", "always avoid c") == [Not(at("c", True))]
    assert clauses(spec, "sys_init", "always avoid c") == [Not(at("c"))]
    assert clauses(spec, "sys_safety", "avoid any of a, c") == [Not(disj([at("a", True), at("c", True)]))]


def test_moves_forms_span_this_step_and_the_next():
    spec = spec_of(
        "if d is closed then the robot never moves from a to b\n"
        "if s then the robot never moves to c\n"
        "if t then never moves from any of (b, c)\n"
    )
    assert clauses(spec, "sys_safety", "if d is closed then the robot never moves from a to b") == [
        Implies(Not(Var("d_open")), Not(conj([at("a"), at("b", True)])))
    ]
    assert clauses(spec, "sys_safety", "if s then the robot never moves to c") == [
        Implies(Var("s"), Not(conj([Not(at("c")), at("c", True)])))
    ]
    assert clauses(spec, "sys_safety", "if t then never moves from any of (b, c)") == [
        Implies(Var("t"), Not(conj([disj([at("b"), at("c")]), Not(disj([at("b", True), at("c", True)]))])))
    ]


def test_if_then_avoid_and_the_robot_is_not_in():
    spec = spec_of("if s then avoid c\nif the robot is not in a then next not m implies t\n")
    assert clauses(spec, "sys_safety", "if s then avoid c") == [Implies(x("s"), Not(at("c", True)))]
    assert clauses(spec, "sys_safety", "if the robot is not in a then next not m implies t") == [
        Implies(Not(at("a")), Implies(Not(x("m")), Var("t")))
    ]


def test_after_is_an_assumption_when_only_the_world_answers():
    spec = spec_of("after the robot opens d, d is open\nafter the robot grabs x, m\n")
    assert clauses(spec, "env_safety", "after the robot opens d, d is open") == [Implies(Var("open_d"), x("d_open"))]
    assert clauses(spec, "sys_safety", "after the robot grabs x, m") == [Implies(Var("grab_x"), x("m"))]


def test_assumptions_invariant_and_transition():
    spec = spec_of("assume always not (s and t)\nassume if s then next s\nassume s or t\n")
    assert clauses(spec, "env_init", "assume always not (s and t)") == [Not(conj([Var("s"), Var("t")]))]
    assert clauses(spec, "env_safety", "assume always not (s and t)") == [Not(conj([x("s"), x("t")]))]
    assert clauses(spec, "env_safety", "assume if s then next s") == [Implies(Var("s"), x("s"))]
    assert clauses(spec, "env_safety", "assume s or t") == [disj([x("s"), x("t")])]


def test_comparisons_on_finite_domains():
    spec = spec_of(
        "robot variable mode: idle, busy, charging\nenvironment variable battery: 0..5\n"
        "if battery < 2 then next mode is charging\nalways mode is not idle or battery >= 3\n"
    )
    assert clauses(spec, "sys_safety", "if battery < 2 then next mode is charging") == [
        Implies(Compare("battery", "<", 2), Compare("mode", "==", "charging", True))
    ]
    assert clauses(spec, "sys_safety", "always mode is not idle or battery >= 3") == [
        disj([Compare("mode", "!=", "idle", True), Compare("battery", ">=", 3, True)])
    ]


def test_constants_and_while():
    spec = spec_of("always true\nif s while m then false\n")
    assert clauses(spec, "sys_safety", "always true") == [TRUE]
    assert clauses(spec, "sys_safety", "if s while m then false") == [Implies(conj([x("s"), x("m")]), FALSE)]


# ---- liveness -----------------------------------------------------------------------


def test_goals():
    spec = spec_of(
        "visit c\ngo to b\nwhen not s, go to c\nwhen in c and not t, grab x\ninfinitely often m or in a\n"
    )
    assert clauses(spec, "sys_liveness", "visit c") == [at("c")]
    assert clauses(spec, "sys_liveness", "go to b") == [at("b")]
    assert clauses(spec, "sys_liveness", "when not s, go to c") == [Implies(Not(Var("s")), at("c"))]
    assert clauses(spec, "sys_liveness", "when in c and not t, grab x") == [
        Implies(conj([at("c"), Not(Var("t"))]), Var("grab_x"))
    ]
    assert clauses(spec, "sys_liveness", "infinitely often m or in a") == [disj([Var("m"), at("a")])]


def test_patrol_and_each_make_one_goal_per_region():
    spec = spec_of("patrol a, c\nvisit each of b, c\nwhen s, visit each room\n")
    assert [c.formula for c in spec.sys_liveness if c.text.startswith("patrol")] == [at("a"), at("c")]
    assert [c.text for c in spec.sys_liveness if c.text.startswith("visit")] == [
        "visit each of b, c [b]", "visit each of b, c [c]"
    ]
    assert [c.formula for c in spec.sys_liveness if c.text.startswith("when")] == [
        Implies(Var("s"), at(r)) for r in ("a", "b", "c")
    ]


def test_each_in_a_safety_rule_and_any_room():
    spec = spec_of("if s then never moves to each of (a, c)\nnever grab x unless in any room\n")
    assert [c.formula for c in spec.sys_safety if c.text.startswith("if s")] == [
        Implies(Var("s"), Not(conj([Not(at(r)), at(r, True)]))) for r in ("a", "c")
    ]
    assert clauses(spec, "sys_safety", "never grab x unless in any room") == [
        Implies(x("grab_x"), disj([at("a", True), at("b", True), at("c", True)]))
    ]


def test_fairness_may_read_the_robot_and_the_next_state():
    spec = spec_of(
        "infinitely often, if the robot grabs x while d is open, s\nassume infinitely often not t\n"
        "infinitely often not s\n"
    )
    assert clauses(spec, "env_liveness", "infinitely often, if the robot grabs x while d is open, s") == [
        Implies(conj([Var("grab_x"), Var("d_open")]), x("s"))
    ]
    assert clauses(spec, "env_liveness", "assume infinitely often not t") == [Not(Var("t"))]
    # only the environment controls s: an assumption even without "assume"
    assert clauses(spec, "env_liveness", "infinitely often not s") == [Not(Var("s"))]


# ---- includes -----------------------------------------------------------------------


def test_includes_are_spliced_once_and_recorded(tmp_path):
    (tmp_path / "world.spec").write_text(WORLD)
    (tmp_path / "lib.spec").write_text('include "world.spec"\nafter the robot opens d, d is open\n')
    (tmp_path / "other.spec").write_text('include "world.spec"\n')
    main = tmp_path / "task.spec"
    main.write_text('include "lib.spec"\ninclude "other.spec"\nvisit c\n')
    from semplan.spec import compile_file

    spec = compile_file(str(main))
    assert spec.metadata["includes"] == [str((tmp_path / n).resolve()) for n in ("lib.spec", "world.spec", "other.spec")]
    assert spec.metadata["spec_file"] == str(main.resolve())
    rule = next(c for c in spec.env_safety if c.text == "after the robot opens d, d is open")
    assert rule.origin == SourceSpan(str(tmp_path / "lib.spec"), 2, 1, 2, 35)


def test_parse_keeps_spans_of_rules_and_names():
    tree = parse_text("sensor s\n\n  never s unless in a  # why\n", "f.spec")
    rule = tree.statements[1]
    assert (rule.form, rule.text, rule.span) == ("never", "never s unless in a", SourceSpan("f.spec", 3, 3, 3, 22))
    assert tree.statements[0].names[0].span == SourceSpan("f.spec", 1, 8, 1, 9)


def test_remaining_formula_forms():
    spec = spec_of(
        "action wave\n"
        "if the robot waves then next at any region\n"
        "if d is not closed then do wave\n"
        "if d is not open then the robot is in b implies next m implies t\n"
        "assume never s unless t\n"
        "always (m iff next wave)\n"
    )
    assert spec.variable("wave").verb == "wave" and spec.variable("wave").target is None
    assert clauses(spec, "sys_safety", "if the robot waves then next at any region") == [
        Implies(Var("wave"), disj([at("a", True), at("b", True), at("c", True)]))
    ]
    assert clauses(spec, "sys_safety", "if d is not closed then do wave") == [Implies(x("d_open"), x("wave"))]
    # implies groups to the right
    assert clauses(spec, "sys_safety", "if d is not open then the robot is in b implies next m implies t") == [
        Implies(Not(Var("d_open")), Implies(at("b"), Implies(x("m"), Var("t"))))
    ]
    assert clauses(spec, "env_safety", "assume never s unless t") == [Implies(x("s"), x("t"))]
    assert clauses(spec, "sys_safety", "always (m iff next wave)") == [Iff(Var("m"), x("wave"))]


def test_map_override_and_floorplan_argument_agree(tmp_path):
    house = Path(__file__).resolve().parents[1] / "maps" / "house.yaml"
    if not house.is_file():
        pytest.skip("maps/house.yaml is not there")
    from semplan.spec import compile_file
    from semplan.world.loader import load_floorplan

    task = tmp_path / "task.spec"
    task.write_text("sensor has_beer\naction grab beer\nwhen not has_beer, go to fridge\n")
    by_path = compile_file(str(task), map_path=str(house))
    by_plan = compile_text(task.read_text(), str(task), floorplan=load_floorplan(str(house)))
    assert by_path == by_plan
    assert by_path.metadata["map"] == str(house.resolve())
    assert [c.formula for c in by_path.sys_init] == [at("bedroom")]  # the map's robot start
