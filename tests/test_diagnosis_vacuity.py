"""Vacuity: assumptions the environment cannot keep are reported as errors at their lines."""

from __future__ import annotations

import pytest

from semplan.diagnosis.vacuity import vacuity_problems
from semplan.spec import compile_file
from semplan.synthesis.solver import Solver

WORLD = "regions kitchen, hall\nkitchen connects to hall\nsensor s, t\nthe robot starts in kitchen\n"

#: rules after the 4 lines of WORLD -> (severity, lines reported, words of the cause)
CASES = {
    "initial": ("initially s\ninitially not t\ninitially not s\nvisit hall\n",
                "error", [5, 7], "initial assumptions contradict"),
    "no-move-at-start": ("assume infinitely often t\nassume always s\nassume if s then next not s\nvisit hall\n",
                         "error", [6, 7], "no move from the start"),
    "forced-dead-end": ("assume if in hall then next s\nassume if s then next not s\nassume if s then next s\n"
                        "visit kitchen\n", "error", [5, 6], "lead the environment into a state"),
    "liveness": ("assume infinitely often s\nassume if in kitchen then next not s\nassume infinitely often t\n"
                 "visit kitchen\n", "error", [5, 6], "fulfilling its liveness"),
    "reachable-dead-end": ("initially not s\nassume if s then next not s\nassume if s then next s\n"
                           "assume infinitely often t\nvisit hall\n", "warning", [6, 7], "reachable state (in "),
}


def compiled(tmp_path, name: str, rules: str):
    path = tmp_path / f"{name}.spec"
    path.write_text(WORLD + rules)
    return compile_file(str(path))


@pytest.mark.parametrize("name", sorted(CASES))
def test_conflicting_assumptions_are_reported_at_their_lines(tmp_path, name):
    rules, severity, lines, words = CASES[name]
    spec = compiled(tmp_path, name, rules)
    assert Solver(spec).solve(strategy=False).realizable, "vacuous specs are realizable"
    problems = vacuity_problems(spec)
    assert [d.span.line for d in problems] == lines
    assert {d.severity for d in problems} == {severity}
    assert all(words in d.message for d in problems)
    # each diagnostic names the other conflicting lines
    for d in problems:
        for other in lines:
            if other != d.span.line:
                assert f"{name}.spec:{other}" in d.message


def test_keepable_assumptions_are_not_reported(tmp_path):
    spec = compiled(tmp_path, "fine", "assume infinitely often s\nif s then next in hall\nvisit kitchen\n")
    assert vacuity_problems(spec) == []


def test_robotics_start_that_no_state_satisfies(tmp_path):
    spec = compiled(tmp_path, "start", "initially s\ninitially s implies in hall\nvisit hall\n")
    assert Solver(spec, "robotics").solve(strategy=False).realizable
    problems = vacuity_problems(spec, "robotics")
    assert [d.span.line for d in problems] == [4, 5, 6]
    assert all(d.severity == "error" and "no start satisfies" in d.message for d in problems)
    # under the default semantics the same spec is simply unrealizable, not vacuous
    assert not Solver(spec).solve(strategy=False).realizable
    assert vacuity_problems(spec) == []
