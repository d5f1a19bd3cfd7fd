"""Peak memory of ``simulate`` and ``run`` on a grid building, per whole process and per phase.

    python bench/memory.py [--size 15x15] [--steps 60] [--samples 2000] [--top 12]

The building is bench/house_family.py's grid (225 rooms, 224 doors at
15x15: fetch a parcel from the far room, patrol the four corners), its
controller a ``.ctrl`` written by ``semplan synth``. First each command as its
own process, peak resident memory by GNU time: ``synth`` (synthesis itself,
which issue 23's item 2 is about), ``check controller`` (the verification
``simulate --controller`` and ``run`` do before they start), ``simulate``
synthesizing in its own process, ``simulate --controller``, with
``--no-verify`` and ``run`` on a robot of Python handlers
(bench/memory_robot.py: it arrives at once wherever it is sent). Then the
same paths in one process phase by phase, resident memory after each phase,
the process's peak so far, and what the phase holds (roadmap nodes and
edges, the caches of the strategy, the goal scheduler and the travel model,
the trace's size as JSON); ``--top N`` also lists the N source lines holding
most memory at the end of the run (tracemalloc, which slows the run several
times). Target (issue 23, item 3): at most 500 MB for simulate and run.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from rich.console import Console
from rich.table import Table

BENCH = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH))
from house_family import grid, write_building  # noqa: E402
from house_scale import run as measure  # noqa: E402

TARGET_MB = 500
ROBOT_MODULE = "memory_robot"


def robot_file(spec_path: Path) -> Path:
    """A robot file of bench/memory_robot.py's handlers for every input and action of the building's spec,
    with the module and its world (free points of the rooms, what is open, the start) beside it."""
    from semplan.api import load
    from semplan.world.loader import load_floorplan

    gr1 = load(str(spec_path))
    map_path = spec_path.parent / gr1.metadata["map"]
    floorplan = load_floorplan(str(map_path))
    world = {
        "points": {name: [float(c) for c in floorplan.free_point_in_region(name)] for name in floorplan.region_names},
        "open": [d.name for d in floorplan.doors if d.initially_open] + [c.name for c in floorplan.containers if c.initially_open],
        "start": floorplan.abstraction(*floorplan.robot.start),
    }
    folder = spec_path.parent
    shutil.copy(BENCH / f"{ROBOT_MODULE}.py", folder / f"{ROBOT_MODULE}.py")
    (folder / f"{ROBOT_MODULE}.json").write_text(json.dumps(world), encoding="utf-8")
    sensors = "".join(f"  {v.name}: {ROBOT_MODULE}:read\n" for v in gr1.inputs)
    text = (f"format: 1\nname: teleporting robot\nmap: {map_path.name}\npose: {ROBOT_MODULE}:pose\n"
            f"stop: {ROBOT_MODULE}:stop\nsensors:\n{sensors}actions:\n  move: {ROBOT_MODULE}:move\n"
            f"  open: {ROBOT_MODULE}:open_thing\n  grab: {ROBOT_MODULE}:grab\ntimeouts: {{call: 30}}\n")
    path = folder / "robot.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def commands(spec: Path, ctrl: Path, robot: Path, steps: int, samples: int) -> list[tuple[str, list[str]]]:
    simulate = ["simulate", str(spec), "--controller", str(ctrl), "--steps", str(steps), "--samples", str(samples), "--json"]
    return [
        ("synth -o .ctrl (synthesis)", ["synth", str(spec), "-o", str(ctrl), "--json"]),
        ("check controller", ["check", "controller", str(spec), str(ctrl), "--json"]),
        ("simulate (synthesizes in the process)", ["simulate", str(spec), "--steps", str(steps), "--samples", str(samples),
                                                   "--json"]),
        ("simulate --controller", simulate),
        ("simulate --controller --no-verify", [*simulate, "--no-verify"]),
        ("run --robot (Python handlers)", ["run", str(spec), "--robot", str(robot), "--controller", str(ctrl),
                                           "--max-steps", str(steps), "--speedup", "1000", "--json"]),
    ]


# -- one process, phase by phase (the child) ----------------------------------------


def resident_mb() -> float:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def peak_mb() -> float:
    """This process's peak resident memory (VmHWM: getrusage's maxrss would keep the parent's across exec)."""
    with open("/proc/self/status") as status:
        return next(int(line.split()[1]) for line in status if line.startswith("VmHWM:")) / 1024


def phase(name: str, held: str = "") -> None:
    print(json.dumps({"phase": name, "rss": resident_mb(), "peak": peak_mb(), "held": held}), flush=True)


def manager(bdd) -> str:
    """The BDD manager's nodes and memory (CUDD's own, which tracemalloc does not see)."""
    stats = bdd.statistics() if hasattr(bdd, "statistics") else {}
    if "mem" not in stats:
        return f"{len(bdd)} BDD nodes"
    return f"{stats['n_nodes']} BDD nodes (peak {stats['peak_nodes']}), CUDD {stats['mem'] / 2**20:.0f} MB"


def held_by_run(strategy, roadmap, trace) -> str:
    """The caches a run fills, counted: the ones that grow with its steps and look-aheads."""
    inner = getattr(strategy, "strategy", strategy)
    travel = getattr(strategy, "travel", None)
    route_graphs = len(roadmap._graphs) + sum(len(r._graphs) for r in roadmap._restricted.values())
    document = json.dumps(trace.to_json(), default=str)
    return (f"{len(trace.steps)} steps; {manager(inner.bdd)}; look-ahead legs {len(getattr(strategy, '_legs', {}))}, "
            f"state numbers {len(getattr(inner, '_ids', {}))}, travel prices {len(travel._moves) if travel else 0}; "
            f"roadmaps within regions {len(roadmap._restricted)}, route graphs {route_graphs}; "
            f"trace {len(document) / 2**20:.1f} MB as JSON")


