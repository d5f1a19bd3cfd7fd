"""What `semplan task` knows about households beside the map: where objects usually are, synonyms, conditions.

The shipped knowledge is ``knowledge.yaml`` beside this module; a user adds to
it with ``--knowledge FILE`` or a file at :func:`user_knowledge_path`
(docs/tasks.md, "The knowledge base"). Every file is read with the project's
safe YAML reader, so a mistake is reported at its line and column.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from semplan.errors import SemplanError, read_user_file
from semplan.world.yamlnodes import YamlSource

SHIPPED = Path(__file__).with_name("knowledge.yaml")
SECTIONS = ("objects", "synonyms", "conditions")
#: the placeholders a condition's words may hold, and what stands for them
PLACEHOLDERS = ("{region}", "{door}")


@dataclass(frozen=True)
class Condition:
    """Words a request may wait for ("the door bell rings") and the input that tells them.

    ``sensor`` is declared as a sensor of the task; ``formula`` is spec text
    about the map itself ("{door} is open"). Either may hold a placeholder.
    """

    words: tuple[str, ...]
    sensor: str | None = None
    formula: str | None = None


@dataclass
class Knowledge:
    #: object words -> the places it usually is, most likely first
    objects: dict[str, tuple[str, ...]] = field(default_factory=dict)
    #: a person's words -> the words the map and the objects use
    synonyms: dict[str, str] = field(default_factory=dict)
    conditions: list[Condition] = field(default_factory=list)
    #: the files it was read from, in order
    files: list[str] = field(default_factory=list)

    def add(self, other: "Knowledge") -> None:
        """Add ``other``'s entries; an object it lists gets its places, a condition it lists is tried first."""
        self.objects.update(other.objects)
        self.synonyms.update(other.synonyms)
        self.conditions[:0] = other.conditions
        self.files.extend(other.files)


def user_knowledge_path() -> Path:
    """Where a user's own knowledge file is read from when it exists: $XDG_CONFIG_HOME/semplan/knowledge.yaml."""
    base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base) / "semplan" / "knowledge.yaml"


def load_knowledge(extra: tuple[str, ...] = (), use_user_file: bool = True) -> Knowledge:
    """The shipped knowledge, then the user's file (when it exists), then each of ``extra`` on top."""
    try:
        shipped = SHIPPED.read_text(encoding="utf-8")
    except OSError as exc:  # an installation that left the package's data out
        raise SemplanError(f"the shipped knowledge base {SHIPPED} cannot be read ({exc.strerror or exc}): "
                           "reinstall semplan; its package data must hold semplan/request/knowledge.yaml") from None
    knowledge = parse_knowledge(shipped, str(SHIPPED))
    user = user_knowledge_path()
    files = ([str(user)] if use_user_file and user.is_file() else []) + list(extra)
    for path in files:
        knowledge.add(parse_knowledge(read_user_file(path, kind="knowledge file"), path))
    return knowledge


def parse_knowledge(text: str, path: str) -> Knowledge:
    """A knowledge file's entries; any mistake is a SemplanError at its position."""
    source = YamlSource(path, text)
    root = source.compose()
    knowledge = Knowledge(files=[path])
    if root is None:
        return knowledge
    sections = source.mapping(root, "a knowledge file", SECTIONS)
    if "objects" in sections:
        for name, key_node, places in source.entries(sections["objects"], "objects"):
            listed = tuple(_words(source, item, f"a place of '{name}'") for item in source.sequence(places, f"the places of '{name}'"))
            if not listed:
                raise source.error(places, f"'{name}' needs at least one place it is usually in")
            knowledge.objects[_phrase(source, key_node, name, "an object")] = listed
    if "synonyms" in sections:
        for word, key_node, meaning in source.entries(sections["synonyms"], "synonyms"):
            knowledge.synonyms[_phrase(source, key_node, word, "a synonym")] = _words(source, meaning, f"the meaning of '{word}'")
    if "conditions" in sections:
        for item in source.sequence(sections["conditions"], "conditions"):
            knowledge.conditions.append(_condition(source, item))
    return knowledge


def _condition(source: YamlSource, node) -> Condition:
    fields = source.mapping(node, "a condition", ("when", "sensor", "formula"), ("when",))
    words = tuple(_words(source, item, "the words of a condition") for item in source.sequence(fields["when"], "'when'"))
    if not words:
        raise source.error(fields["when"], "a condition needs the words that say it")
    if ("sensor" in fields) == ("formula" in fields):
        raise source.error(node, "a condition needs exactly one of 'sensor' (an input the task declares) and 'formula'")
    sensor = source.string(fields["sensor"], "'sensor'") if "sensor" in fields else None
    if sensor is not None and not sensor.replace("{region}", "r").replace("_", "a").isalnum():
        raise source.error(fields["sensor"], f"'{sensor}' is not a sensor name: letters, digits, _ and {{region}}")
    formula = source.string(fields["formula"], "'formula'") if "formula" in fields else None
    return Condition(words, sensor, formula)


def _words(source: YamlSource, node, what: str) -> str:
    text = source.string(node, what)
    return _phrase(source, node, text, what)


def _phrase(source: YamlSource, node, text: str, what: str) -> str:
    """``text`` as lower-case words separated by single spaces, or an error at ``node`` when there are none."""
    words = " ".join(text.lower().replace("_", " ").split())
    if not words:
        raise source.error(node, f"{what} is empty")
    return words

