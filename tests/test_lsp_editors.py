"""The editor files: the TextMate grammar scopes spec text as expected, the VS Code extension is consistent.

A small scanner applies the grammar the way a TextMate engine applies
single-line ``match`` rules (leftmost match wins, ties go to the earlier rule;
a rule without a name scopes only its captures), so the scopes are checked on
real lines, not only looked up in the JSON. Python's ``re`` reads these
patterns as Oniguruma does.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from semplan.spec.format import keywords

ROOT = Path(__file__).resolve().parents[1]
EDITORS = ROOT / "editors"
GRAMMAR = EDITORS / "semplan.tmLanguage.json"
VSCODE = EDITORS / "vscode"


def grammar() -> dict:
    return json.loads(GRAMMAR.read_text(encoding="utf-8"))


def match_rules(g: dict) -> list[tuple[dict, re.Pattern]]:
    """The grammar's top-level rules in order, each as (rule, compiled pattern)."""
    rules = []
    for include in g["patterns"]:
        entry = g["repository"][include["include"].lstrip("#")]
        for rule in entry.get("patterns", [entry]):
            rules.append((rule, re.compile(rule["match"])))
    return rules


def rule_scopes(rule: dict) -> set[str]:
    return ({rule["name"]} if "name" in rule else set()) | {c["name"] for c in rule.get("captures", {}).values()}


def pieces(rule: dict, m: re.Match) -> list[tuple[str, str]]:
    """What one match scopes: all of it by the rule's name, or else each capture that took part."""
    if "name" in rule:
        return [(m.group(), rule["name"])]
    found = [(int(group), capture["name"]) for group, capture in rule["captures"].items()]
    return [(m.group(group), name) for group, name in sorted(found) if m.group(group) is not None]


def scopes(line: str) -> list[tuple[str, str]]:
    """(text, scope) for each matched piece of ``line``."""
    rules = match_rules(grammar())
    out, pos = [], 0
    while pos < len(line):
        best = None
        for rule, pattern in rules:
            m = pattern.search(line, pos)
            if m and m.end() > m.start() and (best is None or m.start() < best[1].start()):
                best = (rule, m)
        if best is None:
            break
        out.extend(pieces(*best))
        pos = best[1].end()
    return out


def test_grammar_is_json_with_the_language_identity() -> None:
    g = grammar()
    assert g["scopeName"] == "source.semplan" and g["fileTypes"] == ["spec"]
    names = set().union(*(rule_scopes(rule) for rule, _ in match_rules(g)))
    for expected in (
        "comment.line.number-sign.semplan",
        "string.quoted.double.semplan",
        "constant.numeric.integer.semplan",
        "keyword.control.semplan",
        "keyword.operator.logical.semplan",
        "keyword.operator.comparison.semplan",
        "storage.type.declaration.semplan",
        "constant.language.semplan",
    ):
        assert expected in names


@pytest.mark.parametrize("word", keywords())
def test_every_keyword_of_the_language_is_highlighted(word: str) -> None:
    for written in (word, word.upper(), word.capitalize()):
        if word == "open":  # a keyword only as a state; alone it is the verb (see below)
            text, scope = scopes(f"d is {written}")[-1]
        else:
            [(text, scope)] = scopes(written)
        assert text == written and scope != "variable.other.semplan"


@pytest.mark.parametrize("line", [
    "action open each door, open each container",
    "never open lab_door unless in any of (corridor, lab)",
    "if alarm then do Open fridge_door",
    "when in fridge and fridge_door is closed, open fridge_door",
])
def test_open_as_a_verb_is_a_name_like_grab_not_a_constant(line: str) -> None:
    verbs = [scope for text, scope in scopes(line) if text.lower() == "open"]
    assert verbs and set(verbs) == {"variable.other.semplan"}


IS, NOT, STATE = "keyword.other.semplan", "keyword.operator.logical.semplan", "constant.language.semplan"


@pytest.mark.parametrize("line, state", [
    ("after the robot opens each door, it is open", [("is", IS), ("open", STATE)]),
    ("never grab beer unless fridge_door Is  not\tOPEN", [("Is", IS), ("not", NOT), ("OPEN", STATE)]),
    ("initially lab_door is closed and not alarm", [("is", IS), ("closed", STATE)]),
    ("when night, all doors are not closed", [("are", IS), ("not", NOT), ("closed", STATE)]),
])
def test_open_and_closed_as_a_state_are_constants(line: str, state: list[tuple[str, str]]) -> None:
    found = scopes(line)
    start = found.index(state[0])
    assert found[start:start + len(state)] == state


