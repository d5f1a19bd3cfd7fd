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

strict_option = click.option(
    "--strict", is_flag=True,
    help="Exit 3 (not 0) when the spec is realizable only vacuously, and report the assumptions as errors.",
)

VACUOUS_WARNING = (
    "realizable only vacuously: the robot can stop the environment from keeping its assumptions, "
    "so the robot's own rules promise nothing (exit 3 with --strict)"
)


def vacuity_gate(spec, semantics: str, strict: bool, as_json: bool, solver=None) -> list[dict]:
    """The vacuity check of ``check realizability``, for commands that go on to use the controller.

    Assumptions the environment cannot keep are warnings (on stderr, under the
    banner; returned as JSON for the command's document). With ``strict`` a
    vacuous spec stops the command with exit 3 before it writes or runs
    anything, as ``check realizability --strict`` answers. ``solver`` may be
    one whose strategy is no longer needed, so its clause BDDs are reused.
    """
    from semplan.diagnosis.explain import Explanation
    from semplan.diagnosis.rules import RuleGame
    from semplan.diagnosis.vacuity import vacuity_problems

    verdict = Explanation(True, semantics, vacuity=vacuity_problems(spec, semantics, RuleGame(spec, semantics, solver)))
    code = verdict.exit_code(strict)
    shown = verdict.diagnostics(strict)
    if as_json:
        if code:
            emit_json({"ok": False, "vacuous": True, "vacuity": [d.to_json() for d in shown]})
    else:
        if verdict.vacuous:
            err_console.print(f"[bold yellow]warning:[/] {VACUOUS_WARNING}", highlight=False, soft_wrap=True)
        for diagnostic in shown:
            err_console.print(diagnostic.render(), markup=False, highlight=False, soft_wrap=True)
    if code:
        sys.exit(code)
    return [d.to_json() for d in shown]


def print_explanation(explanation, strict: bool = False, out=None) -> None:
    """Diagnostics (errors, core notes, vacuity) on stderr, compiler-style; the play-out on ``out`` (stdout).

    A vacuous verdict gets a banner first: the exit code is 0 unless ``strict``,
    so the warning is what a reader must not miss.
    """
    if explanation.vacuous:
        err_console.print(f"[bold yellow]warning:[/] {VACUOUS_WARNING}", highlight=False, soft_wrap=True)
    for diagnostic in explanation.diagnostics(strict):
        err_console.print(diagnostic.render(), markup=False, highlight=False, soft_wrap=True)
    print_playout(explanation.playout, out)


def print_playout(lines: list[str], out=None) -> None:
    """The play-out, each step wrapped to the terminal with its continuation lines indented (on ``out``, or stdout)."""
    out = out or console
    if lines:
        out.print("how the environment wins:", markup=False, highlight=False)
        for line in lines:
            out.print(Padding(Text(line), (0, 0, 0, 2), expand=False), highlight=False)


def register(main: click.Group, check: click.Group) -> None:
    @main.command()
    @spec_argument
    @map_option
    @click.option(
        "--semantics", type=click.Choice(["default", "robotics"]), default="default", show_default=True,
        help="Initial-condition semantics (docs/synthesis.md).",
    )
    @strict_option
    @json_option
    @user_errors
    def explain(spec, map_path, semantics, strict, as_json):
        """Explain the realizability verdict of SPEC in the spec's own words.

        For an unrealizable spec: the kind of failure, a minimal unrealizable
        core of the robot's rules (file:line) and a play of the environment's
        winning moves. For every spec: assumptions the environment cannot keep.
        Exit codes: 0 realizable (a vacuous verdict is a warning), 1
        unrealizable, 2 bad input, 3 vacuously realizable with --strict.
        """
        from semplan.diagnosis.explain import explain as explain_spec

        explanation = explain_spec(load_gr1(spec, map_path), semantics)
        if as_json:
            emit_json({"ok": explanation.exit_code(strict) == EXIT_OK, "explanation": explanation.to_json()})
        else:
            verdict = "realizable" if explanation.realizable else "unrealizable"
            if explanation.vacuous:
                verdict = "realizable, but only vacuously"
            console.print(f"{verdict} ({semantics} semantics)", markup=False, highlight=False)
            print_explanation(explanation, strict)
        sys.exit(explanation.exit_code(strict))
