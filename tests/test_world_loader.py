"""The floorplan loader: shipped maps load, malformed maps fail at the right node.

Each fixture in tests/maps/ starts with ``# expect: LINE:COL: message part``,
the position and a substring of the first diagnostic the loader must report,
optionally followed by ``# hint: part`` for the diagnostic's hint.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from semplan.errors import SemplanError
from semplan.world import load_floorplan, parse_floorplan

ROOT = Path(__file__).resolve().parent.parent
MAPS = sorted((ROOT / "maps").glob("*.yaml"))
BAD_MAPS = sorted((Path(__file__).parent / "maps").glob("*.yaml"))
_EXPECT = re.compile(r"# expect: (\d+):(\d+): (.+)")
_HINT = re.compile(r"# hint: (.+)")


def first_error(path: Path | str):
    with pytest.raises(SemplanError) as caught:
        load_floorplan(str(path))
    return caught.value.diagnostics[0]


@pytest.mark.parametrize("path", MAPS, ids=lambda p: p.name)
def test_every_shipped_map_loads(path):
    plan = load_floorplan(str(path))
    assert plan.regions and plan.adjacency is not None
    assert plan.abstraction(*plan.robot.start) is not None


def test_there_are_enough_malformed_fixtures():
    assert len(BAD_MAPS) >= 15


@pytest.mark.parametrize("path", BAD_MAPS, ids=lambda p: p.stem)
def test_malformed_map_is_reported_at_its_node(path):
    header = path.read_text().splitlines()
    expected = _EXPECT.match(header[0])
    assert expected, f"{path.name} lacks an '# expect: LINE:COL: message' first line"
    line, col, message = int(expected[1]), int(expected[2]), expected[3]
    diagnostic = first_error(path)
    assert (diagnostic.span.file, diagnostic.span.line, diagnostic.span.col) == (str(path), line, col)
    assert message in diagnostic.message
    hint = _HINT.match(header[1]) if len(header) > 1 else None
    if hint:
        assert hint[1] in diagnostic.hint
    rendered = diagnostic.render().splitlines()
    assert rendered[0].startswith(f"{path}:{line}:{col}: error: ")
    if line <= len(path.read_text().splitlines()):
        source_line = path.read_text().splitlines()[line - 1]
        assert rendered[1].endswith(source_line.expandtabs(1))
        assert rendered[2].index("^") == rendered[1].index("|") + 2 + col - 1


def test_missing_file_and_non_utf8_are_errors_not_tracebacks(tmp_path):
    assert "no such file" in first_error(tmp_path / "absent.yaml").message
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    assert "not UTF-8" in first_error(binary).message


def test_empty_file_is_an_error(tmp_path):
    empty = tmp_path / "empty.yaml"
    empty.write_text("# nothing here\n")
    assert "empty" in first_error(empty).message


def test_exponent_numbers_are_read_as_numbers(tmp_path):
    path = tmp_path / "exp.yaml"
    path.write_text("robot: {radius: 2e-1, start: [1, 1]}\nregions: {left: {box: [0, 0, 3e0, 3]}}\n")
    assert load_floorplan(str(path)).robot.radius == pytest.approx(0.2)


def test_container_holds_objects_placed_in_it(tmp_path):
    path = tmp_path / "holds.yaml"
    path.write_text(
        "robot: {radius: 0.2, start: [1, 1]}\nregions: {left: {box: [0, 0, 3, 3]}}\n"
        "containers: {box_a: {region: left, holds: [a]}, box_b: {region: left}}\n"
        "objects: {a: {}, b: {in: box_b}, c: {at: [2, 2]}}\n"
    )
    plan = load_floorplan(str(path))
    assert plan.container("box_a").holds == ("a",)
    assert plan.container("box_b").holds == ("b",)
    assert plan.world_object("a").location == "box_a"
    assert plan.world_object("c").location == "left"


def test_house_contents():
    plan = load_floorplan(str(ROOT / "maps" / "house.yaml"))
    assert set(plan.region_names) == {"bedroom", "kitchen", "fridge", "living_room", "bathroom", "hallway"}
    assert plan.region("fridge").parent == "kitchen" and plan.region("fridge").kind == "area"
    assert plan.door("bedroom_door").joins == ("bedroom", "kitchen")
    assert not plan.door("bedroom_door").initially_open
    fridge = plan.container("fridge_door")
    assert (fridge.region, fridge.initially_open, fridge.holds) == ("fridge", False, ("beer",))
    assert {o.name: o.location for o in plan.objects} == {"beer": "fridge_door", "cup": "kitchen", "book": "living_room"}
    assert plan.abstraction(*plan.robot.start) == "bedroom"
    assert (plan.robot.radius, plan.robot.speed) == (0.2, 0.5)
    furniture = {o.name for o in plan.obstacles if o.kind == "furniture"}
    assert {"bed", "wardrobe", "sofa", "tv", "dining_table", "kitchen_counter", "bathtub"} <= furniture
    for door in plan.doors:
        assert door.opening.length >= 0.8


def test_documented_example_loads(tmp_path):
    doc = (ROOT / "docs" / "floorplan.md").read_text()
    example = re.search(r"```yaml\n(.*?)```", doc, re.S)
    path = tmp_path / "example.yaml"
    path.write_text(example[1])
    plan = load_floorplan(str(path))
    assert plan.region("kitchenette").parent == "main"
    assert plan.world_object("keys").location == "main"


_HOUSE_TEXT = (ROOT / "maps" / "house.yaml").read_text()


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.integers(0, len(_HOUSE_TEXT)), st.integers(0, 6), st.text(":-[]{},#&*!|>'\" \n0123456789.abe", max_size=4)), min_size=1, max_size=4))
def test_mangled_house_gives_a_diagnostic_or_a_map(tmp_path_factory, edits):
    """Splicing junk into a valid map never escapes as anything but a SemplanError."""
    text = _HOUSE_TEXT
    for position, cut, junk in edits:
        text = text[:position] + junk + text[position + cut:]
    path = tmp_path_factory.mktemp("fuzz") / "mangled.yaml"
    path.write_text(text)
    try:
        load_floorplan(str(path))
    except SemplanError as exc:
        span = exc.diagnostics[0].span
        assert span is not None and span.line >= 1 and span.col >= 1


def test_text_in_memory_renders_its_caret_without_a_file():
    text = "robot: {radius: 0.2, start: [9, 9]}\nregions: {left: {box: [0, 0, 3, 3]}}\n"
    with pytest.raises(SemplanError) as caught:
        parse_floorplan(text, "buffer.yaml")
    rendered = caught.value.render().splitlines()
    assert rendered[0] == "buffer.yaml:1:29: error: the robot starts at (9, 9), outside every region"
    assert rendered[1].endswith(text.splitlines()[0]) and rendered[2].strip() == "^~~~~~"
