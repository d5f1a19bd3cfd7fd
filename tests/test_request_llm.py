"""The optional model backend of `semplan task --llm` (semplan/request/llm.py), against fake servers on 127.0.0.1.

Whatever the model says is parsed and compiled like any spec: a reply that
does not parse, names what the map lacks or names a file is an error that
says what was wrong, and a server that does not answer, or answers too much,
is an error too, never a hang.
"""

from __future__ import annotations

import json
import subprocess
import sys
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import pytest

from semplan.errors import SemplanError
from semplan.request import llm
from semplan.world.loader import load_floorplan

REPO = Path(__file__).resolve().parents[1]
HEAD = ['map "maps/house.yaml"', 'include "specs/house-rules.spec"']
SPEC_FILE = REPO / "task.spec"  # where the task would be written: the head's paths are relative to it


class FakeModel:
    """A chat endpoint on 127.0.0.1 that answers each POST with ``reply(path, body)``: (status, bytes)."""

    def __init__(self, reply):
        self.reply, self.bodies, self.release = reply, [], threading.Event()
        model = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                model.bodies.append((self.path, body))
                status, data = model.reply(self.path, body)
                if status is None:  # a server that never answers (until the test is over)
                    model.release.wait(30)
                    return
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                if status in (301, 302, 307, 308):
                    self.send_header("Location", data.decode())
                    data = b""
                if callable(data):  # a server that sends its answer a byte now and then
                    self.send_header("Content-Length", "1000")
                    self.end_headers()
                    while not model.release.wait(0.05):
                        self.wfile.write(b" ")
                        self.wfile.flush()
                    return
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            def log_message(self, *args):
                pass

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)

    def url(self, path: str) -> str:
        return f"http://127.0.0.1:{self.server.server_address[1]}{path}"

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.release.set()
        self.server.shutdown()
        self.server.server_close()


def openai_reply(content: str):
    return lambda path, body: (200, json.dumps({"choices": [{"message": {"role": "assistant", "content": content}}]}).encode())


def ollama_reply(content: str):
    return lambda path, body: (200, json.dumps({"message": {"role": "assistant", "content": content}, "done": True}).encode())


@pytest.fixture(scope="module")
def house():
    return load_floorplan(str(REPO / "maps" / "house.yaml"))


def propose(url: str, house, model: str | None = None, timeout: float = 30.0) -> str:
    rules, _ = llm.propose_rules(url, "wander over to the kitchen", house, HEAD, SPEC_FILE, "bedroom", model=model,
                                 timeout=timeout)
    return rules


def test_an_openai_compatible_server_proposes_rules_that_are_parsed_and_checked(house):
    with FakeModel(openai_reply("Here you are:\n```spec\nvisit kitchen\n```\nEnjoy.")) as server:
        rules = propose(server.url("/v1/chat/completions"), house)
    assert rules == "visit kitchen\n"
    path, body = server.bodies[0]
    assert path == "/v1/chat/completions" and body["temperature"] == 0 and body["seed"] == 0 and "model" not in body
    asked = body["messages"][-1]["content"]
    assert "Request: wander over to the kitchen" in asked and "Regions: bedroom, kitchen, fridge" in asked
    assert "open_bedroom_door" in asked  # what the house's rules declare already
    assert "fridge_door (in fridge)" in asked and "beer (in fridge_door)" in asked


def test_an_ollama_server_is_told_by_its_path_and_needs_a_model(house):
    with FakeModel(ollama_reply("visit kitchen\nalways avoid bathroom")) as server:
        assert propose(server.url("/api/chat"), house, model="tiny") == "visit kitchen\nalways avoid bathroom\n"
        with pytest.raises(SemplanError, match="Ollama needs the model's name"):
            propose(server.url("/api/chat"), house)
    path, body = server.bodies[0]
    assert path == "/api/chat" and body["model"] == "tiny" and body["stream"] is False
    assert body["options"] == {"temperature": 0, "seed": 0}


def test_a_reply_that_does_not_parse_is_an_error_naming_its_line(house):
    with FakeModel(openai_reply("visit kitchen\nplease go and fetch me a beer")) as server:
        with pytest.raises(SemplanError) as caught:
            propose(server.url("/v1/chat/completions"), house)
    text = caught.value.render()
    assert "the model's rules do not parse" in text and "<model reply>:2:" in text
    assert "please go and fetch me a beer" in text and "^" in text


def test_a_reply_naming_what_the_map_lacks_is_an_error_at_its_line_of_the_reply(house):
    with FakeModel(openai_reply("always avoid bathroom\nvisit garage")) as server:
        with pytest.raises(SemplanError) as caught:
            propose(server.url("/v1/chat/completions"), house)
    text = caught.value.render()
    assert "the model's rules do not check" in text and "garage" in text and "<model reply>:2:" in text


@pytest.mark.parametrize("line", ['include "/etc/passwd.spec"', 'map "../maps/flat.yaml"'])
def test_a_reply_that_names_a_file_is_refused_before_anything_is_read(house, line):
    with FakeModel(openai_reply(f"visit kitchen\n{line}")) as server:
        with pytest.raises(SemplanError, match="may not name a file") as caught:
            propose(server.url("/v1/chat/completions"), house)
    assert "<model reply>:2:1" in caught.value.render()


