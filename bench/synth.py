"""Solver benchmark: verdict, time, memory and explicit extraction, against slugs.

    python bench/synth.py --quick          # small cases only, a couple of minutes
    python bench/synth.py --timeout 300    # everything, each run capped at 300 s
    python bench/synth.py --baseline /path/to/slugs --timeout 120

With ``--baseline`` every file (the shipped and generated slugs files and the
literature families of bench/families, written to a temporary folder) is run
through slugs and then through ``semplan check realizability --no-explain``,
one right after the other, each as a whole process with the same options
(realizability only; the robotics semantics where the file's row asks for it):
both wall times, the ratio, both peak resident memories, and the share of
semplan's time spent encoding. Without it, the times slugs took when the
files were recorded (VERDICTS.tsv) stand in, and the table's title says so.

Rows: the shipped slugs examples (../shared/bench/slugs-examples), the generated
slugs families (../shared/bench/slugs-generated) and the literature families of
bench/families at their listed sizes until a run takes about --family-seconds;
a family instance written in the spec language has a second row, "(.spec)",
where semplan reads (and compiles) the .spec and slugs the slugsin compiled from it.
Each run is a fresh process, so "peak MB" is that run's own peak resident
memory. In the recorded-time mode "seconds" is reading + encoding + the
fixpoint (with the early stop an unrealizable verdict allows) and "extract s"
is building the symbolic strategy plus the explicit controller. "ratio" is
ours / slugs'; the caption sums up the files slugs solves in TARGET_RANGE
seconds by the worst ratio (naming its file), the median and the geometric
mean, since a mean alone hides the files that lag.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import multiprocessing as mp
import os
import resource
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

from families import families, write_instance

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT.parent / "shared" / "bench"
#: explicit extraction gives up beyond this many transitions (memory), like the state limit
MAX_TRANSITIONS = 5_000_000
SUPPORTED_FLAGS = {"--sysInitRoboticsSemantics": "robotics"}
SLUGS_FLAGS = {"default": [], "robotics": ["--sysInitRoboticsSemantics"]}
#: the targets (issue 23) are stated for files slugs solves in this many seconds
TARGET_RANGE = (1.0, 300.0)


def run_case(path: str, semantics: str, extract: bool, max_states: int, out: mp.Queue) -> None:
    """Child process of the recorded-time mode: solve, optionally extract, report numbers."""
    from semplan.logic.slugsin import read_slugsin
    from semplan.spec import compile_file
    from semplan.synthesis.explicit import TooManyStates, extract_explicit
    from semplan.synthesis.solver import Solver

    started = time.perf_counter()
    spec = compile_file(path) if path.endswith(".spec") else read_slugsin(path)
    result = Solver(spec, semantics).solve(strategy=False)
    row = {"seconds": time.perf_counter() - started, "realizable": result.realizable, "bits": result.stats["bits"]}
    if extract and result.realizable:
        synthesis = Solver(spec, semantics).solve(strategy=True)
        try:
            controller = extract_explicit(synthesis.strategy, max_states=max_states, max_transitions=MAX_TRANSITIONS)
            row["states"] = len(controller.states)
            row["extract"] = synthesis.stats["strategy_seconds"] + controller.stats["extraction_seconds"]
        except TooManyStates:
            row["states"] = f"> {max_states} / {MAX_TRANSITIONS} moves"
    row["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    out.put(row)


def measure(path: str, semantics: str, extract: bool, max_states: int, timeout: float) -> dict:
    out: mp.Queue = mp.Queue()
    child = mp.Process(target=run_case, args=(path, semantics, extract, max_states, out))
    child.start()
    child.join(timeout)
    if child.is_alive():
        child.kill()
        child.join()
        return {"timeout": True}
    if out.empty():
        return {"error": f"exit code {child.exitcode}"}
    return out.get()


#: runs one command and reports its wall time and peak memory; see run_process
SPAWNER = """
import json, os, signal, sys, time
timeout, out, err, command = float(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4:]
actions = [(os.POSIX_SPAWN_OPEN, 0, os.devnull, os.O_RDONLY, 0),
           (os.POSIX_SPAWN_OPEN, 1, out, os.O_WRONLY, 0), (os.POSIX_SPAWN_OPEN, 2, err, os.O_WRONLY, 0)]
started = time.perf_counter()
pid = os.posix_spawnp(command[0], command, os.environ, file_actions=actions)
signal.signal(signal.SIGALRM, lambda *_: os.kill(pid, signal.SIGKILL))
signal.setitimer(signal.ITIMER_REAL, timeout)
_, status, usage = os.wait4(pid, 0)
seconds = time.perf_counter() - started
print(json.dumps({"seconds": seconds, "cpu": usage.ru_utime + usage.ru_stime, "peak_mb": usage.ru_maxrss / 1024,
                  "code": os.waitstatus_to_exitcode(status)}))
