"""Spec regressions found by writing specs as a new user would: odd file names, self-joined doors."""

from __future__ import annotations

from pathlib import Path

import pytest

from semplan.errors import SemplanError
from semplan.spec import compile_file, compile_text

ROOT = Path(__file__).resolve().parents[1]


def _first_error(path: Path, **kwargs):
    with pytest.raises(SemplanError) as caught:
        compile_file(str(path), **kwargs)
    return caught.value.diagnostics[0]


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ('include ""', "cannot include '': the file name is empty"),
        ('include "lib"', "is a directory, not a file"),
        ('map ""', "cannot use the map '': the file name is empty"),
        ('map "lib"', "is a directory, not a file"),
    ],
)
def test_an_empty_name_or_a_directory_is_not_taken_for_a_missing_file(tmp_path, line, message):
    (tmp_path / "lib").mkdir()
    task = tmp_path / "task.spec"
    task.write_text(f"sensor s\n{line}\n")
    error = _first_error(task)
    assert message in error.message and "no such file" not in error.message
    assert (error.span.line, error.span.col) == (2, 1)
    assert error.hint is None or "did you mean" not in error.hint


def test_an_empty_map_option_is_an_error_not_the_working_directory(tmp_path):
    task = tmp_path / "task.spec"
    task.write_text("sensor s\n")
    assert "the file name is empty" in _first_error(task, map_path="").message


def test_two_map_lines_written_alike_but_meaning_different_files_name_both_files(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "rules.spec").write_text('map "house.yaml"\n')
    task = tmp_path / "task.spec"
    task.write_text('map "house.yaml"\ninclude "lib/rules.spec"\n')
    error = _first_error(task)
    assert str(tmp_path / "lib" / "house.yaml") in error.message and str(tmp_path / "house.yaml") in error.message


def test_a_declared_door_must_join_two_different_regions():
    with pytest.raises(SemplanError) as caught:
        compile_text("regions a, b\ndoor d between a and a\n", "t.spec")
    error = caught.value.diagnostics[0]
    assert "must join two different regions" in error.message
    assert (error.span.line, error.span.col) == (2, 22)


def test_a_region_cannot_connect_to_itself():
    with pytest.raises(SemplanError) as caught:
        compile_text("regions a, b\na connects to b, a\n", "t.spec")
    error = caught.value.diagnostics[0]
    assert "'a' cannot connect to itself" in error.message and (error.span.line, error.span.col) == (2, 18)


def test_a_very_long_source_line_is_shown_as_a_window_with_the_caret_under_the_word():
    text = "sensor s\naction wave\nalways " + "wave and " * 300 + "foo" + " and wave" * 300 + "\n"
    with pytest.raises(SemplanError) as caught:
        compile_text(text, "long.spec")
    excerpt, caret = caught.value.diagnostics[0].render().splitlines()[1:3]
    assert len(excerpt) < 200 and excerpt.count("...") == 2
    assert excerpt[caret.index("^"):].startswith("foo") and caret.strip() == "^~~"


@pytest.mark.parametrize(
    ("rule", "formula"),
    [
        ("always st is open", "st == open"),
        ("always st is closed", "st == closed"),
        ("always st is not closed", "st != closed"),  # not the same as 'is open' with a third value
        ("always st is not open", "st != open"),
    ],
)
def test_open_and_closed_may_be_values_of_an_enumeration(rule, formula):
    spec = compile_text(f"robot variable st: open, closed, ajar\n{rule}\n", "t.spec")
    (clause,) = spec.part("sys_init")
    compare = clause.formula
    assert f"{compare.var} {compare.op} {compare.value}" == formula


def test_is_open_on_a_boolean_is_still_an_error():
    with pytest.raises(SemplanError, match="'s' is not a door or container, so it cannot be open"):
        compile_text("sensor s\nassume always s is open\n", "t.spec")


