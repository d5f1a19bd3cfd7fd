"""``semplan explain``: why a spec is unrealizable, or whether its "realizable" is vacuous.

``print_explanation`` is shared with ``check realizability``, which calls it
after its verdict unless ``--no-explain`` is given (docs/diagnosis.md).
"""

from __future__ import annotations

import sys

import click
from rich.padding import Padding
from rich.text import Text

from semplan.cli.common import EXIT_OK, console, emit_json, err_console, json_option, load_gr1, map_option, spec_argument, user_errors
from semplan.errors import SemplanError


strict_option = click.option(
    "--strict", is_flag=True, help="Refuse a vacuously realizable spec (exit 2) instead of warning about it.",
)


def vacuity_gate(spec, semantics: str, strict: bool, as_json: bool, solver=None) -> list[dict]:
    """The vacuity check of ``check realizability``, for commands that go on to use the controller.

    Assumptions the environment cannot keep are warnings (on stderr; returned
    as JSON for the command's document); with ``strict`` they refuse the spec
    like an input error (exit 2). ``solver`` may be the synthesizer's, so its
    clause BDDs are reused: the check recombines the game's parts, which a
    strategy built from it no longer reads.
    """
    from dataclasses import replace

    from semplan.diagnosis.rules import RuleGame
    from semplan.diagnosis.vacuity import vacuity_problems

    problems = vacuity_problems(spec, semantics, RuleGame(spec, semantics, solver))
    if strict and any(d.severity == "error" for d in problems):
        raise SemplanError(problems)
    shown = [replace(d, severity="warning") for d in problems]
    if not as_json:
        for diagnostic in shown:
            err_console.print(diagnostic.render(), markup=False, highlight=False, soft_wrap=True)
    return [d.to_json() for d in shown]


def print_explanation(explanation) -> None:
    """Diagnostics (errors, core notes, vacuity) on stderr, compiler-style; the play-out on stdout."""
    for diagnostic in explanation.diagnostics():
        err_console.print(diagnostic.render(), markup=False, highlight=False, soft_wrap=True)
    print_playout(explanation.playout)


def print_playout(lines: list[str]) -> None:
    """The play-out, each step wrapped to the terminal with its continuation lines indented."""
    if lines:
        console.print("how the environment wins:", markup=False, highlight=False)
        for line in lines:
            console.print(Padding(Text(line), (0, 0, 0, 2), expand=False), highlight=False)


def register(main: click.Group, check: click.Group) -> None:
    @main.command()
    @spec_argument
    @map_option
    @click.option(
        "--semantics", type=click.Choice(["default", "robotics"]), default="default", show_default=True,
        help="Initial-condition semantics (docs/synthesis.md).",
    )
    @json_option
    @user_errors
    def explain(spec, map_path, semantics, as_json):
        """Explain the realizability verdict of SPEC in the spec's own words.

        For an unrealizable spec: the kind of failure, a minimal unrealizable
        core of the robot's rules (file:line) and a play of the environment's
        winning moves. For every spec: assumptions the environment cannot keep.
        Exit codes: 0 realizable, 1 unrealizable, 2 bad input or vacuously
        realizable (the assumptions must be fixed).
        """
        from semplan.diagnosis.explain import explain as explain_spec

        explanation = explain_spec(load_gr1(spec, map_path), semantics)
        if as_json:
            emit_json({"ok": explanation.exit_code == EXIT_OK, "explanation": explanation.to_json()})
        else:
            verdict = "realizable" if explanation.realizable else "unrealizable"
            if explanation.vacuous:
                verdict = "realizable, but only vacuously"
            console.print(f"{verdict} ({semantics} semantics)", markup=False, highlight=False)
            print_explanation(explanation)
        sys.exit(explanation.exit_code)
