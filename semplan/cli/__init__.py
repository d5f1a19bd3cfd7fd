"""The ``semplan`` command line.

Exit codes follow the convention of checkers: 0 ok, 1 a negative answer (for
example an unrealizable spec), 2 a usage or input error. Each module in
``semplan.cli.commands`` registers its commands through ``register(main, check)``,
so adding a command touches one file.
"""

from __future__ import annotations

import importlib
import os
import pkgutil

import click

from semplan import __version__
from semplan.cli import commands
from semplan.cli.common import JsonErrorsGroup


@click.group(cls=JsonErrorsGroup, context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(__version__, prog_name="semplan")
@click.option(
    "--max-input-mb", type=click.FloatRange(min=0, min_open=True), default=None, metavar="MB",
    help="Largest spec, map, scenario or controller file read (default 50; also SEMPLAN_MAX_INPUT_MB).",
)
@click.option(
    "--show-outside-files", is_flag=True,
    help="Quote files outside the spec's folder in errors when they fail to parse (hidden by default: an include of a key file).",
)
def main(max_input_mb: float | None, show_outside_files: bool) -> None:
    """Reactive task planning for household robots.

    Write the rules in structured English (a .spec file), point at a floorplan
    (a .yaml map), and semplan compiles them to GR(1), decides whether a robot
    can always fulfil them, synthesizes a controller and runs it in a simulated
    house.

    \b
    Typical session:
      semplan check syntax specs/beer.spec
      semplan check realizability specs/beer.spec
      semplan synth specs/beer.spec -o beer.controller.json --dot beer.dot
      semplan simulate specs/beer.spec --render beer.svg

    Exit codes: 0 ok, 1 negative answer (e.g. unrealizable), 2 usage or input error.
    """
    if max_input_mb is not None:
        os.environ["SEMPLAN_MAX_INPUT_MB"] = repr(max_input_mb)  # read by semplan.errors.read_user_bytes
    if show_outside_files:
        os.environ["SEMPLAN_SHOW_OUTSIDE_FILES"] = "1"  # read by semplan.errors.show_outside_files


@main.group()
def check() -> None:
    """Checks that answer yes or no: syntax, realizability, a controller against its spec."""


for _info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
    importlib.import_module(f"{commands.__name__}.{_info.name}").register(main, check)