@pytest.mark.parametrize(
    "line, expected",
    [
        ("if person_in_kitchen then do grab beer  # fetch \"it\"", [
            ("if", "keyword.control.semplan"), ("person_in_kitchen", "variable.other.semplan"),
            ("then", "keyword.control.semplan"), ("do", "keyword.control.semplan"),
            ("grab", "variable.other.semplan"), ("beer", "variable.other.semplan"),
            ("# fetch \"it\"", "comment.line.number-sign.semplan"),
        ]),
        ('map "maps/a#b.yaml"', [
            ("map", "storage.type.declaration.semplan"), ('"maps/a#b.yaml"', "string.quoted.double.semplan"),
        ]),
        ("environment variable battery: 0..5", [
            ("environment", "storage.type.declaration.semplan"), ("variable", "storage.type.declaration.semplan"),
            ("battery", "variable.other.semplan"), (":", "punctuation.separator.colon.semplan"),
            ("0", "constant.numeric.integer.semplan"), ("..", "keyword.operator.range.semplan"),
            ("5", "constant.numeric.integer.semplan"),
        ]),
        ("Always not (battery >= -3 Or fridge_door is open).", [
            ("Always", "keyword.control.semplan"), ("not", "keyword.operator.logical.semplan"),
            ("(", "punctuation.section.parens.begin.semplan"), ("battery", "variable.other.semplan"),
            (">=", "keyword.operator.comparison.semplan"), ("-3", "constant.numeric.integer.semplan"),
            ("Or", "keyword.operator.logical.semplan"), ("fridge_door", "variable.other.semplan"),
            ("is", "keyword.other.semplan"), ("open", "constant.language.semplan"),
            (")", "punctuation.section.parens.end.semplan"), (".", "punctuation.terminator.semplan"),
        ]),
        ("when night, all doors are closed", [
            ("when", "keyword.control.semplan"), ("night", "variable.other.semplan"),
            (",", "punctuation.separator.comma.semplan"), ("all", "keyword.other.semplan"),
            ("doors", "keyword.other.semplan"), ("are", "keyword.other.semplan"),
            ("closed", "constant.language.semplan"),
        ]),
        ("visit room_2, if_open", [
            ("visit", "keyword.control.semplan"), ("room_2", "variable.other.semplan"),
            (",", "punctuation.separator.comma.semplan"), ("if_open", "variable.other.semplan"),
        ]),
    ],
)
def test_lines_get_the_expected_scopes(line: str, expected: list) -> None:
    assert scopes(line) == expected


def test_vscode_extension_points_at_the_grammar_and_the_server() -> None:
    package = json.loads((VSCODE / "package.json").read_text(encoding="utf-8"))
    [language] = package["contributes"]["languages"]
    [contributed] = package["contributes"]["grammars"]
    assert language["id"] == contributed["language"] == "semplan" and ".spec" in language["extensions"]
    assert contributed["scopeName"] == grammar()["scopeName"]
    assert (VSCODE / contributed["path"]).resolve() == GRAMMAR.resolve()
    configuration = json.loads((VSCODE / language["configuration"]).read_text(encoding="utf-8"))
    assert configuration["comments"]["lineComment"] == "#"
    assert "vscode-languageclient" in package["dependencies"]
    extension = (VSCODE / package["main"]).read_text(encoding="utf-8")
    assert 'require("vscode-languageclient/node")' in extension
    assert package["contributes"]["configuration"]["properties"]["semplan.server.args"]["default"] == ["lsp"]


def test_ltl_parenthesizes_a_negated_comparison():
    from semplan.logic.expr import And, Compare, Not, Var
    from semplan.lsp.ltl import render

    assert render(Not(Compare("location", "==", "hall"))) == "!(location = hall)"
    assert render(And((Var("a"), Compare("location", "==", "hall")))) == "a & location = hall"


def test_vscode_extension_carries_the_projects_license() -> None:
    """vsce asks before packaging an extension without a LICENSE file; it is the project's license."""
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    package = json.loads((VSCODE / "package.json").read_text(encoding="utf-8"))
    assert package["license"] == project["license"] == "MIT"
    project_license = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert (VSCODE / "LICENSE").read_text(encoding="utf-8") == project_license
    assert project_license.startswith("MIT License\n")
