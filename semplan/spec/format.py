"""The canonical layout of a ``.spec`` file, as ``semplan fmt`` writes it.

The grammar throws comments away, so the formatter works on the token stream
instead of the syntax tree: it parses with the spec grammar keeping every token,
collects the comments through a lexer callback, and lays the tokens out again
line by line. Only whitespace and the case of keywords change, which
:func:`format_text` checks on its own output before returning it.

The canonical form:

* keywords in lower case (``If`` -> ``if``); names, numbers and strings as written;
* one space between words, none before ``,`` ``.`` ``:`` ``)`` or after ``(``,
  one after ``,``; ``0..5`` without spaces; comparisons spaced (``battery >= 3``);
* every statement and comment starts in column 1, a trailing comment follows
  its statement after two spaces;
* runs of blank lines become one; no blank lines at the start or the end;
  the file ends with one newline.
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Iterator
from dataclasses import dataclass

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedInput

from semplan.spec.parser import GRAMMAR_PATH, grammar_cache, parse_text

#: tokens after which no space follows
_NO_SPACE_AFTER = frozenset({"(", ".."})
#: tokens before which no space goes
_NO_SPACE_BEFORE = frozenset({",", ".", ":", ")", ".."})
#: the separator between a statement and its trailing comment
COMMENT_GAP = "  "


@dataclass(frozen=True)
class Layout:
    """A file reduced to what formatting must keep: tokens and comments, by line."""

    #: (line, tokens) for each line holding a statement, in order
    statements: tuple[tuple[int, tuple[Token, ...]], ...]
    #: line -> the comment text on that line
    comments: dict[int, str]
    #: the number of source lines
    line_count: int


class _CommentSink:
    """The lexer callback collecting comments; the list is swapped per parse under a lock."""

    def __init__(self) -> None:
        self.comments: list[Token] = []

    def __call__(self, token: Token) -> Token:
        self.comments.append(token)
        return token


@functools.lru_cache(maxsize=1)
def _token_parser() -> tuple[Lark, _CommentSink, threading.Lock]:
    sink = _CommentSink()
    lark = Lark(
        GRAMMAR_PATH.read_text(encoding="utf-8"),
        parser="lalr",
        lexer="contextual",
        keep_all_tokens=True,
        maybe_placeholders=False,
        lexer_callbacks={"COMMENT": sink},
        cache=grammar_cache("formatter"),
    )
    return lark, sink, threading.Lock()


@functools.lru_cache(maxsize=1)
def _keyword_terminals() -> dict[str, str]:
    """Terminal name -> keyword for every word the grammar spells out literally ("always"i, "if"i, ...).

    Only these are case-insensitive; names and every other pattern keep their case.
    """
    lark, _sink, _lock = _token_parser()
    return {
        t.name: str(t.pattern.value).lower()
        for t in lark.terminals
        if t.pattern.type == "str" and str(t.pattern.value).isalpha()
    }


def keywords() -> tuple[str, ...]:
    """Every keyword of the language, lower case, sorted (from the grammar, for completion)."""
    return tuple(sorted(set(_keyword_terminals().values())))


def _tokens(tree: Tree) -> Iterator[Token]:
    """The tree's tokens in source order (iteratively; a file of 10,000 rules is a wide tree)."""
    stack: list[Tree | Token] = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, Token):
            yield node
        else:
            stack.extend(reversed(node.children))


def layout(text: str, filename: str = "<string>") -> Layout:
    """Tokens and comments of ``text`` by line; a syntax error is the parser's SemplanError."""
    source = text if text.endswith("\n") else text + "\n"
    lark, sink, lock = _token_parser()
    with lock:
        sink.comments = []
        try:
            tree = lark.parse(source)
        except UnexpectedInput:
            tree = None
        comment_tokens = sink.comments
    if tree is None:
        parse_text(text, filename)  # raises the spec parser's positioned diagnostic
        raise AssertionError("the spec parser accepted what the token parser rejected")
    by_line: dict[int, list[Token]] = {}
    for token in _tokens(tree):
        if token.type != "_NL":
            by_line.setdefault(token.line, []).append(token)
    comments = {c.line: str(c).rstrip() for c in comment_tokens}
    statements = tuple((line, tuple(tokens)) for line, tokens in sorted(by_line.items()))
    return Layout(statements, comments, len(source.splitlines()))


def _word(token: Token) -> str:
    return str(token).lower() if token.type in _keyword_terminals() else str(token)


def format_statement(tokens: tuple[Token, ...]) -> str:
    """One statement's tokens with canonical spacing and keyword case."""
    out: list[str] = []
    previous = None
    for token in tokens:
        word = _word(token)
        if previous is not None and previous not in _NO_SPACE_AFTER and word not in _NO_SPACE_BEFORE:
            out.append(" ")
        out.append(word)
        previous = word
    return "".join(out)


def format_text(text: str, filename: str = "<string>") -> str:
    """The canonical form of a spec's text; idempotent, keeps every comment.

    Raises SemplanError (positioned) for a syntax error.
    """
    source = layout(text, filename)
    statements = dict(source.statements)
    lines: list[str] = []
    for number in range(1, source.line_count + 1):
        comment = source.comments.get(number)
        if number in statements:
            line = format_statement(statements[number])
            lines.append(line + COMMENT_GAP + comment if comment else line)
        elif comment:
            lines.append(comment)
        elif lines and lines[-1] != "":
            lines.append("")
    while lines and lines[-1] == "":
        lines.pop()
    result = "\n".join(lines) + "\n" if lines else ""
    _check_same_content(source, layout(result, filename))
    return result


def _signature(source: Layout) -> tuple[list[tuple[str, str]], list[str]]:
    words = [(t.type, _word(t)) for _line, tokens in source.statements for t in tokens]
    return words, [source.comments[line] for line in sorted(source.comments)]


def _check_same_content(before: Layout, after: Layout) -> None:
    """Formatting may change layout and keyword case only; anything else is a bug here."""
    if _signature(before) != _signature(after):
        raise AssertionError("formatting changed the tokens or comments of the spec")


__all__ = ["COMMENT_GAP", "Layout", "format_statement", "format_text", "keywords", "layout"]
