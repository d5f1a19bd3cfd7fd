"""``check controller``: verify a controller file against its spec, independently of the synthesizer."""

from __future__ import annotations

import sys

import click
from rich.table import Table

from semplan.cli.common import (
    EXIT_NEGATIVE,
    console,
    emit_json,
    json_option,
    load_gr1,
    map_option,
    spec_argument,
    user_errors,
)
from semplan.errors import SemplanError
from semplan.logic.gr1 import GR1Spec
from semplan.synthesis.controller import ExplicitController


def check_same_variables(spec: GR1Spec, declared: GR1Spec, controller_path: str) -> None:
    """A controller file names the variables it was made for; they must be the spec's."""
    ours = {v.name: (v.owner, v.domain) for v in spec.variables}
    theirs = {v.name: (v.owner, v.domain) for v in declared.variables}
    if ours == theirs:
        return
    missing = sorted(set(ours) - set(theirs))
    extra = sorted(set(theirs) - set(ours))
    changed = sorted(n for n in set(ours) & set(theirs) if ours[n] != theirs[n])
    problems = [f"lacks {', '.join(missing)}"] if missing else []
    problems += [f"has {', '.join(extra)}, which the spec does not declare"] if extra else []
    problems += [f"declares {', '.join(changed)} with another owner or domain"] if changed else []
    raise SemplanError(
        f"{controller_path}: the controller was made for other variables than the spec's: it {'; it '.join(problems)}"
    )


def register(main: click.Group, check: click.Group) -> None:
    @check.command("controller")
    @spec_argument
    @click.argument("controller_path", metavar="CONTROLLER.json", type=click.Path(dir_okay=False))
    @map_option
    @click.option(
        "--semantics", type=click.Choice(["default", "robotics"]), default=None,
        help="Initial-condition semantics to check against (default: the one recorded in the controller file).",
    )
    @json_option
    @user_errors
    def check_controller(spec: str, controller_path: str, map_path: str | None, semantics: str | None, as_json: bool) -> None:
        """Verify that CONTROLLER.json implements SPEC, by a code path separate from the synthesizer.

        Checks value domains, initial states, that every environment move allowed by the
        assumptions has exactly one answer, the safety guarantees on every transition, and that
        no run fair to the environment's liveness assumptions misses a goal forever.

        Exit 0: the controller satisfies the spec; 1: it violates it; 2: input error.
        """
        from semplan.synthesis.verifier import verify

        gr1 = load_gr1(spec, map_path)
        check_same_variables(gr1, ExplicitController.load(controller_path).spec, controller_path)
        controller = ExplicitController.load(controller_path, gr1)
        report = verify(gr1, controller, semantics)
        if as_json:
            emit_json({"spec": spec, "controller": controller_path, **report.to_json()})
        else:
            table = Table(title=f"{controller_path} against {spec}")
            for column in ("check", "result", "detail"):
                table.add_column(column)
            for c in report.checks:
                table.add_row(c.name, "[green]ok[/]" if c.ok else "[red]FAILED[/]", c.detail)
            console.print(table)
            for failure in report.failures:
                console.print(f"- {failure}", markup=False, highlight=False, soft_wrap=True)
            verdict = "satisfies" if report.ok else "violates"
            console.print(f"controller {verdict} the spec ({report.stats.get('semantics')} semantics)")
        if not report.ok:
            sys.exit(EXIT_NEGATIVE)
