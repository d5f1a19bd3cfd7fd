"""The inline LTL of a spec (``ltl "[]<>(deck)"``): a small parser for the GR(1) fragment.

LTLMoP projects carry raw LTL beside their English; this reads it without
evaluating anything. The syntax is LTLMoP's (and JTLV's): ``!``, ``&``, ``|``,
``->``, ``<->``, ``next(...)``, ``[]`` (always), ``<>`` (eventually),
``TRUE``/``FALSE``, names, and ``name = value`` / ``name != value``. A formula is
a conjunction of GR(1) parts: ``φ`` (the first state), ``[]φ`` (every step, with
``next`` one level deep) and ``[]<>φ`` (infinitely often). Anything else is an
:class:`LtlError` at the offending character, with the reason.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

#: the tokens of the fragment; anything else is an error at its first character
TOKEN = re.compile(r"\s*(?:(\[\]|<>|<->|->|!=|[!&|()=])|([A-Za-z_][A-Za-z0-9_.]*)|(-?[0-9]+))")
#: how deep parentheses and prefix operators may nest before the formula is refused
MAX_DEPTH = 200


class LtlError(Exception):
    """A problem at ``offset`` (characters into the formula's text)."""

    def __init__(self, message: str, offset: int, hint: str | None = None):
        super().__init__(message)
        self.message, self.offset, self.hint = message, offset, hint


@dataclass(frozen=True)
class Node:
    """``op`` is always, eventually, next, not, and, or, implies, iff, const, name or compare.

    A name has ``word``; a comparison ``word``, ``compare`` (= or !=) and ``value``; a constant ``value``.
    """

    op: str
    offset: int
    args: tuple["Node", ...] = ()
    word: str = ""
    compare: str = ""
    value: str | int | bool | None = None


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.tokens: list[tuple[str, str, int]] = []  # (kind, text, offset): kind is op, name or number
        pos = 0
        while text[pos:].strip():
            match = TOKEN.match(text, pos)
            if match is None:
                start = len(text) - len(text[pos:].lstrip())
                raise LtlError(f"unexpected character '{text[start]}' in the LTL formula", start,
                               "the operators are ! & | -> <-> next() [] <>")
            kind = "op" if match.group(1) else "name" if match.group(2) else "number"
            self.tokens.append((kind, match.group(match.lastindex), match.start(match.lastindex)))
            pos = match.end()
        self.index = 0

    def peek(self) -> tuple[str, str, int]:
        return self.tokens[self.index] if self.index < len(self.tokens) else ("end", "", len(self.text))

    def take(self, word: str | None = None) -> tuple[str, str, int]:
        token = self.peek()
        if word is not None and token[1] != word:
            found = f"'{token[1]}'" if token[0] != "end" else "the end of the formula"
            raise LtlError(f"expected '{word}' but found {found}", token[2])
        self.index += 1
        return token

    def formula(self, depth: int = 0) -> Node:
        """Loosest first: <-> and -> (to the right), |, &, then the prefix operators."""
        if depth > MAX_DEPTH:
            raise LtlError("the LTL formula is nested too deeply", self.peek()[2])
        left = self.binary("|", "or", depth)
        kind, word, offset = self.peek()
        if kind == "op" and word in ("->", "<->"):
            self.take()
            right = self.formula(depth + 1)
            return Node("implies" if word == "->" else "iff", offset, (left, right))
        return left

    def binary(self, symbol: str, op: str, depth: int) -> Node:
        inner = (lambda: self.binary("&", "and", depth)) if symbol == "|" else (lambda: self.unary(depth))
        args = [inner()]
        offset = self.peek()[2]
        while self.peek()[:2] == ("op", symbol):
            self.take()
            args.append(inner())
        return args[0] if len(args) == 1 else Node(op, offset, tuple(args))

    def unary(self, depth: int) -> Node:
        if depth > MAX_DEPTH:
            raise LtlError("the LTL formula is nested too deeply", self.peek()[2])
        kind, word, offset = self.peek()
        prefixes = {"!": "not", "[]": "always", "<>": "eventually"}
        if kind == "op" and word in prefixes:
            self.take()
            return Node(prefixes[word], offset, (self.unary(depth + 1),))
        if kind == "op" and word == "(":
            self.take()
            inner = self.formula(depth + 1)
            self.take(")")
            return inner
        following = self.tokens[self.index + 1][1] if self.index + 1 < len(self.tokens) else ""
        if kind == "name" and word.lower() == "next" and following == "(":
            self.take()
            return Node("next", offset, (self.unary(depth + 1),))
        if kind == "name" and word.upper() in ("TRUE", "FALSE"):
            self.take()
            return Node("const", offset, value=word.upper() == "TRUE")
        if kind == "name":
            self.take()
            if self.peek()[:2] in (("op", "="), ("op", "!=")):
                compare = self.take()[1]
                value_kind, value, value_offset = self.take()
                if value_kind not in ("name", "number"):
                    raise LtlError("expected a value after the comparison", value_offset)
                return Node("compare", offset, word=word, compare=compare,
                            value=int(value) if value_kind == "number" else value)
            return Node("name", offset, word=word)
        found = f"'{word}'" if kind != "end" else "the end of the formula"
        raise LtlError(f"expected a proposition, '(', '!', '[]', '<>' or 'next(' but found {found}", offset)


def token_length(text: str, offset: int) -> int:
    """How long the token at ``offset`` is (1 where none starts), for the caret under it."""
    match = TOKEN.match(text, offset)
    return len(match.group(match.lastindex)) if match and match.start(match.lastindex) == offset else 1


def parse(text: str) -> Node:
    """The formula written in ``text``; an LtlError at the first thing that is not LTL."""
    parser = _Parser(text)
    if not parser.tokens:
        raise LtlError("the LTL formula is empty", 0, 'write a formula, e.g. ltl "[]<>(deck)"')
    tree = parser.formula()
    kind, word, offset = parser.peek()
    if kind != "end":
        raise LtlError(f"unexpected '{word}' after the end of the formula", offset)
    return tree


def gr1_parts(tree: Node) -> list[tuple[str, Node]]:
    """The conjuncts of a formula as (init | safety | liveness, body); anything else is not GR(1)."""
    stack, parts = [tree], []
    while stack:
        node = stack.pop()
        if node.op == "and" and any(_temporal(a) for a in node.args):
            stack.extend(reversed(node.args))
            continue
        if node.op == "always" and node.args[0].op == "eventually":
            kind, body = "liveness", node.args[0].args[0]
        elif node.op == "always":
            kind, body = "safety", node.args[0]
        else:
            kind, body = "init", node
        inner = next((n for n in _nodes(body) if n.op in ("always", "eventually")), None)
        if inner is not None:
            raise LtlError(
                f"'{'[]' if inner.op == 'always' else '<>'}' here is not GR(1)", inner.offset,
                "GR(1) takes a conjunction of φ (the first state), [] φ (every step, next one level deep) and "
                "[]<> φ (infinitely often), φ without [] or <>",
            )
        parts.append((kind, body))
    return parts


def _temporal(node: Node) -> bool:
    return any(n.op in ("always", "eventually") for n in _nodes(node))


def _nodes(node: Node):
    stack = [node]
    while stack:
        n = stack.pop()
        yield n
        stack.extend(n.args)
