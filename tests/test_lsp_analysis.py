"""The language server's answers computed in-process: broken buffers, includes, LTL rendering."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from semplan.logic.expr import And, Compare, Iff, Implies, Not, Or, Var
from semplan.lsp import analysis
from semplan.lsp.ltl import render

ROOT = Path(__file__).resolve().parents[1]
HOUSE = ROOT / "maps" / "house.yaml"


@pytest.fixture
def files(tmp_path: Path) -> Path:
    (tmp_path / "people.spec").write_text("sensor person_in_kitchen\nactions grab cup\n", encoding="utf-8")
    (tmp_path / "loop.spec").write_text('include "loop.spec"\nmemory carried\n', encoding="utf-8")
    (tmp_path / "bad.spec").write_text("sensor ok\nalways in nowhere\n", encoding="utf-8")
    return tmp_path


def table_for(text: str, path: Path) -> analysis.SymbolTable:
    return analysis.symbol_table(text, str(path), analysis.FloorplanCache())


def test_broken_buffer_still_knows_the_names_of_the_lines_that_parse(files: Path) -> None:
    text = f'map "{HOUSE}"\ninclude "people.spec"\nactions grab beer\nif person_in_kitchen then\nvisit \n'
    table = table_for(text, files / "main.spec")
    names = {s.name for s in analysis.completions(table, "visit ", 7)}
    assert {"kitchen", "fridge", "person_in_kitchen", "grab", "beer", "fridge_door_open", "if"} <= names


def test_include_cycles_end_and_each_file_is_read_once(files: Path) -> None:
    table = table_for('include "loop.spec"\ninclude "loop.spec"\n', files / "main.spec")
    assert [s.kind for s in table.lookup("carried")] == ["memory"]
    assert [line for line, _ in table.references] == [1, 2]


def test_error_in_an_included_file_shows_on_the_include_line(files: Path) -> None:
    path = files / "main.spec"
    text = 'regions a, b\n\ninclude "bad.spec"\n'
    table = table_for(text, path)
    spec, found = analysis.compile_buffer(text, str(path), table)
    assert spec is None
    placed = [analysis.place_in_buffer(d, str(path), table) for d in found]
    assert [(d.span.file, d.span.line) for d in placed] == [(str(path), 3)]
    assert placed[0].message.startswith(f"{files / 'bad.spec'}:2:")


def test_definition_of_an_action_picks_the_declared_target(files: Path) -> None:
    text = 'include "people.spec"\nactions grab beer, open fridge_door\n'
    table = table_for(text + "regions fridge\n", files / "main.spec")
    beer = analysis.definition(table, "always not grab beer", 3, 13)
    cup = analysis.definition(table, "always not grab cup", 3, 13)
    assert (beer.file, beer.line, beer.col) == (str(files / "main.spec"), 2, 9)
    assert (cup.file, cup.line, cup.col) == (str(files / "people.spec"), 2, 9)


def test_no_completion_inside_a_string_or_after_a_comment_sign(files: Path) -> None:
    table = table_for("regions a\n", files / "main.spec")
    assert analysis.completions(table, 'include "pe', 12) == []
    assert analysis.completions(table, "visit a  # b", 12) == []
    assert analysis.completions(table, 'map "x#y" ', 11) != []


def test_hover_lists_every_clause_of_the_rule(files: Path) -> None:
    path = files / "main.spec"
    text = "regions a, b\na connects to b\nsensor s\nif s then next in b\n"
    table = table_for(text, path)
    spec, found = analysis.compile_buffer(text, str(path), table)
    assert found == []
    hover = analysis.hover_text(spec, table, str(path), "if s then next in b", 4, 1)
    assert "G (s -> X(location = b))" in hover
    assert analysis.hover_text(spec, table, str(path), "sensor s", 3, 8).startswith("**s**: sensor")


@pytest.mark.parametrize(
    "formula, text",
    [
        (Implies(Var("a"), Implies(Var("b"), Var("c"))), "a -> b -> c"),
        (Implies(Implies(Var("a"), Var("b")), Var("c")), "(a -> b) -> c"),
        (And((Var("a"), Or((Var("b"), Not(Var("c", True)))))), "a & (b | !X c)"),
        (Or((And((Var("a"), Var("b"))), Var("c"))), "a & b | c"),
        (Not(And((Var("a"), Compare("n", ">=", 3)))), "!(a & n >= 3)"),
        (Iff(Iff(Var("a"), Var("b")), Var("c")), "(a <-> b) <-> c"),
        (Compare("location", "!=", "kitchen", True), "X(location != kitchen)"),
    ],
)
def test_ltl_rendering_keeps_the_structure(formula, text: str) -> None:
    assert render(formula) == text


def test_error_two_includes_deep_shows_on_the_buffer_line_that_leads_there(files: Path) -> None:
    (files / "middle.spec").write_text('include "bad.spec"\n', encoding="utf-8")
    (files / "fine.spec").write_text("sensor fine\n", encoding="utf-8")
    path = files / "main.spec"
    text = 'include "fine.spec"\nregions a, b\ninclude "middle.spec"\n'
    table = table_for(text, path)
    _spec, found = analysis.compile_buffer(text, str(path), table)
    placed = [analysis.place_in_buffer(d, str(path), table) for d in found]
    assert [d.span.line for d in placed] == [3]


WORDS = [
    "always", "never", "if", "then", "visit", "in", "kitchen", "hall", "not", "(", ")", ",", "and", "or",
    "sensor", "s", "regions", "include", '"fine.spec"', '"nope.spec"', "map", f'"{HOUSE}"', "next", "#", "\n",
    "actions", "grab", "beer", "robot", "variable", "mode", ":", "0", "..", "3", ">=", "is", "open", "the",
    "infinitely", "often", "when", "eventually", "assume", ".", "connects", "to", "é", "\t",
]


@settings(max_examples=150, deadline=None)
@given(words=st.lists(st.sampled_from(WORDS), max_size=40), where=st.tuples(st.integers(0, 8), st.integers(0, 40)))
def test_any_buffer_gets_answers_and_never_an_exception(tmp_path_factory, words: list[str], where) -> None:
    folder = tmp_path_factory.getbasetemp()
    (folder / "fine.spec").write_text("sensor fine\n", encoding="utf-8")
    path = folder / "fuzz.spec"
    text = " ".join(words)
    table = analysis.symbol_table(text, str(path), analysis.FloorplanCache())
    spec, found = analysis.compile_buffer(text, str(path), table)
    assert (spec is None) == bool(found)
    for d in found:
        placed = analysis.place_in_buffer(d, str(path), table)
        assert placed.span is not None and analysis.same_file(placed.span.file, str(path))
    lines = text.splitlines() or [""]
    line = min(where[0], len(lines) - 1)
    line_text, col = lines[line], min(where[1], len(lines[line])) + 1
    analysis.completions(table, line_text, col)
    analysis.hover_text(spec, table, str(path), line_text, line + 1, col)
    analysis.definition(table, line_text, line + 1, col)


def test_every_line_between_broken_ones_counts(files: Path) -> None:
    text = "always (\nsensor one\nif then (\nsensor two\n\nnever (\nsensor three\n"
    statements = analysis.statements_of(text, "x.spec")
    assert [(s.span.line, [n.text for n in s.names]) for s in statements] == [
        (2, ["one"]), (4, ["two"]), (7, ["three"])
    ]


@pytest.mark.parametrize("written", ["a\0b.spec", "loop_a.spec"], ids=["NUL byte", "symlink loop"])
@pytest.mark.parametrize("keyword", ["include", "map"])
def test_a_name_no_file_can_have_is_the_compilers_error_not_a_crash(tmp_path: Path, keyword: str, written: str) -> None:
    """Path.resolve raises for these (ValueError, RuntimeError): the analysis goes on, the line shows an error."""
    (tmp_path / "loop_a.spec").symlink_to(tmp_path / "loop_b.spec")
    (tmp_path / "loop_b.spec").symlink_to(tmp_path / "loop_a.spec")
    buffer = tmp_path / "main.spec"
    text = f'{keyword} "{written}"\nregions a, b\nvisit b\n'
    table = table_for(text, buffer)
    _spec, found = analysis.compile_buffer(text, str(buffer), table)
    [error] = [analysis.place_in_buffer(d, str(buffer), table) for d in found]
    assert error.severity == "error" and error.span.line == 1
    assert analysis.hover_text(None, table, str(buffer), text.splitlines()[0], 1, 3).startswith("`")


def test_the_unrealizable_diagnostic_names_a_goal_of_the_core(tmp_path):
    """The core is lines 6-7 (avoid the bathroom, visit it); the goal named is line 7's, as `explain` names it."""
    from semplan.spec import compile_file
    from test_diagnosis_hint import OWN_RULES  # the spec whose explanation names the same goal

    path = tmp_path / "own.spec"
    path.write_text(OWN_RULES)
    found = analysis.realizability_diagnostics(compile_file(str(path)), str(path))
    assert sorted(d.span.line for d in found) == [6, 7]
    assert all("goal 'visit bathroom'" in d.message and "'visit kitchen'" not in d.message for d in found)
