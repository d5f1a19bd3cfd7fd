"""Editor-side costs on generated specs: ``semplan fmt`` and what the language server does per keystroke.

    python bench/editor.py [--seed N] [--sizes 100,1000,10000]

The specs come from bench/compile.py's generator (same seed, same spec), with a
comment after every tenth rule. "change" is the language server's work on each
edit (names of the buffer and its includes, then a full compile); "broken
change" is the same with a syntax error in the middle, where names come from a
line-by-line parse. Times are wall-clock seconds.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compile import generated_spec  # noqa: E402  (the sibling bench script's generator)

from semplan.lsp import analysis  # noqa: E402
from semplan.spec.format import format_text  # noqa: E402


def seconds(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def with_comments(text: str) -> str:
    lines = text.splitlines()
    return "\n".join(f"{line}  # rule {i}" if i % 10 == 0 and line else line for i, line in enumerate(lines)) + "\n"


def change_cost(text: str) -> float:
    def run():
        table = analysis.symbol_table(text, "bench.spec", analysis.FloorplanCache())
        analysis.compile_buffer(text, "bench.spec", table)

    return seconds(run)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--sizes", default="100,1000,10000")
    args = parser.parse_args()
    format_text("always true\n")  # build the parsers outside the timings
    table = Table(title=f"editor costs (seed {args.seed})")
    for column in ("rules", "fmt s", "fmt again s", "change s", "broken change s"):
        table.add_column(column, justify="right")
    for size in (int(s) for s in args.sizes.split(",")):
        text = with_comments(generated_spec(size, args.seed))
        lines = text.splitlines()
        broken = "\n".join(lines[: len(lines) // 2] + ["if then ("] + lines[len(lines) // 2:]) + "\n"
        formatted = format_text(text)
        table.add_row(
            str(size),
            f"{seconds(lambda: format_text(text)):.3f}",
            f"{seconds(lambda: format_text(formatted)):.3f}",
            f"{change_cost(text):.3f}",
            f"{change_cost(broken):.3f}",
        )
    Console().print(table)


if __name__ == "__main__":
    main()
