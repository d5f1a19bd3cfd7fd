"""The language server under abuse (issue 9, items 9-12): URIs it must not read, messages too
large to hold, children that must die with it, and analyses that must not block requests."""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from test_lsp_server import Client

from semplan.lsp import analysis
from semplan.lsp.server import MAX_ANALYSED_BYTES, SemplanLanguageServer
from semplan.lsp.transport import OVERSIZED, CappedStdin

#: seconds a child may take to notice its parent is gone (the watchdog polls every 0.5 s)
DEATH_TIMEOUT = 20


@pytest.fixture()
def workspace(tmp_path: Path) -> Path:
    folder = tmp_path / "ws"
    folder.mkdir()
    (folder / "rules.spec").write_text("regions a, b\na  connects to b\nvisit b\n", encoding="utf-8")
    return folder


@pytest.fixture()
def client(workspace: Path):
    c = Client(workspace)
    c.request("initialize", {"processId": None, "rootUri": workspace.as_uri(), "capabilities": {}})
    c.notify("initialized", {})
    yield c
    c.close()


def raw_request(client: Client, method: str, params: dict) -> dict:
    """The whole answer, error included."""
    client.next_id += 1
    wanted = client.next_id
    client.send({"id": wanted, "method": method, "params": params})
    return client.wait_for(lambda m: m.get("id") == wanted and "method" not in m)


def format_uri(client: Client, uri: str) -> dict:
    return raw_request(client, "textDocument/formatting", {"textDocument": {"uri": uri}, "options": {"tabSize": 4, "insertSpaces": True}})


# ---- 9: unopened URIs --------------------------------------------------------


def test_an_unopened_device_outside_the_workspace_is_refused_without_reading(client: Client) -> None:
    answer = format_uri(client, "file:///dev/zero")
    assert answer["error"]["code"] == -32602 and "outside the workspace" in answer["error"]["message"]


def test_an_unopened_fifo_in_the_workspace_is_refused_without_hanging(client: Client, workspace: Path) -> None:
    fifo = workspace / "pipe.spec"
    os.mkfifo(fifo)
    answer = format_uri(client, fifo.as_uri())
    assert "not a regular file" in answer["error"]["message"]


def test_a_missing_file_is_a_clean_error(client: Client, workspace: Path) -> None:
    answer = format_uri(client, (workspace / "gone.spec").as_uri())
    assert answer["error"]["code"] == -32602 and "no such file" in answer["error"]["message"]


def test_an_unopened_regular_file_in_the_workspace_is_still_served(client: Client, workspace: Path) -> None:
    answer = format_uri(client, (workspace / "rules.spec").as_uri())
    assert "error" not in answer and answer["result"][0]["newText"].startswith("regions a, b\na connects to b")


# ---- 10: message size ----------------------------------------------------------


def test_a_huge_content_length_gets_a_json_rpc_error_and_the_server_lives(workspace: Path) -> None:
    client = Client(workspace)
    try:
        client.request("initialize", {"processId": None, "rootUri": workspace.as_uri(), "capabilities": {}})
        client.process.stdin.write(b"Content-Length: 1000000000000\r\n\r\n")
        client.process.stdin.flush()
        error = client.wait_for(lambda m: "error" in m and m.get("id") is None)
        assert error["error"]["code"] == -32600 and "1000000000000 bytes" in error["error"]["message"]
        assert client.process.poll() is None
        # it now skips the 1e12 bytes it was promised, so it can only be told to stop by closing stdin
        client.process.stdin.close()
        assert client.process.wait(timeout=60) == 0
    finally:
        if client.process.poll() is None:
            client.process.kill()
            client.process.wait()


def test_a_body_over_the_limit_is_skipped_and_the_next_message_is_read() -> None:
    small = b'{"jsonrpc": "2.0", "method": "initialized", "params": {}}'
    stream = io.BytesIO(b"Content-Length: 150\r\n\r\n" + b"x" * 150 + b"Content-Length: %d\r\n\r\n" % len(small) + small)
    closed = []
    reader = CappedStdin(stream, on_close=lambda: closed.append(True), limit=100)
    assert reader.readline() == b"Content-Length: 150\r\n" and reader.readline() == b"\r\n"
    stand_in = json.loads(reader.read(150))
    assert stand_in["method"] == OVERSIZED and stand_in["params"] == {"bytes": 150, "limit": 100}
    assert reader.readline() == b"Content-Length: %d\r\n" % len(small)
    reader.readline()
    assert reader.read(len(small)) == small and not closed
    assert reader.readline() == b"" and closed


