"""One request on one map: the knowledge, the map's words, the rules file's actions, then the task spec."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from semplan.errors import SemplanError
from semplan.request.knowledge import load_knowledge
from semplan.request.plan import NeedsAnswer, Question, Task, build_task
from semplan.request.vocabulary import Vocabulary
from semplan.world.model import Floorplan

#: the house's rules a task gets when no --rules file is given, for the doors and containers the map has
DEFAULT_RULES = {
    "door": ("after the robot opens each door, it is open", "never open each door unless next to it"),
    "container": ("after the robot opens each container, it is open", "never open each container unless next to it"),
}


@dataclass
class TaskRequest:
    """What ``semplan task`` was asked: the words, the map, the house's rules, where its paths are relative to."""

    request: str
    map_path: str
    rules_path: str | None = None
    knowledge_files: tuple[str, ...] = ()
    #: where the person asking is, in their words; None: where the robot starts (docs/tasks.md, "Who is me")
    me: str | None = None
    #: the folder of the spec written (or of the working directory, for a printed spec)
    base: Path = field(default_factory=Path.cwd)


def translate(asked: TaskRequest, floorplan: Floorplan) -> Task:
    """The task spec of the request, or :class:`NeedsAnswer` with the question to ask back."""
    knowledge = load_knowledge(asked.knowledge_files)
    vocabulary = Vocabulary(floorplan, knowledge)
    start = floorplan.abstraction(*floorplan.robot.start)
    head, actions = _head(asked, floorplan)
    me = _me(asked, vocabulary, start)
    return build_task(asked.request, vocabulary, actions, me, start, head)


def _me(asked: TaskRequest, vocabulary: Vocabulary, start: str | None) -> str:
    rooms = [r.name for r in vocabulary.floorplan.regions]
    if asked.me is None:
        if start is None:
            raise NeedsAnswer(Question("Where are you? The robot's start is in no region of the map.", "person", tuple(rooms)))
        return start
    found = {t.region for t in vocabulary.resolve(asked.me)}
    if len(found) != 1:
        raise NeedsAnswer(Question(f"Where are you? '{asked.me}' is {'no place' if not found else 'more than one place'}"
                                   " on this map.", "person", tuple(sorted(found) or rooms)))
    return found.pop()


def _head(asked: TaskRequest, floorplan: Floorplan) -> tuple[list[str], set[str]]:
    """The spec's first lines (what it is, its map, the house's rules) and the names those rules declare."""
    quoted = " ".join(asked.request.split())
    head = [
        "# A task written by `semplan task` from the request",
        f"#   {quoted}",
        "# It is an ordinary spec: read it, edit it, check it (docs/tasks.md, docs/language.md).",
        "",
        f'map "{_relative(asked.map_path, asked.base)}"',
    ]
    if asked.rules_path is not None:
        head.append(f'include "{_relative(asked.rules_path, asked.base)}"')
        return head, _rule_names(asked.rules_path, floorplan)
    kinds = [kind for kind, items in (("door", floorplan.doors), ("container", floorplan.containers)) if items]
    if not kinds:
        return head, set()
    head += ["", "# the house's rules (no --rules file was given): opening makes open, and only within reach",
             "action " + ", ".join(f"open each {kind}" for kind in kinds)]
    head += [rule for kind in kinds for rule in DEFAULT_RULES[kind]]
    return head, {f"open_{name}" for name in floorplan.openables}


def _rule_names(rules_path: str, floorplan: Floorplan) -> set[str]:
    """The names the rules file declares, actions and sensors alike, also those left out because no rule reads
    them (so the task neither declares them again nor takes them for its memories)."""
    from semplan.spec import compile_text
    from semplan.spec.parser import read_source

    spec = compile_text(read_source(rules_path), rules_path, floorplan=floorplan)
    return {v.name for v in spec.variables} | {entry["name"] for entry in spec.metadata.get("left_out", ())}


def _relative(path: str, base: Path) -> str:
    """``path`` as the spec names it: relative to the spec's folder, with / between parts."""
    if '"' in path or "\n" in path:
        raise SemplanError(f"cannot name {path!r} in a spec: a file name there may not hold a double quote or a newline")
    absolute = Path(path).resolve()
    try:
        written = os.path.relpath(absolute, base.resolve())
    except ValueError:  # another drive
        written = str(absolute)
    return Path(written).as_posix()
