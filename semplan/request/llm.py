"""An optional language model proposes the rules of a request the request grammar does not cover (``semplan task --llm``).

The model is a suggestion box, never an authority: its reply is parsed by
semplan's own grammar and compiled against the map and the house's rules
like any spec, so a reply that does not parse, names what the map lacks or
reads a file (a ``map`` or ``include`` line) is an error naming what was
wrong, and the task command checks the result (realizability, vacuity) before
anything runs. Only the standard library speaks to the endpoint (an
OpenAI-compatible ``/v1/chat/completions`` or Ollama's ``/api/chat``, told
apart by the URL's path), with a timeout and a cap on the reply's size;
nothing listens, and nothing is sent unless ``--llm`` names the endpoint.
"""

from __future__ import annotations

import json
import re
import socket
import time
import urllib.error
import urllib.request
from dataclasses import replace
from pathlib import Path
from urllib.parse import urlsplit

from semplan.errors import Diagnostic, SemplanError, SourceSpan
from semplan.world.model import Floorplan

#: seconds the endpoint may take to answer
DEFAULT_TIMEOUT = 120.0
#: bytes of reply read at most: a chat answer with a few rules is a few kilobytes
MAX_REPLY_BYTES = 1 << 20
#: how a reply's rules are named in errors
REPLY_FILE = "<model reply>"

_FENCE = re.compile(r"```[a-zA-Z0-9_-]*\n(.*?)```", re.DOTALL)

LANGUAGE_SUMMARY = """\
You write tasks for a household robot in semplan's structured English spec language. One rule per line; '#' starts a
comment. Declarations: 'sensor NAME, ...' (booleans the world reports), 'action VERB TARGET, ...' (verbs: open, close,
grab, drop, put OBJECT in PLACE, clean, find; targets are names of the map), 'memory NAME' (a boolean the robot keeps).
Rules: 'never ACTION unless CONDITION', 'if CONDITION then never ACTION', 'always avoid REGION',
'after the robot ACTION, CONDITION' (the effect of an action), 'assume CONDITION' / 'assume if C then next C2'
(what the world does), 'initially CONDITION', 'when CONDITION, go to REGION', 'when CONDITION, ACTION',
'infinitely often CONDITION' (a goal), 'visit REGION', 'patrol REGION, REGION'. Conditions: 'in REGION',
'next to THING', 'DOOR is open', 'SENSOR', 'not C', 'C and C', 'C or C', '(C)'. Use only the names listed below,
exactly as written, and no 'map' or 'include' line (they are given). Reply with the spec lines only."""

EXAMPLE = """\
Example, for "bring me a beer from the fridge" on a house whose rules declare 'open each door, open each container':
sensor has_beer
action grab beer
initially not has_beer
assume if has_beer then next has_beer
infinitely often, if the robot grabs beer while fridge_door is open, has_beer
never grab beer unless in fridge and fridge_door is open
when not has_beer, go to fridge
infinitely often (has_beer and in bedroom)"""


def endpoint_kind(url: str) -> str:
    """'openai' or 'ollama', from the URL's path; an error naming the two forms for anything else."""
    parts = urlsplit(url)
    if parts.scheme not in ("http", "https") or not parts.netloc:
        raise SemplanError(f"--llm {url}: give an http:// or https:// URL of a chat endpoint")
    path = parts.path.rstrip("/")
    if path.endswith("/chat/completions"):
        return "openai"
    if path.endswith("/api/chat"):
        return "ollama"
    raise SemplanError(Diagnostic(
        f"--llm {url}: the path says neither API",
        hint="an OpenAI-compatible server: http://HOST:PORT/v1/chat/completions; Ollama: http://HOST:11434/api/chat",
    ))


def prompt(request: str, floorplan: Floorplan, declared: dict[str, list[str]], me: str) -> list[dict]:
    """The chat messages: the language, the map's names, what the house's rules declare, and the request."""
    objects = [f"{o.name} (in {o.location})" for o in floorplan.objects]
    names = [
        f"Regions: {', '.join(r.name for r in floorplan.regions)}.",
        f"Doors: {', '.join(d.name for d in floorplan.doors) or 'none'}.",
        f"Containers: {', '.join(f'{c.name} (in {c.region})' for c in floorplan.containers) or 'none'}.",
        f"Objects: {', '.join(objects) or 'none'}.",
        f"The robot starts in {me}, where the person asking is.",
    ]
    names += [f"Already declared {kind}s (do not declare them again): {', '.join(items)}." for kind, items in declared.items()
              if items]
    return [
        {"role": "system", "content": f"{LANGUAGE_SUMMARY}\n\n{EXAMPLE}"},
        {"role": "user", "content": "\n".join([*names, "", f"Request: {request}"])},
    ]


