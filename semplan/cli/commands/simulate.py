"""``semplan simulate``: run a controller in the simulated house and show what happened."""

from __future__ import annotations

import sys

import click

from semplan.cli.commands.diagnose import strict_option, vacuity_gate
from semplan.cli.common import (
    EXIT_NEGATIVE,
    OutputFiles,
    command_line,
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
from semplan.errors import Diagnostic, SemplanError
from semplan.runtime.policies import GOAL_ORDERS, MAX_SIMULATED_STEPS

reenter_option = click.option(
    "--reenter/--no-reenter", default=True, show_default=True,
    help="After a failed move, carry on from where the robot really is when that state is winning; "
         "--no-reenter stops the run as blocked (docs/simulation.md).",
)


goal_order_option = click.option(
    "--goal-order", type=click.Choice(GOAL_ORDERS), default=GOAL_ORDERS[0], show_default=True,
    help="Which goal the robot serves next: 'shortest' the pending goals in the order of least travel on the roadmap, "
         "a goal whose condition just arose first, never idling while another goal can progress; 'listed' the same in "
         "the spec's order; 'counter' the GR(1) goal counter alone (docs/simulation.md, \"Which goal next\").",
)


def register(main: click.Group, check: click.Group) -> None:
    from semplan.runtime.policies import DEFAULT_MAX_STEPS, SYNC_POLICIES

    @main.command()
    @spec_argument
    @map_option
    @click.option("--scenario", "scenario_path", type=click.Path(dir_okay=False), help="Scenario YAML: what the environment does.")
    @click.option("--seed", type=int, default=0, show_default=True, help="Seed for the roadmap and for random faults.")
    @click.option("--steps", type=click.IntRange(1, MAX_SIMULATED_STEPS), default=DEFAULT_MAX_STEPS, show_default=True,
                  help=f"Stop after this many controller steps (at most {MAX_SIMULATED_STEPS:,}: the trace keeps every step).")
    @click.option(
        "--sync", type=click.Choice(list(SYNC_POLICIES)), default="on-completion", show_default=True,
        help="When the sensors are sampled and the controller consulted (docs/simulation.md).",
    )
    @click.option("--render", "render_path", type=click.Path(dir_okay=False), help="Write a picture of the run (.svg, or .png with cairosvg).")
    @click.option("--animate", "animate_path", type=click.Path(dir_okay=False), help="Write an animated HTML page of the run.")
    @click.option("--roadmap", "show_roadmap", is_flag=True, help="Draw the PRM roadmap in the pictures.")
    @click.option("--samples", type=click.IntRange(50, None), default=2000, show_default=True, help="Roadmap samples.")
    @click.option("--controller", "controller_path", type=click.Path(dir_okay=False), help="Use this controller (.ctrl symbolic, or explicit JSON) instead of synthesizing.")
    @click.option("--no-verify", "skip_verify", is_flag=True, help="Run a --controller without checking it against the spec first (says so loudly).")
    @click.option("--record", "record_path", type=click.Path(dir_okay=False), help="Record the run as MCAP (docs/robots.md).")
    @click.option("--epoch", help="The Unix time (seconds, or an ISO 8601 date and time) at which the recording's simulated "
                                  "clock starts; default $SOURCE_DATE_EPOCH, else now (docs/robots.md, \"Recordings\").")
    @reenter_option
    @goal_order_option
    @strict_option
    @json_option
    @user_errors
    def simulate(spec, map_path, scenario_path, seed, steps, sync, render_path, animate_path, show_roadmap, samples, controller_path,
                 skip_verify, record_path, epoch, reenter, goal_order, strict, as_json):
        """Run the controller of SPEC on its floorplan and print the trace.

        Synthesizes the controller unless --controller is given; a given
        controller is verified against SPEC first (as `check controller` does)
        and refused when it violates it, unless --no-verify. Exit codes: 0
        the task was done (every goal carried out, or its condition never
        arose), 1 unrealizable, a goal not done (also when the run waits for an
        environment assumption the scenario never kept, which it names), a
        broken guarantee, a blocked move or an environment that broke an
        assumption (the trace says which), 2 bad input (including a goal
        region the robot cannot reach from its start), 3 a vacuous spec with
        --strict.
        """
        from semplan.execution import load_scenario, simulate as run_simulation
        from semplan.motion.roadmap import Roadmap
        from semplan.world.loader import load_floorplan

        check_picture_names(render_path, animate_path)
        gr1 = load_gr1(spec, map_path)
        floor_path = map_path or gr1.metadata.get("map")
        if not floor_path:
            raise SemplanError(f"{spec}: simulate needs a floorplan: give --map or a map line in the spec")
        floorplan = load_floorplan(str(floor_path))
        scenario = load_scenario(scenario_path) if scenario_path else None
        inputs = spec_inputs(gr1, spec, floor_path, scenario_path, controller_path)
        outputs = OutputFiles({"--render": render_path, "--animate": animate_path, "--record": record_path}, inputs)
        strategy = _strategy(gr1, controller_path, as_json, skip_verify)
        vacuity = vacuity_gate(gr1, "default", strict, as_json, getattr(strategy, "solver", None))
        roadmap = Roadmap.build(floorplan, samples=samples, k=12, seed=seed)
        recorder = open_recorder(record_path, outputs, gr1, str(floor_path), scenario.name if scenario else "none", sync,
                                 clock="simulated", epoch=epoch, seed=seed, controller=controller_path)
        trace = run_simulation(strategy, floorplan, roadmap, scenario, seed=seed, max_steps=steps, sync=sync, recorder=recorder,
                               reenter=reenter, goal_order=goal_order)
        pictures = {}
        if render_path:
            pictures[render_path] = _picture(render_path, floorplan, trace, roadmap if show_roadmap else None)
        if animate_path:
            from semplan.render.animate import render_animation_html

            pictures[animate_path] = render_animation_html(floorplan, trace, roadmap if show_roadmap else None)
        outputs.write(pictures)
        unverified = {"verified": False} if controller_path and skip_verify else {}
        report_trace(trace, as_json, (render_path, animate_path, record_path), {"vacuity": vacuity, **unverified})


def open_recorder(path: str | None, outputs: OutputFiles, gr1, map_path: str, scenario: str, sync: str, *, clock: str,
                  epoch: str | None = None, seed: int | None = None, controller: str | None = None, robot: str | None = None):
    """An MCAP recorder for ``--record`` (checked beforehand as one of ``outputs``), or None.

    ``clock`` is "simulated" (stamped from ``epoch``, see ``recording_epoch``), or "wall" or "/clock" (the
    caller sets the recorder's ``epoch_ns`` to the wall clock as the robot's clock starts).
    """
    if not path:
        return None
    from semplan.extras import require
    from semplan.runtime.record import McapRecorder, provenance, recording_epoch

    require("mcap", "--record (an MCAP recording)")
    require("foxglove_schemas_protobuf", "--record (Foxglove's message schemas)")

    header = {"spec": gr1.name, "map": map_path, "scenario": scenario, "sync": sync}
    sources = provenance(gr1.metadata, map_path, command=command_line(), seed=seed, controller=controller, robot=robot,
                         clock=clock)
    epoch_ns = recording_epoch(epoch) if clock == "simulated" else 0
    return McapRecorder(header, map_path, lambda: outputs.open_stream(path), path, epoch_ns, sources)


def report_trace(trace, as_json: bool, written: tuple = (), extra: dict | None = None, failure: int = EXIT_NEGATIVE) -> None:
    """The trace as a table (or JSON), the run's outcome, the files written; exit ``failure`` unless the task was kept."""
    if as_json:
        emit_json(trace_document(trace, extra))
    else:
        print_trace(trace, written)
    if trace.outcome.exit_code:
        sys.exit(failure)


def trace_document(trace, extra: dict | None = None) -> dict:
    """What `simulate --json` prints about a run: ok, ``extra`` (the vacuity warnings), the trace."""
    return {"ok": trace.outcome.exit_code == 0, **(extra or {}), "trace": trace.to_json()}


def print_trace(trace, written: tuple = (), out=None) -> None:
    """The trace table, how the run ended with each goal, the "task done" verdict, and the files written (on ``out``,
    or standard output)."""
    from semplan.render.table import print_outcome, trace_table

    out = out or console
    out.print(trace_table(trace))
    print_outcome(out, trace)
    for path in written:
        if path:
            out.print(f"wrote {path}", markup=False)


def _strategy(gr1, controller_path: str | None, as_json: bool, skip_verify: bool = False):
    if controller_path:
        from semplan.synthesis.ctrl_file import load_controller

        controller = load_controller(controller_path, gr1)
        _verify_before_running(gr1, controller_path, skip_verify)
        return controller
    from semplan.synthesis.solver import synthesize

    result = synthesize(gr1, counterstrategy=False)
    if not result.realizable:
        if as_json:
            emit_json({"ok": False, "realizable": False, "message": "the spec is unrealizable; nothing to simulate"})
        else:
            console.print("[red]unrealizable[/red]: no controller satisfies the spec, so there is nothing to simulate")
        sys.exit(EXIT_NEGATIVE)
    return result.strategy


def _verify_before_running(gr1, controller_path: str, skip: bool) -> None:
    """A controller from a file may not implement the spec: refuse it, or warn that nobody checked."""
    if skip:
        err_console.print(
            f"[bold yellow]warning:[/] {controller_path} was NOT verified against the spec (--no-verify); "
            "the run shows what this controller does, not what the spec promises", highlight=False,
        )
        return
    from semplan.api import verify

    report = verify(gr1, controller_path)
    if not report.ok:
        shown = "; ".join(report.failures[:3]) + ("; ..." if len(report.failures) > 3 else "")
        raise SemplanError(Diagnostic(
            f"{controller_path} violates the spec, so it is not simulated: {shown}",
            hint="`semplan check controller` lists every failure; --no-verify runs it anyway",
        ))


#: names of pictures a viewer opens as such, so never the name of the HTML page --animate writes
PICTURE_SUFFIXES = (".svg", ".png")


def check_picture_names(render_path: str | None, animate_path: str | None) -> None:
    """--render must name a picture (a .png one drawn by cairosvg, if it imports), --animate must not (it
    writes an HTML page): refused before the run."""
    if render_path and not render_path.lower().endswith(PICTURE_SUFFIXES):
        raise SemplanError(f"--render {render_path}: the picture must be a .svg or .png file")
    if render_path and render_path.lower().endswith(".png"):
        from semplan.extras import require
        from semplan.render.svg import PNG_FEATURE

        require("cairosvg", PNG_FEATURE)
    if animate_path and animate_path.lower().endswith(PICTURE_SUFFIXES):
        raise SemplanError(f"--animate {animate_path}: the animation is an HTML page, not a picture; name it .html"
                           " (--render writes a picture)")


def _picture(path: str, floorplan, trace, roadmap) -> str | bytes:
    from semplan.render.svg import render_trace_svg, svg_to_png

    svg = render_trace_svg(floorplan, trace, roadmap)
    return svg_to_png(svg) if path.lower().endswith(".png") else svg
