"""Malformed specs: each is reported at the offending token, with a message and (when obvious) a fix."""

from __future__ import annotations

import pytest

from semplan.errors import SemplanError
from semplan.spec import compile_file, compile_text

# (case, spec text, line, col, message substring, hint substring or None)
MALFORMED = [
    ("syntax: rule ends too early", "regions a\nalways in a and\n", 2, 16, "unexpected end of line", None),
    ("syntax: stray character", "sensor s$\n", 1, 9, "unexpected character '$'", None),
    ("syntax: unquoted include", "include house.spec\n", 1, 9, "expected a quoted file name", 'include "'),
    ("syntax: no rule keyword", "sensor s\ns or s\n", 2, 1, "'s' does not start a rule", None),
    ("syntax: misspelt keyword", "regions a\nallways in a\n", 2, 1, "'allways' does not start a rule", "'always'"),
    ("unknown region", "regions kitchen, bedroom\nvisit kitchn\n", 2, 7, "unknown region 'kitchn'", "'kitchen'"),
    ("duplicate declaration", "sensor s\nmemory s\n", 2, 8, "'s' is already declared as a sensor", None),
    ("variable named like a region", "regions a, b\nsensor b\n", 2, 8, "already declared as a region", None),
    ("persistence", "regions a\neventually always in a\n", 2, 1, "persistence", "infinitely often"),
    ("reach once", "regions a\neventually in a\n", 2, 1, "not a GR(1) goal", "infinitely often"),
    ("next of next", "memory m\nalways next next m\n", 2, 13, "one step ahead only", None),
    ("eventually inside a rule", "memory m\nalways eventually m\n", 2, 8, "'eventually' inside a rule", None),
    ("always inside a rule", "sensor s\nmemory m\nif s then always m\n", 3, 11, "'always' inside a rule", None),
    ("until", "sensor s\nmemory m\nalways m until s\n", 3, 8, "'until' is not GR(1)", "memory"),
    ("assumption sets a robot output", "sensor s\naction beep\nassume if s then next beep\n", 3, 23,
     "cannot constrain what the robot does next", None),
    ("assumption invariant about the robot", "regions a\nsensor s\nassume always s or in a\n", 3, 20,
     "'location' belongs to the robot", "assume if"),
    ("robot rule sets a sensor", "sensor s\nalways s\n", 2, 1, "the robot cannot make this true", "'assume'"),
    ("boolean compared with a region", "regions kitchen\nsensor s\nalways s is kitchen\n", 3, 8,
     "'s' is a boolean; it cannot be compared with 'kitchen'", None),
    ("value outside an enumeration", "robot variable mode: idle, busy\nalways mode is sleeping\n", 2, 16,
     "'sleeping' is not a value of 'mode'", None),
    ("number outside a range", "environment variable battery: 0..5\nassume always battery = 9\n", 2, 25,
     "not a value of 'battery', which takes the numbers 0..5", None),
    ("region used as a proposition", "regions kitchen\nalways kitchen\n", 2, 8, "not a proposition", "in kitchen"),
    ("sensor said to be open", "sensor s\nalways s is open\n", 2, 8, "not a door or container", None),
    ("misspelt action", "action grab beer\nnever grab bear\n", 2, 7, "no action 'grab bear'", "'grab beer'"),
    ("door to an unknown region", "regions a, b\ndoor d between a and c\n", 2, 22, "unknown region 'c'", None),
    ("reserved name", "sensor location\n", 1, 8, "reserved", None),
    ("empty range", "robot variable n: 3..1\n", 1, 17, "empty range", "1..3"),
    ("two starts", "regions a\nthe robot starts in a\nthe robot starts in a\n", 3, 1, "already given", None),
    ("next in an initial condition", "memory m\ninitially next m\n", 2, 16, "initial condition", None),
    ("two each groups", "regions a, b\nsensor s\nif s then never moves from each room to each of (a, b)\n", 3, 41,
     "only one 'each'", None),
    ("next before a move", "regions a, b\nalways next moves to a\n", 2, 13, "two steps ahead", None),
    ("missing include", 'sensor s\ninclude "nope.spec"\n', 2, 1, "cannot include 'nope.spec'", None),
    ("missing map", 'map "nomap.yaml"\n', 1, 1, "map file not found", None),
    ("enumeration used as a boolean", "robot variable mode: idle, busy\nalways mode\n", 2, 8,
     "not a boolean", "mode is idle"),
    ("goal about the environment reading a move", "regions a, b\na connects to b\nsensor s\nwhen moves to b, s\n",
     4, 6, "the rule is an assumption because what it requires mentions only the environment", None),
    ("all with a singular kind", "sensor s\nwhen s, all door is closed\n", 2, 13, "unexpected 'door'",
     "'all' takes the plural"),
    ("all with is", "sensor s\nwhen s, all doors is closed\n", 2, 19, "unexpected 'is'", "write 'are'"),
    ("all rooms", "regions a, b\nvisit all rooms\n", 2, 11, "unknown region 'rooms'", "write 'each room'"),
    ("all in a declaration", "action open all doors\n", 1, 17, "unexpected 'doors'", "'each door'"),
]


