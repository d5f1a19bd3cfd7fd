"""What every command shares: error rendering, JSON output, the rich consoles."""

from __future__ import annotations

import functools
import json
import math
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click
from rich.console import Console

from semplan.cli.outputs import OutputFiles, write_output  # noqa: F401 (the commands import them from here)
from semplan.errors import Diagnostic, SemplanError, printable


class _TerminalSafeConsole(Console):
    """A rich console that shows control characters in the strings it renders as U+FFFD (docs/architecture.md).

    Every string printed (a message, a table cell) passes through ``render_str``,
    so a region name or include path holding an escape sequence cannot retitle
    or clear the user's terminal; rich's own styling is added after. Emoji codes
    are off: ``deep.yaml:100:3`` is a position, not ``:100:``.
    """

    def render_str(self, text: str, *args, **kwargs):
        return super().render_str(printable(text), *args, **kwargs)


#: human output goes to stdout; diagnostics to stderr
console = _TerminalSafeConsole(highlight=False, emoji=False)
err_console = _TerminalSafeConsole(stderr=True, highlight=False, emoji=False)

EXIT_OK, EXIT_NEGATIVE, EXIT_INPUT = 0, 1, 2

json_option = click.option("--json", "as_json", is_flag=True, help="Print a machine-readable JSON document instead of tables.")


def _finite(data: Any) -> Any:
    """``data`` with every NaN or infinite float replaced by None: JSON has no such numbers."""
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    if isinstance(data, dict):
        return {key: _finite(value) for key, value in data.items()}
    if isinstance(data, (list, tuple)):
        return [_finite(value) for value in data]
    return data


def emit_json(data: Any) -> None:
    """Print ``data`` as strict JSON (no ``NaN`` or ``Infinity``, which JSON parsers reject)."""
    click.echo(json.dumps(_finite(data), indent=2, sort_keys=False, default=str, allow_nan=False))


#: the arguments the command line was invoked with (also through click's test runner, where sys.argv is the
#: test runner's own), for what a command records of itself: see :func:`command_line`
INVOKED_WITH: list[str] = []


def command_line() -> str:
    """The command as the user typed it, quoted for a shell (a recording's metadata)."""
    import shlex

    return shlex.join(["semplan", *INVOKED_WITH])


class JsonErrorsGroup(click.Group):
    """A command group that reports click's own usage errors as JSON when ``--json`` is on the command line.

    Click parses options before any command runs, so a bad option value or a
    missing argument never reaches :func:`user_errors`; without this a
    ``--json`` caller would get plain text on an error.
    """

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        argv = list(sys.argv[1:] if args is None else args)
        INVOKED_WITH[:] = argv
        if not standalone_mode or "--json" not in argv:
            try:
                return super().main(argv, prog_name, complete_var, standalone_mode, **extra)
            except OSError as exc:  # click's own output (--help, a usage error) on a full disk
                exit_on_os_error(exc)
        try:
            # outside standalone mode click returns the code of a ctx.exit(code) instead of exiting
            code = super().main(argv, prog_name, complete_var, standalone_mode=False, **extra)
        except click.ClickException as exc:
            context = getattr(exc, "ctx", None)
            hint = f"see '{context.command_path} --help'" if context is not None else None
            emit_json({"ok": False, "diagnostics": [Diagnostic(exc.format_message(), hint=hint).to_json()]})
            sys.exit(exc.exit_code)
        except click.Abort:
            err_console.print("interrupted")
            sys.exit(130)
        sys.exit(code if isinstance(code, int) else EXIT_OK)


def user_errors(fn: Callable) -> Callable:
    """Turn SemplanError into a compiler-style message and exit code 2 (JSON when --json)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except SemplanError as exc:
            if kwargs.get("as_json"):
                emit_json({"ok": False, "diagnostics": [d.to_json() for d in exc.diagnostics]})
            else:
                for d in exc.diagnostics:
                    err_console.print(d.render(), markup=False, highlight=False, soft_wrap=True)
            sys.exit(EXIT_INPUT)
        except KeyboardInterrupt:
            err_console.print("interrupted")
            sys.exit(130)
        except OSError as exc:
            exit_on_os_error(exc)

    return wrapper


def exit_on_os_error(exc: OSError) -> None:
    """One line and exit 2 for an OS error no reader or writer turned into a SemplanError.

    That is standard output on a full disk or a closed pipe: it is pointed at
    /dev/null first, so the interpreter's last flush cannot fail a second time.
    """
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, sys.stdout.fileno())
        os.close(null)
    except (OSError, ValueError):
        pass
    what = f"cannot use {exc.filename}" if exc.filename else "cannot write standard output"
    err_console.print(f"error: {what}: {exc.strerror or exc}", markup=False, highlight=False)
    sys.exit(EXIT_INPUT)


class FiniteFloat(click.ParamType):
    """A coordinate on the command line: a float that is neither NaN nor infinite."""

    name = "number"

    def convert(self, value, param, ctx):
        try:
            number = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number", param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        return number


def spec_inputs(spec, *others: str | Path | None) -> tuple[str | Path, ...]:
    """Every file a compiled spec was read from (the spec, its includes, its map) and ``others``.

    Pass this as ``protected`` to :func:`write_output`, so an output never
    replaces an included file or the map.
    """
    meta = spec.metadata
    files = [meta.get("spec_file"), meta.get("source"), *meta.get("includes", ()), meta.get("map"), *others]
    return tuple(f for f in files if f and not str(f).startswith("<"))


spec_argument = click.argument("spec", type=click.Path(dir_okay=False))
map_option = click.option(
    "--map", "map_path", type=click.Path(dir_okay=False), default=None,
    help="Floorplan YAML; overrides the spec's own `map` line.",
)


def load_gr1(spec_path: str, map_path: str | None = None):
    """The GR(1) form of a ``.spec`` file (compiled) or a ``.slugsin`` file (read as it is)."""
    from semplan.api import load

    spec = load(spec_path, map_path)
    return spec if spec_path.endswith(".slugsin") else with_rules(spec, spec_path)


def rules_in(clauses) -> int:
    """How many places of .spec files the clauses come from (a rule with an 'each' makes several clauses)."""
    return len({(c.origin.file, c.origin.line) for c in clauses if c.origin and c.origin.file.endswith(".spec")})


def with_rules(spec, spec_path: str):
    """``spec``, which has a rule; a spec of nothing but declarations and comments has nothing to do (exit 2)."""
    from semplan.logic.gr1 import PARTS

    if not any(rules_in(spec.part(part)) for part in PARTS):
        raise SemplanError(Diagnostic(
            f"{spec_path}: the spec has no rules, so there is nothing to do",
            hint="say what the robot must do, e.g. 'infinitely often in kitchen' (docs/language.md)",
        ))
    return spec
