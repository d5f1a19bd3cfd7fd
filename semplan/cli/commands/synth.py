"""``check realizability`` and ``synth``: the solver from the command line."""

from __future__ import annotations

import json
import sys
from contextlib import nullcontext

import click
from rich.table import Table

from semplan.cli.commands.diagnose import print_explanation, print_playout, strict_option, vacuity_gate
from semplan.cli.common import (
    EXIT_NEGATIVE,
    EXIT_OK,
    OutputFiles,
    console,
    emit_json,
    err_console,
    json_option,
    load_gr1,
    map_option,
    spec_argument,
    spec_inputs,
    user_errors,
)
from semplan.errors import SemplanError
from semplan.synthesis.controller import DEFAULT_MAX_BYTES, DEFAULT_MAX_STATES, LARGE_BYTES, is_measured

semantics_option = click.option(
    "--semantics", type=click.Choice(["default", "robotics"]), default=None,
    help="Initial-condition semantics: default (slugs) or robotics (slugs --sysInitRoboticsSemantics: every initial "
         "state is winning, as LTLMoP's JTLV asks); docs/synthesis.md. Default: robotics for a spec whose file says "
         "'timing: ltlmop', else default.",
)


def spec_semantics(spec_path: str, given: str | None) -> str:
    """The semantics asked for, or the spec's own: an LTLMoP project (``timing: ltlmop``) is decided as LTLMoP
    decides it, every initial state winning (JTLV's check), so imported projects keep their verdicts."""
    if given is not None:
        return given
    if spec_path.endswith(".spec"):
        from semplan.spec import ast
        from semplan.spec.parser import parse_file

        if any(isinstance(s, ast.TimingDecl) and s.timing.text == "ltlmop" for s in parse_file(spec_path).statements):
            return "robotics"
    return "default"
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
    if stats.get("start_reason"):  # docs/synthesis.md, "the frozen start"
        table.add_row("variable order", f"started over: {stats['start_reason']}")
    table.add_row("winning set (BDD nodes)", str(stats["winning_nodes"]))
    table.add_row("system safety (BDD nodes)", str(stats["sys_trans_nodes"]))
    if "states" in stats:
        table.add_row("explicit states", str(stats["states"]))
    table.add_row("peak memory", f"{stats['peak_rss_mb']:.0f} MB")
    return table


def _verdict_line(result) -> str:
    return f"{'realizable' if result.realizable else 'unrealizable'} ({result.semantics} semantics)"


def check_realizability_of(gr1, semantics: str = "default", reorder: bool = True, with_explanation: bool = True,
                           strict: bool = False, quiet: bool = True, strategy: bool = False, sources=None):
    """What `check realizability` finds: (result, explanation or None, exit code, its --json document).

    ``strategy`` keeps the controller in the result, for a command that goes on
    to run it (`semplan task --simulate`); ``sources`` are spec texts not on disk.
    """
    from semplan.synthesis.solver import Solver

    with _status("solving the GR(1) game", quiet):
        solver = Solver(gr1, semantics, reorder=reorder)
        result = solver.solve(strategy=strategy)
    explanation = None
    if with_explanation:
        from semplan.diagnosis.explain import explain

        with _status("explaining the verdict", quiet):
            explanation = explain(gr1, semantics, solver=solver, sources=sources)
    code = explanation.exit_code(strict) if explanation is not None else (EXIT_OK if result.realizable else EXIT_NEGATIVE)
    document = {"ok": code == EXIT_OK, **result.to_json()}
    if explanation is not None:
        document["explanation"] = explanation.to_json()
    return result, explanation, code, document


