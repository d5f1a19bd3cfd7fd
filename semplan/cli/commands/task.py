"""``semplan task "REQUEST"``: a household request in plain English becomes a checked task spec (docs/tasks.md)."""

from __future__ import annotations

import sys
from pathlib import Path

import click
from rich.markup import escape

from semplan.cli.common import (
    EXIT_INPUT,
    EXIT_NEGATIVE,
    EXIT_OK,
    OutputFiles,
    console,
    emit_json,
    err_console,
    json_option,
    user_errors,
)
from semplan.errors import SemplanError
from semplan.runtime.policies import DEFAULT_MAX_STEPS, MAX_SIMULATED_STEPS

#: the longest request read: a request is a sentence or a few, and the grammar's patterns are tried on it whole
MAX_REQUEST_CHARS = 2000
#: controller steps a simulation may take per step of the task (a memory or a goal): a beer run takes nine
STEPS_PER_TASK_STEP = 15
#: the name a printed spec is checked under: paths in it are relative to the working directory
PRINTED_SPEC = "<task>"


def register(main: click.Group, check: click.Group) -> None:
    @main.command()
    @click.argument("request")
    @click.option("--map", "map_path", required=True, type=click.Path(dir_okay=False), help="The floorplan YAML the request is about.")
    @click.option("--rules", "rules_path", type=click.Path(dir_okay=False),
                  help="The house's rules (a .spec such as specs/house-rules.spec) the task includes; without it the task "
                       "carries the usual door and container rules itself.")
    @click.option("-o", "--output", "output", type=click.Path(dir_okay=False),
                  help="Write the task spec here (an existing file only with --force); without it the spec is printed.")
    @click.option("--force", is_flag=True, help="Replace an existing -o file.")
    @click.option("--simulate", "simulate_run", is_flag=True, help="Simulate the task on the map, as `semplan simulate` does.")
    @click.option("--scenario", "scenario_path", type=click.Path(dir_okay=False), help="With --simulate: what the environment does.")
    @click.option("--seed", type=int, default=0, show_default=True, help="With --simulate: seed of the roadmap and random faults.")
    @click.option("--steps", type=click.IntRange(1, MAX_SIMULATED_STEPS), default=None,
                  help=f"With --simulate: stop after this many controller steps (default: {STEPS_PER_TASK_STEP} for each step "
                       f"of the task, at least simulate's default; at most {MAX_SIMULATED_STEPS:,}).")
    @click.option("--run", "robot_path", type=click.Path(dir_okay=False),
                  help="Run the task on the robot of this robot file, as `semplan run` does (needs -o).")
    @click.option("--knowledge", "knowledge_files", multiple=True, type=click.Path(dir_okay=False),
                  help="A knowledge file (YAML) of where things are, synonyms and conditions, added to the shipped one (repeatable).")
    @click.option("--me", "me", default=None,
                  help="Where the person asking is (a region or thing of the map); default: where the robot starts.")
    @click.option("--llm", "llm_url", metavar="URL",
                  help="Off by default. For a request the grammar does not understand, let the chat model at URL "
                       "(OpenAI-compatible .../v1/chat/completions, or Ollama .../api/chat) propose the rules; they are "
                       "parsed and checked like any spec (docs/tasks.md).")
    @click.option("--llm-model", "llm_model", metavar="NAME", help="The model --llm asks for (Ollama needs it).")
    @json_option
    @click.pass_context
    @user_errors
    def task(ctx, request, map_path, rules_path, output, force, simulate_run, scenario_path, seed, steps, robot_path, knowledge_files,
             me, llm_url, llm_model, as_json):
        """Turn REQUEST into progression rules on MAP, check them, and simulate or run them when asked.

        The rules are an ordinary spec that includes the house's rules (--rules),
        printed or written with -o, so what the robot will do can be read and
        edited. An object or place the map and the knowledge base cannot resolve
        is a question back, never a guess that runs. Exit codes: 0 the task is
        realizable (and with --simulate it was done), 1 a question was asked,
        the request is unrealizable (explained in its own words) or the
        simulated task was not done, 2 bad input.
        """
        from semplan.request.plan import NeedsAnswer
        from semplan.request.translate import TaskRequest, translate
        from semplan.world.loader import load_floorplan

        if not request.strip():
            raise SemplanError("the request is empty: say what the robot should do, e.g. "
                               "semplan task \"bring me a beer from the fridge\" --map maps/house.yaml")
        if len(request) > MAX_REQUEST_CHARS:
            raise SemplanError(f"the request is {len(request):,} characters long; at most {MAX_REQUEST_CHARS:,} are read: "
                               "say one errand (or a few steps) at a time")
        if simulate_run and robot_path:
            raise SemplanError("--simulate and --run both given: choose one (simulate first, then run)")
        if robot_path and (not output or output == "-"):
            raise SemplanError("--run needs -o TASK.spec: the run reads the spec from a file, as `semplan run` does")
        if robot_path and as_json:
            raise SemplanError("--run with --json: the run prints its own document; write the task with -o T.spec "
                               "(check it with --json), then `semplan run T.spec --robot ROBOT.yaml --json`")
        if (scenario_path or steps) and not simulate_run:
            raise SemplanError("--scenario and --steps are for --simulate")
        if llm_url:
            from semplan.request.llm import check_endpoint

            check_endpoint(llm_url, llm_model)
        floorplan = load_floorplan(map_path)
        inputs = [map_path, rules_path, scenario_path, robot_path, *knowledge_files]
        outputs = _output(output, force, inputs, as_json)
        base = Path(output).parent if output and output != "-" else Path.cwd()
        asked = TaskRequest(request, map_path, rules_path, tuple(knowledge_files), me, base)
        try:
            translated = translate(asked, floorplan)
        except NeedsAnswer as needs:
            # a model may say what the request means, never which thing or place the person meant
            if not (llm_url and needs.question.about == "request"):
                _report_question(request, needs.question, as_json)
                sys.exit(EXIT_NEGATIVE)
            from semplan.request.llm import proposed_task

            translated = proposed_task(llm_url, asked, floorplan, llm_model)
        simulation = {"scenario_path": scenario_path, "seed": seed, "steps": steps} if simulate_run else None
        _report(ctx, translated, floorplan, outputs, output, simulation, robot_path, as_json)


