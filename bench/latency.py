"""Start-up latency: how long whole `semplan` processes take, the way a user or a CI job runs them.

Each command runs ``--runs`` times (default 5) as a fresh process; the table
shows the median wall time against the target of issue 11. ``--baseline DIR``
also runs, one right after the other, the same commands from another checkout
of semplan's source (for instance ``git archive <rev> | tar -x -C DIR``) with
the same interpreter, and prints the ratio. Runs share the machine with
whatever else runs on it: compare ratios from one session, not seconds across
sessions.

    python bench/latency.py [--runs 5] [--baseline /tmp/semplan-before]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

REPO = Path(__file__).resolve().parent.parent

#: (arguments, target median in seconds) from issue 11
COMMANDS = (
    (["--help"], 0.15),
    (["check", "syntax", "specs/beer.spec"], 0.35),
    (["compile", "specs/beer.spec", "--to", "slugsin"], 0.5),
    (["check", "realizability", "specs/beer.spec"], 0.8),
    (["simulate", "specs/beer.spec"], 1.5),
)

#: the runs' environment. Without PYTHONDONTWRITEBYTECODE (some shells and sandboxes set it) the warm-up
#: writes the bytecode a user's first run writes; with it, every run would compile semplan's modules again
#: (0.03-0.05 s of each command here)
RUN_ENV = {**{k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}, "PYTHONHASHSEED": "0"}

#: how a process starts the command line from a given source folder (the console script does the same)
LAUNCH = "import sys; sys.path.insert(0, sys.argv.pop(1)); from semplan.cli import main; main()"


def _children_cpu() -> float:
    """CPU seconds (user + system) of every finished child so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def wall_seconds_of(command: list[str], cpu: list[float] | None = None) -> float:
    """One whole process: interpreter start, imports, the work, exit; its CPU seconds go to ``cpu``.

    CPU time barely depends on what else runs on the machine, wall time does:
    on a shared machine the CPU column is the steadier figure.
    """
    before = _children_cpu()
    start = time.perf_counter()
    done = subprocess.run(command, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=RUN_ENV)
    elapsed = time.perf_counter() - start
    if done.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(command)} exited {done.returncode}")
    if cpu is not None:
        cpu.append(_children_cpu() - before)
    return elapsed


def wall_seconds(source: Path, arguments: list[str], cpu: list[float] | None = None) -> float:
    """``semplan ARGUMENTS`` run from the source folder ``source``."""
    return wall_seconds_of([sys.executable, "-c", LAUNCH, str(source), *arguments], cpu)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--baseline", type=Path, help="another semplan source folder to run side by side")
    args = parser.parse_args()

    title = f"whole-process wall time, median of {args.runs} runs ({os.cpu_count()} cores)"
    table = Table(title=title + (f", against {args.baseline}" if args.baseline else ""))
    for column in ("semplan ...", "median s", "min s", "max s", "cpu s", "target s", "meets"):
        table.add_column(column, justify="right" if column != "semplan ..." else "left", no_wrap=column == "semplan ...")
    if args.baseline:
        table.add_column("baseline median s", justify="right")
        table.add_column("ratio", justify="right")
        table.add_column("baseline cpu s", justify="right")
        table.add_column("cpu ratio", justify="right")
    # one warm-up run each, so compiled bytecode and the grammar cache exist for both sides
    for arguments, _ in COMMANDS:
        wall_seconds(REPO, arguments)
        if args.baseline:
            wall_seconds(args.baseline, arguments)
    for arguments, target in COMMANDS:
        ours, theirs, our_cpu, their_cpu = [], [], [], []
        for _ in range(args.runs):
            ours.append(wall_seconds(REPO, arguments, our_cpu))
            if args.baseline:
                theirs.append(wall_seconds(args.baseline, arguments, their_cpu))
        median, cpu = statistics.median(ours), statistics.median(our_cpu)
        row = [" ".join(arguments), f"{median:.3f}", f"{min(ours):.3f}", f"{max(ours):.3f}", f"{cpu:.3f}",
               f"{target:g}", "[green]yes[/]" if median <= target else "[red]no[/]"]
        if args.baseline:
            base, base_cpu = statistics.median(theirs), statistics.median(their_cpu)
            row += [f"{base:.3f}", f"{median / base:.2f}", f"{base_cpu:.3f}", f"{cpu / base_cpu:.2f}"]
        table.add_row(*row)
    floor = statistics.median(
        wall_seconds_of([sys.executable, "-c", "pass"]) for _ in range(args.runs)
    )
    console = Console(width=max(Console().width, 130))
    console.print(table)
    console.print(f"the interpreter alone (python -c pass): {floor:.3f} s median")


if __name__ == "__main__":
    main()
