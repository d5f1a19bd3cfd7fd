"""Fuzzing: whatever the text, the compiler answers with a spec or a SemplanError, never a crash."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from semplan.errors import SemplanError
from semplan.logic.expr import Var
from semplan.spec import compile_text

SPECS = Path(__file__).resolve().parents[1] / "specs"
HOUSE = Path(__file__).resolve().parents[1] / "maps" / "house.yaml"
SHIPPED = sorted(SPECS.glob("*.spec"))

VOCABULARY = (
    "always never if then after assume infinitely often visit go to patrol when each any of room region "
    "not and or implies iff next eventually until while in at is open closed the robot moves from starts "
    "initially sensor action memory regions door between object container connects robot environment "
    "variable true false s t m kitchen bedroom fridge_door grab beer open 0 5 -1 .. , ( ) . : = < >= != "
    '"house-rules.spec" include map avoid do'
).split()


@pytest.fixture(scope="module")
def house():
    if not HOUSE.is_file():
        pytest.skip("maps/house.yaml is not there")
    from semplan.world.loader import load_floorplan

    return load_floorplan(str(HOUSE))


def _compiles_or_reports(text: str, filename: str, floorplan=None) -> None:
    try:
        compile_text(text, filename, floorplan=floorplan)
    except SemplanError as exc:
        assert exc.diagnostics
        for diagnostic in exc.diagnostics:
            diagnostic.render()


def _mutate(text: str, data) -> str:
    """Delete, duplicate or swap words, or delete, insert or replace characters, a few times."""
    for _ in range(data.draw(st.integers(1, 4), label="mutations")):
        words = text.split(" ")
        kind = data.draw(st.sampled_from(["delete", "duplicate", "swap", "char_delete", "char_insert", "char_replace"]))
        if kind in ("delete", "duplicate", "swap") and len(words) > 1:
            i = data.draw(st.integers(0, len(words) - 2))
            if kind == "delete":
                del words[i]
            elif kind == "duplicate":
                words.insert(i, words[i])
            else:
                words[i], words[i + 1] = words[i + 1], words[i]
            text = " ".join(words)
        elif text:
            i = data.draw(st.integers(0, len(text) - 1))
            char = data.draw(st.sampled_from(list("\n #(),.:=<>\"-_aZ09\t\\é")))
            if kind == "char_delete":
                text = text[:i] + text[i + 1:]
            elif kind == "char_insert":
                text = text[:i] + char + text[i:]
            else:
                text = text[:i] + char + text[i + 1:]
    return text


@settings(max_examples=250, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_mutated_shipped_specs_fail_only_with_semplan_errors(house, data):
    path = data.draw(st.sampled_from(SHIPPED), label="spec")
    text = _mutate(path.read_text(encoding="utf-8"), data)
    _compiles_or_reports(text, str(path), floorplan=house if 'map "' in text else None)


@settings(max_examples=250, deadline=None, derandomize=True)
@given(words=st.lists(st.sampled_from(VOCABULARY), max_size=40), newlines=st.lists(st.integers(0, 40), max_size=5))
def test_random_word_soup_fails_only_with_semplan_errors(words, newlines):
    for position in sorted(newlines, reverse=True):
        words.insert(min(position, len(words)), "\n")
    _compiles_or_reports("regions kitchen, bedroom\nsensor s, t\nmemory m\n" + " ".join(words), "<fuzz>")


@settings(max_examples=150, deadline=None, derandomize=True)
@given(text=st.text(max_size=200))
def test_arbitrary_text_fails_only_with_semplan_errors(text):
    _compiles_or_reports(text, "<fuzz>")


def test_deep_nesting_is_refused_not_a_crash():
    with pytest.raises(SemplanError, match="nested too deeply"):
        compile_text("sensor s\nalways " + "not " * 5000 + "s\n")
    # parentheses alone add no depth to the formula
    deep = compile_text("memory m\nalways " + "(" * 3000 + "m" + ")" * 3000 + "\n")
    assert [c.formula for c in deep.sys_init] == [Var("m")]
