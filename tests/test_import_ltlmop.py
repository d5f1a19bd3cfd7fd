"""``semplan import ltlmop`` (issue 22, item 1) on small LTLMoP projects written for these tests.

The projects are in LTLMoP's own file formats (the ``.spec`` sections, a
``.regions`` file in JSON or the older tab format, a decomposed regions file
with a RegionMapping); none is LTLMoP's (its examples are GPL and are read
from a checkout outside the repository by bench/ltlmop.py).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from semplan.cli import main
from semplan.importers.ltlmop import _pushed_out
from semplan.importers.ltlmop_english import SentenceReader, Vocabulary, parse_jtlv
from semplan.world.loader import parse_floorplan

SPEC_HEAD = """\
# This is a specification definition file for the LTLMoP toolkit.

======== SETTINGS ========

Actions: # List of action propositions and their state (enabled = 1, disabled = 0)
{actions}

CompileOptions:
convexify: True
parser: {parser}
decompose: True

Customs: # List of custom propositions
{customs}

RegionFile: # Relative path of region description file
{regions}

Sensors: # List of sensor propositions and their state (enabled = 1, disabled = 0)
{sensors}


======== SPECIFICATION ========

RegionMapping: # Mapping between region names and their decomposed counterparts
{mapping}

Spec: # Specification in structured English
"""


def region(name: str, points: list[tuple[int, int]], position=(0, 0)) -> dict:
    return {"name": name, "color": [0, 0, 255], "holeList": [], "height": 0, "points": [list(p) for p in points],
            "position": list(position), "type": "poly", "size": [0, 0]}


def regions_file(regions: list[dict], obstacles: list[str] = (), transitions: list[str] = ()) -> str:
    return ("# This is a region definition file for the LTLMoP toolkit.\n\nBackground: # image\nNone\n\n"
            "CalibrationPoints: # Vertices\n\nObstacles: # Names of regions to treat as obstacles\n"
            + "".join(f"{o}\n" for o in obstacles) + "\nRegions: # Stored as JSON string\n"
            + json.dumps(regions, indent=4) + "\n\nTransitions: # Region 1 Name, Region 2 Name, faces\n"
            + "".join(f"{t}\n" for t in transitions))


#: three rooms in a row, 300 pixels square each: hall | study | porch
ROOMS = [region("hall", [(0, 0), (300, 0), (300, 300), (0, 300)]),
         region("study", [(300, 0), (600, 0), (600, 300), (300, 300)]),
         region("porch", [(600, 0), (900, 0), (900, 300), (600, 300)])]


def project(tmp_path: Path, sentences: str, *, sensors="person, 1\nfire, 0", actions="radio, 1\ndrop, 1",
            customs="alarmed", parser="structured", mapping="", regions: str | None = None, name="house") -> Path:
    folder = tmp_path / "ltlmop"
    folder.mkdir(exist_ok=True)
    (folder / "rooms.regions").write_text(regions if regions is not None else regions_file(ROOMS))
    spec = folder / f"{name}.spec"
    spec.write_text(SPEC_HEAD.format(actions=actions, parser=parser, customs=customs, regions="rooms.regions",
                                     sensors=sensors, mapping=mapping) + sentences)
    return spec


def run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(main, list(args))
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    return result.exit_code, result.output


def imported(tmp_path: Path, spec: Path, *extra: str) -> tuple[str, str]:
    code, output = run("import", "ltlmop", str(spec), "-o", str(tmp_path / "out"), *extra)
    assert code == 0, output
    stem = spec.stem
    return (tmp_path / "out" / f"{stem}.spec").read_text(), (tmp_path / "out" / f"{stem}.yaml").read_text()


PATROL = """\
Env starts with false
Robot starts in hall with false
If you were in porch then do not person
Do radio if and only if you are sensing person
If you are activating radio then stay there
alarmed is set on person and reset on drop
Do drop if and only if you are activating alarmed and you are in porch
Group rooms is hall, study, porch
If you are not activating radio then visit all rooms
"""


def test_a_project_imports_with_every_sentence_above_its_translation(tmp_path):
    spec_text, map_text = imported(tmp_path, project(tmp_path, PATROL))
    assert "timing: ltlmop" in spec_text and 'map "house.yaml"' in spec_text
    lines = spec_text.splitlines()
    for sentence in PATROL.strip().splitlines():
        at = lines.index(f"# {sentence}")
        assert not lines[at + 1].startswith("# ") or sentence.startswith("Group")
    assert "the robot starts in hall" in spec_text and "the robot starts with false" in spec_text
    assert "assume always was in porch implies not person" in spec_text
    assert "always person iff radio" in spec_text
    assert "always radio implies stay there" in spec_text
    assert "alarmed is set on person, reset on drop" in spec_text
    assert spec_text.count("infinitely often not radio implies in") == 3
    assert "group rooms is hall, study, porch" in spec_text
    assert "regions:\n  hall:" in map_text and "actions:" in map_text and "drop: {seconds: 1}" in map_text
    assert "fire" not in spec_text.split("sensor ")[1].splitlines()[0]  # a disabled sensor is no proposition


def test_a_start_in_a_named_group_is_written_with_the_group(tmp_path):
    sentences = "Group Ends is hall, porch\nRobot starts in any Ends with false\nvisit study\n"
    spec_text, _ = imported(tmp_path, project(tmp_path, sentences))
    assert "the robot starts in any Ends\n" in spec_text
    code, output = run("check", "realizability", str(tmp_path / "out" / "house.spec"))
    assert code == 0, output


def test_an_imported_project_gets_ltlmop_verdicts(tmp_path):
    imported(tmp_path, project(tmp_path, PATROL))
    code, output = run("check", "realizability", str(tmp_path / "out" / "house.spec"))
    assert code == 0 and output.startswith("realizable (robotics semantics)"), output
    # LTLMoP's 'multi-step unrealizability': a robot that must stay while dropping in the porch, and may only be
    # there after a pick-up, loses from a start in the porch, which LTLMoP (JTLV) requires to be winning
    spec = project(tmp_path, "Do radio if and only if you are sensing person\n"
                             "Do drop if and only if you were in porch\n"
                             "If you are activating drop or you activated drop then stay there\n"
                             "If you did not activate radio then always not porch\n", name="lost")
    imported(tmp_path, spec)
    code, output = run("check", "realizability", str(tmp_path / "out" / "lost.spec"))
    assert code == 1 and output.startswith("unrealizable (robotics semantics)"), output
    assert "Traceback" not in output
    assert "the robot starts anywhere" in (tmp_path / "out" / "lost.spec").read_text()


CARRY = """\
Env starts with false
Robot starts in porch with false
If you were in porch then do not box
Do lift if and only if you are sensing box and you are not activating alarmed
If you are activating lift then stay there
alarmed is set on lift and reset on drop
Do drop if and only if you are in porch and you are activating alarmed
If you did not activate alarmed then always not porch
Do radio if and only if you are sensing person
If you are activating radio or you were activating radio then stay there
Group rooms is hall, study
If you are not activating alarmed and you are not activating radio then visit all rooms
If you are activating alarmed and you are not activating radio then visit porch
"""


def test_an_unrealizable_import_is_explained(tmp_path):
    """A person may appear at the porch, where the robot starts: it must radio and stay, but may only be in the
    porch while it holds something; every start must be winning (LTLMoP's JTLV), so this one loses. The play-out
    of the environment's win used to fail on it (no start left once the rules outside the core were dropped)."""
    spec = project(tmp_path, CARRY, sensors="person, 1\nbox, 1", actions="radio, 1\ndrop, 1\nlift, 1", name="carry")
    imported(tmp_path, spec)
    code, output = run("check", "realizability", str(tmp_path / "out" / "carry.spec"))
    assert code == 1 and output.startswith("unrealizable (robotics semantics)"), output
    assert "how the environment wins" in output


def test_an_untranslatable_sentence_is_an_error_at_its_word(tmp_path):
    spec = project(tmp_path, "Env starts with false\nIf you are sensing smoke then do radio\n")
    code, output = run("import", "ltlmop", str(spec), "-o", str(tmp_path / "out"))
    assert code == 2 and "Traceback" not in output
    line = spec.read_text().splitlines().index("If you are sensing smoke then do radio") + 1
    assert f"house.spec:{line}:20: error: cannot import this sentence: 'smoke' is not" in output
    assert "^~~~~" in output
    assert not (tmp_path / "out" / "house.spec").exists()


def test_a_sentence_in_no_form_is_an_error(tmp_path):
    code, output = run("import", "ltlmop", str(project(tmp_path, "Please fetch the radio\n")), "-o", str(tmp_path / "out"))
    assert code == 2 and "this sentence is in no form LTLMoP knows" in output


def test_existing_files_are_not_overwritten_without_force(tmp_path):
    spec = project(tmp_path, PATROL)
    imported(tmp_path, spec)
    (tmp_path / "out" / "house.spec").write_text("# mine\n")
    code, output = run("import", "ltlmop", str(spec), "-o", str(tmp_path / "out"))
    assert code == 2 and "refusing to overwrite" in output
    assert (tmp_path / "out" / "house.spec").read_text() == "# mine\n"
    imported(tmp_path, spec, "--force")
    assert "timing: ltlmop" in (tmp_path / "out" / "house.spec").read_text()


def test_the_decomposed_file_and_region_mapping_give_the_regions(tmp_path):
    """LTLMoP's decomposition (the study in two pieces) and its Transitions are the map's regions and adjacency."""
    pieces = [region("p1", [(0, 0), (300, 0), (300, 300), (0, 300)]),
              region("p2", [(300, 0), (450, 0), (450, 300), (300, 300)]),
              region("p3", [(450, 0), (600, 0), (600, 300), (450, 300)]),
              region("p4", [(600, 0), (900, 0), (900, 300), (600, 300)])]
    spec = project(tmp_path, "Robot starts in study\nVisit hall\nIf you are in study then do radio\n",
                   mapping="hall = p1\nstudy = p2, p3\nporch = p4\nothers = ")
    (spec.parent / "house_decomposed.regions").write_text(
        regions_file(pieces, transitions=["p1\tp2\t300\t0\t300\t300", "p2\tp3\t450\t0\t450\t300", "p3\tp4\t600\t0\t600\t300"]))
    code, output = run("import", "ltlmop", str(spec), "-o", str(tmp_path / "out"), "--json")
    assert code == 0, output
    answer = json.loads(output)
    assert answer["regions"] == ["hall", "study_1", "study_2", "porch"]
    assert not [n for n in answer["notes"] if "joins" in n]  # the geometry's adjacency is LTLMoP's
    text = (tmp_path / "out" / "house.spec").read_text()
    assert "group study is study_1, study_2" in text  # the LTLMoP name stays the spec's word for its pieces
    assert "infinitely often in hall" in text
    assert "the robot starts in study\n" in text  # a region of pieces is named as a region, not 'any study'
    assert "always in study implies radio" in text
    assert run("check", "realizability", answer["spec"])[0] == 0


def test_a_region_mapping_naming_a_missing_piece_is_an_error(tmp_path):
    spec = project(tmp_path, "Visit study\n", mapping="hall = p1\nstudy = p9")
    (spec.parent / "house_decomposed.regions").write_text(regions_file([region("p1", [(0, 0), (9, 0), (9, 9)])]))
    code, output = run("import", "ltlmop", str(spec), "-o", str(tmp_path / "out"))
    assert code == 2 and "piece 'p9' is not in house_decomposed.regions" in output


def test_overlapping_regions_and_obstacles_without_a_decomposition(tmp_path):
    """Without LTLMoP's decomposed file the overlay is computed: an overlap its own piece, obstacles cut out,
    the boundary's free space 'others'."""
    regions = [region("boundary", [(0, 0), (900, 0), (900, 300), (0, 300)]),
               region("left", [(0, 0), (500, 0), (500, 300), (0, 300)]),
               region("right", [(400, 0), (800, 0), (800, 300), (400, 300)]),
               region("pillar", [(100, 100), (150, 100), (150, 150), (100, 150)])]
    spec = project(tmp_path, "Visit left\nVisit right\n", actions="radio, 1",
                   regions=regions_file(regions, obstacles=["pillar"]))
    spec_text, map_text = imported(tmp_path, spec)
    assert "# LTLMoP's left: left_and_right, left_1" in spec_text and "group left is left_and_right, left_1" in spec_text
    assert "infinitely often in right" in spec_text
    assert "  others:" in map_text and "pillar: {polygon:" in map_text
    assert run("check", "realizability", str(tmp_path / "out" / "house.spec"))[0] == 0


def test_the_older_tab_separated_regions_format(tmp_path):
    rows = ["hall\trect\t0\t0\t300\t300\t0\t0\t255", "study\tpoly\t300\t0\t300\t300\t255\t0\t0\t0\t0\t300\t0\t300\t300\t0\t300"]
    old = "Background: # image\nNone\n\nRegions: # tab separated\n" + "\n".join(rows) + "\n"
    spec_text, map_text = imported(tmp_path, project(tmp_path, "Visit study\nVisit hall\n", regions=old))
    assert "study:" in map_text and "hall:" in map_text
    assert "infinitely often in study" in spec_text


#: hall and porch at the top corners of a 900 x 300 boundary, nook at the bottom middle: "between hall and porch"
#: is the top middle (LTLMoP's region: the convex hull of the two less both), and the robot can go round it
AISLE = [region("boundary", [(0, 0), (900, 0), (900, 300), (0, 300)]),
         region("hall", [(0, 0), (300, 0), (300, 150), (0, 150)]),
         region("porch", [(600, 0), (900, 0), (900, 150), (600, 150)]),
         region("nook", [(300, 150), (600, 150), (600, 300), (300, 300)])]
AROUND = "Robot starts in hall with false\nVisit porch\nVisit hall\nAlways not between hall and porch\n"


@pytest.mark.parametrize("extra, realizable", [("", True), ("Always not nook\n", False)])
def test_between_without_ltlmops_decomposition(tmp_path, extra, realizable):
    """No decomposed file: the region LTLMoP's compiler makes for "between" is computed from the polygons.
    LTLMoP (HEAD b6cd72d) compiles both projects to 6 pieces (between = one, others = two: the bottom corners)
    and says realizable, then unrealizable once the nook is closed too."""
    spec = project(tmp_path, AROUND + extra, regions=regions_file(AISLE))
    spec_text, map_text = imported(tmp_path, spec)
    assert "always not in between_hall_and_porch" in spec_text and "group others is others_1, others_2" in spec_text
    plan = parse_floorplan(map_text, str(tmp_path / "out" / "house.yaml"))
    shapes = {r.name: r.polygon for r in plan.regions}
    assert sorted(shapes) == ["between_hall_and_porch", "hall", "nook", "others_1", "others_2", "porch"]
    assert shapes["between_hall_and_porch"].area == pytest.approx(3.0 * 1.5)  # 300 x 150 pixels at 0.01 m
    code, output = run("check", "realizability", str(tmp_path / "out" / "house.spec"), "--json")
    assert json.loads(output)["realizable"] is realizable and code == (0 if realizable else 1)


def test_within_is_ltlmops_pushed_out_outline(tmp_path):
    """"within 40 of porch": the porch's faces 40 pixels out, each corner cut at 40 from the vertex (an octagon
    round the square), so LTLMoP's region holds the porch and a strip of the study."""
    square = [(0, 0), (100, 0), (100, 100), (0, 100)]
    cut = 40 * (2 ** 0.5 - 1)
    assert _pushed_out(square, 40).area == pytest.approx(180 ** 2 - 4 * cut ** 2)
    spec = project(tmp_path, "Visit hall\nVisit porch\nAlways not within 40 of porch\n")
    spec_text, _ = imported(tmp_path, spec)
    assert "within_40_of_porch" in spec_text
    code, output = run("check", "realizability", str(tmp_path / "out" / "house.spec"), "--json")
    assert code == 1 and json.loads(output)["realizable"] is False  # the porch itself is within 40 of it


def test_a_locative_of_no_area_is_an_error_at_its_words(tmp_path):
    """hall and study share a wall: the hull of the two less both is empty, so is LTLMoP's region."""
    code, output = run("import", "ltlmop", str(project(tmp_path, "Visit hall\nAlways not between hall and study\n")),
                       "-o", str(tmp_path / "out"))
    assert code == 2 and "'between hall and study' covers no area of the map" in output
    assert ":32:12:" in output and "Traceback" not in output


def test_a_locative_missing_from_ltlmops_mapping_is_an_error(tmp_path):
    """A decomposed file older than the spec: its RegionMapping has no key for the sentence's locative."""
    spec = project(tmp_path, "Visit hall\nAlways not between hall and porch\n", mapping="hall = p1\nothers = ")
    (spec.parent / "house_decomposed.regions").write_text(regions_file([ROOMS[0] | {"name": "p1"}]))
    code, output = run("import", "ltlmop", str(spec), "-o", str(tmp_path / "out"))
    assert code == 2 and "LTLMoP's decomposition has no region for 'between hall and porch'" in output
    assert "Traceback" not in output


def test_a_locative_naming_no_region_is_an_error_at_its_words(tmp_path):
    spec = project(tmp_path, "Visit hall\nAlways not between hall and garden\n")
    code, output = run("import", "ltlmop", str(spec), "-o", str(tmp_path / "out"))
    assert code == 2 and "'garden', which is no region of rooms.regions" in output
    assert "between hall and garden" in output and "^" in output


def test_slurp_projects_are_refused_with_the_reason(tmp_path):
    code, output = run("import", "ltlmop", str(project(tmp_path, "Go to the porch.\n", parser="slurp")),
                       "-o", str(tmp_path / "out"))
    assert code == 2 and "'slurp' parser is not imported" in output


def test_an_ltl_project(tmp_path):
    spec_text, _ = imported(tmp_path, project(tmp_path, "--\n[]<>(hall)\n[]<>(porch)\n", parser="ltl"))
    assert "infinitely often in hall" in spec_text and "infinitely often in porch" in spec_text
    assert run("check", "realizability", str(tmp_path / "out" / "house.spec"))[0] == 0


# -- LTLMoP's reading of sentences ---------------------------------------------------------------


@pytest.fixture
def reader():
    return SentenceReader(Vocabulary(["e.a", "e.b"], ["s.m", "s.x"], ["s.p1", "s.p2"]))


def tree(reader, sentence: str):
    return [(f.part, parse_jtlv(f.text)) for f in reader.read(sentence)]


def test_present_tense_reads_the_next_state_and_past_the_current(reader):
    assert tree(reader, "if you were in s.p1 then do not e.a") == [
        ("EnvTrans", ("imp", ("var", "s.p1", False), ("not", ("var", "e.a", True))))]
    assert tree(reader, "do s.x if and only if you are sensing e.a") == [
        ("SysTrans", ("iff", ("var", "e.a", True), ("var", "s.x", True)))]


def test_a_bare_condition_reads_the_current_state(reader):
    assert tree(reader, "if s.m then do s.x") == [("SysTrans", ("imp", ("var", "s.m", False), ("var", "s.x", True)))]


def test_a_negated_phrase_covers_its_whole_body(reader):
    """'you are not sensing a or b and you are ...' negates 'a or b' (LTLMoP closes the body at the next phrase)."""
    (_, node), = tree(reader, "if you are not sensing e.a or e.b and you are activating s.m then do s.x")
    assert node[1] == ("and", ("not", ("or", ("var", "e.a", True), ("var", "e.b", True))), ("var", "s.m", True))


def test_goal_conditions_read_the_current_state(reader):
    assert tree(reader, "if you are sensing e.a then visit s.p2") == [
        ("SysGoals", ("imp", ("var", "e.a", False), ("var", "s.p2", False)))]


def test_an_edge_and_a_toggle(reader):
    (_, node), = tree(reader, "if start of s.m then do s.x")
    assert node[1] == ("and", ("not", ("var", "s.m", False)), ("var", "s.m", True))
    (toggle,) = reader.read("s.m is toggled on end of s.x")
    assert toggle.toggle[0] == "s.m"
    assert tree(reader, "s.m is toggled on end of s.x")[0][1][0] == "and"


def test_a_toggle_imports_as_semplan_toggle_when_its_event_reads_as_one(tmp_path):
    """LTLMoP's four rules of 'X is toggled on A' are semplan's 'X is toggled on A' when A reads inputs next and
    the robot's own propositions now (its memory events); an edge of the robot's own is written out."""
    sentences = ("Env starts with false\nRobot starts in hall with false\nalarmed is toggled on radio\n"
                 "If you were activating radio then do not radio\ninfinitely often radio\nvisit porch\n")
    spec_text, _ = imported(tmp_path, project(tmp_path, sentences))
    at = spec_text.splitlines().index("# alarmed is toggled on radio")
    assert spec_text.splitlines()[at + 1] == "alarmed is toggled on radio"
    code, output = run("check", "realizability", str(tmp_path / "out" / "house.spec"))
    assert code == 0, output
    (tmp_path / "edge").mkdir()
    edge, _ = imported(tmp_path / "edge", project(tmp_path / "edge", "alarmed is toggled on end of radio\n"))
    assert "is toggled" not in edge.replace("# alarmed is toggled", "") and edge.count("always ") == 4


def test_events_read_inputs_next_and_the_robot_current(reader):
    (formula,) = reader.read("s.m is set on e.a and s.x and reset on false")
    memory, set_on, reset_on = formula.event
    assert (memory, reset_on) == ("s.m", None)
    assert parse_jtlv(set_on) == ("and", ("var", "e.a", True), ("var", "s.x", False))


def test_groups_and_quantifiers(reader):
    reader.read("group spots is s.p1, s.p2")
    assert [n for _, n in tree(reader, "visit all spots")] == [("var", "s.p1", False), ("var", "s.p2", False)]
    assert tree(reader, "go to any spot") == [("SysGoals", ("or", ("var", "s.p1", False), ("var", "s.p2", False)))]


def test_ltlmops_region_bits_become_a_target_variable(tmp_path):
    """LTLMoP's follow sensor: sensors sbit0, sbit1 are the code of a target's region (bit 0 the most significant
    of its index in the decomposed file), FOLLOW_SENSOR_CONSTRAINTS moves it as the robot may move."""
    pieces = [region(f"p{i}", [(300 * i, 0), (300 * i + 300, 0), (300 * i + 300, 300), (300 * i, 300)]) for i in range(4)]
    spec = project(tmp_path, "FOLLOW_SENSOR_CONSTRAINTS\n--\nhall\n"
                             "[](next(s.alarmed) = ((e.sbit0 = next(e.sbit0)) & (e.sbit1 = next(e.sbit1))))\n"
                             "[]<>((s.alarmed & (e.sbit0 & !e.sbit1)) -> (s.bit0 & !s.bit1))\n"
                             "[]<>((s.bit0 = e.sbit0) & (s.bit1 = e.sbit1))\n",
                   sensors="sbit0, 1\nsbit1, 1", actions="radio, 0", parser="ltl",
                   mapping="hall = p0\nstudy = p1, p2\nporch = p3\nothers = ")
    (spec.parent / "house_decomposed.regions").write_text(regions_file(
        pieces, transitions=["p0\tp1\t300\t0\t300\t300", "p1\tp2\t600\t0\t600\t300", "p2\tp3\t900\t0\t900\t300"]))
    text, _ = imported(tmp_path, spec)
    assert "environment variable target: hall, study_1, study_2, porch" in text
    assert "assume always was target = study_1 implies (target = study_1 or target = hall or target = study_2)" in text
    assert "the robot starts in hall" in text
    assert "always alarmed iff ((was target = hall and target = hall) or" in text
    assert "infinitely often (alarmed and target = study_2) implies in study_2" in text
    assert "infinitely often location = target" in text
    assert "sensor sbit0" not in text
    assert run("check", "realizability", str(tmp_path / "out" / "house.spec"))[0] == 0


def test_a_piece_in_anothers_hole_is_nested_and_the_holed_one_is_said_exactly(tmp_path):
    """semplan nests a region drawn inside another's outline; LTLMoP's holed piece is then 'exactly in' it."""
    outer = region("p1", [(0, 0), (600, 0), (600, 600), (0, 600)])
    outer["holeList"] = [[(200, 200), (400, 200), (400, 400), (200, 400)]]
    inner = region("p2", [(200, 200), (400, 200), (400, 400), (200, 400)])
    spec = project(tmp_path, "Robot starts in yard\nVisit yard\nVisit pond\n", mapping="yard = p1\npond = p2\nothers = ")
    (spec.parent / "house_decomposed.regions").write_text(
        regions_file([outer, inner], transitions=["p1\tp2\t200\t200\t400\t200"]))
    code, output = run("import", "ltlmop", str(spec), "-o", str(tmp_path / "out"), "--json")
    assert code == 0, output
    assert not [n for n in json.loads(output)["notes"] if "joins" in n]
    text = (tmp_path / "out" / "house.spec").read_text()
    assert "infinitely often exactly in yard" in text and "infinitely often in pond" in text
    assert "the robot starts in yard" in text
    assert run("check", "realizability", str(tmp_path / "out" / "house.spec"))[0] == 0


def test_the_regions_file_a_project_names_is_a_regions_file_and_not_quoted_from_outside(tmp_path):
    spec = project(tmp_path, "Visit hall\n")
    text = spec.read_text()
    spec.write_text(text.replace("rooms.regions", "../secret.txt"))
    (tmp_path / "secret.txt").write_text("password: hunter2\n")
    code, output = run("import", "ltlmop", str(spec), "-o", str(tmp_path / "out"))
    assert code == 2 and "must be an LTLMoP .regions file" in output and "hunter2" not in output
    (tmp_path / "secret.regions").write_text("password: hunter2\nmore\n")
    spec.write_text(text.replace("rooms.regions", "../secret.regions"))
    code, output = run("import", "ltlmop", str(spec), "-o", str(tmp_path / "out"))
    assert code == 2 and "is outside" in output and "hunter2" not in output


def test_a_translation_that_would_not_compile_is_refused_before_anything_is_written(tmp_path, monkeypatch):
    from semplan.importers import ltlmop

    monkeypatch.setattr(ltlmop._Writer, "_rules", lambda self, formulas: ["always in nowhere"])
    code, output = run("import", "ltlmop", str(project(tmp_path, "Visit hall\n")), "-o", str(tmp_path / "out"))
    assert code == 2 and "the translation does not compile" in output and "nowhere" in output
    assert not (tmp_path / "out").exists()


def test_scale_turns_pixels_into_metres(tmp_path):
    _, small = imported(tmp_path, project(tmp_path, "Visit study\n"))
    _, large = imported(tmp_path, project(tmp_path, "Visit study\n"), "--scale", "0.02", "--force")
    # the study is pixels 300..600 across and 0..300 down (y flipped): 3..6 m by default, 6..12 m at 0.02
    assert "study:  # LTLMoP's p2\n    polygon: [[3, 0], [6, 0], [6, 3], [3, 3]]" in small
    assert "study:  # LTLMoP's p2\n    polygon: [[6, 0], [12, 0], [12, 6], [6, 6]]" in large


def test_an_imported_project_runs_its_actions_in_simulate(tmp_path):
    """LTLMoP's actions (radio, and drop, a built-in verb without a target) run as the map's timed actions."""
    imported(tmp_path, project(tmp_path, PATROL))
    (tmp_path / "scenario.yaml").write_text("events:\n  - when: {robot_enters: study}\n    set: {person: true}\n"
                                            "  - when: {at_step: 10}\n    set: {person: false}\n")
    code, output = run("simulate", str(tmp_path / "out" / "house.spec"), "--scenario", str(tmp_path / "scenario.yaml"),
                       "--steps", "12", "--json")
    assert code in (0, 1), output  # 1: the patrol was cut short by --steps
    trace = json.loads(output)["trace"]
    assert trace["stop"] == "max-steps"
    steps = trace["steps"]
    radios = [o for s in steps for o in s["outcomes"] if o["verb"] == "radio"]
    assert radios and all(o["success"] for o in radios)
    radio_steps = [s for s in steps if any(o["verb"] == "radio" for o in s["outcomes"])]
    assert len({s["location"] for s in radio_steps}) == 1  # it stays while on the radio
