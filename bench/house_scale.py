"""Houses of real size: each stage as its own process, whole-process CPU seconds, wall seconds and peak memory.

    python bench/house_scale.py [--sizes 2x2,3x3,5x5,10x10] [--office 75] [--timeout 300]

Per building (bench/house_family.py): compile, check realizability, synth to a
symbolic controller (.ctrl), check controller on it, and a simulate of the
fetch task with that controller. Targets (issue 10): 100 rooms in <= 10 s for
realizability and <= 20 s for synth + symbolic verification, peak <= 2 GB.
CPU seconds (user + sys) are what to compare on a shared machine: wall
seconds grow with the load, which the title states (the 1-minute load average).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

sys.path.insert(0, str(Path(__file__).resolve().parent))
from house_family import grid, office, write_building  # noqa: E402

SEMPLAN = [sys.executable, "-m", "semplan"]


def run(args: list[str], timeout: float) -> tuple[str, float, float, float]:
    """(exit status, CPU seconds, wall seconds, peak resident MB) of one semplan process, measured by GNU time."""
    started = time.perf_counter()
    try:
        proc = subprocess.run(["/usr/bin/time", "-f", "%U %S %M", *SEMPLAN, *args], capture_output=True, text=True,
                              timeout=timeout)
    except subprocess.TimeoutExpired:
        return "timeout", float("nan"), timeout, float("nan")
    seconds = time.perf_counter() - started
    try:
        user, system, peak = proc.stderr.strip().splitlines()[-1].split()
        cpu, peak_mb = float(user) + float(system), int(peak) / 1024
    except (ValueError, IndexError):
        cpu, peak_mb = float("nan"), float("nan")
    return str(proc.returncode), cpu, seconds, peak_mb


def stages(spec: Path, folder: Path) -> list[tuple[str, list[str]]]:
    ctrl = folder / f"{spec.stem}.ctrl"
    return [
        ("compile", ["compile", str(spec), "--to", "json"]),
        ("realizability", ["check", "realizability", str(spec), "--no-explain", "--json"]),
        ("synth -o .ctrl", ["synth", str(spec), "-o", str(ctrl), "--json"]),
        ("check controller", ["check", "controller", str(spec), str(ctrl), "--json"]),
        ("simulate", ["simulate", str(spec), "--controller", str(ctrl), "--steps", "60", "--samples", "600", "--json"]),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", default="2x2,3x3,4x4,5x5,7x7,10x10", help="grids ROWSxCOLS, comma separated")
    parser.add_argument("--office", type=int, default=75, help="corridor segments of the office floor (0: none)")
    parser.add_argument("--timeout", type=float, default=300.0)
    args = parser.parse_args()
    buildings = [grid(*map(int, size.split("x"))) for size in args.sizes.split(",") if size]
    if args.office:
        buildings.append(office(args.office))
    console = Console(width=None if sys.stdout.isatty() else 150)  # a file gets the whole table, not 80 columns
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    table = Table(title=f"houses of real size: CPU s (wall s) / peak MB per whole process; "
                        f"load average {load} on {os.cpu_count()} cores")
    table.add_column("building")
    table.add_column("rooms / doors", justify="right")
    names = [name for name, _ in stages(Path("x.spec"), Path("."))]
    for name in names:
        table.add_column(name, justify="right")
    with tempfile.TemporaryDirectory(prefix="house-scale-") as tmp:
        folder = Path(tmp)
        for b in buildings:
            spec = write_building(b, folder)
            row = [b.name, f"{b.rooms} / {len(b.doors)}"]
            for _, command in stages(spec, folder):
                status, cpu, seconds, peak = run(command, args.timeout)
                mark = "" if status in ("0",) else f" (exit {status})"
                row.append(f"{cpu:.1f} s ({seconds:.0f} s) / {peak:.0f} MB{mark}")
            table.add_row(*row)
            console.print(f"{b.name}: {' | '.join(row[2:])}", highlight=False)
    console.print(table)


if __name__ == "__main__":
    main()
