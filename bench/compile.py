"""Parse and compile time of generated specs with 100, 1,000 and 10,000 rules.

    python bench/compile.py [--seed N] [--repeat K] [--sizes 100,1000,10000]

The generated specs use a declared world of 20 regions in a chain of doors and
mix every kind of rule (safety, assumptions, fairness, goals) with names drawn
from a seeded random generator, so the same seed gives the same spec. The
target is 10,000 rules parsed and compiled in under 2 s.
"""

from __future__ import annotations

import argparse
import random
import time

from rich.console import Console
from rich.table import Table

from semplan.logic.gr1 import PARTS
from semplan.spec import compile_text, parse_text

REGIONS = 20
TEMPLATES = (
    "never grab {o} unless in {r} and {d} is open",
    "if {s} and in {r} then next not in {r2}",
    "after the robot opens {d}, {d} is open",
    "when {s} and not {s2}, go to {r}",
    "infinitely often, if the robot grabs {o} while {d} is open, {s}",
    "assume if {s} then next ({s} or {s2})",
    "visit {r}",
    "if {m} then next ({m} or grab {o})",
    "always not (grab {o} and open {d})",
    "if {d} is closed then the robot never moves from {r} to {r2}",
)


def world() -> str:
    regions = [f"r{i}" for i in range(REGIONS)]
    lines = ["regions " + ", ".join(regions)]
    lines += [f"door d{i} between r{i} and r{i + 1}" for i in range(REGIONS - 1)]
    lines += [f"object o{i} in r{i}" for i in range(REGIONS)]
    lines.append("sensor " + ", ".join(f"s{i}" for i in range(REGIONS)))
    lines.append("memory " + ", ".join(f"m{i}" for i in range(REGIONS)))
    lines.append("action " + ", ".join([f"grab o{i}" for i in range(REGIONS)] + [f"open d{i}" for i in range(REGIONS - 1)]))
    return "\n".join(lines) + "\n"


def generated_spec(rules: int, seed: int) -> str:
    rng = random.Random(seed)
    lines = []
    for _ in range(rules):
        names = {
            "o": f"o{rng.randrange(REGIONS)}", "r": f"r{rng.randrange(REGIONS)}", "r2": f"r{rng.randrange(REGIONS)}",
            "d": f"d{rng.randrange(REGIONS - 1)}", "s": f"s{rng.randrange(REGIONS)}", "s2": f"s{rng.randrange(REGIONS)}",
            "m": f"m{rng.randrange(REGIONS)}",
        }
        lines.append(rng.choice(TEMPLATES).format(**names))
    return world() + "\n".join(lines) + "\n"


def best_of(repeat: int, fn) -> tuple[float, float, object]:
    """Best wall-clock and best CPU time of ``repeat`` runs (CPU time is steadier on a shared machine)."""
    wall, cpu, result = float("inf"), float("inf"), None
    for _ in range(repeat):
        started, started_cpu = time.perf_counter(), time.process_time()
        result = fn()
        wall = min(wall, time.perf_counter() - started)
        cpu = min(cpu, time.process_time() - started_cpu)
    return wall, cpu, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3, help="report the best of this many runs")
    parser.add_argument("--sizes", default="100,1000,10000")
    args = parser.parse_args()
    parse_text("visit r0\n")  # build the parser once, outside the timings

    table = Table(title=f"spec compiler (seed {args.seed}, best of {args.repeat})")
    columns = ("rules", "lines", "parse (s)", "parse + compile (s)", "cpu: parse + compile (s)", "rules/s", "clauses")
    for column in columns:
        table.add_column(column, justify="right")
    for size in (int(s) for s in args.sizes.split(",")):
        text = generated_spec(size, args.seed)
        parse_time, _, _ = best_of(args.repeat, lambda: parse_text(text, "generated.spec"))
        total_time, total_cpu, spec = best_of(args.repeat, lambda: compile_text(text, "generated.spec"))
        clauses = sum(len(spec.part(p)) for p in PARTS)
        table.add_row(
            f"{size:,}", f"{text.count(chr(10)):,}", f"{parse_time:.3f}", f"{total_time:.3f}", f"{total_cpu:.3f}",
            f"{size / total_time:,.0f}", f"{clauses:,}",
        )
    Console().print(table)


if __name__ == "__main__":
    main()