def register(main: click.Group, check: click.Group) -> None:
    @check.command("realizability")
    @spec_argument
    @map_option
    @semantics_option
    @no_reorder_option
    @click.option("--no-explain", is_flag=True, help="Only the verdict: skip the diagnosis (docs/diagnosis.md).")
    @strict_option
    @json_option
    @user_errors
    def check_realizability(spec, map_path, semantics, no_reorder, no_explain, strict, as_json):
        """Decide whether a robot can always fulfil SPEC (a .spec or .slugsin file).

        Exit codes: 0 realizable, 1 unrealizable, 2 input error. A spec that is
        realizable only because the robot can stop the environment from keeping
        its assumptions gets a warning and exit 0, or exit 3 with --strict.
        """
        gr1 = load_gr1(spec, map_path)
        semantics = spec_semantics(spec, semantics)
        result, explanation, code, document = check_realizability_of(gr1, semantics, not no_reorder, not no_explain, strict,
                                                                     quiet=as_json)
        if as_json:
            emit_json(document)
        else:
            console.print(_verdict_line(result), markup=False, highlight=False)
            if explanation is not None:
                print_explanation(explanation, strict)
            console.print(_timing_table(result.stats))
        sys.exit(code)

    @main.command()
    @spec_argument
    @map_option
    @semantics_option
    @no_reorder_option
    @click.option("-o", "--output", "output", type=click.Path(dir_okay=False),
                  help="Write the controller: symbolic (.ctrl, any size) unless the name ends in .json (explicit, as --explicit).")
    @click.option("--explicit", "explicit_path", type=click.Path(dir_okay=False),
                  help="Write the explicit controller (a Mealy machine, JSON), within --max-states.")
    @click.option("--dot", "dot_path", type=click.Path(dir_okay=False), help="Write the explicit controller as Graphviz DOT.")
    @click.option("--minimize", is_flag=True, help="Merge bisimilar states of the explicit controller.")
    @click.option("--slugs-json", "slugs_json", type=click.Path(dir_okay=False),
                  help="Write the explicit controller in slugs' --explicitStrategy --jsonOutput format.")
    @click.option("--max-states", type=click.IntRange(1, None), default=DEFAULT_MAX_STATES, show_default=True,
                  help="Stop the explicit extraction past this many states (exit 2).")
    @click.option("--max-memory", "max_memory", type=click.IntRange(64, None), default=None,
                  help="Stop the explicit extraction when it would need more memory (MB; default: half of what is free).")
    @click.option("--max-bytes", "max_bytes", type=click.IntRange(1, None), default=DEFAULT_MAX_BYTES // 2**20,
                  show_default=True, help="Stop the explicit extraction when its JSON would take more (MB, estimated).")
    @click.option("--inputs-from", "inputs_from", type=click.Path(dir_okay=False),
                  help="Restrict the explicit controller to the inputs a simulated run of this scenario produces.")
    @click.option("--seed", type=int, default=0, show_default=True, help="Seed of the run --inputs-from simulates.")
    @click.option("--counterstrategy", "counter_path", type=click.Path(dir_okay=False),
                  help="When unrealizable, write the environment's counterstrategy (JSON).")
    @click.option("--counterstrategy-dot", "counter_dot", type=click.Path(dir_okay=False),
                  help="When unrealizable, write the counterstrategy as Graphviz DOT.")
    @strict_option
    @json_option
    @user_errors
    def synth(spec, map_path, semantics, no_reorder, output, explicit_path, dot_path, minimize, slugs_json, max_states,
              max_memory, max_bytes, inputs_from, seed, counter_path, counter_dot, strict, as_json):
        """Synthesize a controller for SPEC (a .spec or .slugsin file).

        Realizable: the symbolic controller (-o c.ctrl) and, when it fits, the
        explicit one (--explicit, -o c.json, --dot, --slugs-json) go to the
        files you name, after the vacuity check of `check realizability` (a
        warning; --strict refuses a vacuous spec). Unrealizable: a play-out of the environment's
        counterstrategy in the spec's words, and the counterstrategy itself
        with --counterstrategy. Exit codes: 0 realizable, 1 unrealizable, 2
        input error or an explicit controller past its caps, 3 vacuously
        realizable with --strict (then nothing is written).
        """
        from semplan.render.dot import controller_to_dot, counterstrategy_to_dot
        from semplan.synthesis.slugs_json import to_slugs_json
        from semplan.synthesis.solver import Solver

        gr1 = load_gr1(spec, map_path)
        semantics = spec_semantics(spec, semantics)
        inputs = spec_inputs(gr1, spec, map_path, inputs_from)
        explicit_option = explicit_path
        symbolic_path = output if output and not output.lower().endswith(".json") else None
        explicit_path = explicit_option or (output if output and not symbolic_path else None)
        outputs = OutputFiles(
            {"-o": output, "--explicit": explicit_option, "--dot": dot_path, "--slugs-json": slugs_json, "--counterstrategy": counter_path,
             "--counterstrategy-dot": counter_dot},
            inputs, json_on_stdout=as_json,
        )
        with _status("solving the GR(1) game", as_json):
            solver = Solver(gr1, semantics, reorder=not no_reorder)
            result = solver.solve(strategy=True, counterstrategy=True)
        document = {"ok": result.realizable, **result.to_json()}
        contents: dict[str, str] = {}
        if result.realizable:
            with _status("checking the assumptions for vacuity", as_json):
                document["vacuity"] = vacuity_gate(gr1, result.semantics, strict, as_json, solver)
            if symbolic_path:
                from semplan.synthesis.ctrl_file import controller_text

                with _status("preparing the symbolic controller", as_json):
                    contents[symbolic_path] = controller_text(result.strategy)
            allowed = _scenario_inputs(gr1, result.strategy, inputs_from, map_path, seed) if inputs_from else None
            from semplan.synthesis.explicit import default_memory_mb

            limits = {"max_states": max_states, "max_memory_mb": max_memory or default_memory_mb(), "allowed": allowed,
                      "max_bytes": max_bytes * 2**20}
            files = ((explicit_path, lambda c: _file_json(c.to_json())), (dot_path, controller_to_dot))
            if any(path for path, _ in files):
                controller = _extract(result, outputs, contents, minimize=minimize, **limits)
                if allowed is not None:
                    controller.stats["inputs_from"] = inputs_from
                for path, render in files:
                    if path:
                        contents[path] = render(controller)
                document["states"] = len(controller.states)
                document["warnings"] = _size_warnings(controller, max_bytes * 2**20)
            if slugs_json:
                # readers of slugs' files pick the start node from the robot's first outputs: give every one
                starts = _extract(result, outputs, contents, minimize=False, every_start=True, **limits)
                contents[slugs_json] = json.dumps(to_slugs_json(starts, max_states), indent=1) + "\n"
        else:
            counter = result.counterstrategy
            document["playout"] = counter.explain()
            document["counterstrategy_states"] = len(counter.states)
            for path, render in ((counter_path, lambda: _file_json(counter.to_json())),
                                 (counter_dot, lambda: counterstrategy_to_dot(counter))):
                if path:
                    contents[path] = render()
        document["stats"] = result.stats
        document["written"] = written = outputs.write(contents)
        if as_json:
            emit_json(document)
        else:
            report = err_console if outputs.uses_stdout else console
            report.print(_verdict_line(result), markup=False, highlight=False)
            if not result.realizable:
                print_playout(document["playout"], report)
            report.print(_timing_table(result.stats))
            for warning in document.get("warnings", ()):
                err_console.print(f"[bold yellow]warning:[/] {warning}", highlight=False, soft_wrap=True)
            for path in written:
                report.print(f"wrote {path}", markup=False, highlight=False)
        sys.exit(EXIT_OK if result.realizable else EXIT_NEGATIVE)


