"""``semplan run`` (a controller on a robot), ``semplan robot serve`` (the house as a robot over Zenoh), ``semplan replay``."""

from __future__ import annotations

import contextlib
import dataclasses
import sys
import threading
import time

import click
from rich.markup import escape

from semplan.cli.commands.diagnose import strict_option
from semplan.cli.commands.simulate import goal_order_option, reenter_option
from semplan.cli.common import (
    EXIT_NEGATIVE,
    OutputFiles,
    console,
    err_console,
    json_option,
    load_gr1,
    spec_argument,
    spec_inputs,
    user_errors,
)
from semplan.errors import SemplanError
from semplan.extras import require

#: exit codes of a run stopped by Ctrl-C or SIGTERM, as a shell reports SIGINT and SIGTERM
EXIT_INTERRUPTED, EXIT_TERMINATED = 130, 143


def zenoh_config_option(what: str):
    return click.option("--zenoh-config", type=click.Path(dir_okay=False), default=None,
                        help=f"Zenoh configuration file (JSON5) for {what} (docs/robots.md, Security).")


def register(main: click.Group, check: click.Group) -> None:
    from semplan.runtime.policies import DEFAULT_MAX_STEPS, SYNC_POLICIES
    from semplan.runtime.zenoh_link import DEFAULT_ENDPOINT, DEFAULT_LEASE, DEFAULT_PREFIX, MODES

    @main.command()
    @spec_argument
    @click.option("--robot", "robot_path", required=True, type=click.Path(dir_okay=False), help="Robot file (YAML): a handler for each sensor and action.")
    @click.option("--speedup", type=click.FloatRange(0, None, min_open=True), default=1.0, show_default=True,
                  help="The run's clock runs this many times faster than the wall clock (timeouts and periods are on it).")
    @click.option("--max-steps", type=click.IntRange(1, None), default=DEFAULT_MAX_STEPS, show_default=True, help="Stop after this many controller steps.")
    @click.option("--sync", type=click.Choice(list(SYNC_POLICIES)), default="on-completion", show_default=True, help="When the sensors are sampled (docs/simulation.md).")
    @click.option("--record", "record_path", type=click.Path(dir_okay=False), help="Record the run as MCAP, which Foxglove and Lichtblick show and replay reads (docs/robots.md, \"Recordings\").")
    @click.option("--controller", "controller_path", type=click.Path(dir_okay=False), help="Use this controller (.ctrl symbolic, or explicit JSON) instead of synthesizing.")
    @zenoh_config_option("the robot's session: the user and password it connects as, TLS")
    @reenter_option
    @goal_order_option
    @strict_option
    @json_option
    @user_errors
    def run(spec, robot_path, speedup, max_steps, sync, record_path, controller_path, zenoh_config, reenter, goal_order, strict,
            as_json):
        """Run the controller of SPEC on the robot described by --robot, on the wall clock.

        The robot file maps each sensor and action to Python handlers, a robot
        process over Zenoh (e.g. `semplan robot serve`), or a ROS 2 / Nav2
        robot on rmw_zenoh, whose /clock the run follows under the file's
        use_sim_time (docs/robots.md; `semplan examples` has a robot file of
        the Zenoh kind and one of the ROS 2 kind).

        A robot file is code: each module:function handler is imported and
        called with your rights, so only run robot files you trust. Handler
        modules are found beside the robot file first.

        Ctrl-C cancels the running action, stops the robot and completes the
        recording. Exit codes as for simulate (0 the task was done; 1 a goal not
        done or waiting on the environment, a rule or an assumption broken, a
        move blocked), 1 also when the robot failed (a handler raised,
        hung or went away), 2 bad input or no robot at the endpoints, 130
        interrupted (docs/robots.md). A robot driven by another run refuses
        this one (exit 2).
        """
        from semplan.cli.commands.diagnose import vacuity_gate
        from semplan.cli.commands.simulate import _strategy, open_recorder, report_trace
        from semplan.runtime.config import check_against_spec, load_robot
        from semplan.runtime.handlers import HandlerRobot
        from semplan.runtime.loop import Runtime
        from semplan.runtime.robot import RobotBusy, RobotFault
        from semplan.runtime.zenoh_link import exposure, session_config
        from semplan.world.loader import load_floorplan

        gr1 = load_gr1(spec)
        config = load_robot(robot_path)
        check_against_spec(config, gr1)
        if zenoh_config:
            if config.zenoh is None:
                raise SemplanError(f"--zenoh-config {zenoh_config}: the robot file {robot_path} has no 'zenoh:' settings")
            config.zenoh = dataclasses.replace(config.zenoh, config_file=zenoh_config)
        if config.zenoh is not None:  # a mistake in its configuration is an input error before anything runs
            require("zenoh", f"{robot_path}: a robot over Zenoh")
            _warn(exposure(config.zenoh, session_config(config.zenoh)))
        map_path = config.map_path or gr1.metadata.get("map")
        floorplan = config.floorplan() or (load_floorplan(str(map_path)) if map_path else None)
        if config.ros2 is not None:
            from semplan.runtime.ros2 import check_goals

            check_goals(config.ros2, floorplan, config.source.text)
        strategy = _strategy(gr1, controller_path, as_json)
        vacuity = vacuity_gate(gr1, "default", strict, as_json)
        inputs = spec_inputs(gr1, spec, robot_path, controller_path)
        outputs = OutputFiles({"--record": record_path}, inputs)
        # under use_sim_time the run's clock is /clock (from its first reading), laid from the wall clock at the start
        clock = "/clock" if config.ros2 is not None and config.ros2.use_sim_time else "wall"
        recorder = open_recorder(record_path, outputs, gr1, str(map_path or ""), f"robot {config.name}", sync, clock=clock,
                                 controller=controller_path, robot=robot_path)
        if recorder is not None:  # the robot's clock starts as it is made: the recording's times are the wall clock then, plus it
            recorder.epoch_ns = time.time_ns()
        try:
            robot = HandlerRobot(config, floorplan, speedup)
        except RobotBusy as busy:
            raise SemplanError(f"{robot_path}: the robot refuses this run: {busy}") from None
        except RobotFault as fault:
            raise SemplanError(f"{robot_path}: cannot reach the robot: {fault}") from None
        timeouts = {k: v for k, v in config.timeouts.items() if k != "call"}
        try:
            with _sigterm_as_interrupt() as terminated:
                runtime = Runtime(scheduled_on(strategy, goal_order, floorplan), robot, max_steps=max_steps, sync=sync,
                                  timeouts=timeouts, recorder=recorder,
                                  labels={"map": map_path or "", "scenario": f"robot {config.name}", "seed": 0},
                                  reenter=reenter)
                trace = runtime.run()
        finally:
            robot.close()
        interrupted = EXIT_TERMINATED if terminated else EXIT_INTERRUPTED
        report_trace(trace, as_json, (record_path,), {"vacuity": vacuity},
                     failure=interrupted if trace.stop == "interrupted" else EXIT_NEGATIVE)

    def scheduled_on(strategy, goal_order: str, floorplan):
        """The strategy with its goals served as ``goal_order`` says; travel is priced on a roadmap of the robot's map."""
        from semplan.motion.roadmap import Roadmap
        from semplan.runtime.loop import scheduled

        roadmap = Roadmap.build(floorplan, samples=2000, k=12, seed=0) if floorplan and goal_order == "shortest" else None
        return scheduled(strategy, goal_order, floorplan, roadmap)

    @main.group()
    def robot() -> None:
        """Robots for `semplan run`: serve the simulated house over Zenoh."""

    @robot.command()
    @click.argument("map_path", metavar="MAP", type=click.Path(dir_okay=False))
    @click.option("--scenario", "scenario_path", type=click.Path(dir_okay=False), help="Scenario YAML: what the environment does.")
    @click.option("--seed", type=int, default=0, show_default=True, help="Seed for the roadmap and for random faults.")
    @click.option("--samples", type=click.IntRange(50, None), default=2000, show_default=True, help="Roadmap samples.")
    @click.option("--endpoint", "endpoints", multiple=True,
                  help=f"Zenoh endpoint to listen on (repeatable) [default: the configuration file's, else {DEFAULT_ENDPOINT}].")
    @click.option("--connect", "connect", multiple=True,
                  help="Zenoh endpoint to connect to (repeatable), e.g. a router's [default: the configuration file's, else none].")
    @click.option("--mode", type=click.Choice(list(MODES)), default=None,
                  help="Zenoh session mode [default: the configuration file's, else peer].")
    @click.option("--prefix", default=DEFAULT_PREFIX, show_default=True, help="Key expression prefix of the robot's topics.")
    @click.option("--scouting/--no-scouting", default=None,
                  help="Zenoh multicast and gossip scouting, both [default: the configuration file's, else multicast off and gossip on].")
    @click.option("--speedup", type=click.FloatRange(0, None, min_open=True), default=None,
                  help="Play each action out in wall time, this many times faster than it takes; without it, answer at once.")
    @click.option("--lease", type=click.FloatRange(0.1, 3600), default=DEFAULT_LEASE, show_default=True,
                  help="Seconds without word from the run driving the house after which another run may take it.")
    @zenoh_config_option("who may connect (users and passwords), what each may do (access control), TLS")
    @json_option
    @user_errors
    def serve(map_path, scenario_path, seed, samples, endpoints, connect, mode, prefix, scouting, speedup, lease, zenoh_config,
              as_json):
        """Serve the simulated house of MAP as a robot over Zenoh to one run at a time, until Ctrl-C or SIGTERM.

        The house answers actions on PREFIX/actions/VERB/TARGET and publishes
        every sensor a spec on this map can read on PREFIX/sensors/NAME and the
        pose on PREFIX/pose (docs/robots.md). A run holds the house's lease; a
        second run is refused until the first ends or is silent for --lease
        seconds, and each run after the first finds the house reset. Anyone who
        reaches the endpoint may connect unless --zenoh-config restricts it
        (docs/robots.md, Security). Without --zenoh-config, the file that
        ZENOH_SESSION_CONFIG_URI names is read, as rmw_zenoh does; the options
        given here override it.
        """
        import json
        import signal

        from semplan.cli.common import emit_json
        from semplan.execution import check_scenario, load_scenario
        from semplan.execution.sim import SimRobot
        from semplan.logic.gr1 import GR1Spec
        from semplan.motion.roadmap import Roadmap
        from semplan.runtime.robot import RobotFault
        from semplan.runtime.zenoh_link import (
            RobotServer,
            ZenohSettings,
            connected_to,
            described,
            exposure,
            listened_on,
            prefix_problem,
            session_config,
        )
        from semplan.world.loader import load_floorplan

        prefix = prefix.strip("/")
        if prefix_problem(prefix):
            raise SemplanError(f"--prefix: {prefix_problem(prefix)}")
        settings = ZenohSettings(prefix, mode, tuple(connect) or None, tuple(endpoints) or None, scouting, scouting,
                                 zenoh_config, serves=True)
        require("zenoh", "semplan robot serve")
        session = session_config(settings)  # a bad endpoint or configuration file before the roadmap is built
        warnings = exposure(settings, session)
        _warn(warnings)
        floorplan = load_floorplan(map_path)
        scenario = load_scenario(scenario_path) if scenario_path else None
        roadmap = Roadmap.build(floorplan, samples=samples, k=12, seed=seed)
        house = SimRobot(floorplan, roadmap, scenario, seed=seed)
        if scenario is not None:  # names against the map; the house publishes every input a spec could read
            check_scenario(scenario, GR1Spec(tuple(house.published_inputs()), name="served house"), floorplan)
        try:
            server = RobotServer(house, settings, speedup, lease)
        except RobotFault as fault:
            raise SemplanError(str(fault)) from None
        stopped = threading.Event()
        signal.signal(signal.SIGTERM, lambda *_: stopped.set())
        ready = {"ok": True, "serving": map_path, "endpoints": listened_on(session), "connect": connected_to(session),
                 "mode": json.loads(session.get_json("mode")), "prefix": settings.prefix,
                 "sensors": [v.name for v in server.inputs], "lease": lease, "warnings": warnings}
        if as_json:
            emit_json(ready)
        else:
            console.print(f"serving {map_path} ({described(session)}) under {settings.prefix}/ (Ctrl-C to stop)", markup=False)
        sys.stdout.flush()
        try:
            while not stopped.wait(0.2):
                pass
        except KeyboardInterrupt:
            pass
        finally:
            server.close()
        err_console.print("stopped")

    @main.command()
    @click.argument("recording", type=click.Path(dir_okay=False))
    @click.option("--render", "render_path", type=click.Path(dir_okay=False), help="Write a picture of the run (.svg, or .png).")
    @click.option("--animate", "animate_path", type=click.Path(dir_okay=False), help="Write an animated HTML page of the run.")
    @click.option("--map", "map_path", type=click.Path(dir_okay=False),
                  help="Draw on this floorplan instead of the one the recording holds (for a recording that holds none).")
    @json_option
    @user_errors
    def replay(recording, render_path, animate_path, map_path, as_json):
        """Show a recorded run (an MCAP file from --record): its trace, and pictures from the log alone.

        The pictures are drawn on the floorplan the recording holds, or on
        --map. A run on a robot that reports no doors or objects of its own
        (a robot file's handlers) is drawn with the world its sensors
        reported (docs/robots.md, "Recordings").
        """
        from semplan.cli.commands.simulate import _picture, check_picture_names, report_trace
        from semplan.runtime.record import drawing_problem, read_recording, with_sensed_world
        from semplan.world.loader import load_floorplan, parse_floorplan

        check_picture_names(render_path, animate_path)
        require("mcap", "semplan replay (reading an MCAP recording)")
        outputs = OutputFiles({"--render": render_path, "--animate": animate_path}, tuple(p for p in (recording, map_path) if p))
        recorded = read_recording(recording)
        trace = recorded.trace
        if recorded.cut_off is not None:
            _report_cut_off(recording, trace, recorded.cut_off, as_json, bool(render_path or animate_path))
        if render_path or animate_path:
            if map_path:
                floorplan = load_floorplan(map_path)
            elif recorded.map_text:
                floorplan = parse_floorplan(recorded.map_text, recorded.map_path or "<recorded floorplan>")
            else:
                named = recorded.metadata.get("map") or recorded.map_path
                raise SemplanError(f"{recording}: the recording holds no floorplan to draw the run on; pass one with --map"
                                   + (f" (the run was on {named})" if named else ""))
            drawn = trace if "open" in trace.final_world else with_sensed_world(trace, floorplan)
            problem = drawing_problem(drawn, floorplan)
            if problem is not None:
                raise SemplanError(f"{recording}: the run cannot be drawn on {'--map ' + map_path if map_path else 'its recorded floorplan'}:"
                                   f" {problem}")
            pictures = {}
            if render_path:
                pictures[render_path] = _picture(render_path, floorplan, drawn, None)
            if animate_path:
                from semplan.render.animate import render_animation_html

                pictures[animate_path] = render_animation_html(floorplan, drawn)
            outputs.write(pictures)
        report_trace(trace, as_json, (render_path, animate_path))


