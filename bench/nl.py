"""Household requests in plain English, judged by what the robot then does (issue 26).

Each request of the corpus (``bench/nl/*.yaml``, one file a map) goes through
``semplan task REQUEST --map MAP [--rules RULES] --simulate --json``, and the
effect the entry states is checked against the simulation's trace, never
against the spec text, so any spec that makes the robot do the right thing
passes. A corpus file names its ``map``, its ``rules`` file (if the map has
one) and ``me``, where the person asking is: the robot's start, checked. An
entry states what it must come to:

* a run: ``brought: {object: region}`` (the object lies in the region, or the
  robot holds it there at the end), ``placed: {object: place}`` (the object
  lies exactly there, a container or a region), ``holds: [object]``,
  ``visits: [region]`` (entered at some time), ``avoids: [region]`` (never
  entered, the start included), ``sequence: [region, ...]`` (entered in this
  order), ``ends_in: region``, ``did: [regex]`` / ``never_did: [regex]``
  (a successful action whose words, such as ``grab beer``, match in full; an
  action tried at all), ``open: [name]`` / ``shut: [name]`` (a door or
  container at the end), ``done`` (the run ends "task done"; true unless given,
  ``null`` for "either"). Entering an area (the fridge) counts as entering the
  room it lies in (the kitchen);
* ``question: WORDS``: the request must come back as a question whose ``about``
  or text names WORDS, with ``choices`` (if given) among its choices;
* ``unrealizable: true``: the request must be reported back, explained, and
  not run;
* ``accept_question: WORDS | any``: a run with the effects above is right, and so
  is a question about WORDS (phrasings outside the request forms of the issue,
  objects the knowledge base may or may not place);
* ``trigger: {sensor: REGEX, at: STEP, <effects>}``: a condition
  ("when the door bell rings"). The entry's own effects are checked on the
  task's simulation, where the condition never arises; the trigger's effects
  on a second simulation of the written spec in which the sensor of the spec
  whose name matches REGEX is true from step ``at`` on (from the start unless
  given; a ``person_in_<region>`` sensor: the person stands in the region).

Verdicts: *correct* (the effects hold, a right question, a right refusal),
*asked* (rightly or wrongly), *wrong*, and the worst failure, a *silent*
wrong: a task that ran and said "task done" but was the wrong task (or a task
ran where a question or a refusal was due). The target of the issue is at
least 95 % correct and no silent wrong.

    python bench/nl.py                        # every map, 2 requests at a time
    python bench/nl.py --map house --limit 10 --jobs 2
    python bench/nl.py --json > nl.json
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import yaml
from rich.console import Console
from rich.table import Table

REPO = Path(__file__).resolve().parent.parent
CORPUS = REPO / "bench" / "nl"

#: what an entry may say it must come to (besides ``say``)
RUN_EFFECTS = ("brought", "placed", "holds", "visits", "avoids", "sequence", "ends_in", "did", "never_did", "open", "shut",
               "done")
ENTRY_KEYS = frozenset(("say", "question", "choices", "unrealizable", "accept_question", "trigger", *RUN_EFFECTS))
TRIGGER_KEYS = frozenset(("sensor", "at", *RUN_EFFECTS))
#: the share of correct answers the issue asks for
TARGET = 0.95


class CorpusError(Exception):
    """A corpus file that says something this harness cannot check."""


@dataclass(frozen=True)
class Request:
    map_name: str
    map_path: str
    rules: str | None
    me: str
    index: int
    say: str
    expect: dict


@dataclass
class Verdict:
    request: Request
    #: what the command did: "ran", "asked", "refused", "not-understood", "error"
    outcome: str
    correct: bool
    #: a task ran, said it was done, and was not what the request asked for
    silent: bool = False
    why: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def asked(self) -> bool:
        return self.outcome == "asked"

    def to_json(self) -> dict:
        data = asdict(self)
        data["request"] = {"map": self.request.map_name, "index": self.request.index, "say": self.request.say,
                           "expect": self.request.expect}
        data["seconds"] = round(self.seconds, 2)
        return data


# --------------------------------------------------------------------------- corpus

def load_corpus(folder: Path = CORPUS, maps: list[str] | None = None, limit: int | None = None) -> list[Request]:
    """The requests of every corpus file (or those of ``maps``, by map name), at most ``limit`` a map."""
    requests: list[Request] = []
    for path in sorted(folder.glob("*.yaml")):
        data = yaml.safe_load(path.read_text())
        map_name = Path(data["map"]).stem
        if maps and map_name not in maps and path.stem not in maps:
            continue
        entries = data["requests"][:limit] if limit else data["requests"]
        for index, entry in enumerate(entries):
            check_entry(path, index, entry)
            expect = {k: v for k, v in entry.items() if k != "say"}
            requests.append(Request(map_name, str(REPO / data["map"]), str(REPO / data["rules"]) if data.get("rules") else None,
                                    data["me"], index, entry["say"], expect))
    return requests


def check_entry(path: Path, index: int, entry: dict) -> None:
    where = f"{path.name}, request {index + 1}"
    if not isinstance(entry, dict) or not isinstance(entry.get("say"), str):
        raise CorpusError(f"{where}: an entry is a mapping with the request under 'say'")
    unknown = set(entry) - ENTRY_KEYS
    if unknown:
        raise CorpusError(f"{where}: unknown keys {sorted(unknown)} (known: {sorted(ENTRY_KEYS)})")
    if "trigger" in entry:
        trigger = entry["trigger"]
        if not isinstance(trigger, dict) or "sensor" not in trigger or set(trigger) - TRIGGER_KEYS:
            raise CorpusError(f"{where}: a trigger names its 'sensor' and effects among {sorted(TRIGGER_KEYS)}")
    if not (set(entry) & {"question", "unrealizable", *RUN_EFFECTS}):
        raise CorpusError(f"{where}: the entry states no effect")


# --------------------------------------------------------------------------- effects

class World:
    """What the effect checker needs of a map: which room each area lies in."""

    def __init__(self, map_path: str):
        from semplan.world.loader import load_floorplan

        floorplan = load_floorplan(map_path)
        self.start = floorplan.abstraction(*floorplan.robot.start)
        self.parents = {r.name: r.parent for r in floorplan.regions}
        self.objects = {o.name for o in floorplan.objects}
        self.openables = {d.name for d in floorplan.doors} | {c.name for c in floorplan.containers}

    def rooms_of(self, region: str | None) -> set[str]:
        """The region and every region it lies in."""
        out: set[str] = set()
        while region is not None and region not in out:
            out.add(region)
            region = self.parents.get(region)
        return out


    def unknown_names(self, expect: dict) -> list[str]:
        """The names an entry's effects use that are not the map's (a typo would make an effect that cannot hold)."""
        regions, places = set(self.parents), set(self.parents) | {c for c in self.openables}
        wanted = [(r, regions) for key in ("visits", "avoids", "sequence") for r in expect.get(key, [])]
        wanted += [(expect["ends_in"], regions)] if "ends_in" in expect else []
        wanted += [(o, self.objects) for key in ("brought", "placed") for o in expect.get(key) or {}]
        wanted += [(r, regions) for r in (expect.get("brought") or {}).values()]
        wanted += [(p, places) for p in (expect.get("placed") or {}).values()]
        wanted += [(o, self.objects) for o in expect.get("holds", [])]
        wanted += [(n, self.openables) for key in ("open", "shut") for n in expect.get(key, [])]
        unknown = [name for name, known in wanted if name not in known]
        return unknown + (self.unknown_names(expect["trigger"]) if "trigger" in expect else [])


def check_names(requests: list[Request], worlds: dict[str, "World"]) -> None:
    """Refuse a corpus whose effects name what its map does not have, or that puts "me" elsewhere than the start."""
    for r in requests:
        if r.me != worlds[r.map_path].start:
            raise CorpusError(f"{r.map_name}: 'me' is {r.me}, but the robot starts in {worlds[r.map_path].start}, where "
                              "the person gives the request")
        unknown = worlds[r.map_path].unknown_names(r.expect)
        if unknown:
            raise CorpusError(f"{r.map_name}, request {r.index + 1} ({r.say!r}): not on the map: {', '.join(unknown)}")


def entered(trace: dict) -> list[str]:
    """The regions the robot was in, in order, from its start: each region once for each time it entered."""
    order = [trace["initial_world"].get("region")]
    for step in trace["steps"]:
        for region in [*step.get("regions_crossed", []), step.get("actual_region")]:
            if region is not None and region != order[-1]:
                order.append(region)
    return [r for r in order if r is not None]


def action_words(trace: dict, succeeded: bool) -> list[str]:
    """The words of every action of the run ("grab beer"), moves and waiting left out; only those that worked if asked."""
    words = []
    for step in trace["steps"]:
        for outcome in step.get("outcomes", []):
            if outcome.get("verb") in ("move", "stay"):
                continue
            if succeeded and (not outcome.get("success") or outcome.get("no_effect")):
                continue
            words.append(outcome.get("words", ""))
    return words


def effect_failures(expect: dict, simulation: dict, world: World) -> list[str]:
    """What of ``expect`` the simulation (the JSON of `semplan simulate --json`) did not do; empty when all of it."""
    trace = simulation.get("trace") if isinstance(simulation, dict) else None
    if not isinstance(trace, dict) or "steps" not in trace:
        return ["the simulation has no trace"]
    failures: list[str] = []
    path = entered(trace)
    inside = [world.rooms_of(r) for r in path]
    everywhere = set().union(*inside) if inside else set()
    final = trace.get("final_world", {})
    final_rooms = world.rooms_of(final.get("region"))
    objects = final.get("objects", {})
    opened = final.get("open", {})
    task = (trace.get("outcome") or {}).get("task")

    if expect.get("done", True) and not (simulation.get("ok") and task == "done"):
        failures.append(f"the task is not done ({task}: {(trace.get('outcome') or {}).get('message', '')})")
    for region in expect.get("visits", []):
        if region not in everywhere:
            failures.append(f"never entered {region}")
    for region in expect.get("avoids", []):
        if region in everywhere:
            failures.append(f"entered {region}")
    sequence = expect.get("sequence", [])
    at = 0
    for rooms in inside:
        if at < len(sequence) and sequence[at] in rooms:
            at += 1
    if at < len(sequence):
        failures.append(f"did not enter {' then '.join(sequence)} in this order (went {' > '.join(path)})")
    if "ends_in" in expect and expect["ends_in"] not in final_rooms:
        failures.append(f"ended in {final.get('region')}, not {expect['ends_in']}")
    for thing, region in (expect.get("brought") or {}).items():
        place = objects.get(thing)
        there = place == "robot" and region in final_rooms or place is not None and region in world.rooms_of(place)
        if not there:
            failures.append(f"{thing} is {'held' if place == 'robot' else 'in ' + str(place)}"
                            f"{' in ' + str(final.get('region')) if place == 'robot' else ''}, not brought to {region}")
    for thing, place in (expect.get("placed") or {}).items():
        if objects.get(thing) != place:
            failures.append(f"{thing} is in {objects.get(thing)}, not {place}")
    for thing in expect.get("holds", []):
        if objects.get(thing) != "robot":
            failures.append(f"the robot does not hold {thing} at the end")
    done_words = action_words(trace, succeeded=True)
    for pattern in expect.get("did", []):
        if not any(re.fullmatch(pattern, w, re.IGNORECASE) for w in done_words):
            failures.append(f"no action '{pattern}' was carried out")
    tried_words = action_words(trace, succeeded=False)
    for pattern in expect.get("never_did", []):
        if any(re.fullmatch(pattern, w, re.IGNORECASE) for w in tried_words):
            failures.append(f"an action '{pattern}' was tried")
    for name in expect.get("open", []):
        if opened.get(name) is not True:
            failures.append(f"{name} is not open at the end")
    for name in expect.get("shut", []):
        if opened.get(name) is not False:
            failures.append(f"{name} is not closed at the end")
    return failures


def _words(text) -> str:
    return re.sub(r"[_\s]+", " ", str(text or "")).strip().lower()


def question_failures(wanted: str, choices: list[str], question: dict) -> list[str]:
    """What is wrong with ``question`` as a question about ``wanted`` ('any': any question) offering ``choices``."""
    failures = []
    about, text = _words(question.get("about")), _words(question.get("text"))
    if wanted != "any" and _words(wanted) not in about and _words(wanted) not in text:
        failures.append(f"asked about {question.get('about')!r}, not {wanted!r}: {question.get('text')!r}")
    offered = {_words(c) for c in question.get("choices") or []}
    missing = [c for c in choices if _words(c) not in offered]
    if missing:
        failures.append(f"the choices {question.get('choices')} leave out {missing}")
    return failures


# --------------------------------------------------------------------------- running

def semplan_command() -> list[str]:
    return [sys.executable, "-m", "semplan"]


def run_json(args: list[str], timeout: float) -> tuple[int, dict | None, str]:
    """Run semplan with ``args``; its exit code, its JSON on standard output (None if there is none), its stderr."""
    try:
        done = subprocess.run([*semplan_command(), *args], capture_output=True, text=True, timeout=timeout, cwd=REPO,
                              env={**os.environ, "COLUMNS": "200"})
    except subprocess.TimeoutExpired:
        return -1, None, f"no answer within {timeout:g} s"
    try:
        data = json.loads(done.stdout)
    except json.JSONDecodeError:
        data = None
    return done.returncode, data if isinstance(data, dict) else None, done.stderr.strip()


def trigger_scenario(spec_path: str, trigger: dict) -> tuple[str | None, str]:
    """A scenario in which the spec's sensor matching the trigger turns true; (None, why) when the spec has none."""
    from semplan.spec import compile_file

    gr1 = compile_file(spec_path)
    sensors = [v.name for v in gr1.variables if v.owner == "env" and v.role == "sensor"]
    matching = [s for s in sensors if re.search(trigger["sensor"], s, re.IGNORECASE)]
    if not matching:
        return None, f"the spec has no sensor for the condition (/{trigger['sensor']}/; sensors: {', '.join(sensors) or 'none'})"
    sensor = matching[0]
    at = int(trigger.get("at", 0))
    person = re.fullmatch(r"person_in_(\w+)", sensor)
    scenario: dict = {"name": f"{sensor} from step {at}"}
    if person and at == 0:
        scenario["person"] = person.group(1)
    elif person:
        scenario["events"] = [{"when": {"at_step": at}, "move_person": person.group(1)}]
    else:
        scenario["sensors"] = {sensor: at == 0}
        scenario["events"] = [{"when": {"at_step": at}, "set": {sensor: True}}] if at else []
    return yaml.safe_dump(scenario, sort_keys=False), sensor