def test_a_byte_order_mark_is_not_part_of_the_spec(tmp_path):
    spec_file = tmp_path / "bom.spec"
    spec_file.write_bytes("\ufeffsensor s\naction wave\nif s then wave\n".encode("utf-8"))
    assert [v.name for v in compile_file(str(spec_file)).variables] == ["s", "wave"]
    spec_file.write_bytes("\ufeffsensor s$\n".encode("utf-8"))
    error = _first_error(spec_file)
    assert (error.span.line, error.span.col) == (1, 9)
    assert error.render().splitlines()[1:3] == ["   1 | sensor s$", "               ^"]


@pytest.mark.parametrize(
    ("rule", "hint"),
    [
        ("when s, avoid kitchen", "'avoid' starts a rule of its own"),
        ("always visit kitchen", "'visit' starts a rule of its own"),
        ("when each room, wave", "write 'in each room'"),
    ],
)
def test_a_keyword_read_as_an_action_is_not_offered_as_one_to_declare(rule, hint):
    with pytest.raises(SemplanError) as caught:
        compile_text(f"regions kitchen\nsensor s\naction wave\n{rule}\n", "t.spec")
    error = caught.value.diagnostics[0]
    assert hint in error.hint and "declare it" not in error.hint


def test_a_move_in_an_initial_condition_is_named_as_such():
    with pytest.raises(SemplanError, match="'next' and moves look at the second"):
        compile_text("regions a, b\na connects to b\ninitially moves to b\n", "t.spec")


@pytest.mark.parametrize("rule", ["patrol a, b, a", "visit each of a, a", "always in any of (b, a, b)"])
def test_a_region_listed_twice_is_an_error(rule):
    with pytest.raises(SemplanError, match="is listed twice"):
        compile_text(f"regions a, b\na connects to b\n{rule}\n", "t.spec")


def test_a_file_that_is_not_utf8_is_reported_at_its_first_bad_byte(tmp_path):
    bad = tmp_path / "bad.spec"
    bad.write_bytes(b"sensor s\naction wave\nalways w\xffave\n")
    error = _first_error(bad)
    assert "not a UTF-8 text file (byte 0xff is not UTF-8)" in error.message
    assert (error.span.line, error.span.col) == (3, 9)
    task = tmp_path / "task.spec"
    task.write_text('include "bad.spec"\n')
    error = _first_error(task)  # reported at the include line, the byte's place in the message
    assert (error.span.file, error.span.line) == (str(task), 1) and "at line 3, column 9" in error.message


@pytest.mark.parametrize("reader", ["spec", "map", "slugsin"])
def test_every_reader_of_user_files_reports_the_same_way(tmp_path, reader):
    from semplan.logic.slugsin import read_slugsin
    from semplan.world.loader import load_floorplan

    read = {"spec": compile_file, "map": load_floorplan, "slugsin": read_slugsin}[reader]
    for path, message in [
        (tmp_path / "absent", "no such file"),
        (tmp_path, "it is a directory, not a file"),
    ]:
        with pytest.raises(SemplanError, match=message):
            read(str(path))
    binary = tmp_path / "binary"
    binary.write_bytes(b"\x01\xfe\x00")
    with pytest.raises(SemplanError) as caught:
        read(str(binary))
    assert caught.value.diagnostics[0].span.line == 1


def test_control_characters_never_reach_the_terminal_in_an_error():
    with pytest.raises(SemplanError) as caught:
        compile_text("sensor s\x1b[31m\n", "esc.spec")
    (diagnostic,) = caught.value.diagnostics
    assert "U+001B" in diagnostic.message
    assert "\x1b" not in diagnostic.render()


def test_a_non_ascii_letter_in_a_name_gets_a_hint_about_names():
    with pytest.raises(SemplanError) as caught:
        compile_text("sensor café\n", "t.spec")
    error = caught.value.diagnostics[0]
    assert (error.span.line, error.span.col) == (1, 11) and "letters a-z" in error.hint
