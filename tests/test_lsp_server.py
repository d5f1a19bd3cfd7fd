"""The language server driven over stdio the way an editor drives it.

``python -m semplan lsp`` runs as a subprocess; the tests frame JSON-RPC with
Content-Length headers themselves and wait for every answer with a timeout, so
a hung server fails a test instead of hanging CI.
"""

from __future__ import annotations

import json
import queue
import subprocess
import sys
import threading
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HOUSE = ROOT / "maps" / "house.yaml"
#: seconds to wait for any one answer (the first compile imports the solver)
TIMEOUT = 60

MAIN = f"""# fetch a beer
map "{HOUSE}"
include "people.spec"
actions grab beer

if person_in_kitchen then do grab beer
never in bathrom
visit kitchen
"""
PEOPLE = "sensor person_in_kitchen\n"
#: never in hall keeps the robot from the bedroom; every one of the three rules is needed for
#: the conflict (without the start rule the robot would start in the bedroom), so the core is unique
UNREALIZABLE = """regions kitchen, hall, bedroom
kitchen connects to hall
hall connects to bedroom
the robot starts in kitchen

never in hall
visit bedroom
"""


class Client:
    """A minimal LSP client: one reader thread, messages in a queue, bounded waits."""

    def __init__(self, cwd: Path, stderr=subprocess.DEVNULL):
        self.process = subprocess.Popen(
            [sys.executable, "-m", "semplan", "lsp"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=stderr, cwd=cwd,
        )
        self.messages: queue.Queue = queue.Queue()
        self.next_id = 0
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        stream = self.process.stdout
        while True:
            headers = {}
            while True:
                line = stream.readline()
                if not line:
                    return
                line = line.decode("ascii").strip()
                if not line:
                    break
                key, _, value = line.partition(":")
                headers[key.strip().lower()] = value.strip()
            body = stream.read(int(headers["content-length"]))
            self.messages.put(json.loads(body))

    def send(self, message: dict) -> None:
        body = json.dumps({"jsonrpc": "2.0", **message}).encode("utf-8")
        self.process.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.process.stdin.flush()

    def notify(self, method: str, params: dict) -> None:
        self.send({"method": method, "params": params})

    def wait_for(self, accept) -> dict:
        """The next message ``accept`` takes; requests from the server get an empty answer meanwhile."""
        while True:
            try:
                message = self.messages.get(timeout=TIMEOUT)
            except queue.Empty:
                pytest.fail(f"no expected message from the language server within {TIMEOUT} s")
            if accept(message):
                return message
            if "method" in message and "id" in message:
                self.send({"id": message["id"], "result": None})

    def request(self, method: str, params: dict) -> object:
        self.next_id += 1
        wanted = self.next_id
        self.send({"id": wanted, "method": method, "params": params})
        answer = self.wait_for(lambda m: m.get("id") == wanted and "method" not in m)
        assert "error" not in answer, answer
        return answer["result"]

    def diagnostics(self, uri: str) -> list[dict]:
        message = self.wait_for(
            lambda m: m.get("method") == "textDocument/publishDiagnostics" and m["params"]["uri"] == uri
        )
        return message["params"]["diagnostics"]

    def close(self) -> None:
        try:
            self.request("shutdown", None)
            self.notify("exit", None)
            assert self.process.wait(timeout=TIMEOUT) == 0, "shutdown and exit must end the server with code 0"
        finally:
            if self.process.poll() is None:
                self.process.kill()
                self.process.wait(timeout=TIMEOUT)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("lsp")
    (folder / "main.spec").write_text(MAIN, encoding="utf-8")
    (folder / "people.spec").write_text(PEOPLE, encoding="utf-8")
    (folder / "core.spec").write_text(UNREALIZABLE, encoding="utf-8")
    return folder


@pytest.fixture(scope="module")
def client(workspace: Path):
    c = Client(workspace)
    result = c.request("initialize", {"processId": None, "rootUri": workspace.as_uri(), "capabilities": {}})
    capabilities = result["capabilities"]
    assert capabilities["hoverProvider"] and capabilities["definitionProvider"]
    assert "completionProvider" in capabilities
    c.notify("initialized", {})
    yield c
    c.close()


def open_document(client: Client, path: Path, text: str | None = None) -> list[dict]:
    text = path.read_text(encoding="utf-8") if text is None else text
    client.notify(
        "textDocument/didOpen",
        {"textDocument": {"uri": path.as_uri(), "languageId": "semplan", "version": 1, "text": text}},
    )
    return client.diagnostics(path.as_uri())


def position(line: int, character: int) -> dict:
    return {"line": line, "character": character}


def test_unknown_name_is_marked_on_open_and_cleared_on_change(client: Client, workspace: Path) -> None:
    path = workspace / "main.spec"
    found = open_document(client, path)
    assert len(found) == 1
    diagnostic = found[0]
    assert "bathrom" in diagnostic["message"] and diagnostic["severity"] == 1
    column = MAIN.splitlines()[6].index("bathrom")
    assert diagnostic["range"] == {"start": position(6, column), "end": position(6, column + len("bathrom"))}

    fixed = MAIN.replace("bathrom", "bathroom")
    client.notify(
        "textDocument/didChange",
        {"textDocument": {"uri": path.as_uri(), "version": 2}, "contentChanges": [{"text": fixed}]},
    )
    assert client.diagnostics(path.as_uri()) == []


def test_syntax_error_range(client: Client, workspace: Path) -> None:
    path = workspace / "broken.spec"
    found = open_document(client, path, "regions a, b\nalways in a\nif in a then\n")
    assert len(found) == 1 and "syntax error" in found[0]["message"]
    assert found[0]["range"]["start"]["line"] == 2


def test_completion_offers_map_regions_included_sensors_and_keywords(client: Client, workspace: Path) -> None:
    path = workspace / "main.spec"
    result = client.request(
        "textDocument/completion", {"textDocument": {"uri": path.as_uri()}, "position": position(7, len("visit "))}
    )
    labels = {item["label"]: item for item in result["items"]}
    for region in ("kitchen", "bedroom", "living_room", "bathroom", "hallway", "fridge"):
        assert region in labels
    assert labels["kitchen"]["detail"].startswith("region")
    assert "person_in_kitchen" in labels and labels["person_in_kitchen"]["detail"] == "sensor"
    assert {"fridge_door", "beer", "grab", "always", "visit"} <= set(labels)


def test_completion_is_silent_in_comments(client: Client, workspace: Path) -> None:
    path = workspace / "main.spec"
    result = client.request(
        "textDocument/completion", {"textDocument": {"uri": path.as_uri()}, "position": position(0, 5)}
    )
    assert result["items"] == []


def test_hover_shows_the_rule_as_ltl(client: Client, workspace: Path) -> None:
    path = workspace / "main.spec"
    result = client.request("textDocument/hover", {"textDocument": {"uri": path.as_uri()}, "position": position(6, 2)})
    text = result["contents"]["value"]
    assert "guarantee, always" in text and "G (!X(location = bathroom))" in text


def test_definition_reaches_includes_and_the_map(client: Client, workspace: Path) -> None:
    path = workspace / "main.spec"
    sensor = client.request(
        "textDocument/definition", {"textDocument": {"uri": path.as_uri()}, "position": position(5, 5)}
    )
    assert sensor["uri"] == (workspace / "people.spec").as_uri()
    assert sensor["range"]["start"] == position(0, len("sensor "))

    region = client.request(
        "textDocument/definition", {"textDocument": {"uri": path.as_uri()}, "position": position(7, 8)}
    )
    kitchen_line = next(i for i, line in enumerate(HOUSE.read_text().splitlines()) if line.startswith("  kitchen:"))
    assert region["uri"] == HOUSE.as_uri() and region["range"]["start"]["line"] == kitchen_line

    include = client.request(
        "textDocument/definition", {"textDocument": {"uri": path.as_uri()}, "position": position(2, 12)}
    )
    assert include["uri"] == (workspace / "people.spec").as_uri()


def test_save_of_unrealizable_spec_marks_the_core(client: Client, workspace: Path) -> None:
    path = workspace / "core.spec"
    assert open_document(client, path) == []
    client.notify("textDocument/didSave", {"textDocument": {"uri": path.as_uri()}})
    assert client.diagnostics(path.as_uri()) == []  # the compile pass, published first
    marked = client.diagnostics(path.as_uri())
    assert [d["range"]["start"]["line"] for d in marked] == [3, 5, 6]
    assert all("unrealizable" in d["message"] and d["severity"] == 1 for d in marked)


def test_save_of_realizable_spec_adds_nothing(client: Client, workspace: Path) -> None:
    path = workspace / "core.spec"
    realizable = UNREALIZABLE.replace("never in hall\n", "")
    client.notify(
        "textDocument/didChange",
        {"textDocument": {"uri": path.as_uri(), "version": 3}, "contentChanges": [{"text": realizable}]},
    )
    assert client.diagnostics(path.as_uri()) == []
    client.notify("textDocument/didSave", {"textDocument": {"uri": path.as_uri()}})
    assert client.diagnostics(path.as_uri()) == []
    assert client.diagnostics(path.as_uri()) == []


def test_formatting_returns_the_canonical_text(client: Client, workspace: Path) -> None:
    path = workspace / "messy.spec"
    open_document(client, path, "REGIONS a ,b\n\n\n\nALWAYS   in a   # stay\n")
    edits = client.request(
        "textDocument/formatting",
        {"textDocument": {"uri": path.as_uri()}, "options": {"tabSize": 4, "insertSpaces": True}},
    )
    assert [e["newText"] for e in edits] == ["regions a, b\n\nalways in a  # stay\n"]


def test_saving_an_included_file_refreshes_the_buffers_that_include_it(client: Client, workspace: Path) -> None:
    library, user = workspace / "library.spec", workspace / "user.spec"
    library.write_text("sensor alarm\n", encoding="utf-8")
    user.write_text('include "library.spec"\nregions a, b\na connects to b\nif alarm then next in b\n', encoding="utf-8")
    assert open_document(client, user) == []
    assert open_document(client, library) == []
    library.write_text("sensor siren\n", encoding="utf-8")
    client.notify("textDocument/didSave", {"textDocument": {"uri": library.as_uri()}})
    [found] = client.diagnostics(user.as_uri())
    assert "alarm" in found["message"] and found["range"]["start"]["line"] == 3


def test_hover_on_an_include_line_names_the_file(client: Client, workspace: Path) -> None:
    path = workspace / "main.spec"
    result = client.request("textDocument/hover", {"textDocument": {"uri": path.as_uri()}, "position": position(2, 3)})
    assert str((workspace / "people.spec").resolve()) in result["contents"]["value"]


def test_core_rule_in_an_included_file_shows_on_the_include_line(client: Client, workspace: Path) -> None:
    rules, main = workspace / "core_rules.spec", workspace / "core_main.spec"
    rules.write_text("never in hall\n", encoding="utf-8")
    main.write_text(
        'include "core_rules.spec"\n' + UNREALIZABLE.replace("never in hall\n", "").replace("\n\n", "\n"),
        encoding="utf-8",
    )
    assert open_document(client, main) == []
    client.notify("textDocument/didSave", {"textDocument": {"uri": main.as_uri()}})
    assert client.diagnostics(main.as_uri()) == []
    marked = sorted(client.diagnostics(main.as_uri()), key=lambda d: d["range"]["start"]["line"])
    assert [d["range"]["start"]["line"] for d in marked] == [0, 4, 5]
    assert marked[0]["message"].startswith(f"{rules}:1:1: unrealizable")


def test_requests_right_after_an_edit_see_the_edited_text(client: Client, workspace: Path) -> None:
    path = workspace / "edited.spec"
    assert open_document(client, path, "regions a, b\na connects to b\nnever in a\n") == []
    for version, region in enumerate(["b", "a", "b"], start=2):
        client.notify(
            "textDocument/didChange",
            {"textDocument": {"uri": path.as_uri(), "version": version},
             "contentChanges": [{"text": f"regions a, b\na connects to b\nnever in {region}\nsensor s{version}\n"}]},
        )
    hover = client.request("textDocument/hover", {"textDocument": {"uri": path.as_uri()}, "position": position(2, 1)})
    assert "G (!X(location = b))" in hover["contents"]["value"]
    labels = {item["label"] for item in client.request(
        "textDocument/completion", {"textDocument": {"uri": path.as_uri()}, "position": position(2, 9)}
    )["items"]}
    assert "s4" in labels and "s3" not in labels