def judge(request: Request, code: int, result: dict | None, stderr: str, world: World,
          triggered: dict | None = None, trigger_problem: str | None = None) -> Verdict:
    """The verdict on one request from what `semplan task --json` answered (and the triggered run, if any)."""
    expect = request.expect
    if result is None or code not in (0, 1):
        said = "; ".join(d.get("message", "") for d in (result or {}).get("diagnostics", []) if isinstance(d, dict))
        return Verdict(request, "error", False, why=[f"exit {code}: {said or stderr[-400:] or 'no JSON on standard output'}"])
    question, simulation = result.get("question"), result.get("simulation")
    wants_run = bool(set(expect) & set(RUN_EFFECTS))
    if question:
        wanted = expect.get("question") or expect.get("accept_question")
        if not wanted:
            return Verdict(request, "asked", False, why=[f"asked {question.get('text')!r}, but the request is clear"])
        why = question_failures(str(wanted), expect.get("choices", []), question)
        return Verdict(request, "asked", not why, why=why)
    if simulation is not None:
        ran_ok = code == 0 and bool(simulation.get("ok"))
        if not wants_run:
            due = "a question" if "question" in expect else "a refusal (unrealizable)"
            return Verdict(request, "ran", False, silent=ran_ok, why=[f"ran a task where {due} was due"])
        why = effect_failures(expect, simulation, world)
        if "trigger" in expect:
            if trigger_problem:
                why.append(trigger_problem)
            elif triggered is None:
                why.append("the run with the condition gave no trace")
            else:
                why += [f"with the condition: {w}" for w in effect_failures(expect["trigger"], triggered, world)]
        return Verdict(request, "ran", not why, silent=bool(why) and ran_ok, why=why)
    if not result.get("understood"):
        return Verdict(request, "not-understood", False, why=["not understood, and no question asked"])
    explained = bool(result.get("explanation"))
    if expect.get("unrealizable"):
        return Verdict(request, "refused", explained and code == 1, why=[] if explained else ["refused without an explanation"])
    return Verdict(request, "refused", False, why=[f"refused: {result.get('explanation')}"])


