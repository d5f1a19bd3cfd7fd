"""Editor-side costs on generated specs: ``semplan fmt`` and what the language server does per keystroke.

    python bench/editor.py [--seed N] [--sizes 100,1000,10000] [--no-server]

The specs come from bench/compile.py's generator (same seed, same spec), with a
comment after every tenth rule. "change" is the language server's work on each
edit (names of the buffer and its includes, then a full compile); "broken
change" is the same with a syntax error in the middle, where names come from a
line-by-line parse; "all broken" has a syntax error on every line (each line
gets a stray ")"), the worst case of error recovery.

The second table drives ``python -m semplan lsp`` over stdio as an editor does:
it opens the all-broken buffer, asks for a hover and a completion at once, and
times the answers and the diagnostics. Requests run while the analysis does, so
their answers must not wait for it. Times are wall-clock seconds.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import threading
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


def all_broken(text: str) -> str:
    return "".join(f"{line} )\n" if line.strip() else "\n" for line in text.splitlines())


class StdioClient:
    """Just enough of an LSP client: framed messages out, a reader thread that timestamps what comes back."""

    def __init__(self) -> None:
        self.process = subprocess.Popen([sys.executable, "-m", "semplan", "lsp"], stdin=subprocess.PIPE,
                                        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        self.arrived: list[tuple[float, dict]] = []
        self.changed = threading.Condition()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        stream = self.process.stdout
        while True:
            length = None
            while True:
                line = stream.readline()
                if not line:
                    return
                if not line.strip():
                    break
                if line.lower().startswith(b"content-length:"):
                    length = int(line.split(b":")[1])
            message = json.loads(stream.read(length))
            with self.changed:
                self.arrived.append((time.perf_counter(), message))
                self.changed.notify_all()

    def send(self, message: dict) -> None:
        body = json.dumps({"jsonrpc": "2.0", **message}).encode()
        self.process.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.process.stdin.flush()

    def wait(self, accept, timeout: float = 600.0) -> float:
        """When the first message ``accept`` takes arrived."""
        with self.changed:
            found = self.changed.wait_for(lambda: next((t for t, m in self.arrived if accept(m)), None), timeout)
        if found is None:
            raise TimeoutError("the language server did not answer")
        return found

    def close(self) -> None:
        self.process.stdin.close()
        self.process.wait(timeout=60)


def short_broken_lines(count: int) -> str:
    """``count`` lines of about 11 bytes, each a syntax error: the shape of the buffer in issue 9."""
    return "".join("if then (\n" if i % 2 else f"visit r{i % 1000} )\n" for i in range(count))


def server_costs(text: str) -> tuple[float, float, float]:
    """Seconds from opening ``text`` to the hover answer, the completion answer and the diagnostics,
    in a server warmed up by one small document (as an editor's server is after its first file)."""
    client = StdioClient()
    try:
        client.send({"id": 1, "method": "initialize", "params": {"processId": None, "rootUri": None, "capabilities": {}}})
        client.wait(lambda m: m.get("id") == 1)
        client.send({"method": "initialized", "params": {}})
        client.send({"method": "textDocument/didOpen", "params": {"textDocument": {
            "uri": "file:///bench/warm.spec", "languageId": "semplan", "version": 1, "text": "regions a, b\nvisit b\n"}}})
        client.wait(lambda m: m.get("method") == "textDocument/publishDiagnostics")
        uri = "file:///bench/broken.spec"
        where = {"textDocument": {"uri": uri}, "position": {"line": 1, "character": 3}}
        start = time.perf_counter()
        client.send({"method": "textDocument/didOpen",
                     "params": {"textDocument": {"uri": uri, "languageId": "semplan", "version": 1, "text": text}}})
        client.send({"id": 2, "method": "textDocument/hover", "params": where})
        client.send({"id": 3, "method": "textDocument/completion", "params": where})
        hover = client.wait(lambda m: m.get("id") == 2)
        completion = client.wait(lambda m: m.get("id") == 3)
        diagnostics = client.wait(lambda m: m.get("method") == "textDocument/publishDiagnostics"
                                  and m["params"]["uri"] == uri)
        return hover - start, completion - start, diagnostics - start
    finally:
        client.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--sizes", default="100,1000,10000")
    parser.add_argument("--no-server", action="store_true", help="skip the table that drives the server over stdio")
    args = parser.parse_args()
    format_text("always true\n")  # build the parsers outside the timings
    table = Table(title=f"editor costs (seed {args.seed})")
    for column in ("rules", "fmt s", "fmt again s", "change s", "broken change s", "all broken s"):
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
            f"{change_cost(all_broken(text)):.3f}",
        )
    Console().print(table)
    if args.no_server:
        return
    served = Table(title="language server over stdio, a syntax error on every line (seconds after didOpen)")
    for column in ("buffer", "lines", "KB", "hover", "completion", "diagnostics"):
        served.add_column(column, justify="right")
    for size in (int(s) for s in args.sizes.split(",")):
        for kind, text in (("short lines", short_broken_lines(size)),
                           ("generated rules", all_broken(with_comments(generated_spec(size, args.seed))))):
            hover, completion, diagnostics = server_costs(text)
            served.add_row(kind, str(text.count("\n")), f"{len(text.encode()) / 1e3:.0f}",
                           f"{hover:.3f}", f"{completion:.3f}", f"{diagnostics:.3f}")
    Console().print(served)


if __name__ == "__main__":
    main()