def phases(kind: str, spec_path: str, ctrl_path: str, robot_path: str, steps: int, samples: int, top: int) -> None:
    """Run one path in this process, printing a JSON line per phase."""
    phase("start (imports)")
    from semplan.api import load
    from semplan.motion.roadmap import Roadmap
    from semplan.runtime.loop import Runtime, scheduled
    from semplan.synthesis.ctrl_file import load_controller
    from semplan.world.loader import load_floorplan

    gr1 = load(spec_path)
    floorplan = load_floorplan(str(Path(spec_path).parent / gr1.metadata["map"]))
    phase("load spec and map", f"{len(gr1.variables)} variables, {len(floorplan.regions)} regions, {len(floorplan.doors)} doors")
    strategy = load_controller(ctrl_path, gr1)
    phase("load controller (.ctrl)", manager(strategy.bdd))
    roadmap = Roadmap.build(floorplan, samples=samples, k=12, seed=0)
    phase("build roadmap", f"{len(roadmap.nodes)} nodes ({len(roadmap.corners.vertices)} corners), {len(roadmap.edges)} edges "
                           f"x {roadmap.edge_doors.shape[1]} doors")
    if top:
        import tracemalloc

        tracemalloc.start()
    if kind == "simulate":
        from semplan.execution.sim import SimRobot

        robot = SimRobot(floorplan, roadmap)
        run_strategy = scheduled(strategy, "shortest", floorplan, roadmap, robot.geometry)
    else:
        from semplan.runtime.config import load_robot
        from semplan.runtime.handlers import HandlerRobot

        robot = HandlerRobot(load_robot(robot_path), floorplan, speedup=1000.0)
        run_strategy = scheduled(strategy, "shortest", floorplan, roadmap)
    trace = Runtime(run_strategy, robot, max_steps=steps).run()
    phase(f"{kind} {steps} steps ({trace.stop}, task {trace.outcome.task})", held_by_run(run_strategy, roadmap, trace))
    if top:
        snapshot = tracemalloc.take_snapshot()
        for stat in snapshot.statistics("lineno")[:top]:
            frame = stat.traceback[0]
            print(json.dumps({"line": f"{frame.filename}:{frame.lineno}", "mb": stat.size / 2**20, "blocks": stat.count}))


def phase_table(kind: str, lines: list[dict], title: str) -> Table:
    table = Table(title=title)
    for column, justify in (("phase", "left"), ("resident MB", "right"), ("peak so far MB", "right"), ("what it holds", "left")):
        table.add_column(column, justify=justify)
    for line in lines:
        if "phase" in line:
            table.add_row(line["phase"], f"{line['rss']:.0f}", f"{line['peak']:.0f}", line["held"])
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--size", default="15x15", help="the grid, ROWSxCOLS")
    parser.add_argument("--steps", type=int, default=60)
    parser.add_argument("--samples", type=int, default=2000, help="roadmap samples (simulate's default)")
    parser.add_argument("--top", type=int, default=0, help="list the N source lines holding most memory after the run")
    parser.add_argument("--timeout", type=float, default=1800.0)
    parser.add_argument("--phases", nargs=4, metavar=("KIND", "SPEC", "CTRL", "ROBOT"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.phases:
        phases(*args.phases, args.steps, args.samples, args.top)
        return
    console = Console(width=None if sys.stdout.isatty() else 160)
    rows, cols = map(int, args.size.split("x"))
    with tempfile.TemporaryDirectory(prefix="memory-") as tmp:
        building = grid(rows, cols)
        spec = write_building(building, Path(tmp))
        ctrl, robot = spec.with_suffix(".ctrl"), robot_file(spec)
        table = Table(title=f"{building.name} ({building.rooms} rooms, {len(building.doors)} doors), {args.steps} steps: "
                            f"whole process (target: at most {TARGET_MB} MB for simulate and run)")
        for column in ("command", "exit", "CPU s", "peak MB"):
            table.add_column(column, justify="left" if column == "command" else "right")
        for name, command in commands(spec, ctrl, robot, args.steps, args.samples):
            status, cpu, _, peak = measure(command, args.timeout)
            table.add_row(name, status, f"{cpu:.1f}", f"{peak:.0f}")
            console.print(f"{name}: exit {status}, {cpu:.1f} CPU s, {peak:.0f} MB", highlight=False)
        console.print(table)
        for kind in ("simulate", "run"):
            child = [sys.executable, __file__, "--steps", str(args.steps), "--samples", str(args.samples),
                     "--top", str(args.top), "--phases", kind, str(spec), str(ctrl), str(robot)]
            done = subprocess.run(child, capture_output=True, text=True, timeout=args.timeout, cwd=tmp)
            lines = [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]
            console.print(phase_table(kind, lines, f"{kind}, one process phase by phase"
                                                   + ("" if done.returncode == 0 else f" (exit {done.returncode})")))
            for line in lines:
                if "line" in line:
                    console.print(f"  {line['mb']:8.1f} MB in {line['blocks']:>8} blocks  {line['line']}", highlight=False)
            if done.returncode:
                console.print(done.stderr[-2000:], markup=False)


if __name__ == "__main__":
    main()