def evaluate(request: Request, workdir: Path, timeout: float, worlds: dict[str, World]) -> Verdict:
    """Run one request through `semplan task` (and its condition through `semplan simulate`) and judge it."""
    started = time.monotonic()
    args = ["task", request.say, "--map", request.map_path, "--simulate", "--json"]
    if request.rules:
        args += ["--rules", request.rules]
    spec_path = workdir / f"{request.map_name}-{request.index}.spec"
    if "trigger" in request.expect:
        args += ["-o", str(spec_path)]
    code, result, stderr = run_json(args, timeout)
    triggered, problem = None, None
    if "trigger" in request.expect and result and result.get("simulation") is not None:
        try:
            scenario, sensor = trigger_scenario(str(spec_path), request.expect["trigger"])
        except Exception as exc:  # the written spec must compile; anything else is the command's failure
            scenario, sensor = None, f"the written spec does not compile: {exc}"
        if scenario is None:
            problem = sensor
        else:
            scenario_path = workdir / f"{request.map_name}-{request.index}.yaml"
            scenario_path.write_text(scenario)
            _, triggered, trigger_err = run_json(["simulate", str(spec_path), "--scenario", str(scenario_path), "--json"], timeout)
            if triggered is None:
                problem = f"the run with {sensor} set failed: {trigger_err[-300:]}"
    verdict = judge(request, code, result, stderr, worlds[request.map_path], triggered, problem)
    verdict.seconds = time.monotonic() - started
    return verdict


