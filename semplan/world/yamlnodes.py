"""Reading YAML while keeping where every value came from.

PyYAML's safe loader throws positions away once it builds Python objects, so we
stop one step earlier: compose the node tree (``yaml.CSafeLoader`` or ``yaml.SafeLoader``, no custom
tags, nothing evaluated) and walk it. Each accessor here takes a node and either
returns a plain value or raises :class:`SemplanError` pointing at that node's
``file:line:col``.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterator

import yaml
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from semplan.errors import Diagnostic, SemplanError, SourceSpan

_TAG = "tag:yaml.org,2002:"
#: libyaml's safe loader when PyYAML was built with it: it composes a 1,000-room map about 10 times
#: faster than the pure-Python one (bench/world.py), and caps nesting at 1,000 levels
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
#: builds scalars only; its per-node cache is never touched (no construct_object)
_CONSTRUCTOR = SafeConstructor()
#: a number with an exponent that YAML 1.1 leaves as a string (``1e-3``)
_EXPONENT = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)[eE][-+]?[0-9]+\Z")
_KIND_NAMES = {
    "str": "a string",
    "int": "an integer",
    "float": "a number",
    "bool": "true or false",
    "null": "null",
    "timestamp": "a date",
    "binary": "binary data",
}


#: deeper nesting than any map or scenario needs; PyYAML's composer recurses once per level
MAX_DEPTH = 100


def _too_deep(root: Node | None) -> Node | None:
    """A collection at depth :data:`MAX_DEPTH` that holds another one, or None; iterative, as the walkers recurse."""
    stack = [(root, 1)] if root is not None else []
    while stack:
        node, depth = stack.pop()
        if isinstance(node, MappingNode):
            children = [child for pair in node.value for child in pair]
        elif isinstance(node, SequenceNode):
            children = list(node.value)
        else:
            continue
        if depth >= MAX_DEPTH and any(isinstance(c, (MappingNode, SequenceNode)) for c in children):
            return node
        stack.extend((child, depth + 1) for child in children)
    return None


class YamlSource:
    """One YAML file: its text, for carets, and a factory of spans and errors.

    ``max_magnitude`` bounds every number read, so absurd values fail here
    instead of overflowing later geometry.
    """

    def __init__(self, path: str, text: str, max_magnitude: float = math.inf):
        self.path = path
        self.text = text
        self.max_magnitude = max_magnitude

    def span(self, node: Node) -> SourceSpan:
        start, end = node.start_mark, node.end_mark
        return SourceSpan(self.path, start.line + 1, start.column + 1, end.line + 1, end.column + 1)

    def diagnostic(self, node: Node | None, message: str, hint: str | None = None) -> Diagnostic:
        span = self.span(node) if node is not None else SourceSpan(self.path, 1, 1)
        return Diagnostic(message, span, hint=hint, source_text=self.text)

    def error(self, node: Node | None, message: str, hint: str | None = None) -> SemplanError:
        return SemplanError(self.diagnostic(node, message, hint))

    def compose(self) -> Node | None:
        """The document's root node; a YAML syntax error becomes a diagnostic at its mark.

        libyaml composes (ten times faster on a large map); a document it
        rejects is parsed again by the pure-Python parser, which words the
        error as the messages and tests expect.
        """
        try:
            root = yaml.compose(self.text, Loader=_LOADER)
        except yaml.YAMLError:
            root = self._compose_slowly()
        deep = _too_deep(root)
        if deep is not None:
            raise self.error(deep, f"invalid YAML: nested more than {MAX_DEPTH} levels deep")
        return root

    def _compose_slowly(self) -> Node | None:
        try:
            return yaml.compose(self.text, Loader=yaml.SafeLoader)
        except RecursionError:
            raise SemplanError(Diagnostic(f"invalid YAML: nested more than {MAX_DEPTH} levels deep",
                                          SourceSpan(self.path, 1, 1))) from None
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            problem = exc.problem or exc.context or "malformed YAML"
            span = SourceSpan(self.path, mark.line + 1, mark.column + 1) if mark else SourceSpan(self.path, 1, 1)
            hint = None
            if exc.problem and exc.context and exc.context_mark:
                where = exc.context_mark
                hint = f"{exc.context} that starts at line {where.line + 1}, column {where.column + 1}"
            raise SemplanError(Diagnostic(f"invalid YAML: {problem}", span, hint=hint, source_text=self.text)) from None
        except yaml.YAMLError as exc:
            raise SemplanError(Diagnostic(f"invalid YAML: {exc}", SourceSpan(self.path, 1, 1))) from None

    # -- typed accessors -------------------------------------------------

    def describe(self, node: Node) -> str:
        if isinstance(node, MappingNode):
            return "a mapping"
        if isinstance(node, SequenceNode):
            return "a list"
        kind = node.tag[len(_TAG):] if node.tag.startswith(_TAG) else node.tag
        return _KIND_NAMES.get(kind, kind)

    def mapping(self, node: Node, what: str, allowed: tuple[str, ...], required: tuple[str, ...] = ()) -> dict[str, Node]:
        """A mapping with string keys from ``allowed``; duplicates and unknown keys are errors."""
        entries = {}
        for key, key_node, value_node in self.entries(node, what):
            if key not in allowed:
                raise self.error(key_node, f"unknown key '{key}' in {what}", hint=suggest(key, allowed, "allowed keys"))
            entries[key] = value_node
        for key in required:
            if key not in entries:
                raise self.error(node, f"{what} needs the key '{key}'")
        return entries

    def entries(self, node: Node, what: str) -> Iterator[tuple[str, Node, Node]]:
        """(key, key node, value node) for each entry of a mapping with string keys, each key once."""
        if not isinstance(node, MappingNode):
            raise self.error(node, f"{what} must be a mapping, not {self.describe(node)}")
        seen: dict[str, Node] = {}
        for key_node, value_node in node.value:
            if not (isinstance(key_node, ScalarNode) and key_node.tag == _TAG + "str"):
                raise self.error(key_node, f"keys in {what} must be strings, not {self.describe(key_node)}")
            key = key_node.value
            if key in seen:
                first = seen[key].start_mark.line + 1
                raise self.error(key_node, f"duplicate key '{key}' in {what} (first given on line {first})")
            seen[key] = key_node
            yield key, key_node, value_node

    def sequence(self, node: Node, what: str) -> list[Node]:
        if not isinstance(node, SequenceNode):
            raise self.error(node, f"{what} must be a list, not {self.describe(node)}")
        return list(node.value)

    def string(self, node: Node, what: str) -> str:
        if not (isinstance(node, ScalarNode) and node.tag == _TAG + "str"):
            raise self.error(node, f"{what} must be a string, not {self.describe(node)}")
        return node.value

    def boolean(self, node: Node, what: str) -> bool:
        if not (isinstance(node, ScalarNode) and node.tag == _TAG + "bool"):
            raise self.error(node, f"{what} must be true or false, not {self.describe(node)}")
        return node.value.lower() in ("true", "yes", "on")

    def number(self, node: Node, what: str) -> float:
        """A finite int or float (YAML booleans are not numbers).

        YAML 1.1 reads an unquoted ``1e-3`` as a string; we take it as the number
        a user means, as YAML 1.2 does (unquoted: style None, or '' from libyaml).
        """
        if isinstance(node, ScalarNode) and node.tag == _TAG + "str" and not node.style and _EXPONENT.match(node.value):
            value = float(node.value)
        elif isinstance(node, ScalarNode) and node.tag in (_TAG + "int", _TAG + "float"):
            construct = _CONSTRUCTOR.construct_yaml_int if node.tag == _TAG + "int" else _CONSTRUCTOR.construct_yaml_float
            try:
                value = float(construct(node))
            except OverflowError:
                raise self.error(node, f"{what} is too large") from None
        else:
            raise self.error(node, f"{what} must be a number, not {self.describe(node)}")
        if not math.isfinite(value):
            raise self.error(node, f"{what} must be a finite number, not {node.value}")
        if abs(value) > self.max_magnitude:
            raise self.error(node, f"{what} is out of range: {value:g} (at most {self.max_magnitude:g} either way)")
        return value

    def point(self, node: Node, what: str) -> tuple[float, float]:
        items = self.sequence(node, what)
        if len(items) != 2:
            raise self.error(node, f"{what} must be a point [x, y], not a list of {len(items)} values")
        return (self.number(items[0], f"the x of {what}"), self.number(items[1], f"the y of {what}"))

    def points(self, node: Node, what: str, at_least: int) -> list[tuple[float, float]]:
        items = self.sequence(node, what)
        points = [self.point(item, f"point {i + 1} of {what}") for i, item in enumerate(items)]
        if len(points) < at_least:
            raise self.error(node, f"{what}: at least {at_least} points are needed, got {len(points)}")
        return points


def suggest(name: str, choices, label: str = "known") -> str:
    """A hint naming the closest choice, if one is close, then all of them."""
    choices = list(choices)
    if not choices:
        return f"{label}: none"
    close = difflib.get_close_matches(name, choices, n=1)
    listing = f"{label}: {', '.join(choices)}"
    return f"did you mean '{close[0]}'? {listing}" if close else listing