def _output(output: str | None, force: bool, inputs: list[str | None], as_json: bool) -> OutputFiles | None:
    """The -o file, checked before any work; an existing regular file is the user's and kept unless --force."""
    if not output:
        return None
    target = Path(output)
    if output != "-" and not force and target.is_file():
        raise SemplanError(f"refusing to overwrite {output}: it exists, and what is in it may be yours; "
                           "name another file, or give --force to replace it")
    return OutputFiles({"-o": output}, [p for p in inputs if p], json_on_stdout=as_json)


def _document(request: str, **fields) -> dict:
    """The --json document; every key is always there (docs/tasks.md, "--json")."""
    document = {"request": request, "understood": False, "question": None, "spec": None, "rules": [], "check": None,
                "simulation": None, "explanation": None}
    document.update(fields)
    return document


def _report_question(request: str, question, as_json: bool) -> None:
    if as_json:
        emit_json(_document(request, question=question.to_json()))
        return
    console.print(f"[bold yellow]question:[/] {escape(question.text)}", highlight=False)
    for choice in question.choices:
        console.print(f"  - {escape(choice)}", highlight=False)
    console.print("nothing was written or run: answer by saying the request again with the thing named", highlight=False)


def _report(ctx, translated, floorplan, outputs, output, simulate_with: dict | None, robot_path, as_json):
    """Check the task's spec, write or print it, simulate it when asked; exit with the verdict."""
    from semplan.cli.commands.synth import check_realizability_of
    from semplan.request.report import explain_unrealizable
    from semplan.spec import compile_text

    text = translated.text
    filename = str(Path(output).resolve()) if output and output != "-" else PRINTED_SPEC
    gr1 = compile_text(text, filename, floorplan=floorplan)
    result, explanation, code, check = check_realizability_of(gr1, strategy=simulate_with is not None, sources={filename: text})
    words = None
    if not result.realizable:
        words = explain_unrealizable(translated, explanation, floorplan, filename)
    elif translated.notes:
        words = "; ".join(translated.notes)
    written = outputs.write({output: text}) if outputs is not None else []
    simulation = trace = None
    if simulate_with is not None and result.realizable:
        trace = _simulate(result.strategy, floorplan, **simulate_with)
        from semplan.cli.commands.simulate import trace_document
        from semplan.diagnosis.explain import as_warnings

        simulation = trace_document(trace, {"vacuity": [d.to_json() for d in as_warnings(explanation.vacuity)]})
    if not result.realizable or (trace is not None and trace.outcome.exit_code):
        code = EXIT_NEGATIVE
    if as_json:
        emit_json(_document(translated.request, understood=True, spec=text, rules=translated.rules, check=check,
                            simulation=simulation, explanation=words))
        sys.exit(code)
    out = err_console if output == "-" else console  # the spec itself is on standard output
    _print_task(translated, text, written, output, result, explanation, words, out)
    if trace is not None:
        from semplan.cli.commands.simulate import print_trace

        print_trace(trace, out=out)
    if robot_path and result.realizable:
        run = ctx.find_root().command.commands["run"]
        ctx.invoke(run, spec=output, robot_path=robot_path)
    sys.exit(code if code in (EXIT_OK, EXIT_NEGATIVE) else EXIT_INPUT)


def _print_task(translated, text, written, output, result, explanation, words, out) -> None:
    from semplan.cli.commands.diagnose import print_explanation

    out.print("[bold]the request became these rules:[/]", highlight=False)
    for rule in translated.rules:
        out.print(f"  {escape(rule)}", highlight=False, soft_wrap=True)
    if not output:
        # unwrapped and unpadded, so the printed spec can be copied into a file as it is
        out.print("[bold]the task spec:[/]", highlight=False)
        out.print(text, markup=False, highlight=False, soft_wrap=True, end="" if text.endswith("\n") else "\n")
    for path in written:
        if path != "-":
            out.print(f"wrote {escape(path)}", highlight=False)
    verdict = "[green]realizable[/]" if result.realizable else "[red]unrealizable[/]"
    out.print(f"check: {verdict} (syntax, realizability and vacuity checked)", highlight=False)
    if explanation.vacuous or not result.realizable:
        print_explanation(explanation, out=out)
    if words:
        style = "red" if not result.realizable else "cyan"
        out.print(f"[{style}]{escape(words)}[/]", highlight=False)


def _simulate(strategy, floorplan, scenario_path: str | None, seed: int, steps: int | None):
    """A run of the task's controller in the simulated house, with simulate's defaults but a step budget that
    grows with the task (a sequence of twenty errands takes more than simulate's sixty steps)."""
    from semplan.execution import load_scenario, simulate
    from semplan.motion.roadmap import Roadmap

    scenario = load_scenario(scenario_path) if scenario_path else None
    roadmap = Roadmap.build(floorplan, samples=2000, k=12, seed=seed)
    if steps is None:
        parts = sum(v.role == "memory" for v in strategy.spec.variables) + len(strategy.spec.sys_liveness)
        steps = min(MAX_SIMULATED_STEPS, max(DEFAULT_MAX_STEPS, STEPS_PER_TASK_STEP * parts))
    return simulate(strategy, floorplan, roadmap, scenario, seed=seed, max_steps=steps)