def worlds_of(requests: list[Request]) -> dict[str, World]:
    return {path: World(path) for path in sorted({r.map_path for r in requests})}


def run_all(requests: list[Request], jobs: int, timeout: float, worlds: dict[str, World]) -> list[Verdict]:
    with tempfile.TemporaryDirectory(prefix="semplan-nl-") as folder:
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            futures = [pool.submit(evaluate, r, Path(folder), timeout, worlds) for r in requests]
            return [future.result() for future in futures]


# --------------------------------------------------------------------------- report

def shares(verdicts: list[Verdict]) -> dict:
    n = len(verdicts)

    def share(count: int) -> float:
        return round(count / n, 4) if n else 0.0

    counts = {
        "requests": n,
        "correct": sum(v.correct for v in verdicts),
        "asked_rightly": sum(v.asked and v.correct for v in verdicts),
        "asked_wrongly": sum(v.asked and not v.correct for v in verdicts),
        "refused_rightly": sum(v.outcome == "refused" and v.correct for v in verdicts),
        "wrong": sum(not v.correct for v in verdicts),
        "silent_wrong": sum(v.silent for v in verdicts),
        "errors": sum(v.outcome == "error" for v in verdicts),
    }
    counts.update({f"{k}_share": share(counts[k]) for k in ("correct", "asked_rightly", "asked_wrongly", "wrong")})
    counts["asked_share"] = share(counts["asked_rightly"] + counts["asked_wrongly"])
    counts["seconds"] = round(sum(v.seconds for v in verdicts), 1)
    return counts


