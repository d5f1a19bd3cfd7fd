"""Cost of diagnosis on the shipped unrealizable specs and slugs benchmarks.

    python bench/diagnosis.py [--max-seconds 1.0] [--bench ../shared/bench]

For every unrealizable spec in specs/ and every benchmark whose slugs time is
at most ``--max-seconds`` (VERDICTS.tsv), prints the failure kind, the size of
the core against the number of rules searched, the solver checks run, and the
time of the verdict alone against the whole explanation.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

from semplan.diagnosis.explain import explain
from semplan.logic.slugsin import read_slugsin
from semplan.spec import compile_file
from semplan.synthesis.solver import Solver

ROOT = Path(__file__).resolve().parents[1]


def cases(bench: Path, max_seconds: float) -> list[tuple[str, object, str]]:
    found = [(p.name, compile_file(str(p)), "default") for p in sorted((ROOT / "specs").glob("unrealizable-*.spec"))]
    for folder in ("slugs-examples", "slugs-generated"):
        table = bench / folder / "VERDICTS.tsv"
        if not table.is_file():
            continue
        with table.open(encoding="utf-8") as fh:
            for row in csv.DictReader(fh, delimiter="\t"):
                flags = row.get("slugs_flags", "").split()
                if row["verdict"] != "unrealizable" or float(row["slugs_seconds"]) > max_seconds:
                    continue
                if any(f != "--sysInitRoboticsSemantics" for f in flags):
                    continue
                semantics = "robotics" if flags else "default"
                found.append((row["path"], read_slugsin(str(bench / folder / row["path"])), semantics))
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-seconds", type=float, default=1.0)
    parser.add_argument("--bench", type=Path, default=ROOT.parent / "shared" / "bench")
    args = parser.parse_args()
    table = Table("spec", "kind", "core / rules", "checks", "verdict s", "explain s", "play-out end")
    for name, spec, semantics in cases(args.bench, args.max_seconds):
        started = time.perf_counter()
        Solver(spec, semantics).solve(strategy=False)
        verdict = time.perf_counter() - started
        started = time.perf_counter()
        e = explain(spec, semantics)
        whole = time.perf_counter() - started
        ending = e.playout[-1] if e.playout else ""
        table.add_row(name, e.failure.kind, f"{len(e.core.rules)} / {e.core.candidates}", str(e.checks),
                      f"{verdict:.3f}", f"{whole:.3f}", ending[:40])
    Console(width=200).print(table)


if __name__ == "__main__":
    main()