# ---- 11: lifetimes -------------------------------------------------------------

_PARENT = """
import multiprocessing, os, sys, time
from semplan.lsp.background import die_with_parent

def child(parent):
    die_with_parent(parent)
    time.sleep(600)

if __name__ == "__main__":
    process = multiprocessing.get_context("spawn").Process(target=child, args=(os.getpid(),))
    process.start()
    print(process.pid, flush=True)
    time.sleep(600)
"""


def _gone(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split()[2]
    except (FileNotFoundError, ProcessLookupError):
        return True
    return state in ("Z", "X")  # a zombie has exited; nothing may be left to reap it in a container


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads process states from /proc")
@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_a_check_child_exits_when_its_parent_is_killed(tmp_path: Path, how) -> None:
    script = tmp_path / "parent.py"
    script.write_text(_PARENT)
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    try:
        child = int(parent.stdout.readline())
        assert not _gone(child)
        parent.send_signal(how)
        parent.wait(timeout=DEATH_TIMEOUT)
        deadline = time.monotonic() + DEATH_TIMEOUT
        while not _gone(child) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert _gone(child), "the child outlived its parent"
    finally:
        parent.kill()
        parent.wait()


def test_the_check_child_arms_the_guard_before_solving() -> None:
    import multiprocessing

    from semplan.lsp.background import _check
    from semplan.spec import compile_text

    context = multiprocessing.get_context("spawn")
    receiver, sender = context.Pipe(duplex=False)
    spec = compile_text("regions a, b\na connects to b\nvisit b\n")
    dead_parent = 2 ** 22 + 1  # above any pid this machine hands out, so never our parent
    process = context.Process(target=_check, args=(sender, spec, "x.spec", "default", dead_parent))
    process.start()
    sender.close()
    process.join(timeout=60)
    assert process.exitcode == 1
    with pytest.raises(EOFError):  # it stopped before it solved and sent anything
        receiver.recv()


def test_the_server_exits_when_stdin_closes(workspace: Path) -> None:
    c = Client(workspace)
    c.request("initialize", {"processId": None, "rootUri": workspace.as_uri(), "capabilities": {}})
    c.process.stdin.close()
    assert c.process.wait(timeout=60) == 0


# ---- 12: analysis off the event loop, linear recovery ---------------------------


def test_hover_on_a_big_buffer_is_answered_before_its_analysis_finishes(client: Client, workspace: Path) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
    from compile import generated_spec

    text = generated_spec(10000, 0)
    uri = (workspace / "big.spec").as_uri()
    client.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "semplan", "version": 1, "text": text}})
    client.next_id += 1
    hover_id = client.next_id
    client.send({"id": hover_id, "method": "textDocument/hover", "params": {"textDocument": {"uri": uri}, "position": {"line": 3, "character": 2}}})
    first = client.wait_for(lambda m: m.get("id") == hover_id or m.get("method") == "textDocument/publishDiagnostics")
    assert first.get("id") == hover_id, "the hover waited for the analysis of the whole buffer"


def test_error_recovery_parses_each_line_a_bounded_number_of_times(monkeypatch) -> None:
    parsed: list[int] = []
    real = analysis.parse_text

    def counting(text, filename, first_line=1):
        parsed.append(len(text))
        return real(text, filename, first_line)

    monkeypatch.setattr(analysis, "parse_text", counting)
    lines = [f"visit r{i} )" if i % 2 else f"sensor s{i}" for i in range(4000)]
    text = "\n".join(lines) + "\n"
    statements = analysis.statements_of(text, "b.spec")
    assert [s.span.line for s in statements] == list(range(1, 4001, 2))
    # before: every error re-parsed the rest of the buffer (~n^2 / 2 characters in all)
    assert sum(parsed) <= 40 * len(text)


def test_a_buffer_over_the_analysis_limit_gets_one_warning_instead_of_an_analysis() -> None:
    text = "sensor s\n" * (MAX_ANALYSED_BYTES // 9 + 1)
    state = SemplanLanguageServer().analyse(text, "huge.spec", 1)
    [warning] = state.diagnostics
    assert warning.severity == "warning" and "analyses buffers up to" in warning.message
