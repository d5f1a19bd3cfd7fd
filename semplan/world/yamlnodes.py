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
from collections import Counter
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
#: values that aliases may add to a document beyond those written out in it (or as many as are
#: written, if that is more): every reader walks the tree as if it were written out, so nested
#: aliases (an "alias bomb": nine lists of nine aliases is 9**9 values in 300 bytes) are refused here
MAX_REPEATED_VALUES = 10_000


def _children(node: Node) -> list[Node]:
    if isinstance(node, MappingNode):
        return [child for pair in node.value for child in pair]
    if isinstance(node, SequenceNode):
        return list(node.value)
    return []


class _Shape:
    """The height and written-out size of every collection of a composed tree, each collection visited once.

    An alias is the very node its anchor names, so a walk that follows every
    reference re-walks each alias (exponential in nested aliases); this one
    expands each collection once and adds up the sizes. ``visits`` counts the
    nodes it looked at, so tests can bound the work without a timer.
    """

    def __init__(self, root: Node):
        #: of collections only (a scalar's height is 0 and its size 1, and one written twice is cheap)
        self.height: dict[int, int] = {}
        self.size: dict[int, int] = {}
        self.nodes: dict[int, Node] = {}
        #: the values written out: each collection once, each scalar where a collection holds it
        self.written = 0
        self.recursive: Node | None = None
        self.visits = 0
        self._measure(root)

    def _measure(self, root: Node) -> None:
        """Post-order, iterative (the readers recurse, so this must not); a node still open when reached again is its own ancestor."""
        open_nodes: set[int] = set()
        stack: list[tuple[Node, list[Node] | None]] = [(root, None)]
        while stack:
            node, children = stack.pop()
            key = id(node)
            if children is not None:  # every child is measured
                open_nodes.discard(key)
                self.height[key] = 1 + max(map(self.height_of, children), default=0)
                self.size[key] = 1 + sum(map(self.size_of, children))
                continue
            self.visits += 1
            if isinstance(node, ScalarNode):
                self.written += 1
                continue
            if key in open_nodes:
                self.recursive = node
                return
            if key in self.nodes:
                continue
            self.nodes[key] = node
            self.written += 1
            children = _children(node)
            open_nodes.add(key)
            stack.append((node, children))
            stack.extend((child, None) for child in children)

    def height_of(self, node: Node) -> int:
        return self.height.get(id(node), 0)

    def size_of(self, node: Node) -> int:
        return self.size.get(id(node), 1)

    def too_deep(self, root: Node) -> Node | None:
        """A collection at depth :data:`MAX_DEPTH` that holds another one, or None."""
        if self.height_of(root) <= MAX_DEPTH:
            return None
        node = root
        for _ in range(MAX_DEPTH - 1):
            node = max(_children(node), key=self.height_of)
        return node

    def most_repeated(self) -> Node:
        """The value that aliases repeat that is the largest written out (where the bomb's top anchor is)."""
        references = Counter(id(child) for node in self.nodes.values() for child in _children(node) if id(child) in self.nodes)
        shared = [self.nodes[key] for key, count in references.items() if count > 1]
        return max(shared, key=self.size_of)


def _check_shape(src: "YamlSource", root: Node) -> None:
    """Refuse a tree nested too deep, recursive through an alias, or grown by aliases far beyond its text."""
    shape = _Shape(root)
    if shape.recursive is not None:
        raise src.error(shape.recursive, "invalid YAML: this value contains itself through an alias")
    deep = shape.too_deep(root)
    if deep is not None:
        raise src.error(deep, f"invalid YAML: nested more than {MAX_DEPTH} levels deep")
    written, expanded = shape.written, shape.size_of(root)
    if expanded - written > max(MAX_REPEATED_VALUES, written):
        raise src.error(shape.most_repeated(),
                        f"invalid YAML: its aliases repeat values until the document holds {expanded:,} values, "
                        f"{written:,} of them written out",
                        hint=f"aliases may add at most {MAX_REPEATED_VALUES:,} values, or as many as the file "
                             f"writes out; write the values out, or nest fewer aliases")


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
        if root is not None:
            _check_shape(self, root)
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
            except (OverflowError, ValueError):  # ValueError: over Python's 4,300 digits of an int
                raise self.error(node, f"{what} is too large: a number of {len(node.value):,} characters") from None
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