def _file_json(document: dict) -> str:
    """A controller or counterstrategy as a file: its stats without what is measured (seconds, peak memory).

    Two solves of one spec then write the same bytes; the measurements are in
    the terminal table and in `--json` (docs/synthesis.md).
    """
    stats = document.get("stats")
    if isinstance(stats, dict):
        document = {**document, "stats": {k: v for k, v in stats.items() if not is_measured(k)}}
    return json.dumps(document, indent=1, default=str) + "\n"


def _extract(result, outputs: OutputFiles, contents: dict[str, str], **options):
    """The explicit controller within its caps; past them, an input error that says what to do instead.

    The files prepared before it (the symbolic controller) are written first:
    they fit, and they are what the message recommends.
    """
    from semplan.synthesis.explicit import TooManyStates, extract_explicit

    try:
        controller = extract_explicit(result.strategy, **options)
    except TooManyStates as exc:
        factors = ", ".join(f"{name} (x{factor:.3g})" for name, factor in exc.multipliers)
        lines = [f"{exc}; no explicit controller was written."]
        if factors:
            lines.append(f"The inputs that multiply the states most: {factors}.")
        lines.append("Instead: write the symbolic controller (-o controller.ctrl; simulate --controller and check "
                     "controller read it), restrict the machine to a scenario's inputs (--inputs-from scenario.yaml), "
                     "or raise --max-states / --max-memory / --max-bytes.")
        written = outputs.write(contents)
        if written:
            lines.append(f"Already written: {', '.join(written)}.")
        raise SemplanError(" ".join(lines)) from None
    result.stats.update(controller.stats)
    controller.stats = dict(result.stats)
    return controller


def _size_warnings(controller, max_bytes: int) -> list[str]:
    """A warning when the explicit controller's JSON is large, though under the cap: the symbolic one stays small."""
    size = controller.stats.get("estimated_bytes", 0)
    if size < min(LARGE_BYTES, max_bytes // 2):
        return []
    return [f"the explicit controller's JSON takes about {size / 2**20:.1f} MB ({len(controller.states)} states, "
            f"{controller.stats.get('transitions', 0)} transitions; the cap is {max_bytes / 2**20:.0f} MB): "
            "the symbolic controller (-o controller.ctrl) stays small, and simulate --controller and check controller "
            "read it"]


def _scenario_inputs(gr1, strategy, scenario_path: str, map_path: str | None, seed: int):
    """The input valuations a simulated run of the scenario hands the controller, as a BDD over next inputs."""
    from semplan.execution import load_scenario, simulate
    from semplan.motion.roadmap import Roadmap
    from semplan.synthesis.explicit import inputs_bdd
    from semplan.world.loader import load_floorplan

    floor_path = map_path or gr1.metadata.get("map")
    if not floor_path:
        raise SemplanError("--inputs-from needs a floorplan: give --map or a map line in the spec")
    floorplan = load_floorplan(str(floor_path))
    recorder = RecordingStrategy(strategy)
    simulate(recorder, floorplan, Roadmap.build(floorplan, samples=2000, k=12, seed=seed), load_scenario(scenario_path),
             seed=seed)
    return inputs_bdd(strategy, recorder.seen)


class RecordingStrategy:
    """A strategy that remembers every input valuation it is asked about."""

    def __init__(self, strategy):
        self.strategy = strategy
        self.spec = strategy.spec
        self.seen: list[dict] = []

    def initial(self, inputs):
        self.seen.append(dict(inputs))
        return self.strategy.initial(inputs)

    def successor(self, state, inputs):
        self.seen.append(dict(inputs))
        return self.strategy.successor(state, inputs)

    def reenter(self, values, mode):
        """A re-entry after a failed move (docs/simulation.md): its inputs are among those the run hands over."""
        self.seen.append({v.name: values[v.name] for v in self.spec.inputs})
        return self.strategy.reenter(values, mode)
