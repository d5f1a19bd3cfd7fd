"""The language server the way real editors drive it (issue 21, item 17): eglot sends a hover
right after every edit, editors quit with or without waiting, and URIs name what they name.

Every test runs ``python -m semplan lsp`` as a subprocess over stdio (the Client of
test_lsp_server) and keeps its stderr in a file, so a traceback fails the test.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from test_lsp_server import HOUSE, TIMEOUT, Client, position

#: a spec with one unknown name, in three spellings the edits go through
SPEC = f"""map "{HOUSE}"
actions grab beer
never in {{avoided}}
visit {{visited}}
"""


@pytest.fixture()
def workspace(tmp_path: Path) -> Path:
    folder = tmp_path / "ws"
    folder.mkdir()
    return folder


def started(workspace: Path, stderr: Path) -> Client:
    with stderr.open("wb") as sink:
        client = Client(workspace, stderr=sink)
    client.request("initialize", {"processId": None, "rootUri": workspace.as_uri(), "capabilities": {}})
    client.notify("initialized", {})
    return client


def stopped(client: Client) -> int:
    """The exit code, once the server has ended by itself (it is killed if it has not)."""
    try:
        return client.process.wait(timeout=TIMEOUT)
    finally:
        killed(client.process)


def killed(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.kill()
        process.wait(timeout=TIMEOUT)


def published(client: Client, uri: str, version: int) -> list[dict]:
    """The diagnostics published for ``version`` of ``uri``; a publish for any other version after
    an earlier one, or for an older version after this one, would show a stale buffer."""
    seen: list[int] = []
    message = client.wait_for(
        lambda m: m.get("method") == "textDocument/publishDiagnostics" and m["params"]["uri"] == uri
        and (seen.append(m["params"]["version"]) or m["params"]["version"] == version)
    )
    assert seen == sorted(seen), f"diagnostics published out of order: versions {seen}"
    return message["params"]["diagnostics"]


def summary(diagnostics: list[dict]) -> list[tuple]:
    return sorted((d["range"]["start"]["line"], d["range"]["start"]["character"], d["message"]) for d in diagnostics)


@pytest.mark.parametrize("request_method", ["textDocument/hover", "textDocument/completion", "textDocument/definition"])
def test_a_request_right_after_each_edit_does_not_swallow_the_diagnostics(
    workspace: Path, tmp_path: Path, request_method: str
) -> None:
    stderr = tmp_path / "stderr"
    client = started(workspace, stderr)
    path = workspace / "edited.spec"
    uri = path.as_uri()
    texts = [
        SPEC.format(avoided="bathroom", visited="kitchen"),
        SPEC.format(avoided="bathrom", visited="kitchen"),  # a typo ...
        SPEC.format(avoided="bathroom", visited="kitchen"),  # ... fixed
        SPEC.format(avoided="bathroom", visited="kichen"),  # another typo, the final text
    ]
    try:
        client.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "semplan", "version": 1, "text": texts[0]}})
        assert published(client, uri, 1) == []
        # as eglot does: each change is followed at once (well within the 0.2 s pause) by a request
        for version, text in enumerate(texts[1:], start=2):
            client.notify("textDocument/didChange", {"textDocument": {"uri": uri, "version": version}, "contentChanges": [{"text": text}]})
            params = {"textDocument": {"uri": uri}, "position": position(3, 7)}
            client.request(request_method, params)
        final = published(client, uri, len(texts))
        # the same text opened fresh is the reference the edited buffer must match
        reference = workspace / "reference.spec"
        client.notify("textDocument/didOpen", {"textDocument": {"uri": reference.as_uri(), "languageId": "semplan", "version": 1, "text": texts[-1]}})
        assert summary(final) == summary(published(client, reference.as_uri(), 1))
        [typo] = final
        assert "kichen" in typo["message"] and typo["range"]["start"] == position(3, len("visit "))
        client.close()  # shutdown and exit, and the exit code checked
    finally:
        killed(client.process)
    assert stderr.read_text() == ""


def test_shutdown_then_exit_ends_with_code_0_and_nothing_on_stderr(workspace: Path, tmp_path: Path) -> None:
    stderr = tmp_path / "stderr"
    client = started(workspace, stderr)
    path = workspace / "a.spec"
    client.notify("textDocument/didOpen", {"textDocument": {"uri": path.as_uri(), "languageId": "semplan", "version": 1, "text": "regions a, b\nvisit b\n"}})
    client.request("shutdown", None)
    client.notify("exit", None)
    assert stopped(client) == 0
    assert stderr.read_text() == ""


def test_exit_without_shutdown_ends_with_code_1_as_the_protocol_says(workspace: Path, tmp_path: Path) -> None:
    stderr = tmp_path / "stderr"
    client = started(workspace, stderr)
    client.notify("exit", None)
    assert stopped(client) == 1
    assert stderr.read_text() == ""


def frame(message: dict) -> bytes:
    body = json.dumps({"jsonrpc": "2.0", **message}).encode("utf-8")
    return b"Content-Length: %d\r\n\r\n" % len(body) + body


@pytest.mark.parametrize("says_goodbye", [True, False], ids=["shutdown-and-exit", "no-goodbye"])
def test_a_client_that_quits_without_reading_the_answers_gets_no_tracebacks(
    workspace: Path, tmp_path: Path, says_goodbye: bool
) -> None:
    """Every answer (the initialize result, diagnostics, hovers) meets a closed pipe: the server drops
    them, and ends when its stdin does (or at the exit notification), cutting short the analysis of a
    big buffer still running then."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
    from compile import generated_spec

    uri, big = (workspace / "a.spec").as_uri(), (workspace / "big.spec").as_uri()
    messages = [
        {"id": 1, "method": "initialize", "params": {"processId": None, "rootUri": workspace.as_uri(), "capabilities": {}}},
        {"method": "initialized", "params": {}},
        {"method": "textDocument/didOpen", "params": {"textDocument": {"uri": uri, "languageId": "semplan", "version": 1, "text": "regions a, b\nvisit c\n"}}},
        {"method": "textDocument/didOpen", "params": {"textDocument": {"uri": big, "languageId": "semplan", "version": 1, "text": generated_spec(10000, 0)}}},
    ]
    messages += [
        {"id": 10 + n, "method": "textDocument/hover", "params": {"textDocument": {"uri": uri}, "position": position(1, 1)}}
        for n in range(20)
    ]
    if says_goodbye:
        messages += [{"id": 99, "method": "shutdown", "params": None}, {"method": "exit", "params": None}]
    stderr = tmp_path / "stderr"
    with stderr.open("wb") as sink:
        process = subprocess.Popen(
            [sys.executable, "-m", "semplan", "lsp"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=sink, cwd=workspace
        )
    try:
        process.stdout.close()  # before the server wrote anything: its first answer breaks the pipe
        process.stdin.write(b"".join(map(frame, messages)))
        process.stdin.close()
        assert process.wait(timeout=TIMEOUT) == 0
    finally:
        killed(process)
    assert stderr.read_text() == ""


def test_unopened_uris_naming_no_readable_file_are_error_answers(workspace: Path, tmp_path: Path) -> None:
    """A directory, a symlink loop, a NUL byte in the name: each a -32602 answer saying why, for every
    request that reads an unopened document, with no traceback in the answer or on stderr."""
    (workspace / "folder.spec").mkdir()
    (workspace / "loop.spec").symlink_to(workspace / "loop2.spec")
    (workspace / "loop2.spec").symlink_to(workspace / "loop.spec")
    unreadable = {
        (workspace / "folder.spec").as_uri(): "not a regular file",
        (workspace / "loop.spec").as_uri(): "symlink loop",
        workspace.as_uri() + "/a%00b.spec": "null byte",
    }
    stderr = tmp_path / "stderr"
    client = started(workspace, stderr)
    try:
        for uri, reason in unreadable.items():
            for method in ("textDocument/hover", "textDocument/formatting", "textDocument/definition", "textDocument/completion"):
                client.next_id += 1
                wanted = client.next_id
                params = {"textDocument": {"uri": uri}, "position": position(0, 0), "options": {"tabSize": 4, "insertSpaces": True}}
                client.send({"id": wanted, "method": method, "params": params})
                answer = client.wait_for(lambda m: m.get("id") == wanted and "method" not in m)
                assert answer["error"]["code"] == -32602, (method, uri, answer)
                assert reason in answer["error"]["message"].lower() and "data" not in answer["error"]
        client.close()  # shutdown and exit, and the exit code checked
    finally:
        killed(client.process)
    assert stderr.read_text() == ""