def measured_commit() -> str:
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=REPO).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "semplan"], capture_output=True, text=True,
                               cwd=REPO).stdout.strip()
    except OSError:
        return "unknown"
    return (commit or "unknown") + (" (with uncommitted changes under semplan/)" if dirty else "")


def print_report(console: Console, verdicts: list[Verdict], wall: float, show: int) -> None:
    table = Table(title=f"semplan task on the request corpus (commit {measured_commit()})")
    for column in ("map", "requests", "correct", "asked rightly", "asked wrongly", "refused rightly", "wrong", "silent",
                   "errors", "s/request"):
        table.add_column(column, justify="left" if column == "map" else "right")
    maps = sorted({v.request.map_name for v in verdicts})
    for name in [*maps, "total"]:
        group = verdicts if name == "total" else [v for v in verdicts if v.request.map_name == name]
        s = shares(group)
        table.add_row(
            f"[bold]{name}[/]" if name == "total" else name, str(s["requests"]), f"{s['correct_share']:.1%}",
            f"{s['asked_rightly_share']:.1%}", f"{s['asked_wrongly_share']:.1%}", str(s["refused_rightly"]),
            f"{s['wrong_share']:.1%}", f"[red]{s['silent_wrong']}[/]" if s["silent_wrong"] else "0", str(s["errors"]),
            f"{s['seconds'] / max(1, s['requests']):.1f}",
        )
    console.print(table)
    wrong = [v for v in verdicts if not v.correct]
    if wrong:
        failures = Table(title=f"wrong answers ({len(wrong)}; silent ones first)", show_lines=False)
        for column in ("map", "#", "request", "outcome", "why"):
            failures.add_column(column)
        for v in sorted(wrong, key=lambda v: (not v.silent, v.request.map_name, v.request.index))[:show]:
            failures.add_row(v.request.map_name, str(v.request.index + 1), v.request.say,
                             "[red]silent[/]" if v.silent else v.outcome, "; ".join(v.why))
        console.print(failures)
    total = shares(verdicts)
    met = total["correct_share"] >= TARGET and total["silent_wrong"] == 0
    console.print(f"{total['correct_share']:.1%} correct, {total['asked_share']:.1%} asked a question "
                  f"({total['asked_rightly_share']:.1%} rightly, {total['asked_wrongly_share']:.1%} wrongly), "
                  f"{total['wrong_share']:.1%} wrong, {total['silent_wrong']} wrong task(s) run silently; "
                  f"target {TARGET:.0%} correct and none silent: {'met' if met else 'NOT met'}; "
                  f"{wall:.0f} s wall clock", markup=False)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--map", action="append", dest="maps", help="only this map's requests (house, flat, office, apartment); repeatable")
    parser.add_argument("--limit", type=int, help="at most this many requests a map (the first ones)")
    parser.add_argument("--jobs", type=int, default=2, help="requests run at once (default 2)")
    parser.add_argument("--timeout", type=float, default=300.0, help="seconds one command may take (default 300)")
    parser.add_argument("--corpus", type=Path, default=CORPUS, help="folder of corpus files (default bench/nl)")
    parser.add_argument("--show", type=int, default=60, help="wrong answers listed at most (default 60)")
    parser.add_argument("--json", action="store_true", help="print the shares and every verdict as JSON")
    args = parser.parse_args(argv)
    console = Console(stderr=args.json, width=max(120, shutil.get_terminal_size((120, 40)).columns))
    try:
        requests = load_corpus(args.corpus, args.maps, args.limit)
        worlds = worlds_of(requests)
        check_names(requests, worlds)
    except (CorpusError, OSError, KeyError, yaml.YAMLError) as exc:
        console.print(f"error: {exc}", markup=False)
        return 2
    if not requests:
        console.print("error: no request matches", markup=False)
        return 2
    started = time.monotonic()
    verdicts = run_all(requests, args.jobs, args.timeout, worlds)
    wall = time.monotonic() - started
    total = shares(verdicts)
    if args.json:
        maps = {name: shares([v for v in verdicts if v.request.map_name == name]) for name in sorted({r.map_name for r in requests})}
        json.dump({"commit": measured_commit(), "wall_seconds": round(wall, 1), "target": TARGET, "total": total,
                   "maps": maps, "verdicts": [v.to_json() for v in verdicts]}, sys.stdout, indent=2)
        print()
    else:
        print_report(console, verdicts, wall, args.show)
    return 0 if total["correct_share"] >= TARGET and total["silent_wrong"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