def test_a_server_that_does_not_answer_is_an_error_after_the_timeout(house):
    with FakeModel(lambda path, body: (None, b"")) as server:
        with pytest.raises(SemplanError, match=r"no answer within 0\.5 s"):
            propose(server.url("/v1/chat/completions"), house, timeout=0.5)


def test_a_server_that_sends_its_answer_a_byte_now_and_then_is_an_error_at_the_timeout(house):
    with FakeModel(lambda path, body: (200, lambda: None)) as server:
        with pytest.raises(SemplanError, match=r"no answer within 0\.5 s"):
            propose(server.url("/v1/chat/completions"), house, timeout=0.5)


def test_a_redirect_is_not_followed(house):
    with FakeModel(lambda path, body: (302, b"http://127.0.0.1:9/v1/chat/completions")) as server:
        with pytest.raises(SemplanError, match="answered HTTP 302"):
            propose(server.url("/v1/chat/completions"), house)
    assert len(server.bodies) == 1


@pytest.mark.parametrize("reply, message", [
    (lambda path, body: (500, b"model not loaded"), "answered HTTP 500: model not loaded"),
    (lambda path, body: (200, b"<html>hello</html>"), "is not a chat completion reply"),
    (lambda path, body: (200, json.dumps({"choices": []}).encode()), "is not a chat completion reply"),
    (openai_reply("   "), "the model's answer is empty"),
])
def test_a_broken_answer_is_an_error_saying_what_came(house, reply, message):
    with FakeModel(reply) as server:
        with pytest.raises(SemplanError, match=message):
            propose(server.url("/v1/chat/completions"), house)


def test_an_answer_over_the_size_cap_is_refused():
    with FakeModel(openai_reply("visit kitchen\n" * 1000)) as server:
        with pytest.raises(SemplanError, match="larger than 1,000 bytes"):
            llm.ask(server.url("/v1/chat/completions"), [{"role": "user", "content": "x"}], None, max_bytes=1000)


def test_nothing_listening_is_an_error_not_a_hang(house):
    with FakeModel(openai_reply("")) as server:
        url = server.url("/v1/chat/completions")
    with pytest.raises(SemplanError, match="cannot reach the model"):
        propose(url, house, timeout=5)


@pytest.mark.parametrize("url, message", [
    ("http://127.0.0.1:1/v1/models", "the path says neither API"),
    ("ftp://127.0.0.1/api/chat", "http:// or https://"),
    ("kitchen", "http:// or https://"),
])
def test_an_endpoint_must_say_its_api_in_its_path(url, message):
    with pytest.raises(SemplanError, match=message):
        llm.endpoint_kind(url)


def test_a_check_error_names_the_reply_line_also_for_a_spec_named_relative_to_the_working_folder(monkeypatch):
    monkeypatch.chdir(REPO)
    with pytest.raises(SemplanError) as caught:
        llm.check_proposal("sensor bedroom\nvisit kitchen\n", HEAD, Path("task.spec"))
    first, note = caught.value.diagnostics
    assert str(first.span) == "<model reply>:1:8" and first.message.startswith("the model's rules do not check: ")
    assert note.severity == "note" and not note.message.startswith("the model's")


def task(*args: str) -> tuple[int, dict]:
    done = subprocess.run([sys.executable, "-m", "semplan", "task", *args, "--map", "maps/house.yaml",
                           "--rules", "specs/house-rules.spec", "--json"], cwd=REPO, capture_output=True, text=True,
                          timeout=300)
    return done.returncode, json.loads(done.stdout)


def test_semplan_task_lets_the_model_propose_only_what_the_grammar_does_not_understand_and_checks_and_runs_it():
    with FakeModel(openai_reply("```\nvisit kitchen\n```")) as server:
        code, answer = task("wander over to the kitchen and wait there", "--simulate",
                            "--llm", server.url("/v1/chat/completions"))
        assert code == 0, answer
        assert answer["rules"] == ["visit kitchen"] and "proposed by the model" in answer["spec"]
        assert "proposed by the model at" in answer["explanation"]
        assert answer["check"] is not None and answer["simulation"]["trace"]["final_world"]["region"] == "kitchen"
        asked = len(server.bodies)
        # a thing the map and the knowledge base do not know stays a question: the model is not asked to guess it
        code, answer = task("bring me the thingamajig", "--simulate", "--llm", server.url("/v1/chat/completions"))
        assert code == 1 and answer["question"] is not None and answer["simulation"] is None
        assert len(server.bodies) == asked == 1


def test_semplan_task_reports_a_proposal_that_does_not_parse_and_runs_nothing():
    with FakeModel(openai_reply("walk to the kitchen")) as server:
        code, answer = task("wander over to the kitchen and wait there", "--simulate",
                            "--llm", server.url("/v1/chat/completions"))
    assert code == 2 and "simulation" not in answer
    (diagnostic,) = answer["diagnostics"]
    assert diagnostic["message"].startswith("the model's rules do not parse")
    assert diagnostic["span"]["file"] == "<model reply>" and diagnostic["span"]["line"] == 1


def test_semplan_task_refuses_an_unusable_llm_endpoint_before_it_does_anything():
    code, answer = task("go to the kitchen", "--llm", "http://127.0.0.1:9/v1/models")
    assert code == 2 and "the path says neither API" in answer["diagnostics"][0]["message"]
    code, answer = task("go to the kitchen", "--llm", "http://127.0.0.1:9/api/chat")
    assert code == 2 and "Ollama needs the model's name" in answer["diagnostics"][0]["message"]
