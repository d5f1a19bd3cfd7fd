"""``semplan simulate``: run a controller in the simulated house and show what happened."""

from __future__ import annotations

import sys

import click

from semplan.cli.commands.diagnose import strict_option, vacuity_gate
from semplan.cli.common import (
    EXIT_NEGATIVE,
    console,
    emit_json,
    json_option,
    load_gr1,
    map_option,
    spec_argument,
    spec_inputs,
    user_errors,
    write_output,
)
from semplan.errors import SemplanError

def register(main: click.Group, check: click.Group) -> None:
    from semplan.execution.executor import DEFAULT_MAX_STEPS, SYNC_POLICIES

    @main.command()
    @spec_argument
    @map_option
    @click.option("--scenario", "scenario_path", type=click.Path(dir_okay=False), help="Scenario YAML: what the environment does.")
    @click.option("--seed", type=int, default=0, show_default=True, help="Seed for the roadmap and for random faults.")
    @click.option("--steps", type=click.IntRange(1, None), default=DEFAULT_MAX_STEPS, show_default=True, help="Stop after this many controller steps.")
    @click.option(
        "--sync", type=click.Choice(list(SYNC_POLICIES)), default="on-completion", show_default=True,
        help="When the sensors are sampled and the controller consulted (docs/simulation.md).",
    )
    @click.option("--render", "render_path", type=click.Path(dir_okay=False), help="Write a picture of the run (.svg, or .png with cairosvg).")
    @click.option("--animate", "animate_path", type=click.Path(dir_okay=False), help="Write an animated HTML page of the run.")
    @click.option("--roadmap", "show_roadmap", is_flag=True, help="Draw the PRM roadmap in the pictures.")
    @click.option("--samples", type=click.IntRange(50, None), default=2000, show_default=True, help="Roadmap samples.")
    @click.option("--controller", "controller_path", type=click.Path(dir_okay=False), help="Use this controller (.ctrl symbolic, or explicit JSON) instead of synthesizing.")
    @strict_option
    @json_option
    @user_errors
    def simulate(spec, map_path, scenario_path, seed, steps, sync, render_path, animate_path, show_roadmap, samples, controller_path,
                 strict, as_json):
        """Run the controller of SPEC on its floorplan and print the trace.

        Synthesizes the controller unless --controller is given. Exit codes: 0
        every goal was reached (or the run waits for an environment assumption
        the scenario never fulfilled, which it names), 1 unrealizable, a goal
        never reached, a broken guarantee, a blocked move or an environment
        that broke an assumption (the trace says which), 2 bad input
        (including a goal region the robot cannot reach from its start).
        """
        from semplan.execution import load_scenario, simulate as run_simulation
        from semplan.motion.roadmap import Roadmap
        from semplan.world.loader import load_floorplan

        if render_path and not render_path.lower().endswith((".svg", ".png")):
            raise SemplanError(f"--render {render_path}: the picture must be a .svg or .png file")
        gr1 = load_gr1(spec, map_path)
        floor_path = map_path or gr1.metadata.get("map")
        if not floor_path:
            raise SemplanError(f"{spec}: simulate needs a floorplan: give --map or a map line in the spec")
        floorplan = load_floorplan(str(floor_path))
        scenario = load_scenario(scenario_path) if scenario_path else None
        strategy = _strategy(gr1, controller_path, as_json)
        vacuity = vacuity_gate(gr1, "default", strict, as_json, getattr(strategy, "solver", None))
        roadmap = Roadmap.build(floorplan, samples=samples, k=12, seed=seed)
        trace = run_simulation(strategy, floorplan, roadmap, scenario, seed=seed, max_steps=steps, sync=sync)
        inputs = spec_inputs(gr1, spec, floor_path, scenario_path, controller_path)
        if render_path:
            _write_picture(render_path, floorplan, trace, roadmap if show_roadmap else None, inputs)
        if animate_path:
            from semplan.render.animate import render_animation_html

            write_output(animate_path, render_animation_html(floorplan, trace, roadmap if show_roadmap else None), inputs)
        if as_json:
            emit_json({"ok": trace.outcome.exit_code == 0, "vacuity": vacuity, "trace": trace.to_json()})
        else:
            from semplan.render.table import print_outcome, trace_table

            console.print(trace_table(trace))
            print_outcome(console, trace)
            for written in (render_path, animate_path):
                if written:
                    console.print(f"wrote {written}", markup=False)
        if trace.outcome.exit_code:
            sys.exit(EXIT_NEGATIVE)


def _strategy(gr1, controller_path: str | None, as_json: bool):
    if controller_path:
        from semplan.synthesis.ctrl_file import load_controller

        return load_controller(controller_path, gr1)
    from semplan.synthesis.solver import synthesize

    result = synthesize(gr1, counterstrategy=False)
    if not result.realizable:
        if as_json:
            emit_json({"ok": False, "realizable": False, "message": "the spec is unrealizable; nothing to simulate"})
        else:
            console.print("[red]unrealizable[/red]: no controller satisfies the spec, so there is nothing to simulate")
        sys.exit(EXIT_NEGATIVE)
    return result.strategy


def _write_picture(path: str, floorplan, trace, roadmap, inputs) -> None:
    from semplan.render.svg import render_trace_svg, svg_to_png

    svg = render_trace_svg(floorplan, trace, roadmap)
    write_output(path, svg_to_png(svg) if path.lower().endswith(".png") else svg, inputs)
