"""``check realizability`` and ``synth``: the solver from the command line."""

from __future__ import annotations

import json
import sys
from contextlib import nullcontext

import click
from rich.table import Table

from semplan.cli.commands.diagnose import strict_option, vacuity_gate
from semplan.cli.common import (
    EXIT_NEGATIVE,
    EXIT_OK,
    console,
    emit_json,
    err_console,
    json_option,
    load_gr1,
    map_option,
    spec_argument,
    spec_inputs,
    user_errors,
    write_output,
)

semantics_option = click.option(
    "--semantics", type=click.Choice(["default", "robotics"]), default="default", show_default=True,
    help="Initial-condition semantics: default (slugs) or robotics (slugs --sysInitRoboticsSemantics); docs/synthesis.md.",
)
no_reorder_option = click.option("--no-reorder", is_flag=True, help="Turn off dynamic BDD variable reordering.")

TIMINGS = (
    ("encode_seconds", "encode (bit-blast, BDDs)"),
    ("fixpoint_seconds", "fixpoint (realizability)"),
    ("strategy_seconds", "symbolic strategy"),
    ("extraction_seconds", "explicit extraction"),
    ("minimization_seconds", "minimization"),
    ("counterstrategy_seconds", "counterstrategy"),
)


def _status(message: str, quiet: bool):
    return nullcontext() if quiet else err_console.status(message)


def _timing_table(stats: dict) -> Table:
    table = Table(title="timings and sizes", title_justify="left")
    table.add_column("what")
    table.add_column("value", justify="right")
    for key, words in TIMINGS:
        if key in stats:
            table.add_row(words, f"{stats[key]:.3f} s")
    table.add_row("variables / bits", f"{stats['variables']} / {stats['bits']}")
    table.add_row("winning set (BDD nodes)", str(stats["winning_nodes"]))
    table.add_row("system safety (BDD nodes)", str(stats["sys_trans_nodes"]))
    if "states" in stats:
        table.add_row("explicit states", str(stats["states"]))
    table.add_row("peak memory", f"{stats['peak_rss_mb']:.0f} MB")
    return table


def _verdict_line(result) -> str:
    return f"{'realizable' if result.realizable else 'unrealizable'} ({result.semantics} semantics)"


