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


def register(main: click.Group, check: click.Group) -> None:
    @check.command("controller")
    @spec_argument
    @click.argument("controller_path", metavar="CONTROLLER", type=click.Path(dir_okay=False))
    @map_option
    @click.option(
        "--semantics", type=click.Choice(["default", "robotics"]), default=None,
        help="Initial-condition semantics to check against (default: the one recorded in the controller file).",
    )
    @json_option
    @user_errors
    def check_controller(spec: str, controller_path: str, map_path: str | None, semantics: str | None, as_json: bool) -> None:
        """Verify that CONTROLLER implements SPEC, by a code path separate from the synthesizer.

        CONTROLLER is a symbolic controller (.ctrl), an explicit one (semplan's JSON), or a
        slugs --explicitStrategy --jsonOutput file (also semplan's --slugs-json) for the
        slugsin or spec it came from. Checks value domains, initial states, that every
        environment move allowed by the assumptions has an answer, the safety guarantees on
        every reachable transition, and that no run fair to the environment's liveness
        assumptions misses a goal forever, all with BDD fixpoints.

        Exit 0: the controller satisfies the spec; 1: it violates it; 2: input error.
        """
        from semplan.api import verify

        gr1 = load_gr1(spec, map_path)
        report = verify(gr1, controller_path, semantics)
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