def _warn(warnings: list[str]) -> None:
    for warning in warnings:
        err_console.print(f"[bold yellow]warning:[/] {escape(warning)}", highlight=False, soft_wrap=True)


def _report_cut_off(recording: str, trace, cut_off: str, as_json: bool, pictures: bool) -> None:
    """The steps a cut-off recording holds, and exit 2: the run's end, and so its verdict, is not in it."""
    from semplan.cli.common import EXIT_INPUT, emit_json
    from semplan.errors import Diagnostic

    problem = Diagnostic(f"{recording}: {cut_off}" + ("; no picture is drawn from it" if pictures else ""))
    if as_json:
        emit_json({"ok": False, "cut_off": cut_off, "trace": trace.to_json(), "diagnostics": [problem.to_json()]})
    else:
        from semplan.render.table import trace_table

        console.print(trace_table(trace))
        err_console.print(problem.render(), markup=False, soft_wrap=True)
    sys.exit(EXIT_INPUT)


@contextlib.contextmanager
def _sigterm_as_interrupt():
    """SIGTERM (systemd, ``timeout``, a CI cancel) stops a run as Ctrl-C does: the action cancelled, the robot
    stopped, the recording completed; the list it yields says whether one came."""
    import signal

    terminated: list[int] = []

    def interrupt(signum, frame):
        terminated.append(signum)
        raise KeyboardInterrupt("SIGTERM")

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield terminated
    finally:
        signal.signal(signal.SIGTERM, previous)
