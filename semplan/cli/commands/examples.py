"""``semplan examples``: the shipped specs, maps, scenarios and robot files, listed or copied to a folder."""

from __future__ import annotations

import click
from rich.table import Table

from semplan.cli.common import console, emit_json, json_option, user_errors


def register(main: click.Group, check: click.Group) -> None:
    @main.group(invoke_without_command=True)
    @json_option
    @click.pass_context
    @user_errors
    def examples(ctx: click.Context, as_json: bool) -> None:
        """The shipped examples: specs, floorplans, scenarios, robot files.

        \b
        semplan examples list               what there is (the default)
        semplan examples copy DIR           copy them all into DIR, then:
        cd DIR && semplan simulate specs/beer.spec --scenario scenarios/beer-door-closed.yaml
        """
        if ctx.invoked_subcommand is None:
            _list(as_json)

    @examples.command("list")
    @json_option
    @user_errors
    def list_examples(as_json: bool) -> None:
        """List the examples: path, kind, what each is (the default)."""
        _list(as_json)

    @examples.command("copy")
    @click.argument("destination", metavar="DIR", type=click.Path(file_okay=False))
    @json_option
    @user_errors
    def copy(destination: str, as_json: bool) -> None:
        """Copy every example into DIR, laid out as in semplan's source tree.

        DIR is made if it is missing (in a folder that exists). Refused, with
        nothing written, when any of the files is in DIR already.
        """
        from semplan.examples import copy_examples

        copied = copy_examples(destination)
        if as_json:
            emit_json({"ok": True, "folder": destination, "copied": [e.to_json() for e in copied]})
            return
        console.print(f"copied {len(copied)} example files into {destination}", markup=False)
        console.print(f"try: cd {destination} && semplan simulate specs/beer.spec "
                      "--scenario scenarios/beer-door-closed.yaml --render beer-run.svg", markup=False, soft_wrap=True)


def _list(as_json: bool) -> None:
    from semplan.examples import examples, folder

    shipped = examples()
    if as_json:
        emit_json({"ok": True, "folder": str(folder()), "examples": [e.to_json() for e in shipped]})
        return
    table = Table(title=f"{len(shipped)} examples (`semplan examples copy DIR` copies them)")
    for column in ("path", "kind", "what"):
        table.add_column(column)
    for example in shipped:
        table.add_row(example.path, example.kind, example.summary)
    console.print(table)