@pytest.mark.parametrize("case, text, line, col, message, hint", MALFORMED, ids=[m[0] for m in MALFORMED])
def test_malformed_spec_is_reported_where_it_is_wrong(tmp_path, case, text, line, col, message, hint):
    path = tmp_path / "task.spec"
    path.write_text(text)
    with pytest.raises(SemplanError) as caught:
        compile_file(str(path))
    first = caught.value.diagnostics[0]
    assert (first.span.file, first.span.line, first.span.col) == (str(path), line, col)
    assert message in first.message
    if hint is not None:
        assert hint in (first.hint or "")
    rendered = first.render()
    assert rendered.startswith(f"{path}:{line}:{col}: error: ")
    assert "^" in rendered  # the source line and a caret


def test_every_broken_rule_is_reported_in_one_run():
    with pytest.raises(SemplanError) as caught:
        compile_text("sensor s\nalways t\nalways u\nvisit nowhere\n")
    assert [(d.span.line, d.span.col) for d in caught.value.diagnostics] == [(2, 8), (3, 8), (4, 7)]


def test_duplicate_declaration_points_at_the_first_one():
    with pytest.raises(SemplanError) as caught:
        compile_text("sensor s\nmemory s\n")
    error, note = caught.value.diagnostics
    assert (note.severity, note.span.line, note.span.col) == ("note", 1, 8)


def test_include_cycle_is_reported_at_the_include_that_closes_it(tmp_path):
    (tmp_path / "a.spec").write_text('sensor s\ninclude "b.spec"\n')
    (tmp_path / "b.spec").write_text('# b\ninclude "a.spec"\n')
    with pytest.raises(SemplanError) as caught:
        compile_file(str(tmp_path / "a.spec"))
    first = caught.value.diagnostics[0]
    assert "include cycle: a.spec -> b.spec -> a.spec" in first.message
    assert (first.span.file, first.span.line, first.span.col) == (str(tmp_path / "b.spec"), 2, 1)


def test_errors_inside_an_included_file_point_into_that_file(tmp_path):
    (tmp_path / "lib.spec").write_text("sensor s\n\nalways s or\n")
    (tmp_path / "task.spec").write_text('include "lib.spec"\n')
    with pytest.raises(SemplanError) as caught:
        compile_file(str(tmp_path / "task.spec"))
    first = caught.value.diagnostics[0]
    assert (first.span.file, first.span.line, first.span.col) == (str(tmp_path / "lib.spec"), 3, 12)
    assert "always s or" in first.render()


def test_include_hint_suggests_a_nearby_file(tmp_path):
    (tmp_path / "house-rules.spec").write_text("sensor s\n")
    (tmp_path / "task.spec").write_text('include "house-rule.spec"\n')
    with pytest.raises(SemplanError) as caught:
        compile_file(str(tmp_path / "task.spec"))
    assert caught.value.diagnostics[0].hint == "did you mean 'house-rules.spec'?"


def test_unreadable_spec_file_is_a_user_error(tmp_path):
    with pytest.raises(SemplanError, match="no such file"):
        compile_file(str(tmp_path / "absent.spec"))
    binary = tmp_path / "binary.spec"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(SemplanError, match="not a UTF-8 text file"):
        compile_file(str(binary))


def test_a_spec_and_its_includes_share_one_map(tmp_path):
    (tmp_path / "lib.spec").write_text('map "other.yaml"\n')
    (tmp_path / "task.spec").write_text('map "house.yaml"\ninclude "lib.spec"\n')
    with pytest.raises(SemplanError) as caught:
        compile_file(str(tmp_path / "task.spec"))
    first = caught.value.diagnostics[0]
    assert "a second map 'other.yaml'" in first.message
    assert (first.span.file, first.span.line, first.span.col) == (str(tmp_path / "lib.spec"), 1, 1)