"""


def run_process(command: list[str], timeout: float) -> dict:
    """Run ``command`` as a whole process: wall and CPU seconds, its own peak resident memory, exit code, output.

    A process's peak memory (wait4's ru_maxrss) includes what it held before
    it exec'ed, that is, a copy of its parent; so a small Python (SPAWNER,
    without site packages) starts the command, and the figure is the
    command's own whenever it needs more than that small process.
    """
    with tempfile.NamedTemporaryFile() as stdout, tempfile.NamedTemporaryFile() as stderr:
        report = subprocess.run([sys.executable, "-S", "-c", SPAWNER, str(timeout), stdout.name, stderr.name, *command],
                                capture_output=True, text=True, check=True)
        run = json.loads(report.stdout)
        run["timeout"] = run["code"] == -signal.SIGKILL and run["seconds"] >= timeout
        run["stdout"] = Path(stdout.name).read_text(errors="replace")
        run["stderr"] = Path(stderr.name).read_text(errors="replace")
        return run


def slugs_run(slugs: str, path: str, semantics: str, timeout: float) -> dict:
    run = run_process([slugs, *SLUGS_FLAGS[semantics], path], timeout)
    text = run["stdout"] + run["stderr"]
    if run["timeout"]:
        run["verdict"] = "timeout"
    elif "RESULT: Specification is realizable." in text:
        run["verdict"] = "realizable"
    elif "RESULT: Specification is unrealizable." in text:
        run["verdict"] = "unrealizable"
    else:
        run["verdict"] = f"error (exit {run['code']})"
    return run


def semplan_run(path: str, semantics: str, timeout: float) -> dict:
    command = [sys.executable, "-m", "semplan", "check", "realizability", path, "--no-explain", "--json",
               "--semantics", semantics]
    run = run_process(command, timeout)
    if run["timeout"]:
        run["verdict"] = "timeout"
    elif run["code"] in (0, 1):
        run["verdict"] = "realizable" if run["code"] == 0 else "unrealizable"
        stats = json.loads(run["stdout"])["stats"]
        run["bits"] = stats["bits"]
        run["encode_share"] = stats["encode_seconds"] / run["seconds"]
    else:
        run["verdict"] = f"error (exit {run['code']})"
    return run


def shipped_rows(folder: str, recorded_range: tuple[float, float]) -> list[dict]:
    table = BENCH / folder / "VERDICTS.tsv"
    if not table.is_file():
        return []
    rows = []
    with table.open(encoding="utf-8") as fh:
        for row in csv.DictReader(fh, delimiter="\t"):
            flags = row.get("slugs_flags", "").split()
            if any(f not in SUPPORTED_FLAGS for f in flags) or row["verdict"] == "error":
                continue  # slugs-only options and sections; see tests/test_synth_verdicts.py
            seconds = float(row["slugs_seconds"])
            if not recorded_range[0] <= seconds <= recorded_range[1] or (
                    row["verdict"] == "timeout" and recorded_range[1] < math.inf):
                continue
            semantics = next((SUPPORTED_FLAGS[f] for f in flags if f in SUPPORTED_FLAGS), "default")
            rows.append({"name": row["path"] + (" (robotics)" if semantics == "robotics" else ""),
                         "path": str(BENCH / folder / row["path"]), "semantics": semantics,
                         "slugs_verdict": row["verdict"], "slugs_seconds": float(row["slugs_seconds"])})
    return rows


def family_rows(folder: Path, quick: bool) -> list[list[dict]]:
    """Per family, its instances written as slugsin files into ``folder``, smallest first.

    An instance written in the spec language has a second row, the ``.spec``
    route: semplan reads the ``.spec`` (compiling it is part of its time)
    and slugs the slugsin semplan compiles it to (``slugs_path``).
    """
    groups = []
    for name, family in families().items():
        group = []
        for n in family.quick_sizes if quick else family.sizes:
            path = write_instance(family.generate(n), folder)
            group.append({"name": f"{name} n={n}", "path": str(path), "semantics": "default",
                          "slugs_verdict": None, "slugs_seconds": None})
            if path.with_suffix(".spec").is_file():
                group.append({**group[-1], "name": f"{name} n={n} (.spec)", "path": str(path.with_suffix(".spec")),
                              "slugs_path": str(path)})
        groups.append(group)
    return groups


def fmt(value, digits: int = 2) -> str:
    if value is None:
        return "-"
    return f"{value:.{digits}f}" if isinstance(value, float) else str(value)


def verdict_text(verdict: str, other: str | None, timeout: float) -> str:
    if verdict == "timeout":
        return f"timeout (> {timeout:.0f} s)"
    if other in ("realizable", "unrealizable") and verdict in ("realizable", "unrealizable") and verdict != other:
        return f"[red]{verdict} (slugs: {other})[/]"
    return verdict


def recorded_mode(args, console: Console, cases: list[dict], family_groups: list[list[dict]]) -> None:
    table = Table(title="semplan GR(1) solver vs slugs' times recorded in VERDICTS.tsv (not re-run; "
                  "pass --baseline PATH/TO/slugs for a side-by-side run)", title_justify="left")
    for column in ("spec", "bits", "verdict", "seconds", "peak MB", "explicit states", "extract s", "slugs s", "ratio"):
        table.add_column(column, justify="left" if column in ("spec", "verdict") else "right")

    in_range: list[tuple[str, float]] = []

    def report(case: dict, outcome: dict) -> None:
        slugs_verdict, slugs_seconds = case["slugs_verdict"], case["slugs_seconds"]
        if outcome.get("timeout"):
            verdict, seconds = verdict_text("timeout", None, args.timeout), None
        elif "error" in outcome:
            verdict, seconds = f"error: {outcome['error']}", None
        else:
            seconds = outcome["seconds"]
            verdict = verdict_text("realizable" if outcome["realizable"] else "unrealizable", slugs_verdict,
                                   args.timeout)
        ratio = seconds / slugs_seconds if seconds is not None and slugs_seconds and slugs_verdict != "timeout" else None
        if ratio is not None and TARGET_RANGE[0] <= slugs_seconds <= TARGET_RANGE[1]:
            in_range.append((case["name"], ratio))
        slugs_text = (">" if slugs_verdict == "timeout" else "") + fmt(slugs_seconds) if slugs_seconds else "-"
        table.add_row(case["name"], fmt(outcome.get("bits")), verdict, fmt(seconds, 3), fmt(outcome.get("peak_mb"), 0),
                      fmt(outcome.get("states")), fmt(outcome.get("extract"), 3), slugs_text, fmt(ratio))
        console.print(f"  {case['name']}: {verdict} {fmt(seconds, 3)} s", highlight=False)

    for case in cases:
        report(case, measure(case["path"], case["semantics"], not args.no_extract, args.max_states, args.timeout))
    for group in family_groups:
        for case in group:
            outcome = measure(case["path"], "default", not args.no_extract, args.max_states, args.timeout)
            report(case, outcome)
            if outcome.get("timeout") or outcome.get("seconds", 0) > args.family_seconds:
                break
    if in_range:
        table.caption = (f"{len(in_range)} files slugs was recorded solving in {TARGET_RANGE[0]:.0f}-"
                         f"{TARGET_RANGE[1]:.0f} s: ratio {ratio_summary(*map(list, zip(*in_range)))}")
    console.print(table)


def baseline_mode(args, console: Console, cases: list[dict], family_groups: list[list[dict]]) -> None:
    title = (f"semplan vs slugs ({args.baseline}), run one right after the other on each file, whole processes, "
             f"realizability only")
    table = Table(title=title, title_justify="left")
    for column in ("spec", "bits", "slugs verdict", "semplan verdict", "slugs s", "semplan s", "ratio",
                   "slugs CPU s", "semplan CPU s", "CPU ratio", "encode %", "slugs MB", "semplan MB"):
        table.add_column(column, justify="left" if column in ("spec", "slugs verdict", "semplan verdict") else "right")
    in_range: list[tuple[str, float, float, float]] = []  # name, wall, CPU and memory ratio
    mismatches = 0

    def run(case: dict) -> tuple[dict, dict]:
        nonlocal mismatches
        slugs = slugs_run(args.baseline, case.get("slugs_path", case["path"]), case["semantics"], args.timeout)
        ours = semplan_run(case["path"], case["semantics"], args.timeout)
        solved = slugs["verdict"] in ("realizable", "unrealizable") and ours["verdict"] in ("realizable", "unrealizable")
        if solved and slugs["verdict"] != ours["verdict"]:
            mismatches += 1
        ratio = ours["seconds"] / slugs["seconds"] if solved else None
        cpu_ratio = ours["cpu"] / slugs["cpu"] if solved and slugs["cpu"] > 0 else None
        if solved and TARGET_RANGE[0] <= slugs["seconds"] <= TARGET_RANGE[1]:
            in_range.append((case["name"], ratio, cpu_ratio or math.inf, ours["peak_mb"] / slugs["peak_mb"]))
        share = ours.get("encode_share")
        table.add_row(case["name"], fmt(ours.get("bits")), verdict_text(slugs["verdict"], None, args.timeout),
                      verdict_text(ours["verdict"], slugs["verdict"], args.timeout),
                      fmt(None if slugs["timeout"] else slugs["seconds"]), fmt(None if ours["timeout"] else ours["seconds"]),
                      fmt(ratio), fmt(slugs["cpu"]), fmt(ours["cpu"]), fmt(cpu_ratio),
                      fmt(None if share is None else 100 * share, 0), fmt(slugs["peak_mb"], 0),
                      fmt(ours["peak_mb"], 0))
        console.print(f"  {case['name']}: slugs {slugs['verdict']} {slugs['seconds']:.2f} s, "
                      f"semplan {ours['verdict']} {ours['seconds']:.2f} s", highlight=False)
        return slugs, ours

    for case in cases:
        run(case)
    for group in family_groups:
        for case in group:
            slugs, ours = run(case)
            if (slugs["timeout"] or slugs["seconds"] > args.family_seconds) and \
                    (ours["timeout"] or ours["seconds"] > args.family_seconds):
                break
    if in_range:
        names = [row[0] for row in in_range]
        wall, cpu, memory = ([row[k] for row in in_range] for k in range(1, 4))
        table.caption = (f"{len(in_range)} files slugs solves in {TARGET_RANGE[0]:.0f}-{TARGET_RANGE[1]:.0f} s: "
                         f"wall ratio {ratio_summary(names, wall)}; CPU ratio {ratio_summary(names, cpu)}; "
                         f"memory ratio {ratio_summary(names, memory)}; verdict mismatches: {mismatches}")
    console.print(table)


def ratio_summary(names: list[str], ratios: list[float]) -> str:
    """The worst ratio (and its file), the median and the geometric mean: a mean alone hides the files that lag."""
    worst = max(range(len(ratios)), key=ratios.__getitem__)
    geometric_mean = math.exp(sum(math.log(r) for r in ratios) / len(ratios))
    return (f"worst {ratios[worst]:.2f} ({names[worst]}), median {statistics.median(ratios):.2f}, "
            f"geometric mean {geometric_mean:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline", metavar="SLUGS", help="path to a slugs binary to run side by side")
    parser.add_argument("--quick", action="store_true", help="only cases slugs solves within a second; small families")
    parser.add_argument("--timeout", type=float, default=180.0, help="seconds per run (default 180)")
    parser.add_argument("--family-seconds", type=float, default=60.0,
                        help="stop growing a family once a run takes this long (with --baseline: both runs)")
    parser.add_argument("--no-extract", action="store_true", help="skip explicit controller extraction")
    parser.add_argument("--max-states", type=int, default=500_000, help="explicit extraction limit")
    parser.add_argument("--recorded-range", nargs=2, type=float, metavar=("MIN", "MAX"), default=(0.0, math.inf),
                        help="only shipped files slugs was recorded solving in MIN-MAX seconds (a finite MAX "
                             "leaves out its time-outs)")
    parser.add_argument("--only", choices=["examples", "generated", "families"], action="append",
                        help="run only these groups (repeatable)")
    parser.add_argument("--family", action="append", choices=sorted(families()),
                        help="with the families group, run only these families (repeatable)")
    args = parser.parse_args()
    if args.baseline and not os.access(args.baseline, os.X_OK):
        parser.error(f"--baseline {args.baseline}: not an executable file")
    groups = set(args.only or ["examples", "generated", "families"])
    recorded_range = (args.recorded_range[0], min(args.recorded_range[1], 1.0 if args.quick else math.inf))
    if args.quick:
        args.family_seconds = min(args.family_seconds, 2.0)

    console = Console(width=None if sys.stdout.isatty() else 200)
    if not BENCH.is_dir():
        console.print(f"[yellow]{BENCH} is absent: only the families of bench/families run[/]")
    cases = []
    if "examples" in groups:
        cases += shipped_rows("slugs-examples", recorded_range)
    if "generated" in groups:
        cases += shipped_rows("slugs-generated", recorded_range)
    with tempfile.TemporaryDirectory(prefix="semplan-bench-") as folder:
        family_groups = family_rows(Path(folder), args.quick) if "families" in groups else []
        if args.family:
            family_groups = [g for g in family_groups if g and g[0]["name"].split()[0] in args.family]
        if args.baseline:
            baseline_mode(args, console, cases, family_groups)
        else:
            recorded_mode(args, console, cases, family_groups)


if __name__ == "__main__":
    sys.exit(main())
