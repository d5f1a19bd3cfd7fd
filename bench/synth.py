"""Solver benchmark: verdict, time, memory and explicit extraction against slugs' recorded times.

    python bench/synth.py --quick          # small cases only, a couple of minutes
    python bench/synth.py --timeout 300    # everything, each run capped at 300 s

Rows: the shipped slugs examples (../shared/bench/slugs-examples), the generated
slugs families (../shared/bench/slugs-generated) and semplan's own scalable
families (semplan.synthesis.families) at growing sizes until a run takes about
--family-seconds. Each run is a fresh process, so "peak MB" is that run's own
peak resident memory. "seconds" is reading + encoding + the fixpoint (with the
early stop an unrealizable verdict allows); "extract s" is building the
symbolic strategy plus the explicit controller. "ratio" is ours / slugs'.
"""

from __future__ import annotations

import argparse
import csv
import multiprocessing as mp
import resource
import sys
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT.parent / "shared" / "bench"
#: explicit extraction gives up beyond this many transitions (memory), like the state limit
MAX_TRANSITIONS = 5_000_000
SUPPORTED_FLAGS = {"--sysInitRoboticsSemantics": "robotics"}
FAMILY_SIZES = {"arbiter": [2, 4, 8, 12, 16, 24, 32, 48, 64], "lift": [4, 8, 16, 32, 64, 128, 256],
                "evasion": [4, 8, 12, 16, 24, 32, 48, 64]}


def load(source: tuple):
    from semplan.logic.slugsin import read_slugsin
    from semplan.synthesis.families import FAMILIES

    kind, what = source
    return read_slugsin(what) if kind == "file" else FAMILIES[what[0]](what[1])


def run_case(source: tuple, semantics: str, extract: bool, max_states: int, out: mp.Queue) -> None:
    """Child process: solve, optionally extract, report numbers."""
    from semplan.synthesis.explicit import TooManyStates, extract_explicit
    from semplan.synthesis.solver import Solver

    started = time.perf_counter()
    spec = load(source)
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


def measure(source: tuple, semantics: str, extract: bool, max_states: int, timeout: float) -> dict:
    out: mp.Queue = mp.Queue()
    child = mp.Process(target=run_case, args=(source, semantics, extract, max_states, out))
    child.start()
    child.join(timeout)
    if child.is_alive():
        child.kill()
        child.join()
        return {"timeout": True}
    if out.empty():
        return {"error": f"exit code {child.exitcode}"}
    return out.get()


def shipped_rows(folder: str, quick_limit: float | None) -> list[dict]:
    table = BENCH / folder / "VERDICTS.tsv"
    if not table.is_file():
        return []
    rows = []
    with table.open(encoding="utf-8") as fh:
        for row in csv.DictReader(fh, delimiter="\t"):
            flags = row.get("slugs_flags", "").split()
            if any(f not in SUPPORTED_FLAGS for f in flags) or row["verdict"] == "error":
                continue  # slugs-only options and sections; see tests/test_synth_verdicts.py
            if quick_limit is not None and (row["verdict"] == "timeout" or float(row["slugs_seconds"]) > quick_limit):
                continue
            semantics = next((SUPPORTED_FLAGS[f] for f in flags if f in SUPPORTED_FLAGS), "default")
            rows.append({"name": row["path"] + (" (robotics)" if semantics == "robotics" else ""),
                         "source": ("file", str(BENCH / folder / row["path"])), "semantics": semantics,
                         "slugs_verdict": row["verdict"], "slugs_seconds": float(row["slugs_seconds"])})
    return rows


def fmt(value, digits: int = 2) -> str:
    if value is None:
        return "-"
    return f"{value:.{digits}f}" if isinstance(value, float) else str(value)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="only cases slugs solves within a second; small families")
    parser.add_argument("--timeout", type=float, default=180.0, help="seconds per run (default 180)")
    parser.add_argument("--family-seconds", type=float, default=60.0, help="grow each family until a run takes this long")
    parser.add_argument("--no-extract", action="store_true", help="skip explicit controller extraction")
    parser.add_argument("--max-states", type=int, default=500_000, help="explicit extraction limit")
    parser.add_argument("--only", choices=["examples", "generated", "families"], action="append",
                        help="run only these groups (repeatable)")
    args = parser.parse_args()
    groups = set(args.only or ["examples", "generated", "families"])
    quick_limit = 1.0 if args.quick else None
    family_seconds = min(args.family_seconds, 2.0) if args.quick else args.family_seconds

    console = Console(width=None if sys.stdout.isatty() else 160)
    if not BENCH.is_dir():
        console.print(f"[yellow]{BENCH} is absent: only semplan's own families run[/]")
    table = Table(title="semplan GR(1) solver vs slugs", title_justify="left")
    for column in ("spec", "bits", "verdict", "seconds", "peak MB", "explicit states", "extract s", "slugs s", "ratio"):
        table.add_column(column, justify="left" if column in ("spec", "verdict") else "right")

    def report(name: str, outcome: dict, slugs_verdict: str | None, slugs_seconds: float | None) -> None:
        if outcome.get("timeout"):
            verdict, seconds = f"timeout (> {args.timeout:.0f} s)", None
        elif "error" in outcome:
            verdict, seconds = f"error: {outcome['error']}", None
        else:
            verdict, seconds = ("realizable" if outcome["realizable"] else "unrealizable"), outcome["seconds"]
            if slugs_verdict in ("realizable", "unrealizable") and verdict != slugs_verdict:
                verdict = f"[red]{verdict} (slugs: {slugs_verdict})[/]"
        ratio = seconds / slugs_seconds if seconds is not None and slugs_seconds and slugs_verdict != "timeout" else None
        slugs_text = (">" if slugs_verdict == "timeout" else "") + fmt(slugs_seconds) if slugs_seconds else "-"
        table.add_row(name, fmt(outcome.get("bits")), verdict, fmt(seconds, 3), fmt(outcome.get("peak_mb"), 0),
                      fmt(outcome.get("states")), fmt(outcome.get("extract"), 3), slugs_text, fmt(ratio))
        console.print(f"  {name}: {verdict} {fmt(seconds, 3)} s", highlight=False)

    cases = []
    if "examples" in groups:
        cases += shipped_rows("slugs-examples", quick_limit)
    if "generated" in groups:
        cases += shipped_rows("slugs-generated", quick_limit)
    for case in cases:
        outcome = measure(case["source"], case["semantics"], not args.no_extract, args.max_states, args.timeout)
        report(case["name"], outcome, case["slugs_verdict"], case["slugs_seconds"])
    if "families" in groups:
        for family, sizes in FAMILY_SIZES.items():
            for n in sizes:
                outcome = measure(("family", (family, n)), "default", not args.no_extract, args.max_states,
                                  args.timeout)
                report(f"{family} n={n}", outcome, None, None)
                if outcome.get("timeout") or outcome.get("seconds", 0) > family_seconds:
                    break
    console.print(table)


if __name__ == "__main__":
    sys.exit(main())