def check_endpoint(url: str, model: str | None) -> str:
    """The endpoint's API ('openai' or 'ollama'), once it is known to be usable with ``model``."""
    kind = endpoint_kind(url)
    if kind == "ollama" and not model:
        raise SemplanError(f"--llm {url}: Ollama needs the model's name (--llm-model)")
    return kind


def ask(url: str, messages: list[dict], model: str | None, timeout: float = DEFAULT_TIMEOUT,
        max_bytes: int = MAX_REPLY_BYTES) -> str:
    """The text of the model's answer; a SemplanError saying what went wrong (no answer, too large, not JSON)."""
    kind = check_endpoint(url, model)
    body: dict = {"messages": messages, "stream": False}
    if model:
        body["model"] = model
    # the same request gets the same answer, as far as the server allows: no sampling, a fixed seed
    if kind == "ollama":
        body["options"] = {"temperature": 0, "seed": 0}
    else:
        body.update(temperature=0, seed=0)
    post = urllib.request.Request(url, data=json.dumps(body).encode(), method="POST",
                                  headers={"Content-Type": "application/json", "Accept": "application/json"})
    no_answer = SemplanError(f"--llm {url}: no answer within {timeout:g} s")
    deadline = time.monotonic() + timeout
    try:
        with _OPENER.open(post, timeout=timeout) as response:
            raw = _read_until(response, max_bytes + 1, deadline)
    except _Late:
        raise no_answer from None
    except urllib.error.HTTPError as exc:
        said = exc.read(500).decode("utf-8", "replace").strip()
        raise SemplanError(f"--llm {url}: the model answered HTTP {exc.code}{': ' + said if said else ''}") from None
    except (socket.timeout, TimeoutError):
        raise no_answer from None
    except (urllib.error.URLError, OSError) as exc:
        reason = getattr(exc, "reason", exc)
        if isinstance(reason, (socket.timeout, TimeoutError)):
            raise no_answer from None
        raise SemplanError(f"--llm {url}: cannot reach the model: {reason}") from None
    if len(raw) > max_bytes:
        raise SemplanError(f"--llm {url}: the answer is larger than {max_bytes:,} bytes; refused")
    try:
        data = json.loads(raw)
        content = data["message"]["content"] if kind == "ollama" else data["choices"][0]["message"]["content"]
    except (ValueError, KeyError, IndexError, TypeError):
        raise SemplanError(f"--llm {url}: the answer is not a {'Ollama' if kind == 'ollama' else 'chat completion'} "
                           f"reply: {raw[:200].decode('utf-8', 'replace')!r}") from None
    if not isinstance(content, str) or not content.strip():
        raise SemplanError(f"--llm {url}: the model's answer is empty")
    return content


class _NoRedirects(urllib.request.HTTPRedirectHandler):
    """A redirect is answered as the error it is: the request goes to the URL the user named, nowhere else."""

    def redirect_request(self, req, fp, code, msg, headers, newurl):
        return None


_OPENER = urllib.request.build_opener(_NoRedirects)


class _Late(Exception):
    """The answer was still coming in when the time was up."""


def _read_until(response, limit: int, deadline: float) -> bytes:
    """At most ``limit`` bytes of ``response``, read before ``deadline``: a server sending a byte now and then
    keeps each read within the socket's timeout, but not the whole answer."""
    chunks, size = [], 0
    while size < limit:
        if time.monotonic() > deadline:
            raise _Late
        chunk = response.read1(min(65536, limit - size))
        if not chunk:
            break
        chunks.append(chunk)
        size += len(chunk)
    return b"".join(chunks)


def rules_of(reply: str) -> str:
    """The spec lines of a reply: the first fenced block if there is one, else the whole text."""
    fenced = _FENCE.search(reply)
    return (fenced.group(1) if fenced else reply).strip() + "\n"


