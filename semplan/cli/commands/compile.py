"""``semplan compile`` (a spec to GR(1) as JSON, slugsin or LTL) and ``semplan check syntax``."""

from __future__ import annotations

import json
from pathlib import Path

import click
from rich.table import Table

from semplan.cli.common import (
    console,
    emit_json,
    json_option,
    map_option,
    rules_in,
    spec_argument,
    spec_inputs,
    user_errors,
    with_rules,
    write_output,
)
from semplan.errors import SemplanError
from semplan.logic.gr1 import PARTS, EnumDomain, GR1Spec, IntDomain

FORMATS = ("json", "slugsin", "ltl")


def _compile(spec_path: str, map_path: str | None) -> GR1Spec:
    if not spec_path.endswith(".spec"):
        raise SemplanError(f"{spec_path}: expected a .spec file")
    from semplan.execution.verbs import check_declared_actions
    from semplan.spec import compile_file

    compiled = compile_file(spec_path, map_path=map_path)
    check_declared_actions(compiled)
    return with_rules(compiled, spec_path)


def _domain_text(variable) -> str:
    if isinstance(variable.domain, EnumDomain):
        return "{" + ", ".join(variable.domain.values) + "}"
    if isinstance(variable.domain, IntDomain):
        return f"{variable.domain.low}..{variable.domain.high}"
    return "bool"


def spec_as_ltl(spec: GR1Spec) -> str:
    """The spec as readable LTL, one clause a line with the rule it came from."""
    from semplan.lsp.ltl import render_clause

    lines = [f"# {spec.name}: (assumptions) -> (guarantees)"]
    for owner, word in (("env", "inputs"), ("sys", "outputs")):
        declared = [f"{v.name}: {_domain_text(v)}" for v in spec.variables if v.owner == owner]
        lines.append(f"# {word}: " + (", ".join(declared) or "none"))
    for side, prefix in (("assumptions", "env_"), ("guarantees", "sys_")):
        lines.append("")
        lines.append(f"{side}:")
        clauses = [(part, c) for part in PARTS if part.startswith(prefix) for c in spec.part(part)]
        if not clauses:
            lines.append("  true")
        for part, clause in clauses:
            formula = render_clause(part, clause.formula)[1]
            where = f" ({clause.origin})" if clause.origin else ""
            lines.append(f"  {formula}    # {clause.text}{where}")
    return "\n".join(lines) + "\n"


def render(spec: GR1Spec, fmt: str) -> str:
    if fmt == "json":
        from semplan.spec.dump import spec_to_json

        return json.dumps(spec_to_json(spec), indent=2, default=str) + "\n"
    if fmt == "slugsin":
        from semplan.logic.slugsin import write_slugsin

        return write_slugsin(spec)
    return spec_as_ltl(spec)


def summary(spec: GR1Spec) -> dict:
    return {
        "name": spec.name,
        "map": spec.metadata.get("map"),
        "includes": spec.metadata.get("includes", []),
        "inputs": len(spec.inputs),
        "outputs": len(spec.outputs),
        "parts": {part: len(spec.part(part)) for part in PARTS},
        "rules": {part: rules_in(spec.part(part)) for part in PARTS},
        "left_out": spec.metadata.get("left_out", []),
        "notes": spec.metadata.get("notes", []),
        "no_primitive": _without_primitive(spec),
    }


def _without_primitive(spec: GR1Spec) -> list[str]:
    """The actions whose verb has no built-in primitive: simulate runs them as timed actions (docs/simulation.md)."""
    from semplan.execution.verbs import BUILT_IN_VERBS

    return [v.name for v in spec.outputs if v.role == "action" and v.verb not in BUILT_IN_VERBS]


def register(main: click.Group, check: click.Group) -> None:
    @main.command("compile")
    @spec_argument
    @map_option
    @click.option("--to", "fmt", type=click.Choice(FORMATS), default="json", show_default=True,
                  help="json: variables and the six parts with spans; slugsin: for slugs; ltl: readable formulas.")
    @click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
                  help="Write to this file instead of standard output.")
    @json_option
    @user_errors
    def compile_command(spec, map_path, fmt, output, as_json):
        """Compile SPEC to its GR(1) formulas.

        Exit codes: 0 compiled, 2 the spec has errors (printed as file:line:col).
        With --json the result is wrapped in {"ok": true, "format": ..., "output": ...}.
        """
        output = None if output == "-" else output  # '-' is standard output, the default
        compiled = _compile(spec, map_path)
        text = render(compiled, fmt)
        if output:
            write_output(output, text, protected=spec_inputs(compiled, spec, map_path))
        if as_json:
            emit_json({"ok": True, "format": fmt, "file": output, "output": None if output else text})
        elif output:
            console.print(f"wrote {output} ({fmt})", markup=False)
        else:
            click.echo(text, nl=False)

    @check.command("syntax")
    @spec_argument
    @map_option
    @json_option
    @user_errors
    def check_syntax(spec, map_path, as_json):
        """Lint SPEC: syntax, names and types, and that every rule is GR(1); note who the rules bind.

        Exit codes: 0 no errors, 2 errors (each printed as file:line:col with a hint).
        """
        from semplan.spec import binding_notes

        compiled = _compile(spec, map_path)
        facts = summary(compiled)
        if as_json:
            emit_json({"ok": True, "file": spec, **facts})
            return
        table = Table(title=f"{spec}: ok", title_justify="left")
        table.add_column("part")
        table.add_column("rules", justify="right")
        table.add_column("clauses", justify="right")
        for part in PARTS:
            table.add_row(part, str(facts["rules"][part]), str(facts["parts"][part]))
        console.print(table)
        world = f"map {facts['map']}" if facts["map"] else "no map"
        included = ", ".join(Path(p).name for p in facts["includes"]) or "nothing"
        console.print(
            f"{facts['inputs']} inputs, {facts['outputs']} outputs; {world}; includes {included}", markup=False
        )
        if facts["left_out"]:
            console.print("left out, as nothing the robot must do depends on them:", markup=False)
            for item in facts["left_out"]:
                console.print(f"  {item['name']}: {item['why']}", markup=False)
        hinted: set[str] = set()
        for note in binding_notes(compiled):
            console.print(f"{note.span}: note: {note.message}", markup=False)
            if note.hint and note.hint not in hinted:  # the same advice once is enough
                hinted.add(note.hint)
                console.print(f"  hint: {note.hint}", markup=False)
        if facts["no_primitive"]:
            console.print(
                f"note: no built-in primitive for {', '.join(facts['no_primitive'])}; simulate runs these as timed"
                " actions (the map's actions: gives their seconds; docs/simulation.md) unless one is registered"
                " (semplan.execution.register_primitive)",
                markup=False,
            )