def register(main: click.Group, check: click.Group) -> None:
    @check.command("realizability")
    @spec_argument
    @map_option
    @semantics_option
    @no_reorder_option
    @click.option("--no-explain", is_flag=True, help="Only the verdict: skip the diagnosis (docs/diagnosis.md).")
    @json_option
    @user_errors
    def check_realizability(spec, map_path, semantics, no_reorder, no_explain, as_json):
        """Decide whether a robot can always fulfil SPEC (a .spec or .slugsin file).

        Exit codes: 0 realizable, 1 unrealizable, 2 input error (or, with the
        explanation, a realizable spec whose assumptions are vacuous).
        """
        from semplan.synthesis.solver import Solver

        gr1 = load_gr1(spec, map_path)
        with _status("solving the GR(1) game", as_json):
            solver = Solver(gr1, semantics, reorder=not no_reorder)
            result = solver.solve(strategy=False)
        explanation = None
        if not no_explain:
            from semplan.diagnosis.explain import explain

            with _status("explaining the verdict", as_json):
                explanation = explain(gr1, semantics, solver=solver)
        code = explanation.exit_code if explanation is not None else (EXIT_OK if result.realizable else EXIT_NEGATIVE)
        if as_json:
            document = {"ok": code == EXIT_OK, **result.to_json()}
            if explanation is not None:
                document["explanation"] = explanation.to_json()
            emit_json(document)
        else:
            console.print(_verdict_line(result), markup=False, highlight=False)
            if explanation is not None:
                from semplan.cli.commands.diagnose import print_explanation

                print_explanation(explanation)
            console.print(_timing_table(result.stats))
        sys.exit(code)

    @main.command()
    @spec_argument
    @map_option
    @semantics_option
    @no_reorder_option
    @click.option("-o", "--output", "output", type=click.Path(dir_okay=False), help="Write the explicit controller (JSON).")
    @click.option("--dot", "dot_path", type=click.Path(dir_okay=False), help="Write the explicit controller as Graphviz DOT.")
    @click.option("--minimize", is_flag=True, help="Merge bisimilar controller states.")
    @click.option("--slugs-json", "slugs_json", type=click.Path(dir_okay=False),
                  help="Write the controller in slugs' --explicitStrategy --jsonOutput format.")
    @click.option("--counterstrategy", "counter_path", type=click.Path(dir_okay=False),
                  help="When unrealizable, write the environment's counterstrategy (JSON).")
    @click.option("--counterstrategy-dot", "counter_dot", type=click.Path(dir_okay=False),
                  help="When unrealizable, write the counterstrategy as Graphviz DOT.")
    @strict_option
    @json_option
    @user_errors
    def synth(spec, map_path, semantics, no_reorder, output, dot_path, minimize, slugs_json, counter_path, counter_dot,
              strict, as_json):
        """Synthesize a controller for SPEC (a .spec or .slugsin file).

        Realizable: the explicit controller (the states reachable under the
        strategy) goes to the files you name, after the vacuity check of
        `check realizability` (a warning; --strict refuses a vacuous spec). Unrealizable: a play-out of the
        environment's counterstrategy in the spec's words, and the
        counterstrategy itself with --counterstrategy. Exit codes: 0
        realizable, 1 unrealizable, 2 input error.
        """
        from semplan.render.dot import controller_to_dot, counterstrategy_to_dot
        from semplan.synthesis.explicit import extract_explicit
        from semplan.synthesis.slugs_json import to_slugs_json
        from semplan.synthesis.solver import Solver

        gr1 = load_gr1(spec, map_path)
        inputs = spec_inputs(gr1, spec, map_path)
        with _status("solving the GR(1) game", as_json):
            solver = Solver(gr1, semantics, reorder=not no_reorder)
            result = solver.solve(strategy=True, counterstrategy=True)
        document = {"ok": result.realizable, **result.to_json()}
        written = []
        if result.realizable:
            with _status("extracting the explicit controller", as_json):
                controller = extract_explicit(result.strategy, minimize=minimize)
            with _status("checking the assumptions for vacuity", as_json):
                document["vacuity"] = vacuity_gate(gr1, result.semantics, strict, as_json, solver)
            result.stats.update(controller.stats)
            controller.stats = dict(result.stats)
            for path, render in ((output, lambda: json.dumps(controller.to_json(), indent=1, default=str)),
                                 (dot_path, lambda: controller_to_dot(controller)),
                                 (slugs_json, lambda: json.dumps(to_slugs_json(controller), indent=1))):
                if path:
                    write_output(path, render() + ("" if path == dot_path else "\n"), protected=inputs)
                    written.append(path)
            document["states"] = len(controller.states)
        else:
            counter = result.counterstrategy
            document["playout"] = counter.explain()
            document["counterstrategy_states"] = len(counter.states)
            for path, render in ((counter_path, lambda: json.dumps(counter.to_json(), indent=1, default=str) + "\n"),
                                 (counter_dot, lambda: counterstrategy_to_dot(counter))):
                if path:
                    write_output(path, render(), protected=inputs)
                    written.append(path)
        document["stats"] = result.stats
        document["written"] = written
        if as_json:
            emit_json(document)
        else:
            console.print(_verdict_line(result), markup=False, highlight=False)
            if not result.realizable:
                from semplan.cli.commands.diagnose import print_playout

                print_playout(document["playout"])
            console.print(_timing_table(result.stats))
            for path in written:
                console.print(f"wrote {path}", markup=False, highlight=False)
        sys.exit(EXIT_OK if result.realizable else EXIT_NEGATIVE)
