"""The verifier on hand-built controllers: a correct one passes, each kind of mistake is named."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest
from click.testing import CliRunner

from semplan.cli import main
from semplan.errors import SourceSpan
from semplan.logic.expr import Compare, Implies, Or, Var
from semplan.logic.gr1 import Clause, EnumDomain, GR1Spec, Variable
from semplan.synthesis import verifier
from semplan.synthesis.controller import ControllerState, ExplicitController
from semplan.synthesis.verifier import verify


def at(line: int) -> SourceSpan:
    return SourceSpan("errand.spec", line, 1)


REQ = Variable("req", "env", role="sensor")
LOC = Variable("location", "sys", EnumDomain(("hall", "kitchen")), role="location")
GRANT = Variable("grant", "sys", role="action", verb="grant", target="request")

#: the robot grants exactly when asked, and keeps visiting the kitchen as long as requests keep coming
SPEC = GR1Spec(
    variables=(REQ, LOC, GRANT),
    env_init=(Clause(Implies(Var("req"), Var("req")), at(1), "anything goes at first"),),
    sys_init=(Clause(Compare("location", "==", "hall"), at(2), "start in the hall"),),
    sys_safety=(Clause(Implies(Var("grant", True), Var("req", True)), at(3), "grant only on request"),),
    env_liveness=(Clause(Var("req"), at(4), "requests keep coming"),),
    sys_liveness=(Clause(Compare("location", "==", "kitchen"), at(5), "visit the kitchen"),),
    name="errand",
)

# states (req, location, grant), with grant == req
VALUES = {
    0: (False, "hall", False),
    1: (True, "hall", True),
    2: (False, "kitchen", False),
    3: (True, "kitchen", True),
}


def controller(successors: dict[int, list[int]], initial=(0, 1), values=VALUES, spec=SPEC, semantics="default"):
    states = [ControllerState(i, dict(zip(("req", "location", "grant"), v))) for i, v in values.items()]
    return ExplicitController(spec, states, list(initial), successors, semantics)


#: alternate hall and kitchen, answer both possible requests
ALTERNATE = {0: [2, 3], 1: [2, 3], 2: [0, 1], 3: [0, 1]}


@pytest.fixture(params=["explicit", "bdd"])
def enumeration(request, monkeypatch):
    """Run each test with brute-force enumeration and with the BDD path."""
    if request.param == "bdd":
        monkeypatch.setattr(verifier, "EXPLICIT_LIMIT", 0)
    return request.param


def failing(report, check: str) -> str:
    assert not report.ok
    by_name = {c.name: c for c in report.checks}
    assert not by_name[check].ok, report.checks
    return "\n".join(report.failures)


def test_correct_controller_is_accepted(enumeration):
    report = verify(SPEC, controller(ALTERNATE))
    assert report.ok, report.failures
    assert [c.name for c in report.checks] == ["domains", "initial states", "environment moves", "system safety", "system goals"]
    assert report.stats["reachable"] == 4 and report.stats["transitions"] == 8


def test_dropped_transition_is_rejected(enumeration):
    report = verify(SPEC, controller({**ALTERNATE, 0: [2]}))
    message = failing(report, "environment moves")
    assert "from state 0 [in hall] the controller has no successor for the inputs [req]" in message


def test_flipped_output_bit_is_rejected(enumeration):
    values = {**VALUES, 2: (False, "kitchen", True)}  # grants without a request
    message = failing(verify(SPEC, controller(ALTERNATE, values=values)), "system safety")
    assert 'breaks the safety guarantee "grant only on request" (errand.spec:3:1)' in message
    assert "to state 2 [in kitchen, grant request]" in message


def test_wrong_initial_state_is_rejected(enumeration):
    report = verify(SPEC, controller(ALTERNATE, initial=(2, 1)))
    message = failing(report, "system safety")
    assert 'initial state 2 [in kitchen] breaks the initial guarantee "start in the hall" (errand.spec:2:1)' in message
    assert "no initial state for the initial inputs [no input on]" in failing(report, "initial states")


def test_missing_initial_input_is_rejected(enumeration):
    message = failing(verify(SPEC, controller(ALTERNATE, initial=(0,))), "initial states")
    assert "no initial state for the initial inputs [req]" in message


def test_cycle_avoiding_a_goal_under_fair_environment_is_rejected(enumeration):
    stay = {0: [0, 1], 1: [0, 1]}
    values = {i: VALUES[i] for i in (0, 1)}
    message = failing(verify(SPEC, controller(stay, values=values)), "system goals")
    assert 'the goal "visit the kitchen" (errand.spec:5:1) is never reached on the cycle' in message
    assert "every environment liveness assumption holds on it" in message


def test_cycle_avoiding_a_goal_only_when_the_environment_is_unfair_is_accepted(enumeration):
    # go to the kitchen only after a request: staying in the hall forever needs requests to stop
    lazy = {0: [0, 1], 1: [2, 3], 2: [0, 1], 3: [2, 3]}
    report = verify(SPEC, controller(lazy))
    assert report.ok, report.failures


def test_without_liveness_assumptions_any_goal_avoiding_cycle_counts(enumeration):
    lazy = {0: [0, 1], 1: [2, 3], 2: [0, 1], 3: [2, 3]}
    message = failing(verify(replace(SPEC, env_liveness=()), controller(lazy)), "system goals")
    assert "the environment has no liveness assumptions" in message and "cycle 0 -> 0" in message


def test_ambiguous_and_ruled_out_successors_are_rejected(enumeration):
    sticky = replace(SPEC, env_safety=(Clause(Implies(Var("req"), Var("req", True)), at(6), "requests persist"),))
    message = failing(verify(sticky, controller(ALTERNATE)), "environment moves")
    assert "from state 1 [req, in hall, grant request] successor 2 answers the inputs [no input on], " \
           "which the environment's assumptions rule out" in message
    doubled = {**ALTERNATE, 0: [2, 3, 3]}
    assert "have 2 successors (3, 3)" in failing(verify(SPEC, controller(doubled)), "environment moves")


def test_values_outside_the_domain_stop_the_checks():
    values = {**VALUES, 3: (True, "garage", True)}
    report = verify(SPEC, controller(ALTERNATE, values=values))
    message = failing(report, "domains")
    assert "state 3 gives location the value 'garage', outside its domain (hall, kitchen)" in message
    assert all(not c.ok and c.detail.startswith("skipped") for c in report.checks[1:])


def test_robotics_semantics_needs_every_allowed_start(enumeration):
    # robotics: the robot may start in (req, hall, grant) for any req and grant the guarantees allow
    message = failing(verify(SPEC, controller(ALTERNATE), semantics="robotics"), "initial states")
    assert "no initial state for [req, in hall], which both initial conditions allow" in message
    assert "no initial state for [in hall, grant request]" in message


# -- the command line -------------------------------------------------------------------------

SLUGSIN = """\
[INPUT]
a
[OUTPUT]
c
[SYS_TRANS]
^ c' a'
[SYS_LIVENESS]
| c a
"""


def write_case(tmp_path, successors):
    spec_path = tmp_path / "echo.slugsin"
    spec_path.write_text(SLUGSIN)
    # c' = !a': states (a, c)
    values = {0: (False, False), 1: (True, False), 2: (False, True), 3: (True, True)}
    from semplan.logic.slugsin import read_slugsin

    spec = read_slugsin(str(spec_path))
    states = [ControllerState(i, {"a": a, "c": c}) for i, (a, c) in values.items()]
    ctrl = ExplicitController(spec, states, [0, 1], successors)
    ctrl_path = tmp_path / "echo.controller.json"
    ctrl_path.write_text(json.dumps(ctrl.to_json()))
    return str(spec_path), str(ctrl_path)


def test_cli_accepts_a_correct_controller(tmp_path):
    paths = write_case(tmp_path, {0: [2, 1], 1: [2, 1], 2: [2, 1]})
    result = CliRunner().invoke(main, ["check", "controller", *paths, "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["ok"] is True


def test_cli_rejects_a_violating_controller(tmp_path):
    paths = write_case(tmp_path, {0: [0, 1], 1: [2, 1], 2: [2, 1]})  # from 0, a' false is answered with c' false
    result = CliRunner().invoke(main, ["check", "controller", *paths])
    assert result.exit_code == 1
    assert "FAILED" in result.output and "controller violates the spec" in result.output
    assert 'breaks the safety guarantee "^ c\' a\'" (' in " ".join(result.output.split())


def test_cli_input_errors_exit_2(tmp_path):
    spec_path, ctrl_path = write_case(tmp_path, {0: [2, 1], 1: [2, 1], 2: [2, 1]})
    bad = tmp_path / "bad.json"
    bad.write_text("{ not json")
    result = CliRunner().invoke(main, ["check", "controller", spec_path, str(bad)])
    assert result.exit_code == 2 and "bad.json:1:3: error: invalid JSON" in " ".join(result.output.split())
    other = tmp_path / "other.slugsin"
    other.write_text(SLUGSIN.replace("c\n[SYS", "d\n[SYS").replace("c'", "d'").replace("| c a", "| d a"))
    result = CliRunner().invoke(main, ["check", "controller", str(other), ctrl_path, "--json"])
    assert result.exit_code == 2
    assert "made for other variables" in json.loads(result.output)["diagnostics"][0]["message"]


def test_initial_assumption_about_outputs_quantifies_them(enumeration):
    # "req or in the hall" allows both inputs at the start (the robot can be in the hall)
    about_outputs = replace(SPEC, env_init=(Clause(Or((Var("req"), Compare("location", "==", "hall"))), at(1), "req or hall"),))
    assert verify(about_outputs, controller(ALTERNATE)).ok
    message = failing(verify(about_outputs, controller(ALTERNATE, initial=(0,))), "initial states")
    assert "no initial state for the initial inputs [req]" in message


def test_a_goal_index_outside_the_spec_goals_is_a_domain_failure():
    states = [ControllerState(i, dict(zip(("req", "location", "grant"), v)), goal=5 if i == 2 else 0)
              for i, v in VALUES.items()]
    report = verify(SPEC, ExplicitController(SPEC, states, [0, 1], ALTERNATE))
    assert "state 2 pursues goal 5, but the spec has goals 0..0" in failing(report, "domains")


def test_cli_a_binary_controller_file_is_an_input_error(tmp_path):
    spec_path, _ = write_case(tmp_path, {0: [2, 1], 1: [2, 1], 2: [2, 1]})
    binary = tmp_path / "binary.json"
    binary.write_bytes(b"\xff\xfe\x92\x00garbage")
    result = CliRunner().invoke(main, ["check", "controller", spec_path, str(binary), "--json"])
    assert result.exit_code == 2
    assert "not a UTF-8 text file" in json.loads(result.stdout)["diagnostics"][0]["message"]