def check_proposal(rules: str, head: list[str], spec_file: Path) -> set[int]:
    """Parse the proposed rules on their own and compile them after ``head`` (map, house rules) as ``spec_file`` would be.

    Errors name the line of the reply (``<model reply>:LINE:COL``) and quote it. Returns the reply's lines that
    are rules (not declarations), for showing them as the request's rules.
    """
    from semplan.spec import compile_text, parse_text
    from semplan.spec.ast import IncludeDecl, MapDecl, Rule, StartRule

    try:
        parsed = parse_text(rules, REPLY_FILE)
    except SemplanError as exc:
        raise _in_reply(exc, rules, 0, "the model's rules do not parse") from None
    for statement in parsed.statements:
        if isinstance(statement, (MapDecl, IncludeDecl)):
            line = statement.span.line
            raise SemplanError(Diagnostic(
                "the model's rules may not name a file (a map or include line): only the map and rules you gave are read",
                SourceSpan(REPLY_FILE, line, 1), source_text=rules))
    offset = len(head) + 1
    try:
        compile_text("\n".join([*head, "", rules]), str(spec_file))
    except SemplanError as exc:
        raise _in_reply(exc, rules, offset, "the model's rules do not check", spec_file.resolve()) from None
    return {st.span.line for st in parsed.statements if isinstance(st, (Rule, StartRule))}


def _in_reply(exc: SemplanError, rules: str, offset: int, what: str, spec_file: Path | None = None) -> SemplanError:
    """The error with its places moved from the assembled spec to the reply's own lines."""

    def in_assembled(file: str) -> bool:
        return file == REPLY_FILE or spec_file is not None and not file.startswith("<") and Path(file).resolve() == spec_file

    moved = []
    for d in exc.diagnostics:
        span = d.span
        if span is not None and in_assembled(span.file) and span.line > offset:
            end = span.end_line - offset if span.end_line else None
            d = replace(d, span=replace(span, file=REPLY_FILE, line=span.line - offset, end_line=end), source_text=rules)
        moved.append(replace(d, message=f"{what}: {d.message}") if d.severity == "error" else d)
    return SemplanError(moved)


def propose_rules(url: str, request: str, floorplan: Floorplan, head: list[str], spec_file: Path, me: str,
                  model: str | None = None, timeout: float = DEFAULT_TIMEOUT) -> tuple[str, set[int]]:
    """The rules the model at ``url`` proposes for ``request``, checked to parse and compile after ``head``, and
    which of their lines are rules.

    ``head`` is the task spec's first lines (its map and house rules), ``spec_file`` where the spec is (or would
    be) written, so that their relative paths resolve as they will.
    """
    from semplan.spec import compile_text

    house = compile_text("\n".join([*head, "", "always true"]), str(spec_file))
    declared = {kind: sorted(v.name for v in house.variables if v.role == kind) for kind in ("action", "sensor", "memory")}
    rules = rules_of(ask(url, prompt(request, floorplan, declared, me), model, timeout))
    return rules, check_proposal(rules, head, spec_file)


def proposed_task(url: str, asked, floorplan: Floorplan, model: str | None = None, timeout: float = DEFAULT_TIMEOUT):
    """The task of a request the grammar did not understand, with the rules the model at ``url`` proposes.

    It has the head every task has (map, house rules) and says in a comment and a note where its rules came from;
    the task command checks it like any other before it simulates or runs it.
    """
    from semplan.request.knowledge import load_knowledge
    from semplan.request.plan import Line, Task
    from semplan.request.translate import _head, _me
    from semplan.request.vocabulary import Vocabulary

    head, _ = _head(asked, floorplan)
    start = floorplan.abstraction(*floorplan.robot.start)
    me = _me(asked, Vocabulary(floorplan, load_knowledge(asked.knowledge_files)), start)
    rules, rule_lines = propose_rules(url, asked.request, floorplan, head, asked.base / "task.spec", me, model, timeout)
    lines = [Line(text) for text in head]
    lines += [Line(""), Line(f"# rules proposed by the model at {url} (--llm), parsed and checked like any spec")]
    lines += [Line(text, asked.request if number in rule_lines else None, number in rule_lines)
              for number, text in enumerate(rules.splitlines(), 1)]
    for number, line in enumerate(lines, 1):
        line.number = number
    note = f"the grammar did not understand the request; its rules were proposed by the model at {url}: read them"
    return Task(asked.request, lines, [note], me, start)
