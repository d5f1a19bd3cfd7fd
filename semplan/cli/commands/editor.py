"""Editor support: ``fmt`` rewrites specs in their canonical layout, ``lsp`` serves editors over stdio."""

from __future__ import annotations

import difflib
import sys

import click

from semplan.cli.common import EXIT_NEGATIVE, emit_json, json_option, user_errors
from semplan.cli.outputs import rewrite_in_place
from semplan.errors import SemplanError, printable


def _unified_diff(path: str, before: str, after: str) -> str:
    return "".join(
        difflib.unified_diff(
            before.splitlines(keepends=True), after.splitlines(keepends=True), f"{path} (original)", f"{path} (formatted)"
        )
    )


def register(main: click.Group, check: click.Group) -> None:
    @main.command()
    @click.argument("specs", nargs=-1, required=True, type=click.Path(dir_okay=False))
    @click.option("--check", "check_only", is_flag=True, help="Write nothing; exit 1 when a file would change (for CI).")
    @click.option("--diff", "show_diff", is_flag=True, help="Print what would change as a unified diff; write nothing.")
    @json_option
    @user_errors
    def fmt(specs, check_only, show_diff, as_json):
        """Rewrite SPEC files in the canonical layout, keeping every comment.

        Keywords go lower case, spacing and blank lines are made uniform; names,
        numbers, strings and comments are kept as written. A file is written
        (atomically) only when it changes. Every file is checked before any is
        written, so a syntax error in one leaves all of them untouched.
        """
        from semplan.spec.format import format_text
        from semplan.spec.parser import parse_text, read_source

        results, diagnostics = [], []
        for path in specs:
            try:
                before = read_source(path)
                parse_text(before, path)  # what the parser rejects is not formatted: its words could change
                results.append((path, before, format_text(before, path)))
            except SemplanError as exc:
                diagnostics.extend(exc.diagnostics)
        if diagnostics:
            raise SemplanError(diagnostics)
        write = not (check_only or show_diff)
        report = []
        for path, before, after in results:
            changed = before != after
            if changed and write:
                rewrite_in_place(path, after)
            entry = {"file": path, "changed": changed, "written": changed and write}
            if show_diff:
                entry["diff"] = _unified_diff(path, before, after)
            report.append(entry)
        if as_json:
            emit_json({"ok": not (check_only and any(e["changed"] for e in report)), "files": report})
        else:
            for entry in report:
                if show_diff and entry["diff"]:
                    click.echo(printable(entry["diff"]), nl=False)
                elif entry["changed"]:
                    verb = "reformatted" if entry["written"] else "would reformat"
                    click.echo(printable(f"{verb} {entry['file']}"))
            changed = sum(e["changed"] for e in report)
            click.echo(f"{changed} of {len(report)} file(s) {'changed' if write else 'would change'}")
        if check_only and any(e["changed"] for e in report):
            sys.exit(EXIT_NEGATIVE)

    @main.command()
    @json_option
    @user_errors
    def lsp(as_json):
        """Run the semplan language server on stdin/stdout (started by an editor).

        Diagnostics while typing (syntax, names, GR(1) form), realizability on
        save, completion, hover (the GR(1) clauses of a rule) and go to
        definition. Setup for VS Code, Neovim and Emacs: docs/editors.md.
        With --json, print the server's capabilities instead of serving.
        """
        from semplan.extras import require

        require("pygls", "semplan lsp")
        from semplan.lsp.server import build_server

        server = build_server()
        if as_json:
            emit_json({"name": server.name, "version": server.version, "features": sorted(server.feature_names)})
            return
        server.serve_stdio()
